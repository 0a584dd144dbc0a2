// `shadelab test` as a user meets it: the real binary on the device, its output, exit status and
// JSON, for passing files, each expectation kind failing, and every kind of bad input.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "testing/run.h"
#include "testing/temp_dir.h"

using shadelab::testing::runShadelab;
using shadelab::testing::TempDirTest;
namespace fs = std::filesystem;

namespace {

class ShtestCli : public TempDirTest {
protected:
  ShtestCli() : TempDirTest("shtest") {}
  std::string write(const std::string& name, const std::string& text)
  {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
  static bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }
};

// The expectation at `line` of `path` failed, and its report holds every string of `parts`.
::testing::AssertionResult failedWith(const std::string& out, const std::string& path, int line,
                                      std::initializer_list<const char*> parts)
{
  const std::string head = path + ":" + std::to_string(line) + ": Failure";
  const size_t at = out.find(head);
  if (at == std::string::npos) return ::testing::AssertionFailure() << "no '" << head << "' in\n" << out;
  const size_t end = out.find(": Failure", at + head.size());
  const std::string block = out.substr(at, end == std::string::npos ? std::string::npos : end - at);
  for (const char* p : parts)
    if (block.find(p) == std::string::npos) return ::testing::AssertionFailure() << "'" << p << "' missing from\n" << block;
  return ::testing::AssertionSuccess();
}

}  // namespace

TEST_F(ShtestCli, PassingFilePasses)
{
  const std::string f = write("pass.shtest",
                              "#include \"common/math.glsl\"\n"
                              "TEST(math, square) { EXPECT_EQ(slSqr(2.0), 4.0); }\n"
                              "TEST_GRID(math, sqr, 300) { EXPECT_GE(slSqr(float(i) - 150.0), 0.0); }\n");
  const auto r = runShadelab("test --validate " + f);
  ASSERT_EQ(r.exitCode, 0) << r.out << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(has(r.out, "[ RUN      ] math.square\n")) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\[       OK \] math\.sqr \([0-9.]+ ms\))"))) << r.out;
  EXPECT_TRUE(has(r.out, "[  PASSED  ] 2 tests.")) << r.out;
}

