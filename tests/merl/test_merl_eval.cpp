// MERL round trip (issue #17): tables tabulated from analytic functions at the table's sample
// angles, written as MERL files, read back through resolveModel and evaluated on the device by
// BrdfEvaluator (what `shadelab brdf eval` runs). A constant table is Lambert per channel, exactly; a
// table that varies along theta_h, theta_d and phi_d returns its samples at their angles and, between
// them, the function within the trilinear interpolation's error bound.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "brdf/merl.h"
#include "brdf/model.h"
#include "merl/merl_writer.h"
#include "render/brdf_eval.h"
#include "testing/gpu_fixture.h"
#include "testing/models.h"

using namespace shadelab;
using namespace shadelab::testing;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;
const glm::dvec3 kAlbedo(0.8, 0.5, 0.2);  // a different value per channel: the planar layout and the scales

glm::dvec3 lambertTable(double, double, double) { return kAlbedo / kPi; }

// Blinn-Phong-like in theta_h, a Fresnel-like rise in theta_d, and terms in cos(2 phi_d) and
// sin(2 phi_d) (period pi, as reciprocity has it; the odd one pins the sign of phi_d) that vanish
// where an isotropic BRDF cannot depend on phi_d (theta_h = 0 or theta_d = 0).
glm::dvec3 varyingTable(double thetaH, double thetaD, double phiD)
{
  const double sd2 = std::sin(thetaD) * std::sin(thetaD), sh2 = std::sin(thetaH) * std::sin(thetaH);
  const double lobe = 0.05 + std::pow(std::cos(thetaH), 50.0) * (1.0 + 0.5 * sd2);
  const double v = lobe * (1.0 + sh2 * sd2 * (0.3 * std::cos(2.0 * phiD) + 0.2 * std::sin(2.0 * phiD)));
  return glm::dvec3(1.0, 0.6, 0.3) * v;
}

// The function at the table's index positions (docs/brdf-files.md, "Measured BRDFs (MERL)").
glm::dvec3 atPositions(const MerlFunction& f, glm::dvec3 p)
{
  const double h = p.x / 90.0;
  return f(h * h * kPi / 2, p.y / 90.0 * kPi / 2, p.z / 180.0 * kPi);
}

// The device's interpolation, on the host in double from the same table.
glm::dvec3 trilinear(const MerlTable& t, glm::dvec3 p)
{
  auto axis = [](double q, double last, uint32_t& lower) {
    q = std::clamp(q, 0.0, last);
    const double lo = std::min(std::floor(q), last - 1.0);
    lower = uint32_t(lo);
    return q - lo;
  };
  uint32_t h, d, k;
  const double fh = axis(p.x, 89.0, h), fd = axis(p.y, 89.0, d), fp = axis(std::fmod(p.z, 180.0), 180.0, k);
  glm::dvec3 sum(0.0);
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c) {
        const double w = (a ? fh : 1 - fh) * (b ? fd : 1 - fd) * (c ? fp : 1 - fp);
        sum += w * glm::dvec3(t.at(MerlTable::index(h + a, d + b, (k + c) % 180)));
      }
  return sum;
}

// The bound on trilinear interpolation's error in the cell around p: sum over the axes of 1/8 of the
// largest |d2f/dp2| (unit sample spacing), estimated by central differences on a grid over the cell.
glm::dvec3 interpolationBound(const MerlFunction& f, glm::dvec3 p)
{
  const glm::dvec3 lo = glm::floor(glm::clamp(p, glm::dvec3(0.0), glm::dvec3(88.0, 88.0, 179.0)));
  glm::dvec3 bound(0.0);
  for (int axis = 0; axis < 3; ++axis) {
    glm::dvec3 worst(0.0);
    for (int i = 0; i <= 4; ++i)
      for (int j = 0; j <= 4; ++j)
        for (int k = 0; k <= 4; ++k) {
          glm::dvec3 q = lo + glm::dvec3(i, j, k) / 4.0, step(0.0);
          step[axis] = 0.05;
          q = glm::clamp(q, glm::dvec3(0.05), glm::dvec3(89.95, 89.95, 1e9));
          const glm::dvec3 second =
            (atPositions(f, q + step) - 2.0 * atPositions(f, q) + atPositions(f, q - step)) / (0.05 * 0.05);
          worst = glm::max(worst, glm::abs(second));
        }
    bound += worst / 8.0;
  }
  return bound;
}

