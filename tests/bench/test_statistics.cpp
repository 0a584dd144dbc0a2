// The benchmark's statistics on synthetic samples with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "bench/compare.h"
#include "bench/report.h"
#include "bench/statistics.h"

namespace shadelab {
namespace {

TEST(BenchStatistics, EmptyIsAllZero)
{
  const SampleStats s = summarize({});
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.median, 0.0);
  EXPECT_EQ(s.cv, 0.0);
}

TEST(BenchStatistics, SingleSample)
{
  const SampleStats s = summarize({4.0});
  EXPECT_EQ(s.count, 1u);
  EXPECT_EQ(s.median, 4.0);
  EXPECT_EQ(s.min, 4.0);
  EXPECT_EQ(s.p95, 4.0);
  EXPECT_EQ(s.cv, 0.0);  // undefined for one sample: reported as no spread
}

TEST(BenchStatistics, OneToFiveInAnyOrder)
{
  const SampleStats s = summarize({5.0, 1.0, 4.0, 2.0, 3.0});
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 5.0);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.p95, 4.8);                    // rank 0.95 * 4 = 3.8: 4 + 0.8 * (5 - 4)
  EXPECT_NEAR(s.cv, std::sqrt(2.5) / 3.0, 1e-12);  // sample standard deviation sqrt(10 / 4)
}

TEST(BenchStatistics, EvenCountMedianIsTheMidpoint) { EXPECT_DOUBLE_EQ(summarize({1.0, 2.0, 3.0, 10.0}).median, 2.5); }

TEST(BenchStatistics, ConstantSamplesHaveNoVariation)
{
  const SampleStats s = summarize(std::vector<double>(50, 7.25));
  EXPECT_DOUBLE_EQ(s.median, 7.25);
  EXPECT_DOUBLE_EQ(s.p95, 7.25);
  EXPECT_DOUBLE_EQ(s.cv, 0.0);
}

TEST(BenchStatistics, MedianIgnoresAPreemptedFrameThatTheMeanAndTailShow)
{
  std::vector<double> frames(99, 10.0);
  frames.push_back(1000.0);  // one frame the scheduler took away
  const SampleStats s = summarize(frames);
  EXPECT_DOUBLE_EQ(s.median, 10.0);
  EXPECT_DOUBLE_EQ(s.p95, 10.0);
  EXPECT_DOUBLE_EQ(s.max, 1000.0);
  EXPECT_NEAR(s.mean, 19.9, 1e-9);
  EXPECT_GT(s.cv, 4.0);
}