TEST_F(ShtestCli, EachExpectationKindFailsWithItsLineAndValues)
{
  const std::string f = write(
    "kinds.shtest",
    "TEST(pass, all) {\n"  // 1
    "  EXPECT_TRUE(true); EXPECT_FALSE(false); EXPECT_EQ(2, 2); EXPECT_NE(2u, 3u);\n"
    "  EXPECT_LT(1.0, 2.0); EXPECT_LE(2, 2); EXPECT_GT(3u, 2u); EXPECT_GE(ivec2(2, 3), ivec2(2, 1));\n"
    "  EXPECT_NEAR(1.0, 1.05, 0.1); EXPECT_NEAR_REL(100.0, 101.0, 0.02); EXPECT_ULP(1.0, 1.0000001, 1);\n"
    "  EXPECT_NEAR(vec3(1, 2, 3), vec3(1, 2.5, 3), vec3(0.1, 1.0, 0.1)); EXPECT_EQ(bvec2(true, false), bvec2(true, false));\n"
    "  float inf = uintBitsToFloat(0x7f800000u); EXPECT_NEAR(inf, inf, 0.0);\n"
    "}\n"
    "TEST(fail, all) {\n"                                                    // 8
    "  EXPECT_TRUE(1 > 2);\n"                                                // 9
    "  EXPECT_FALSE(2 > 1);\n"                                               // 10
    "  EXPECT_EQ(vec3(1, 2, 3), vec3(1, 2, 4));\n"                           // 11
    "  EXPECT_NE(7, 7);\n"                                                   // 12
    "  EXPECT_LT(3u, 2u);\n"                                                 // 13
    "  EXPECT_LE(2.5, 2.0);\n"                                               // 14
    "  EXPECT_GT(-1, 0);\n"                                                  // 15
    "  EXPECT_GE(vec2(0, 1), vec2(0, 2));\n"                                 // 16
    "  EXPECT_NEAR(1.0, 1.5, 0.1);\n"                                        // 17
    "  EXPECT_NEAR_REL(100.0, 110.0, 0.05);\n"                               // 18
    "  EXPECT_ULP(1.0, 1.0 + 1e-6, 4);\n"                                    // 19
    "  float nan = uintBitsToFloat(0x7fc00000u);\n"                          // 20
    "  EXPECT_NEAR(nan, nan, 1e30);\n"                                       // 21
    "  EXPECT_NEAR(vec3(1, 2, 3), vec3(1.5, 2, 3), vec3(0.1, 1.0, 0.1));\n"  // 22
    "  EXPECT_EQ(true, false);\n"                                            // 23
    "}\n"
    "TEST_GRID(fail, grid, 64) { EXPECT_NE(i, 37); }\n");  // 25
  const auto r = runShadelab("test --validate " + f);
  EXPECT_EQ(r.exitCode, 1) << r.out << r.err;
  EXPECT_TRUE(has(r.out, "[       OK ] pass.all")) << r.out;
  EXPECT_TRUE(failedWith(r.out, f, 9, {"Value of: 1 > 2", "Actual: false", "Expected: true"}));
  EXPECT_TRUE(failedWith(r.out, f, 10, {"Value of: 2 > 1", "Actual: true", "Expected: false"}));
  EXPECT_TRUE(failedWith(r.out, f, 11, {"Expected equality", "Which is: vec3(1, 2, 4)", "Failing components: z"}));
  EXPECT_TRUE(failedWith(r.out, f, 12, {"Expected: (7) != (7), actual: 7 vs 7"}));
  EXPECT_TRUE(failedWith(r.out, f, 13, {"Expected: (3u) < (2u), actual: 3u vs 2u"}));
  EXPECT_TRUE(failedWith(r.out, f, 14, {"Expected: (2.5) <= (2.0), actual: 2.5 vs 2"}));
  EXPECT_TRUE(failedWith(r.out, f, 15, {"Expected: (-1) > (0), actual: -1 vs 0"}));
  EXPECT_TRUE(failedWith(r.out, f, 16, {"vec2(0, 1) vs vec2(0, 2)", "Failing components: y"}));
  EXPECT_TRUE(failedWith(r.out, f, 17, {"The difference between 1.0 and 1.5 is 0.5, which exceeds 0.1"}));
  EXPECT_TRUE(failedWith(r.out, f, 18, {"relative difference between 100.0 and 110.0 is 0.0909"}));
  EXPECT_TRUE(failedWith(r.out, f, 19, {"are 8 ULPs apart, which exceeds 4"}));
  EXPECT_TRUE(failedWith(r.out, f, 21, {"nan evaluates to nan", "NaN is never near anything"}));
  EXPECT_TRUE(failedWith(r.out, f, 22, {"is vec3(0.5, 0, 0)", "Failing components: x"}));
  EXPECT_TRUE(failedWith(r.out, f, 23, {"Which is: true", "Which is: false"}));
  EXPECT_TRUE(failedWith(r.out, f, 25, {"(TEST_GRID index i = 37)", "actual: 37 vs 37"}));
  EXPECT_TRUE(has(r.out, "[  FAILED  ] 2 tests, listed below:")) << r.out;
  EXPECT_TRUE(has(r.out, "[  PASSED  ] 1 test.")) << r.out;
}

TEST_F(ShtestCli, FilterAndList)
{
  const std::string f = write("f.shtest",
                              "TEST(a, one) { EXPECT_TRUE(true); }\nTEST_GRID(a, two, 5) { EXPECT_TRUE(true); }\n"
                              "TEST(b, three) { EXPECT_TRUE(false); }\n");
  const auto list = runShadelab("test --list " + f);
  EXPECT_EQ(list.exitCode, 0) << list.err;
  EXPECT_EQ(list.out, "a.\n  one\n  two  # TEST_GRID 5\nb.\n  three\n");
  EXPECT_EQ(runShadelab("test --list --filter 'a.*-*two' " + f).out, "a.\n  one\n");
  const auto run = runShadelab("test --validate --filter 'a.*' " + f);
  EXPECT_EQ(run.exitCode, 0) << run.out;
  EXPECT_TRUE(has(run.out, "Running 2 tests")) << run.out;
  EXPECT_FALSE(has(run.out, "b.three")) << run.out;
  EXPECT_EQ(runShadelab("test --validate --filter 'b.*' " + f).exitCode, 1);
}