BrdfSample sampleOf(glm::dvec3 L, glm::dvec3 V) { return {.L = glm::vec3(L), .V = glm::vec3(V)}; }

class MerlEval : public GpuTest {
protected:
  // The two tables are written once (about 35 MB each), read, and removed.
  static void SetUpTestSuite()
  {
    const fs::path dir = fs::temp_directory_path() / ("shadelab-merl-eval-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    writeMerlFile((dir / "lambert.binary").string(), merlEntries(lambertTable));
    writeMerlFile((dir / "varying.binary").string(), merlEntries(varyingTable));
    lambert_ = std::make_unique<BrdfModel>(resolveModel((dir / "lambert.binary").string()));
    varying_ = std::make_unique<BrdfModel>(resolveModel((dir / "varying.binary").string()));
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  static void TearDownTestSuite()
  {
    lambert_.reset();
    varying_.reset();
  }

  std::vector<glm::vec3> evaluate(const BrdfModel& model, const std::vector<BrdfSample>& samples)
  {
    BrdfEvaluator eval(ctx(), model);
    return eval.evaluate(samples, {ParamValues{}});
  }

  static std::unique_ptr<BrdfModel> lambert_, varying_;
};

std::unique_ptr<BrdfModel> MerlEval::lambert_, MerlEval::varying_;

}  // namespace

TEST_F(MerlEval, TheModelIsNamedAfterTheFileAndHoldsTheScaledTable)
{
  EXPECT_EQ(varying_->name, "varying");
  EXPECT_TRUE(varying_->params.empty());
  ASSERT_TRUE(varying_->measured);
  const MerlTable& t = *varying_->measured;
  ASSERT_EQ(t.rgb.size(), 3 * MerlTable::kSamples);
  for (uint32_t h : {0u, 1u, 45u, 89u})
    for (uint32_t d : {0u, 30u, 89u})
      for (uint32_t p : {0u, 45u, 179u}) {
        const glm::dvec3 a = merlSampleAngles(h, d, p);
        const glm::vec3 want(varyingTable(a.x, a.y, a.z));
        const glm::vec3 got = t.at(MerlTable::index(h, d, p));
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(got[c], want[c], 1e-7 * want[c]) << h << " " << d << " " << p << " channel " << c;
      }
}

TEST_F(MerlEval, AConstantTableIsLambertPerChannel)
{
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<BrdfSample> samples;
  for (int i = 0; i < 4000; ++i) {
    // Cosine-distributed directions, and every tenth one grazing.
    auto direction = [&] {
      const double z = i % 10 == 0 ? 1e-4 * unit(rng) + 1e-6 : std::sqrt(unit(rng)), phi = 2.0 * kPi * unit(rng);
      const double s = std::sqrt(1.0 - z * z);
      return glm::dvec3(s * std::cos(phi), s * std::sin(phi), z);
    };
    samples.push_back(sampleOf(direction(), direction()));
  }
  const std::vector<glm::vec3> merl = evaluate(*lambert_, samples);
  ParamValues kd = defaultValues(builtinModel("lambert"));
  setParam(builtinModel("lambert"), kd, "kd", "0.8,0.5,0.2");
  BrdfEvaluator reference(ctx(), builtinModel("lambert"));
  const std::vector<glm::vec3> lambert = reference.evaluate(samples, {kd});
  for (size_t i = 0; i < samples.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      // Exact but for float rounding (the table's floats, three levels of mix).
      ASSERT_NEAR(merl[i][c], kAlbedo[c] / kPi, 5e-7 * kAlbedo[c] / kPi) << "sample " << i << " channel " << c;
      ASSERT_NEAR(merl[i][c], lambert[i][c], 5e-7 * kAlbedo[c] / kPi) << "sample " << i << " channel " << c;
    }
}

TEST_F(MerlEval, AConstantTableHasTheAlbedoItWasMadeFrom)
{
  // The albedo program binds the table too; the cosine strategy alone is exact for a constant f_r.
  BrdfEvaluator eval(ctx(), *lambert_);
  const std::vector<AlbedoQuery> queries = {{.V = glm::vec3(0, 0, 1)}, {.V = glm::normalize(glm::vec3(0.8f, 0.1f, 0.3f))}};
  const auto albedo = eval.albedo(queries, {ParamValues{}}, {.resolution = 32, .replicas = 2, .cosineOnly = true});
  for (const AlbedoResult& a : albedo)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(a.mean[c], kAlbedo[c], 1e-5);
}

TEST_F(MerlEval, AVaryingTableReturnsItsSamplesAtTheirAngles)
{
  // Every 7th theta_h, 11th theta_d and 13th phi_d sample and the table's ends, the half vector at
  // an arbitrary azimuth (the model is isotropic).
  std::vector<glm::dvec3> angles;
  std::vector<BrdfSample> samples;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> azimuth(0.0, 2.0 * kPi);
  auto picks = [](uint32_t n, uint32_t step) {
    std::vector<uint32_t> v;
    for (uint32_t i = 0; i + 2 < n; i += step)
      v.push_back(i);
    v.insert(v.end(), {n - 2, n - 1});
    return v;
  };
  for (uint32_t h : picks(90, 7))
    for (uint32_t d : picks(90, 11))
      for (uint32_t p : picks(180, 13)) {
        const glm::dvec3 a = merlSampleAngles(h, d, p);
        const auto [L, V] = merlDirections(a.x, a.y, a.z, azimuth(rng));
        if (L.z <= 1e-3 || V.z <= 1e-3) continue;  // below or at the horizon: not a reflection
        angles.push_back(a);
        samples.push_back(sampleOf(L, V));
      }
  ASSERT_GT(samples.size(), 500u);
  const std::vector<glm::vec3> f = evaluate(*varying_, samples);
  double worst = 0.0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const glm::dvec3 want = varyingTable(angles[i].x, angles[i].y, angles[i].z);
    for (int c = 0; c < 3; ++c) {
      // Float directions move a lookup by ~1e-4 of a sample spacing, and next samples differ by a few percent.
      const double error = std::abs(f[i][c] - want[c]) / want[c];
      worst = std::max(worst, error);
      ASSERT_LT(error, 1e-4) << "theta_h " << angles[i].x << " theta_d " << angles[i].y << " phi_d " << angles[i].z << " channel "
                             << c << ": " << f[i][c] << " for " << want[c];
    }
  }
  std::printf("[ info     ] %zu samples at their angles: largest relative error %.2g\n", samples.size(), worst);
}

