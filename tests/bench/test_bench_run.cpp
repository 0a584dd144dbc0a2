// A tiny benchmark on the test device (64x64, 3 frames, two cases plus the floor) with validation
// on, and the CLI's --json and --compare end to end.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "bench/runner.h"
#include "error.h"
#include "schema_check.h"
#include "testing/gpu_fixture.h"
#include "testing/run.h"

namespace shadelab {
namespace {

using nlohmann::json;

BenchSettings tinySettings()
{
  BenchSettings s;
  s.brdfs = {"lambert"};
  s.shadings = {"phong", "gouraud"};
  s.interpolations = {"perspective"};
  s.width = s.height = 64;
  s.frames = 3;
  s.warmupFrames = 1;
  s.tessellation = 8;
  return s;
}

using testing::benchSchema;

class BenchRun : public shadelab::testing::GpuTest {};

TEST_F(BenchRun, TinyMatrixCompletesWithoutValidationMessages)
{
  size_t progressCalls = 0;
  const BenchReport r = runBench(ctx(), tinySettings(), [&](const BenchProgress& p) {
    EXPECT_EQ(p.index, progressCalls);
    EXPECT_EQ(p.count, 3u);
    ++progressCalls;
  });
  EXPECT_EQ(progressCalls, 3u);
  ASSERT_EQ(r.cases.size(), 3u);
  EXPECT_TRUE(r.cases[0].benchCase.isNull);
  EXPECT_DOUBLE_EQ(r.cases[0].ratioToNull, 1.0);
  for (const BenchCaseResult& c : r.cases) {
    EXPECT_EQ(c.cpuMilliseconds.count, 3u) << c.benchCase.key();
    EXPECT_GT(c.frameMilliseconds(), 0.0) << c.benchCase.key();
    EXPECT_GT(c.mpixelsPerSecond, 0.0) << c.benchCase.key();
    EXPECT_GT(c.ratioToNull, 0.0) << c.benchCase.key();
  }
  EXPECT_EQ(r.timeSource, ctx().timestampPeriod() ? "gpu" : "cpu");
  EXPECT_GT(r.triangles, 0u);
  EXPECT_GT(r.score, 0.0);
  EXPECT_EQ(r.validationMessages, 0u);
  const auto errors = testing::checkSchema(benchSchema(), json::parse(reportToJson(r)));
  EXPECT_TRUE(errors.empty()) << errors.front();
}

TEST_F(BenchRun, RayTracerCasesAreOnePerModelAfterTheirFloor)
{
  BenchSettings s = tinySettings();
  s.renderer = "ray";
  s.spp = 2;
  s.brdfs = {"lambert", "blinn-phong"};
  const BenchReport r = runBench(ctx(), s);
  ASSERT_EQ(r.cases.size(), 3u);
  EXPECT_TRUE(r.cases[0].benchCase.isNull);
  EXPECT_EQ(r.cases[1].benchCase.key(), "lambert/ray/-/64x64");
  for (const BenchCaseResult& c : r.cases) {
    EXPECT_EQ(c.cpuMilliseconds.count, 3u) << c.benchCase.key();
    EXPECT_GT(c.frameMilliseconds(), 0.0) << c.benchCase.key();
  }
  EXPECT_EQ(r.timeSource, "cpu");
  EXPECT_EQ(r.validationMessages, 0u);
  const json j = json::parse(reportToJson(r));
  const auto errors = testing::checkSchema(benchSchema(), j);
  EXPECT_TRUE(errors.empty()) << errors.front();
  const BenchReport back = reportFromJson(reportToJson(r), "ray.json");
  EXPECT_EQ(back.settings.renderer, "ray");
  EXPECT_EQ(back.settings.spp, 2u);
}

// --spp on the raster path: a frame is that many passes (or one 4x MSAA pass for 4 with the box
// filter), and the report keeps the filter.
TEST_F(BenchRun, RasterCasesTakeSamplesPerPixel)
{
  for (const char* filter : {"gaussian", "box"}) {
    BenchSettings s = tinySettings();
    s.spp = 4;
    s.filter = filter;
    const BenchReport r = runBench(ctx(), s);
    ASSERT_FALSE(r.cases.empty());
    for (const BenchCaseResult& c : r.cases)
      EXPECT_GT(c.frameMilliseconds(), 0.0) << c.benchCase.key();
    EXPECT_EQ(r.validationMessages, 0u);
    const auto errors = testing::checkSchema(benchSchema(), json::parse(reportToJson(r)));
    EXPECT_TRUE(errors.empty()) << errors.front();
    const BenchReport back = reportFromJson(reportToJson(r), "aa.json");
    EXPECT_EQ(back.settings.spp, 4u);
    EXPECT_EQ(back.settings.filter, filter);
  }
}

TEST_F(BenchRun, LightRingSetsTheLightCount)
{
  BenchSettings s = tinySettings();
  s.shadings = {"phong"};
  s.lights = 8;
  EXPECT_EQ(runBench(ctx(), s).lightCount, 8u);
}

TEST_F(BenchRun, UnknownModelIsAUsageError)
{
  BenchSettings s = tinySettings();
  s.brdfs = {"no-such-model"};
  EXPECT_THROW(runBench(ctx(), s), UsageError);
}

TEST(BenchCli, JsonThenCompare)
{
  const auto dir = std::filesystem::temp_directory_path() / ("shadelab-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string a = (dir / "a.json").string(), b = (dir / "b.json").string();
  const std::string args =
    "bench -W 64 -H 64 --frames 3 --warmup 0 --tessellation 8 --brdf lambert --shading phong,flat --validate --json ";
  const auto ra = testing::runShadelab(args + a);
  ASSERT_EQ(ra.exitCode, 0) << ra.err;
  EXPECT_NE(ra.out.find("score"), std::string::npos);
  EXPECT_NE(ra.out.find("Comparable only between runs with"), std::string::npos);
  EXPECT_EQ(ra.err.find("case 1 of"), std::string::npos);  // no progress line when stderr is not a terminal
  ASSERT_EQ(testing::runShadelab(args + b).exitCode, 0);
  std::ifstream in(a);
  const auto errors = testing::checkSchema(benchSchema(), json::parse(in));
  EXPECT_TRUE(errors.empty()) << errors.front();

  const auto rc = testing::runShadelab("bench --compare " + a + " " + b);
  ASSERT_EQ(rc.exitCode, 0) << rc.err;
  EXPECT_NE(rc.out.find("lambert/flat/perspective/64x64"), std::string::npos);
  EXPECT_NE(rc.out.find("score B/A"), std::string::npos);

  const auto fleet = testing::runShadelab("bench --compare " + a + " " + b + " " + a);
  ASSERT_EQ(fleet.exitCode, 0) << fleet.err;
  EXPECT_NE(fleet.out.find("[3] " + a), std::string::npos) << fleet.out;
  EXPECT_NE(fleet.out.find("lambert/flat/perspective/64x64"), std::string::npos);
  EXPECT_EQ(testing::runShadelab("bench --compare " + a).exitCode, 2);  // one report compares with nothing

  const auto missing = testing::runShadelab("bench --compare " + a + " " + (dir / "missing.json").string());
  EXPECT_EQ(missing.exitCode, 1);
  EXPECT_EQ(testing::runShadelab("bench --shading sideways").exitCode, 2);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shadelab