TEST_F(ShtestCli, CompileErrorsPointAtTheShtestLine)
{
  const std::string syntax = write("syntax.shtest", "// a comment\n\nTEST(a, b) {\n  float x = ;\n}\n");
  auto r = runShadelab("test --validate " + syntax);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, syntax + ":4: error:")) << r.err;
  EXPECT_TRUE(has(r.out, "did not compile")) << r.out;

  const std::string unknown = write("unknown.shtest", "TEST(a, b) {\n  EXPECT_FOO(1, 2);\n}\n");
  r = runShadelab("test --validate " + unknown);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, unknown + ":2: error: unknown expectation macro EXPECT_FOO")) << r.err;

  const std::string missing = write("missing.shtest", "\n#include \"common/no_such_file.glsl\"\nTEST(a, b) {}\n");
  r = runShadelab("test --validate " + missing);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, missing + ":2: error:")) << r.err;
  EXPECT_TRUE(has(r.err, "common/no_such_file.glsl")) << r.err;

  const std::string types = write("types.shtest", "TEST(a, b) {\n\n  EXPECT_LT(true, false);\n}\n");
  r = runShadelab("test --validate " + types);
  EXPECT_TRUE(has(r.err, types + ":3: error: 'EXPECT_LT' : no matching overloaded function")) << r.err;
}

TEST_F(ShtestCli, TooManyFailuresAreCappedPerCase)
{
  const std::string f = write("flood.shtest",
                              "TEST(s, before) { EXPECT_EQ(1, 2); }\n"
                              "TEST_GRID(s, flood, 100000) { EXPECT_EQ(i, -1); }\n"
                              "TEST(s, after) { EXPECT_EQ(3, 4); }\n");
  const std::string json = (dir / "r.json").string();
  const auto r = runShadelab("test --validate --max-failures 8 --json " + json + " " + f);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(
    has(r.out, "... and 99992 more failures of s.flood not recorded (100000 in all; the result buffer keeps 8 per case"))
    << r.out;
  EXPECT_TRUE(failedWith(r.out, f, 1, {"Which is: 2"}));
  EXPECT_TRUE(failedWith(r.out, f, 3, {"Which is: 4"})) << "a later case keeps its own records";
  const auto doc = nlohmann::json::parse(std::ifstream(json));
  const auto& cases = doc["files"][0]["cases"];
  ASSERT_EQ(cases.size(), 3u);
  EXPECT_EQ(cases[1]["failure_count"], 100000);
  EXPECT_EQ(cases[1]["dropped"], 99992);
  EXPECT_EQ(cases[1]["failures"].size(), 8u);
  EXPECT_EQ(cases[2]["failures"].size(), 1u);
  EXPECT_EQ(cases[2]["failures"][0]["line"], 3);
  EXPECT_EQ(cases[2]["failures"][0]["actual"], "3");
  EXPECT_EQ(cases[2]["failures"][0]["expected"], "4");
  EXPECT_EQ(cases[0]["status"], "failed");
  EXPECT_TRUE(cases[0]["time_ms"].is_number());
}

TEST_F(ShtestCli, EndlessLoopInTheFileIsStoppedAtItsLine)
{
  const std::string f = write("loop.shtest",
                              "TEST(s, forever) {\n  uint n = 1u;\n  while (n != 3u) { n = n * 2u; }\n}\n"
                              "TEST(s, after) { EXPECT_TRUE(true); }\n");
  const auto r = runShadelab("test --validate " + f);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(failedWith(r.out, f, 3, {"The loop at line 3 ran more than 65000 iterations"}));
  EXPECT_TRUE(has(r.out, "[       OK ] s.after")) << r.out;
}

TEST_F(ShtestCli, WatchdogEndsARunawayCase)
{
  // Loops in included code are not guarded; this one runs for minutes on lavapipe.
  write("slow.glsl",
        "float slow(int i) { float x = 0.0; for (int k = 0; k < 60000; ++k) x = sin(x + float(k + i)); return x; }\n");
  const std::string f = write("slow.shtest",
                              "#include \"slow.glsl\"\nTEST(s, first) { EXPECT_TRUE(true); }\n"
                              "TEST_GRID(s, slow, 4194304) { EXPECT_LT(slow(i), 10.0); }\n"
                              "TEST(s, never) { EXPECT_TRUE(true); }\n");
  const std::string json = (dir / "r.json").string();
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = runShadelab("test --validate --timeout 1 --json " + json + " " + f);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exitCode, 1) << r.out << r.err;
  EXPECT_LT(seconds, 20.0);
  EXPECT_TRUE(has(r.out, "[       OK ] s.first")) << r.out;
  EXPECT_TRUE(has(r.out, "s.slow did not finish within the 1 s watchdog")) << r.out;
  EXPECT_TRUE(has(r.out, "[  ABORTED ] the watchdog stopped the run; 1 test not run.")) << r.out;
  EXPECT_TRUE(has(r.err, "ran past the 1 s watchdog")) << r.err;
  const auto doc = nlohmann::json::parse(std::ifstream(json));
  EXPECT_EQ(doc["files"][0]["cases"][1]["status"], "timeout");
  EXPECT_EQ(doc["files"][0]["cases"][2]["status"], "not_run");
}