TEST_F(MerlEval, AVaryingTableIsTheFunctionWithinTheInterpolationErrorBetweenSamples)
{
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<glm::dvec3> positions;
  std::vector<BrdfSample> samples;
  while (samples.size() < 3000) {
    const glm::dvec3 p(89.0 * unit(rng), 89.0 * unit(rng), 180.0 * unit(rng));
    const double h = p.x / 90.0;
    const auto [L, V] = merlDirections(h * h * kPi / 2, p.y / 90.0 * kPi / 2, p.z / 180.0 * kPi, 2.0 * kPi * unit(rng));
    if (L.z <= 1e-3 || V.z <= 1e-3) continue;
    positions.push_back(p);
    samples.push_back(sampleOf(L, V));
  }
  const std::vector<glm::vec3> f = evaluate(*varying_, samples);
  double worstImplementation = 0.0, worstOfBound = 0.0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const glm::dvec3 p = positions[i];
    const glm::dvec3 interpolated = trilinear(*varying_->measured, p);
    const glm::dvec3 exact = atPositions(varyingTable, p);
    const glm::dvec3 bound = interpolationBound(varyingTable, p);
    for (int c = 0; c < 3; ++c) {
      // The device interpolates as documented (float angles move the lookup slightly) ...
      const double implementation = std::abs(f[i][c] - interpolated[c]) / interpolated[c];
      worstImplementation = std::max(worstImplementation, implementation);
      ASSERT_LT(implementation, 1e-4) << "positions " << p.x << " " << p.y << " " << p.z << " channel " << c;
      // ... and so is within the table's resolution error of the function it was made from.
      const double allowed = 1.25 * bound[c] + 1e-4 * exact[c];
      worstOfBound = std::max(worstOfBound, std::abs(f[i][c] - exact[c]) / allowed);
      ASSERT_LE(std::abs(f[i][c] - exact[c]), allowed) << "positions " << p.x << " " << p.y << " " << p.z << " channel " << c
                                                       << ": " << f[i][c] << " for " << exact[c] << ", bound " << bound[c];
    }
  }
  std::printf("[ info     ] between samples: device vs host trilinear %.2g relative; error at most %.2f of the bound\n",
              worstImplementation, worstOfBound);
}

