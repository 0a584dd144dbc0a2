// The environment map's sampling distribution, built and sampled on the device (docs/lighting.md):
// its CDFs equal a double-precision reference, its samples follow the piecewise-constant density
// (chi-square), and the density it reports is the texel's share of the function.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "error.h"
#include "render/env_distribution.h"
#include "testing/gpu_fixture.h"

using namespace shadelab;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Luminance times sin(theta) at each texel's centre, as the device's function.
std::vector<double> function(const std::vector<glm::vec4>& texels, uint32_t w, uint32_t h)
{
  std::vector<double> f(texels.size());
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const glm::dvec3 c = glm::max(glm::dvec3(texels[size_t(y) * w + x]), glm::dvec3(0.0));
      f[size_t(y) * w + x] = (0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b) * std::sin(kPi * (y + 0.5) / h);
    }
  return f;
}

// Random radiance with a bright 2 x 1 spot, a black row and negative texels (which count as 0).
std::vector<glm::vec4> testMap(uint32_t w, uint32_t h)
{
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<glm::vec4> t(size_t(w) * h);
  for (glm::vec4& c : t)
    c = glm::vec4(unit(rng), unit(rng), unit(rng), 1.0f);
  for (uint32_t x = 0; x < w; ++x)
    t[size_t(5) * w + x] = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
  t[size_t(9) * w + 17] = t[size_t(9) * w + 18] = glm::vec4(400.0f, 300.0f, 200.0f, 1.0f);
  t[size_t(20) * w + 3] = glm::vec4(-5.0f, 0.2f, 0.1f, 1.0f);
  return t;
}

std::vector<glm::vec2> randomPoints(size_t n, uint32_t seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<glm::vec2> u(n);
  for (glm::vec2& p : u)
    p = glm::vec2(unit(rng), unit(rng));
  return u;
}

class EnvDistributionTest : public shadelab::testing::GpuTest {};

}  // namespace

TEST_F(EnvDistributionTest, CdfsMatchADoublePrecisionReference)
{
  const uint32_t w = 64, h = 32;
  const std::vector<glm::vec4> map = testMap(w, h);
  const EnvDistribution d(ctx(), map, w, h);
  const std::vector<double> f = function(map, w, h);
  const std::vector<float> conditional = d.conditional(), marginal = d.marginal();
  double total = 0.0;
  std::vector<double> rows(h, 0.0);
  for (uint32_t y = 0; y < h; ++y) {
    for (uint32_t x = 0; x < w; ++x)
      rows[y] += f[size_t(y) * w + x];
    double sum = 0.0;
    for (uint32_t x = 0; x <= w; ++x) {
      const double expected = rows[y] > 0.0 ? sum / rows[y] : double(x) / w;
      EXPECT_NEAR(conditional[size_t(y) * (w + 1) + x], expected, 1e-5) << "row " << y << ", x " << x;
      if (x < w) sum += f[size_t(y) * w + x];
    }
    total += rows[y];
  }
  double sum = 0.0;
  for (uint32_t y = 0; y <= h; ++y) {
    EXPECT_NEAR(marginal[y], sum / total, 1e-5) << "row " << y;
    if (y < h) sum += rows[y];
  }
  EXPECT_NEAR(marginal[2 * h + 1], total / (double(w) * h), 1e-5 * total / (double(w) * h));
}

