// Bounded inputs: numeric options refuse NaN, Inf and values out of range where they are parsed
// (exit 2, one short message with the range); inputs must be regular files; clear messages for the
// mistakes a user makes.
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "testing/run.h"
#include "testing/temp_dir.h"

using shadelab::testing::runShadelab;
using shadelab::testing::TempDirTest;
namespace fs = std::filesystem;

namespace {

class Inputs : public TempDirTest {
protected:
  Inputs() : TempDirTest("inputs") {}
  std::string shtest() const
  {
    std::ofstream(dir / "one.shtest") << "TEST(Tiny, Passes) { EXPECT_EQ(1, 1); }\n";
    return path("one.shtest");
  }

  // Exit 2, a message naming `option`, short (no 300-digit bounds) and nothing written.
  void expectUsageError(const std::string& args, const std::string& option)
  {
    const auto r = runShadelab(args);
    EXPECT_EQ(r.exitCode, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(option), std::string::npos) << args << ": " << r.err;
    EXPECT_LT(r.err.size(), 300u) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.exr")) << args;
  }
};

}  // namespace

TEST_F(Inputs, TimeoutMustBeAFinitePositiveNumberWithinTheCap)
{
  const std::string out = " -W 8 -H 8 -o " + path("out.exr");
  for (const char* v : {"nan", "inf", "-inf", "1e20", "1e309", "0", "-1", "abc", "''", "100000"}) {
    expectUsageError("render --validate" + out + " --timeout " + v, "--timeout");
    expectUsageError("bench --validate -W 8 -H 8 --frames 1 --timeout " + std::string(v), "--timeout");
  }
  for (const char* v : {"nan", "inf", "0", "1e20", "3601"})
    expectUsageError("test --validate " + shtest() + " --timeout " + v, "--timeout");
  // The cap itself is accepted: a normal render does not fail at once.
  const auto r = runShadelab("render --validate" + out + " --timeout 86400");
  EXPECT_EQ(r.exitCode, 0) << r.err;
}

TEST_F(Inputs, ExposureAndDurationAreBounded)
{
  const std::string out = "render --validate -W 8 -H 8 -o " + path("out.exr") + " --png " + path("out.png");
  for (const char* v : {"nan", "inf", "1e309", "''", "128", "-128"})
    expectUsageError(out + " --exposure " + v, "--exposure");
  EXPECT_EQ(runShadelab(out + " --exposure -3.5").exitCode, 0);
  fs::remove(dir / "out.exr");
  for (const char* v : {"nan", "0", "-1", "inf", "1e300"})
    expectUsageError("bench --validate -W 8 -H 8 --duration " + std::string(v), "--duration");
}