TEST_F(ShtestCli, HundredCasesRunWellUnderASecond)
{
  std::string text = "#include \"common/math.glsl\"\n";
  for (int k = 0; k < 100; ++k)
    text += "TEST(many, case" + std::to_string(k) + ") { EXPECT_NEAR(slSqr(float(" + std::to_string(k) + ")), " +
            std::to_string(k * k) + ".0, 1e-3); EXPECT_GE(slSqr(float(" + std::to_string(k) + ")), 0.0); }\n";
  const std::string f = write("many.shtest", text);
  std::vector<double> caseMs;
  for (int run = 0; run < 3; ++run) {
    const auto r = runShadelab("test --validate " + f);
    ASSERT_EQ(r.exitCode, 0) << r.out << r.err;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(pipelines ([0-9.]+) ms, cases ([0-9.]+) ms)"))) << r.out;
    caseMs.push_back(std::stod(m[2]));
  }
  std::sort(caseMs.begin(), caseMs.end());
  std::printf("100 cases, once compiled: median %.1f ms over 3 runs\n", caseMs[1]);
  RecordProperty("hundred_cases_median_ms", std::to_string(caseMs[1]));
  EXPECT_LT(caseMs[1], 1000.0);
}

// A file of many cases is compiled in programs of kCasesPerProgram (256) cases: 600 cases make
// three programs, and a failure in the second and third is reported at its own case and line.
TEST_F(ShtestCli, LargeFileRunsInSeveralPrograms)
{
  std::string text = "float twice(float x) { return 2.0 * x; }\n";
  for (int k = 0; k < 600; ++k) {
    const bool fails = k == 300 || k == 599;
    text += "TEST(big, case" + std::to_string(k) + ") { EXPECT_EQ(twice(" + std::to_string(k) + ".0), " +
            std::to_string(fails ? 2 * k + 1 : 2 * k) + ".0); }\n";
  }
  const std::string f = write("big.shtest", text);
  const std::string json = (dir / "big.json").string();
  const auto r = runShadelab("test --validate --json " + json + " " + f);
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_TRUE(has(r.out, "[  PASSED  ] 598 tests.")) << r.out.substr(r.out.size() - 2000);
  EXPECT_TRUE(failedWith(r.out, f, 302, {"twice(300.0)"}));
  EXPECT_TRUE(failedWith(r.out, f, 601, {"twice(599.0)"}));
  EXPECT_TRUE(has(r.out, "[  FAILED  ] big.case300\n")) << r.err;
  EXPECT_TRUE(has(r.out, "[  FAILED  ] big.case599\n")) << r.err;
  const auto doc = nlohmann::json::parse(std::ifstream(json));
  EXPECT_EQ(doc["files"][0]["cases"].size(), 600u);
  // A filter compiles only the chosen cases.
  const auto one = runShadelab("test --validate --filter big.case599 " + f);
  EXPECT_EQ(one.exitCode, 1);
  EXPECT_TRUE(has(one.out, "[==========] 1 test from 1 file ran.")) << one.out;
}

// The driver's compile has its own watchdog: past it, the run stops with a message naming the
// cases being compiled, and the JSON lists every case as not run.
TEST_F(ShtestCli, SlowCompileStopsAtTheCompileTimeout)
{
  std::string text;
  for (int k = 0; k < 40; ++k)
    text += "TEST(slow, case" + std::to_string(k) + ") { EXPECT_NEAR(sin(float(" + std::to_string(k) + ")), sin(float(" +
            std::to_string(k) + ")), 1e-6); }\n";
  const std::string f = write("slow.shtest", text);
  const std::string json = (dir / "slow.json").string();
  const auto r =
    runShadelab("test --validate --compile-timeout 0.001 --json " + json + " " + f, "MESA_SHADER_CACHE_DISABLE=true");
  EXPECT_EQ(r.exitCode, 1) << r.out << r.err;
  EXPECT_TRUE(has(r.err,
                  "slow.shtest: the driver's compile of 40 cases from line 1 did not finish within 0.001 s "
                  "(--compile-timeout)"))
    << r.err;
  EXPECT_TRUE(has(r.out, "[  ABORTED ] the watchdog stopped the run; 40 tests not run.")) << r.out;
  const auto doc = nlohmann::json::parse(std::ifstream(json));
  ASSERT_EQ(doc["files"][0]["cases"].size(), 40u);
  EXPECT_EQ(doc["files"][0]["cases"][0]["status"], "not_run");
  EXPECT_EQ(runShadelab("test --compile-timeout nan " + f).exitCode, 2);
}
