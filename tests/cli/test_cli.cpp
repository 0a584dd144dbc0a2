// The CLI as a user meets it: the real binary, its exit codes, its messages and its files.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "image/exr.h"
#include "testing/run.h"
#include "testing/temp_dir.h"

using namespace shadelab;
using shadelab::testing::runShadelab;
using shadelab::testing::TempDirTest;
namespace fs = std::filesystem;

namespace {

class Cli : public TempDirTest {
protected:
  Cli() : TempDirTest("cli") {}
  std::string out(const std::string& name = "out.exr") const { return path(name); }
  bool empty() const { return fs::is_empty(dir); }
  static size_t lines(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }
};

}  // namespace

TEST_F(Cli, RendersTheDefaultSceneWithItsAttributes)
{
  const auto r = runShadelab("render -o " + out() + " --png " + out("out.png") + " -W 160 -H 90 --validate");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("wrote"), std::string::npos);
  const ExrImage img = readExr(out());
  EXPECT_EQ(img.width, 160u);
  EXPECT_EQ(img.height, 90u);
  EXPECT_EQ(img.type, ExrPixelType::Half);
  for (const char* a : {"shadelabVersion", "device", "driverVersion", "brdf", "shading", "scene", "worldToCamera", "projection",
                        "renderTimeSeconds"})
    EXPECT_EQ(img.attributes.count(a), 1u) << a;
  EXPECT_EQ(std::get<std::string>(img.attributes.at("brdf")), "blinn-phong");
  EXPECT_TRUE(fs::exists(out("out.png")));
}

TEST_F(Cli, FloatExrOnRequest)
{
  const auto r = runShadelab("render -o " + out() + " -W 32 -H 32 --exr-type float --validate");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(readExr(out()).type, ExrPixelType::Float);
}

TEST_F(Cli, UnknownOptionIsAUsageError)
{
  const auto r = runShadelab("render -o " + out() + " --no-such-option");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--no-such-option"), std::string::npos) << r.err;
  EXPECT_TRUE(empty());
}

TEST_F(Cli, BadImageSizesAreUsageErrors)
{
  for (const std::string size : {"-W 0", "-H 0", "-W -5", "-W abc", "-H 1.5", "-W 1000000"}) {
    const auto r = runShadelab("render -o " + out() + " " + size);
    EXPECT_EQ(r.exitCode, 2) << size << ": " << r.err;
    EXPECT_LE(lines(r.err), 2u) << size << ": " << r.err;
    EXPECT_FALSE(r.err.empty()) << size;
    EXPECT_TRUE(empty()) << size;
  }
}

TEST_F(Cli, OutputFolderMustExist)
{
  const auto r = runShadelab("render -o " + (dir / "nope" / "x.exr").string());
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  EXPECT_TRUE(empty());
}

TEST_F(Cli, OutputPathMustNotBeAFolder)
{
  fs::create_directories(dir / "adir");
  const auto r = runShadelab("render -o " + (dir / "adir").string());
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
}

TEST_F(Cli, OutputFolderMustBeWritable)
{
  // Root ignores permission bits, so use a read-only mount where there is one.
  fs::path target;
  if (::geteuid() != 0) {
    fs::create_directories(dir / "ro");
    fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    target = dir / "ro" / "x.exr";
  } else {
    for (const char* candidate : {"/proc/x.exr", "/sys/x.exr"})
      if (::access(fs::path(candidate).parent_path().c_str(), W_OK) != 0) target = candidate;
  }
  if (target.empty()) GTEST_SKIP() << "running as root with no read-only folder to try";
  const auto r = runShadelab("render -o " + target.string());
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("not writable"), std::string::npos) << r.err;
  fs::permissions(dir / "ro", fs::perms::owner_all, fs::perm_options::replace);
}

TEST_F(Cli, NoVulkanDeviceIsAClearError)
{
  const auto r = runShadelab("render -o " + out(), "VK_ICD_FILENAMES=/nonexistent.json VK_DRIVER_FILES=/nonexistent.json");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("no Vulkan device"), std::string::npos) << r.err;
  EXPECT_TRUE(empty());
}

TEST_F(Cli, UnknownDeviceIsAnError)
{
  const auto r = runShadelab("render -o " + out() + " --device no-such-gpu");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("no such device"), std::string::npos) << r.err;
  EXPECT_TRUE(empty());
}

TEST_F(Cli, AFailedRunLeavesAnExistingOutputUntouched)
{
  std::ofstream(out()) << "previous render";
  const auto r = runShadelab("render -o " + out() + " --brdf no-such-model");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("unknown BRDF"), std::string::npos) << r.err;
  std::ifstream in(out());
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "previous render");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST_F(Cli, DevicesListsIndexNameTypeAndUuid)
{
  const auto r = runShadelab("devices");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("0: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("type "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("uuid "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Vulkan 1."), std::string::npos) << r.out;
}

TEST_F(Cli, VersionAndHelp)
{
  const auto v = runShadelab("--version");
  EXPECT_EQ(v.exitCode, 0);
  EXPECT_NE(v.out.find("shadelab "), std::string::npos);
  for (const std::string cmd : {"--help", "render --help", "devices --help", "brdfs --help"}) {
    const auto h = runShadelab(cmd);
    EXPECT_EQ(h.exitCode, 0) << cmd;
    EXPECT_NE(h.out.find("Usage"), std::string::npos) << cmd << ": " << h.out;
  }
  EXPECT_EQ(runShadelab("").exitCode, 2) << "a subcommand is required";
}