TEST_F(MerlEval, BelowTheHorizonIsZeroAndGrazingIsFinite)
{
  const glm::dvec3 up(0, 0, 1), across = glm::normalize(glm::dvec3(1, 0, 1));
  auto grazing = [](double z, double phi) {
    const double s = std::sqrt(1.0 - z * z);
    return glm::dvec3(s * std::cos(phi), s * std::sin(phi), z);
  };
  const std::vector<std::pair<glm::dvec3, glm::dvec3>> below = {
    {glm::dvec3(0, 0, -1), up}, {up, glm::dvec3(0.6, 0, -0.8)}, {glm::dvec3(1, 0, 0), up},
    {up, glm::dvec3(0, 1, 0)},  {grazing(-1e-7, 1.0), across},  {glm::dvec3(1, 0, 0), glm::dvec3(-1, 0, 0)},
    {glm::dvec3(0), up}};
  std::vector<BrdfSample> samples;
  for (const auto& [L, V] : below)
    samples.push_back(sampleOf(L, V));
  const size_t belowCount = samples.size();
  // Grazing, L = V, L = N, nearly opposite L and V (L + V underflows), and a sweep of tiny heights.
  samples.push_back(sampleOf(grazing(1e-4, 0.0), grazing(1e-4, kPi)));
  samples.push_back(sampleOf(grazing(1e-7, 0.3), grazing(1e-7, 0.3 + kPi)));
  samples.push_back({.L = glm::vec3(1.0f, 0.0f, 1e-30f), .V = glm::vec3(-1.0f, 0.0f, 1e-30f)});
  samples.push_back(sampleOf(up, up));
  samples.push_back(sampleOf(across, across));
  samples.push_back(sampleOf(up, grazing(1e-6, 2.0)));
  for (int i = 0; i < 2000; ++i)
    samples.push_back(sampleOf(grazing(std::pow(10.0, -7.0 + 7.0 * i / 2000.0), 0.01 * i), grazing(1e-3, 0.37 * i)));
  for (const BrdfModel* model : {lambert_.get(), varying_.get()}) {
    const std::vector<glm::vec3> f = evaluate(*model, samples);
    for (size_t i = 0; i < belowCount; ++i)
      EXPECT_EQ(f[i], glm::vec3(0.0f)) << model->name << " sample " << i;
    for (size_t i = belowCount; i < samples.size(); ++i) {
      ASSERT_TRUE(finite(f[i])) << model->name << " sample " << i;
      ASSERT_TRUE(glm::all(glm::greaterThanEqual(f[i], glm::vec3(0.0f)))) << model->name << " sample " << i;
    }
    // Reflection at grazing angles is the table's edge, not zero.
    EXPECT_GT(f[belowCount].x, 0.0f) << model->name;
  }
}
