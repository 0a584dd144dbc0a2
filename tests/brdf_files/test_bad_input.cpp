// One test per kind of bad .brdf input, through the real binary as a user meets it:
// `shadelab render --brdf bad.brdf -o out.exr` prints "shadelab: bad.brdf:LINE: ...", exits 1 and
// writes no output file. A BRDF returning NaN or Inf renders (values replaced by 0, a warning with
// the count); a BRDF that never ends is stopped by --timeout (docs/brdf-files.md, "Bad input").
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "image/exr.h"
#include "testing/run.h"

namespace fs = std::filesystem;
using shadelab::testing::runShadelab;

namespace {

class BadBrdf : public ::testing::Test {
protected:
  void SetUp() override
  {
    std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::replace(name.begin(), name.end(), '/', '-');  // a TEST_P's name is Test/Param
    dir_ = fs::temp_directory_path() / ("shadelab-bad-brdf-" + std::to_string(::getpid()) + "-" + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text)
  {
    const fs::path p = dir_ / "bad.brdf";
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  std::string out() const { return (dir_ / "out.exr").string(); }

  // Renders `text` as a .brdf file; expects exit 1, `message` after "bad.brdf:LINE: ", no output.
  void expectRejected(const std::string& text, int line, const std::string& message, const std::string& extra = "")
  {
    const std::string file = write(text);
    const auto r = runShadelab("render --brdf " + file + " -o " + out() + " -W 32 -H 32 --validate " + extra);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    const std::string where = file + ":" + std::to_string(line) + ":";
    EXPECT_NE(r.err.find(where), std::string::npos) << "expected " << where << " in:\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << "expected '" << message << "' in:\n" << r.err;
    EXPECT_FALSE(fs::exists(out())) << "an output file was written";
  }

  fs::path dir_;
};

const std::string kShader =
  "::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(0.1); }\n::end shader\n";

// What the parser refuses: the line it names and the message after "bad.brdf:LINE: ".
struct Rejection {
  const char* kind;  // the test's name
  std::string text;
  int line;
  std::string message;
  friend void PrintTo(const Rejection& r, std::ostream* os) { *os << r.kind; }
};

const Rejection kRejections[] = {
  {"MissingTypeLine", "::begin parameters\nfloat n 1 2 1\n::end parameters\n" + kShader, 1, "expected the type line 'analytic'"},
  {"WrongTypeLine", "# a comment first is fine\nmeasured\n" + kShader, 2, "expected the type line 'analytic', found 'measured'"},
  {"UnknownSection", "analytic\n::begin parameters\n::end parameters\n::begin textures\n::end textures\n" + kShader, 4,
   "unknown section 'textures'"},
  {"MalformedParameterLine", "analytic\n::begin parameters\nfloat n 1 100 10\nfloat m 0 1\n::end parameters\n" + kShader, 4,
   "a float parameter takes NAME MIN MAX DEFAULT"},
  {"ParameterValueNotANumber", "analytic\n::begin parameters\nfloat m zero 1 0.5\n::end parameters\n" + kShader, 3,
   "the minimum of parameter 'm': 'zero' is not a number"},
  {"ParameterValueBeyondFloat", "analytic\n::begin parameters\nfloat m -1e300 1 0.5\n::end parameters\n" + kShader, 3,
   "the minimum of parameter 'm': '-1e300' is beyond a float's range"},
  {"ParameterValueNotFinite", "analytic\n::begin parameters\nfloat m 0 inf 0.5\n::end parameters\n" + kShader, 3,
   "the maximum of parameter 'm': 'inf' is not finite"},
  {"TagOutsideTheComment", "analytic\n::begin parameters\nfloat r 0 1 0.5 {roughness}\n::end parameters\n" + kShader, 3,
   "'{roughness}': a material tag goes at the end of the line's comment, after '#'"},
  {"UnknownParameterType", "analytic\n::begin parameters\ncolour c 1 1 1\n::end parameters\n" + kShader, 3,
   "unknown parameter type 'colour'"},
  {"KeywordAsParameterName", "analytic\n::begin parameters\nfloat float 0 1 0.5\n::end parameters\n" + kShader, 3,
   "'float' cannot name a parameter"},
  {"DefaultOutsideRange", "analytic\n::begin parameters\nfloat n 1 100 1000\n::end parameters\n" + kShader, 3,
   "parameter 'n': default 1000 is outside [1, 100]"},
  {"DuplicateNames", "analytic\n::begin parameters\nfloat n 1 100 10\nbool n 1\n::end parameters\n" + kShader, 4,
   "duplicate parameter 'n' (first declared at line 3)"},
  {"NoBrdfFunction",
   "analytic\n::begin shader\n// vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) is only a comment\nvec3 brdf(vec3 L, vec3 V, "
   "vec3 N, vec3 X, vec3 Y) { return vec3(0); }\n::end shader\n",
   3, "the shader defines no function 'vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)'"},
  {"WrongSignature", "analytic\n::begin shader\n\nfloat BRDF(vec3 L, vec3 V, vec3 N) { return 0.0; }\n::end shader\n", 4,
   "BRDF has the wrong signature"},
  {"UnclosedSection", "analytic\n::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(0); }\n", 2,
   "section 'shader' is never closed"},
};

class RejectedBrdf : public BadBrdf, public ::testing::WithParamInterface<Rejection> {};

}  // namespace

TEST_P(RejectedBrdf, NamesTheLineAndWritesNoOutput) { expectRejected(GetParam().text, GetParam().line, GetParam().message); }

INSTANTIATE_TEST_SUITE_P(BadBrdf, RejectedBrdf, ::testing::ValuesIn(kRejections),
                         [](const ::testing::TestParamInfo<Rejection>& c) { return std::string(c.param.kind); });

// Input of any size is scanned without recursion: a name longer than GLSL allows is one line of
// error, 200,000 spaces inside the BRDF signature parse and render.
TEST_F(BadBrdf, ParameterNameLongerThanGlslAllows)
{
  const std::string name(30000, 'k');
  expectRejected("analytic\n::begin parameters\nfloat " + name + " 0 1 0.5\n::end parameters\n" + kShader, 3,
                 "a parameter name of 30000 characters; GLSL allows at most 1024");
}

TEST_F(BadBrdf, HugeSpacesInTheSignatureParse)
{
  const std::string file = write("analytic\n::begin shader\nvec3 BRDF(vec3 L," + std::string(200000, ' ') +
                                 "vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(0.1); }\n::end shader\n");
  const auto r = runShadelab("render --brdf " + file + " -o " + out() + " -W 32 -H 32 --validate");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(fs::exists(out()));
}

TEST_F(BadBrdf, MissingFile)
{
  const auto r = runShadelab("render --brdf " + (dir_ / "absent.brdf").string() + " -o " + out() + " -W 32 -H 32");
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("absent.brdf: no such BRDF file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out()));
}

// glslang's message, located at the .brdf line (the #line directive before the model's code; the
// compatibility rewrites add no line).
TEST_F(BadBrdf, GlslErrorNamesTheBrdfFileAndLine)
{
  expectRejected(
    "analytic\n::begin parameters\nfloat n 1 100 10\n::end parameters\n::begin shader\n"
    "vec3 reflect(vec3 I, vec3 N) { return 2*dot(I,N)*N - I; }\n"
    "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n    float x = n * 2;\n"
    "    return vec3(x) * notDeclared;\n}\n::end shader\n",
    10, "notDeclared", "--shading gouraud");
}

// NaN and Inf from the BRDF: the image is written with those lighting contributions replaced by 0
// (no NaN reaches it) and a warning gives the number of pixels affected, at every shading
// frequency (at Gouraud and flat, the pixels of triangles with an affected corner). Exit 0.
TEST_F(BadBrdf, NanAndInfAreReplacedCountedAndWarned)
{
  const std::string file = write(
    "analytic\n::begin shader\n"
    "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
    "    float z = dot(N, V) - 2.0;\n"  // < 0: sqrt gives NaN, 1/0 Inf
    "    return X.x > 0.0 ? vec3(sqrt(z)) : vec3(1.0 / (z - z));\n}\n::end shader\n");
  for (const std::string type : {"float", "half"})
    for (const std::string shading : {"phong", "gouraud", "flat"}) {
      SCOPED_TRACE(type + " " + shading);
      const auto r = runShadelab("render --brdf " + file + " -o " + out() + " -W 64 -H 48 --exr-type " + type +
                                 " --validate --shading " + shading);
      ASSERT_EQ(r.exitCode, 0) << shading << ": " << r.err;
      const size_t at = r.err.find("returned NaN or Inf in ");
      ASSERT_NE(at, std::string::npos) << r.err;
      EXPECT_NE(r.err.find("pixels; those values were replaced by 0"), std::string::npos) << r.err;
      const unsigned long reported = std::stoul(r.err.substr(at + std::strlen("returned NaN or Inf in ")));
      ASSERT_TRUE(fs::exists(out()));
      const shadelab::ExrImage img = shadelab::readExr(out());
      ASSERT_FALSE(img.layers.empty());
      size_t bad = 0, covered = 0;
      for (const auto& [name, rgba] : img.layers) {
        for (float v : rgba)
          bad += !std::isfinite(v);
        for (size_t i = 3; i < rgba.size(); i += 4)
          covered += rgba[i] == 1.0f;  // the flag alpha was reset to that of any covered pixel
      }
      EXPECT_EQ(bad, 0u) << shading << ": NaN or Inf reached the image";
      // Every lit pixel of the default scene sees a light above its horizon, so the count is the
      // lit pixels: more than half of those covered, never more than all of them.
      EXPECT_GT(reported, covered / 2) << shading << ": " << r.err;
      EXPECT_LE(reported, covered) << shading << ": " << r.err;
    }
}

// Radiance beyond half's range is Inf in the RGBA16F target; the readback clamps it to the
// largest finite half, 65504, and it is no NaN: no warning.
TEST_F(BadBrdf, RadianceBeyondHalfIsClampedToTheLargestHalf)
{
  const std::string file = write(
    "analytic\n::begin shader\n"
    "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(1e9); }\n::end shader\n");
  const auto r = runShadelab("render --brdf " + file + " -o " + out() + " -W 64 -H 48 --validate");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err.find("NaN"), std::string::npos) << r.err;
  const shadelab::ExrImage img = shadelab::readExr(out());
  ASSERT_FALSE(img.layers.empty());
  size_t clamped = 0, bad = 0;
  for (float v : img.layers.begin()->second) {
    bad += !std::isfinite(v);
    clamped += v == 65504.0f;
  }
  EXPECT_EQ(bad, 0u);
  EXPECT_GT(clamped, 64u * 48u / 4u);
}

// lavapipe cannot preempt a shader: the fence wait gives up after --timeout seconds, the binary
// prints the reason and leaves at once (_Exit(1)) with the device still spinning; no output file.
// The loop guard ends any loop of the model after 65000 iterations, so "endless" here means 65000
// iterations of sin in each of a million pixels: minutes of work, far past the timeout.
TEST_F(BadBrdf, EndlessLoopStopsAtTheTimeout)
{
  const std::string file = write(
    "analytic\n::begin parameters\nfloat step_ 0 1 0.5\n::end parameters\n::begin shader\n"
    "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
    "    float x = 0.0;\n    for (uint i = 0u; ; i++) {\n        x += step_ * sin(float(i));\n"
    "        if (x > 1e30) break;\n    }\n    return vec3(x);\n}\n::end shader\n");
  const auto start = std::chrono::steady_clock::now();
  const auto r = runShadelab("render --brdf " + file + " -o " + out() + " -W 1024 -H 1024 --timeout 2 --validate");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("did not finish within 2 s"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out()));
  EXPECT_LT(seconds, 30.0);
}

// lavapipe ends an invocation's loops after 65535 iterations without a word; the loop guard stops
// the model's loops before that and every path reports it at the loop's line: exit 1, no output.
TEST_F(BadBrdf, EndlessLoopIsReportedAtItsLineByEveryPath)
{
  const std::string file = write(
    "analytic\n::begin parameters\nfloat step_ 0 1 0.5\n::end parameters\n::begin shader\n"
    "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
    "    float s = 0.0;\n    float a = 1.0;\n    while (a > -1.0) s += step_;\n    return vec3(s * 1e-6);\n}\n::end shader\n");
  const std::string where = file + ":10: the loop at line 10 of model 'bad' ran past ";
  for (const char* options : {"--shading phong", "--shading gouraud", "--shading flat", "--renderer ray"}) {
    const auto r = runShadelab("render --brdf " + file + " -o " + out() + " -W 32 -H 24 --validate " + options);
    EXPECT_EQ(r.exitCode, 1) << options << ": " << r.err;
    EXPECT_NE(r.err.find(where), std::string::npos) << options << ": " << r.err;
    EXPECT_NE(r.err.find("it was stopped there and nothing is written"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out())) << options;
  }
  const auto e = runShadelab("brdf eval " + file + " --theta-in 30 --phi-in 0 --theta-out 0:60:30 --phi-out 180 --validate");
  EXPECT_EQ(e.exitCode, 1) << e.err;
  EXPECT_NE(e.err.find(where + "65000 iterations in one shader invocation (the model's loops together), in 3 samples"),
            std::string::npos)
    << e.err;
  EXPECT_EQ(e.out.find("theta_in"), std::string::npos) << e.out;
}

// A model whose loops end renders as the same model without loops, on both renderers.
TEST_F(BadBrdf, LoopsThatEndRenderAsWithoutThem)
{
  const std::string head =
    "analytic\n::begin parameters\ncolor c 0.3 0.5 0.7\n::end parameters\n::begin shader\n"
    "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n";
  const fs::path looped = dir_ / "looped.brdf", plain = dir_ / "plain.brdf";
  std::ofstream(looped)
    << head
    << "    vec3 s = vec3(0.0);\n    for (int k = 0; k < 4; ++k) s += 0.25 * c;\n"
       "    int j = 0;\n    while (j < 2) j++;\n    return s * float(j) * 0.5 / 3.14159265;\n}\n::end shader\n";
  std::ofstream(plain) << head << "    return c / 3.14159265;\n}\n::end shader\n";
  for (const char* options : {"--shading phong", "--shading gouraud", "--renderer ray --spp 2"}) {
    const std::string a = (dir_ / "a.exr").string(), b = (dir_ / "b.exr").string();
    const std::string common = std::string(" -W 48 -H 32 --exr-type float --validate ") + options;
    ASSERT_EQ(runShadelab("render --brdf " + looped.string() + " -o " + a + common).exitCode, 0) << options;
    ASSERT_EQ(runShadelab("render --brdf " + plain.string() + " -o " + b + common).exitCode, 0) << options;
    const auto ia = shadelab::readExr(a), ib = shadelab::readExr(b);
    const std::vector<float>&pa = ia.layers.at(""), &pb = ib.layers.at("");
    ASSERT_EQ(pa.size(), pb.size());
    // Float sums in another order: a few ulp of the brightest pixel.
    double brightest = 0.0, worst = 0.0;
    for (size_t i = 0; i < pa.size(); ++i) {
      brightest = std::max(brightest, double(pb[i]));
      worst = std::max(worst, double(std::abs(pa[i] - pb[i])));
    }
    EXPECT_GT(brightest, 0.01) << options;
    EXPECT_LT(worst, 1e-5 * brightest) << options;
  }
}