// 262,144 random points: each texel's count against its share of the function (Pearson's
// chi-square, texels expecting fewer than 5 pooled, below the 1 - 1e-5 quantile), no sample in a
// texel of zero function, and each sample's density its texel's function over the mean.
TEST_F(EnvDistributionTest, SamplesFollowThePiecewiseConstantDensity)
{
  const uint32_t w = 64, h = 32;
  const std::vector<glm::vec4> map = testMap(w, h);
  EnvDistribution d(ctx(), map, w, h);
  const std::vector<double> f = function(map, w, h);
  double total = 0.0;
  for (double v : f)
    total += v;
  const double mean = total / f.size();
  const std::vector<glm::vec2> u = randomPoints(262144, 9);
  const std::vector<EnvSample> s = d.sample(u);
  std::vector<double> counts(f.size(), 0.0);
  size_t wrongPdf = 0, inEmpty = 0;
  for (const EnvSample& e : s) {
    ASSERT_TRUE(e.point.x >= 0.0f && e.point.x < 1.0f && e.point.y >= 0.0f && e.point.y < 1.0f);
    const uint32_t x = std::min(uint32_t(e.point.x * w), w - 1), y = std::min(uint32_t(e.point.y * h), h - 1);
    const double cell = f[size_t(y) * w + x];
    counts[size_t(y) * w + x] += 1.0;
    inEmpty += cell == 0.0;
    wrongPdf += std::abs(e.pdf - cell / mean) > 1e-3 * (cell / mean) + 1e-6;
    EXPECT_NEAR(e.pdfSolidAngle, e.pdf / (2.0 * kPi * kPi * std::sin(kPi * e.point.y)), 1e-4 * e.pdfSolidAngle);
  }
  EXPECT_EQ(inEmpty, 0u);
  EXPECT_EQ(wrongPdf, 0u);
  double chi2 = 0.0, pooledObserved = 0.0, pooledExpected = 0.0;
  int dof = -1;
  for (size_t i = 0; i < f.size(); ++i) {
    const double expected = double(u.size()) * f[i] / total;
    if (expected < 5.0) {
      pooledObserved += counts[i];
      pooledExpected += expected;
      continue;
    }
    chi2 += (counts[i] - expected) * (counts[i] - expected) / expected;
    ++dof;
  }
  if (pooledExpected >= 5.0) {
    chi2 += (pooledObserved - pooledExpected) * (pooledObserved - pooledExpected) / pooledExpected;
    ++dof;
  }
  ASSERT_GT(dof, 1000);
  const double k = dof, z = 4.265;
  EXPECT_LT(chi2, k * std::pow(1.0 - 2.0 / (9.0 * k) + z * std::sqrt(2.0 / (9.0 * k)), 3.0));
  // The spot holds 43% of the function, and as many of the samples.
  const double spot = (f[9 * w + 17] + f[9 * w + 18]) / total;
  EXPECT_GT(spot, 0.4);
  EXPECT_NEAR((counts[9 * w + 17] + counts[9 * w + 18]) / double(u.size()), spot, 0.005);
}

// A black map has no function to follow: every point is as likely (a uniform CDF), and the
// density reported is 0, so an estimator weighs such samples by nothing. One bright texel takes
// every sample.
TEST_F(EnvDistributionTest, ABlackMapIsUniformAndOneBrightTexelTakesEverySample)
{
  const uint32_t w = 16, h = 8;
  EnvDistribution black(ctx(), std::vector<glm::vec4>(size_t(w) * h, glm::vec4(0.0f)), w, h);
  const std::vector<glm::vec2> u = randomPoints(4096, 3);
  std::vector<int> counts(size_t(w) * h, 0);
  for (const EnvSample& e : black.sample(u)) {
    ++counts[std::min(uint32_t(e.point.y * h), h - 1) * w + std::min(uint32_t(e.point.x * w), w - 1)];
    EXPECT_TRUE(std::isfinite(e.pdf) && std::isfinite(e.pdfSolidAngle));
  }
  for (int c : counts)
    EXPECT_GT(c, 4096 / int(w * h) / 3);

  std::vector<glm::vec4> one(size_t(w) * h, glm::vec4(0.0f));
  one[3 * w + 11] = glm::vec4(1.0f);
  EnvDistribution spot(ctx(), one, w, h);
  for (const EnvSample& e : spot.sample(u)) {
    EXPECT_EQ(std::min(uint32_t(e.point.x * w), w - 1), 11u);
    EXPECT_EQ(std::min(uint32_t(e.point.y * h), h - 1), 3u);
    EXPECT_NEAR(e.pdf, float(w * h), 1e-3f * w * h);
  }
}

TEST_F(EnvDistributionTest, AMisSizedMapIsAUsageError)
{
  EXPECT_THROW(EnvDistribution(ctx(), std::vector<glm::vec4>(10), 4, 4), UsageError);
  EXPECT_THROW(EnvDistribution(ctx(), std::vector<glm::vec4>(), 0, 0), UsageError);
}