TEST_F(Inputs, MessagesAreClear)
{
  const auto unknown = runShadelab("rendr -o x.exr");
  EXPECT_EQ(unknown.exitCode, 2);
  EXPECT_NE(unknown.err.find("unknown subcommand 'rendr'"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("render"), std::string::npos) << unknown.err;

  const std::string out = "render --validate -W 8 -H 8 -o " + path("out.exr");
  expectUsageError(out + " --scene 1", "--scene");
  expectUsageError(out + " --brdf ''", "--brdf");
  expectUsageError("render --validate -o " + path("out.exr") + " --png " + path("out.png") + " -W 60000 -H 60000",
                   "larger than the PNG encoder");
  expectUsageError("test --validate " + shtest() + " -D 1bad=2", "-D 1bad=2");
  expectUsageError("test --validate " + shtest() + " -D ''", "-D");
}

TEST_F(Inputs, InputsMustBeRegularFiles)
{
  ASSERT_EQ(::mkfifo(path("f.brdf").c_str(), 0644), 0);
  ASSERT_EQ(::mkfifo(path("f.gltf").c_str(), 0644), 0);
  ASSERT_EQ(::mkfifo(path("f.shtest").c_str(), 0644), 0);
  const std::string out = " -W 8 -H 8 -o " + path("out.exr");
  for (const std::string& args :
       {"render --validate" + out + " --brdf " + path("f.brdf"), "render --validate " + path("f.gltf") + out,
        "brdf eval --validate " + path("f.brdf") + " --theta-in 0 --theta-out 0 --phi-out 0", "info " + path("f.gltf"),
        "test --validate " + path("f.shtest"), "test --validate " + dir.string()}) {
    const auto r = runShadelab(args);
    EXPECT_EQ(r.exitCode, 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << args << ": " << r.err;
  }
}

TEST_F(Inputs, TestFilesMustBeShtestText)
{
  std::ofstream(dir / "garbage.shtest", std::ios::binary) << std::string(
    "\x7f"
    "ELF\0\0\x01\x02",
    8);
  const auto binary = runShadelab("test --validate " + path("garbage.shtest"));
  EXPECT_EQ(binary.exitCode, 1) << binary.err;
  EXPECT_NE(binary.err.find("not a text file"), std::string::npos) << binary.err;
  std::ofstream(dir / "empty.shtest") << "// nothing here\n";
  const auto none = runShadelab("test --validate " + path("empty.shtest"));
  EXPECT_EQ(none.exitCode, 1) << none.out << none.err;
  EXPECT_NE(none.err.find("no TEST"), std::string::npos) << none.err;
}

TEST_F(Inputs, ARelativeCacheHomeIsIgnored)
{
  // XDG: a relative XDG_CACHE_HOME is invalid; it must not put a cache under the working folder.
  const auto r = runShadelab("render --validate -W 8 -H 8 -o " + path("out.exr"),
                             "-u SHADELAB_SHADER_CACHE XDG_CACHE_HOME=rel-cache-" + std::to_string(::getpid()) +
                               " HOME=rel-home-" + std::to_string(::getpid()));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  // (Mesa's own cache may still go there where MESA_SHADER_CACHE_DIR is not set.)
  EXPECT_FALSE(fs::exists("rel-cache-" + std::to_string(::getpid()) + "/shadelab"));
  EXPECT_FALSE(fs::exists("rel-home-" + std::to_string(::getpid()) + "/.cache/shadelab"));
  std::error_code ec;
  fs::remove_all("rel-cache-" + std::to_string(::getpid()), ec);
  fs::remove_all("rel-home-" + std::to_string(::getpid()), ec);
}

TEST_F(Inputs, DevicesWithoutADriverIsAnError)
{
  const auto r = runShadelab("devices", "VK_ICD_FILENAMES=/nonexistent.json VK_DRIVER_FILES=/nonexistent.json");
  EXPECT_EQ(r.exitCode, 1) << r.out;
  EXPECT_NE(r.err.find("no Vulkan device"), std::string::npos) << r.err;
}

TEST_F(Inputs, BrdfEvalFlagsNaNAndHasATimeout)
{
  std::ofstream(dir / "nan.brdf") << "analytic\n::begin shader\n"
                                     "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(sqrt(-dot(L, N))); }\n"
                                     "::end shader\n";
  const auto r =
    runShadelab("brdf eval --validate " + path("nan.brdf") + " --theta-in 0:20:10 --theta-out 0 --phi-out 0 --timeout 30");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("nan"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("returned NaN or Inf for 3 of 3"), std::string::npos) << r.err;
  expectUsageError("brdf eval --validate lambert --theta-in 0 --theta-out 0 --phi-out 0 --timeout nan", "--timeout");
}

// A valid scene the camera does not see renders, with a warning instead of a silent empty image.
TEST_F(Inputs, AnEmptyViewWarns)
{
  std::ofstream(dir / "away.gltf")
    << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}], "nodes": [{"mesh": 0}, )"
       R"({"camera": 0, "translation": [0, 0, 5], "rotation": [0, 1, 0, 0]}], "cameras": [{"type": "perspective", )"
       R"("perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100}}], "meshes": [{"primitives": [{"attributes": )"
       R"({"POSITION": 0}}]}], "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", )"
       R"("min": [0, 0, 0], "max": [1, 1, 0]}], "bufferViews": [{"buffer": 0, "byteLength": 36}], "buffers": )"
       R"([{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]})";
  const auto r = runShadelab("render --validate " + path("away.gltf") + " -W 16 -H 16 -o " + path("out.exr"));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("no pixel is covered"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out.exr"));
}

// Row counts inside the documented range that no device buffer holds are refused before any
// allocation (4096 rings is 2 GB of vertices; it crashed after a minute), naming what fits.
TEST_F(Inputs, TessellationBeyondTheDeviceIsRefusedUpFront)
{
  const auto start = std::chrono::steady_clock::now();
  expectUsageError("render --validate --tessellation 4096 -o " + path("out.exr"), "at most");
  expectUsageError("bench --validate -W 8 -H 8 --frames 1 --tessellation 4096", "at most");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));
}

TEST_F(Inputs, SweepErrorsNameTheSweep)
{
  const auto r = runShadelab("render --validate -W 8 -H 8 -o " + path("out.exr") + " --sweep n=abc:5");
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find("--sweep n=abc:5"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("--param"), std::string::npos) << r.err;
}