TEST(BenchStatistics, PercentilesOfAUniformRamp)
{
  std::vector<double> ramp;
  for (int i = 0; i <= 100; ++i)
    ramp.push_back(double(i));
  EXPECT_DOUBLE_EQ(percentileOfSorted(ramp, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(percentileOfSorted(ramp, 0.95), 95.0);
  EXPECT_DOUBLE_EQ(percentileOfSorted(ramp, 1.0), 100.0);
  EXPECT_DOUBLE_EQ(percentileOfSorted(ramp, 0.255), 25.5);
}

BenchCaseResult caseWith(const std::string& brdf, bool isNull, double mpix, double ms, double cv)
{
  BenchCaseResult c;
  c.benchCase = {brdf, "phong", "perspective", 64, 64, isNull};
  c.mpixelsPerSecond = mpix;
  c.gpuMilliseconds = SampleStats{.count = 10, .median = ms, .min = ms, .max = ms, .mean = ms, .p95 = ms, .cv = cv};
  c.cpuMilliseconds = *c.gpuMilliseconds;
  return c;
}

TEST(BenchScore, GeometricMeanOfTheNonNullCases)
{
  const std::vector<BenchCaseResult> cases = {caseWith("null", true, 1000.0, 1, 0), caseWith("a", false, 10.0, 1, 0),
                                              caseWith("b", false, 1000.0, 1, 0)};
  EXPECT_NEAR(benchScore(cases), 100.0, 1e-9);
  EXPECT_NEAR(benchScore({cases[0]}), 1000.0, 1e-9);  // only the floor: its own rate
  EXPECT_EQ(benchScore({}), 0.0);
}

TEST(BenchCompare, NoiseAllowanceFromBothCvsWithAFloor)
{
  EXPECT_DOUBLE_EQ(noiseAllowance(0.0, 0.0), 0.02);
  EXPECT_NEAR(noiseAllowance(0.03, 0.04), 0.10, 1e-12);
}

TEST(BenchCompare, FlagsOnlyDifferencesBeyondTheNoise)
{
  BenchReport a, b;
  a.cases = {caseWith("steady", false, 0, 10.0, 0.01), caseWith("noisy", false, 0, 10.0, 0.2),
             caseWith("gone", false, 0, 10.0, 0.01)};
  b.cases = {caseWith("steady", false, 0, 8.0, 0.01), caseWith("noisy", false, 0, 8.0, 0.2),
             caseWith("new", false, 0, 10.0, 0.01)};
  a.score = 10.0;
  b.score = 12.5;
  const ReportComparison c = compareReports(a, b);
  ASSERT_EQ(c.cases.size(), 2u);
  EXPECT_NEAR(c.cases[0].speedup, 1.25, 1e-12);
  EXPECT_TRUE(c.cases[0].significant);   // 25% against 2.8% of noise
  EXPECT_FALSE(c.cases[1].significant);  // 25% against 57% of noise
  EXPECT_EQ(c.onlyInA, std::vector<std::string>{"gone/phong/perspective/64x64"});
  EXPECT_EQ(c.onlyInB, std::vector<std::string>{"new/phong/perspective/64x64"});
  EXPECT_TRUE(c.settingsDifferences.empty());
  EXPECT_NEAR(c.scoreRatio, 1.25, 1e-12);
  const std::string table = formatComparison(c, "a.json", "b.json");
  EXPECT_NE(table.find("B FASTER"), std::string::npos);
  EXPECT_NE(table.find("same within noise"), std::string::npos);
}

TEST(BenchCompare, DifferentSettingsSayTheScoresDoNotCompare)
{
  BenchReport a, b;
  b.settings.width = 64;
  const ReportComparison c = compareReports(a, b);
  ASSERT_EQ(c.settingsDifferences.size(), 1u);
  EXPECT_NE(formatComparison(c, "a", "b").find("do not compare"), std::string::npos);
}

// More than two reports: one row per case of any, one column pair per report against the first.
TEST(BenchCompare, FleetHasAColumnPerReportAgainstTheFirst)
{
  BenchReport a, b, c;
  a.device.name = "llvmpipe";
  b.device.name = "gpu one";
  c.device.name = "gpu two";
  a.cases = {caseWith("steady", false, 0, 10.0, 0.01), caseWith("gone", false, 0, 10.0, 0.01)};
  b.cases = {caseWith("steady", false, 0, 5.0, 0.01), caseWith("gone", false, 0, 10.1, 0.01)};
  c.cases = {caseWith("steady", false, 0, 20.0, 0.01), caseWith("new", false, 0, 1.0, 0.01)};
  a.score = 10.0;
  b.score = 20.0;
  c.score = 5.0;
  c.settings.width = 64;
  const FleetComparison f = compareFleet({a, b, c});
  ASSERT_EQ(f.rows.size(), 3u);
  EXPECT_EQ(f.rows[0].key, "steady/phong/perspective/64x64");
  EXPECT_EQ(f.rows[2].key, "new/phong/perspective/64x64");  // only in the third, after the first's
  EXPECT_EQ(f.rows[0].milliseconds, (std::vector<double>{10.0, 5.0, 20.0}));
  EXPECT_NEAR(f.rows[0].speed[1], 2.0, 1e-12);
  EXPECT_NEAR(f.rows[0].speed[2], 0.5, 1e-12);
  EXPECT_TRUE(f.rows[0].significant[1]);
  EXPECT_FALSE(f.rows[1].significant[1]);     // 1% against 2.8% of noise
  EXPECT_EQ(f.rows[1].milliseconds[2], 0.0);  // "gone" is not in the third
  EXPECT_EQ(f.rows[2].speed[2], 0.0);         // nor "new" in the first: no ratio
  EXPECT_TRUE(f.settingsDifferences[1].empty());
  ASSERT_EQ(f.settingsDifferences[2].size(), 1u);

  const std::string table = formatFleet(f, {"a.json", "b.json", "c.json"});
  EXPECT_NE(table.find("[2] b.json: gpu one"), std::string::npos) << table;
  EXPECT_NE(table.find("[3] ms"), std::string::npos) << table;
  EXPECT_NE(table.find("2.000*"), std::string::npos) << table;
  EXPECT_NE(table.find("[3]'s settings differ from [1]'s"), std::string::npos) << table;
  // b's score compares (2.000), c's does not (different settings): a dash instead of a ratio.
  const std::string scoreLine = table.substr(table.find("score"), table.find('\n', table.find("score")) - table.find("score"));
  EXPECT_NE(scoreLine.find("2.000"), std::string::npos) << scoreLine;
  EXPECT_NE(scoreLine.find(" -"), std::string::npos) << scoreLine;
}

}  // namespace
}  // namespace shadelab
