// Every model at the edges of the renderer's domain (docs/brdfs.md, "At the horizon"): directions
// at exactly 90 degrees (cos 90 in double is 6.1e-17, a normal float that passes N.L > 0) and 1e-30
// above the horizon, and L = -V there, where the half vector is undefined. The built-in models and
// every file of the corpus on the device, and the renderer lit and seen at exact grazing.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <gtest/gtest.h>

#include "brdf_files/corpus_files.h"
#include "error.h"
#include "image/exr.h"
#include "reference.h"
#include "render/brdf_eval.h"
#include "render/raster.h"
#include "scene/meshes.h"
#include "testing/directions.h"
#include "testing/gpu_fixture.h"
#include "testing/model_settings.h"
#include "testing/models.h"

using namespace shadelab;
using shadelab::testing::dirWithZ;
using shadelab::testing::extremeParamSets;
using shadelab::testing::finite;

namespace {

// cos(90 degrees) in double, as `brdf eval --theta-in 90` computes it: 6.123234e-17.
const float kExactly90 = float(std::cos(glm::radians(90.0)));
const float kGrazing[] = {kExactly90, 1e-30f};
// Half's largest finite value: the RGBA16F target and the half EXR clamp radiance to it.
constexpr float kHalfMax = 65504.0f;

// The direction `brdf eval` builds from its angles in degrees.
glm::vec3 evalDirection(double thetaDeg, double phiDeg)
{
  const double t = glm::radians(thetaDeg), p = glm::radians(phiDeg);
  return glm::vec3(float(std::sin(t) * std::cos(p)), float(std::sin(t) * std::sin(p)), float(std::cos(t)));
}

// L = -V to within far less than a float's rounding: the models' half vector is undefined.
bool antiparallel(glm::vec3 L, glm::vec3 V) { return glm::length(glm::dvec3(L) + glm::dvec3(V)) <= 1e-10; }

// The sweep, in the canonical frame (N = z): both directions grazing at every 15 degrees of
// azimuth between them, one grazing and the other anywhere above, exact antiparallel pairs
// (V = (-L.x, -L.y, z): L + V along N), and the pairs `brdf eval --theta-in 90 --theta-out 90`
// gives.
std::vector<BrdfSample> edgePairs()
{
  std::vector<BrdfSample> s;
  const double deg = glm::pi<double>() / 180.0;
  for (float zl : kGrazing)
    for (float zv : kGrazing) {
      for (double phiL : {0.0, 37.0})
        for (int k = 0; k < 24; ++k)
          s.push_back({.L = dirWithZ(zl, phiL * deg), .V = dirWithZ(zv, (phiL + 15.0 * k) * deg)});
      for (int k = 0; k < 24; ++k) {
        const glm::vec3 L = dirWithZ(zl, 15.0 * k * deg);
        s.push_back({.L = L, .V = glm::vec3(-L.x, -L.y, zv)});
      }
    }
  for (float z : kGrazing)
    for (double theta : {0.0, 1e-3, 30.0, 60.0, 89.0, 89.99})
      for (int k = 0; k < 8; ++k) {
        const glm::vec3 other = dirWithZ(float(std::cos(theta * deg)), (45.0 * k + 10.0) * deg);
        s.push_back({.L = dirWithZ(z, 0.0), .V = other});
        s.push_back({.L = other, .V = dirWithZ(z, 0.0)});
      }
  for (int k = 0; k < 24; ++k)
    s.push_back({.L = evalDirection(90.0, 0.0), .V = evalDirection(90.0, 15.0 * k)});
  for (int k = 0; k < 24; ++k)
    s.push_back({.L = evalDirection(90.0, 15.0 * k), .V = evalDirection(90.0, 15.0 * k + 180.0)});
  return s;
}

std::vector<BrdfSample> overSets(const std::vector<BrdfSample>& pairs, size_t sets)
{
  std::vector<BrdfSample> samples;
  for (uint32_t set = 0; set < sets; ++set)
    for (BrdfSample s : pairs) {
      s.set = set;
      samples.push_back(s);
    }
  return samples;
}

std::string describe(const BrdfSample& s)
{
  char buf[160];
  std::snprintf(buf, sizeof buf, "set %u L (%.3g, %.3g, %.3g) V (%.3g, %.3g, %.3g)", s.set, double(s.L.x), double(s.L.y),
                double(s.L.z), double(s.V.x), double(s.V.y), double(s.V.z));
  return buf;
}

// Two 2 x 2 squares in the plane z = 0 under an orthographic camera looking down -z, so that
// V = (0, 0, 1) exactly at every pixel; 10^6 W/m^2 directional lights. The left one's normal is
// N = (0, 0, 1): lit at exactly 90 degrees by L = (1, 0, c) and (0, -1, c), c = cos 90 = 6.1e-17,
// at every shading frequency. The right one's vertex normals are tilted to N = (1, 0, c): seen at
// exactly 90 degrees, lit from N, from V (L = V at grazing), across (L = (c, 1, 0)) and from
// L = (2c, 0, -1) (L + V along N: the L = -V pair), where the formulas give their largest values;
// flat shading lights its face normal, (0, 0, 1), instead.
Scene grazingScene()
{
  const float c = kExactly90;
  Scene s;
  s.name = "grazing";
  s.materials.push_back(Material{});
  for (glm::vec3 normal : {glm::vec3(0.0f, 0.0f, 1.0f), glm::vec3(1.0f, 0.0f, c)}) {
    Mesh plane = makePlane(2.0f, 2.0f, 2);
    plane.normals.assign(plane.vertexCount(), normal);
    plane.tangents.assign(plane.vertexCount(), glm::vec4(0.0f, 1.0f, 0.0f, 1.0f));  // perpendicular to both normals
    s.meshes.push_back(std::move(plane));
  }
  s.instances.push_back(Instance{.mesh = 0, .transform = glm::translate(glm::mat4(1.0f), glm::vec3(-1.05f, 0.0f, 0.0f))});
  s.instances.push_back(Instance{.mesh = 1, .transform = glm::translate(glm::mat4(1.0f), glm::vec3(1.05f, 0.0f, 0.0f))});
  for (glm::vec3 towards : {glm::vec3(1.0f, 0.0f, c), glm::vec3(0.0f, -1.0f, c), glm::vec3(0.0f, 0.0f, 1.0f),
                            glm::vec3(c, 1.0f, 0.0f), glm::vec3(2.0f * c, 0.0f, -1.0f)}) {
    Light l;
    l.type = Light::Type::Directional;
    l.direction = -towards;  // unit already: glm::normalize leaves it as it is
    l.intensity = 1e6f;
    s.lights.push_back(l);
  }
  Camera cam;
  cam.type = Camera::Type::Orthographic;
  cam.cameraToWorld = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, 1.0f));
  cam.xmag = 2.0f;  // both squares cover the whole image
  cam.ymag = 0.9f;
  cam.znear = 0.01f;
  cam.zfar = 10.0f;
  s.cameras.push_back(cam);
  return s;
}

struct PixelCheck {
  size_t nonFinite = 0, aboveClamp = 0;
  float largest = 0.0f;
};

PixelCheck checkPixels(const std::vector<float>& rgba)
{
  PixelCheck c;
  for (float v : rgba) {
    c.nonFinite += !std::isfinite(v);
    c.aboveClamp += std::isfinite(v) && std::abs(v) > kHalfMax;
    if (std::isfinite(v)) c.largest = std::max(c.largest, std::abs(v));
  }
  return c;
}

std::vector<float> floats(const RenderedImage& img)
{
  if (!img.rgba.empty()) return std::vector<float>(img.rgba.begin(), img.rgba.end());
  std::vector<float> v;
  for (uint32_t y = 0; y < img.height; ++y)
    for (uint32_t x = 0; x < img.width; ++x) {
      const glm::vec4 p = img.at(x, y);
      v.insert(v.end(), {p.r, p.g, p.b, p.a});
    }
  return v;
}

// Renders grazingScene at every shading frequency into an RGBA32F and an RGBA16F target and
// writes each as a half EXR: every value finite, the half ones within half's range. Returns the
// number of pixels whose lighting was replaced (non-finite) over the six renders.
uint32_t expectFiniteGrazingRenders(Context& ctx, const BrdfModel& m)
{
  const Scene scene = grazingScene();
  RasterRenderer r(ctx);
  r.setScene(scene, m, instanceParams(scene, m));
  uint32_t replaced = 0;
  for (Shading shading : {Shading::Flat, Shading::Gouraud, Shading::Phong})
    for (vk::Format format : {vk::Format::eR32G32B32A32Sfloat, vk::Format::eR16G16B16A16Sfloat}) {
      const bool half = format != vk::Format::eR32G32B32A32Sfloat;
      SCOPED_TRACE(std::string(toString(shading)) + (half ? ", RGBA16F" : ", RGBA32F"));
      const RenderedImage img =
        r.render(scene.cameras[0], {.width = 32, .height = 16, .shading = shading, .colorFormat = format});
      replaced += img.nonFiniteCount;
      const PixelCheck target = checkPixels(floats(img));
      EXPECT_EQ(target.nonFinite, 0u);
      if (half) { EXPECT_EQ(target.aboveClamp, 0u); }
      // A name of this process and model: ctest -j runs the models' tests side by side.
      const auto path = std::filesystem::path(::testing::TempDir()) /
                        ("shadelab_grazing_" + std::to_string(::getpid()) + "_" + m.name + ".exr");
      writeExr(path,
               {ExrLayer{"", img.width, img.height, img.rgba.empty() ? nullptr : img.rgba.data(),
                         img.rgbaHalf.empty() ? nullptr : img.rgbaHalf.data()}},
               ExrPixelType::Half, {});
      const ExrImage exr = readExr(path);
      std::filesystem::remove(path);
      const PixelCheck file = checkPixels(exr.layers.at(""));
      EXPECT_EQ(file.nonFinite, 0u) << "in the EXR";
      EXPECT_EQ(file.aboveClamp, 0u) << "in the EXR";
      std::printf("[ grazing render ] %-18s %-7s %s: largest value %.4g, %u pixels replaced\n", m.name.c_str(),
                  std::string(toString(shading)).c_str(), half ? "RGBA16F" : "RGBA32F", double(target.largest),
                  img.nonFiniteCount);
    }
  return replaced;
}

class BrdfEdges : public shadelab::testing::BuiltinModelTest {};

}  // namespace

// No NaN and no Inf at exactly 90 degrees, 1e-30 above the horizon and L = -V there, at the
// defaults and at each end of every parameter's range. The largest value is printed: the formulas
// give huge finite ones there (docs/brdfs.md, "At the horizon").
TEST_P(BrdfEdges, IsFiniteAtAndJustAboveTheHorizon)
{
  const BrdfModel& m = model();
  const std::vector<ParamValues> sets = extremeParamSets(m);
  const std::vector<BrdfSample> samples = overSets(edgePairs(), sets.size());
  BrdfEvaluator eval(ctx(), m);
  const std::vector<glm::vec3> f = eval.evaluate(samples, sets);
  size_t bad = 0;
  float largest = 0.0f;
  size_t largestAt = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!finite(f[i])) {
      if (++bad <= 5)
        ADD_FAILURE() << m.name << " " << describe(samples[i]) << " gives " << f[i].x << "," << f[i].y << "," << f[i].z;
      continue;
    }
    const float v = std::max({std::abs(f[i].x), std::abs(f[i].y), std::abs(f[i].z)});
    if (v > largest) {
      largest = v;
      largestAt = i;
    }
  }
  EXPECT_EQ(bad, 0u) << m.name << ": non-finite values of " << samples.size();
  std::printf("[ edges ] %-18s %zu sets x %zu pairs: non-finite %zu, largest f_r %.3g (%s)\n", m.name.c_str(), sets.size(),
              samples.size() / sets.size(), bad, double(largest), describe(samples[largestAt]).c_str());
}

namespace {

// The models whose lobes are built on H = (L+V)/|L+V|. (phong and phong1975 reflect L about N,
// lambert and oren-nayar have no lobe.)
class BrdfHalfVectorEdges : public BrdfEdges {};

}  // namespace

// Where L = -V at grazing the half vector is undefined: the specular lobes are 0 and the diffuse
// part keeps its value (docs/brdfs.md). The CPU reference says the same; the device agrees with it
// within the accuracy test's bound, and is not 0 where the diffuse part is not.
TEST_P(BrdfHalfVectorEdges, AntiparallelGrazingPairsKeepTheDiffusePart)
{
  const BrdfModel& m = model();
  std::vector<ParamValues> sets;
  for (const shadelab::testing::Assignments& a : shadelab::testing::accuracySettings().at(m.name))
    sets.push_back(shadelab::testing::valuesFor(m, a));
  std::vector<BrdfSample> pairs;
  for (const BrdfSample& s : edgePairs())
    if (antiparallel(s.L, s.V)) pairs.push_back(s);
  ASSERT_GE(pairs.size(), 4u * 24u + 1u);
  const std::vector<BrdfSample> samples = overSets(pairs, sets.size());
  BrdfEvaluator eval(ctx(), m);
  const std::vector<glm::vec3> f = eval.evaluate(samples, sets);
  double worst = 0.0;
  size_t nonzero = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const BrdfSample& s = samples[i];
    const glm::dvec3 ref = reference::brdf(m, sets[s.set], s.L, s.V, s.N, s.X, s.Y);
    for (int c = 0; c < 3; ++c) {
      const double err = std::abs(double(f[i][c]) - ref[c]) / std::max(std::abs(ref[c]), 1e-3);
      worst = std::max(worst, err);
      EXPECT_LE(err, 1e-4) << m.name << " " << describe(s) << " channel " << c << ": device " << f[i][c] << ", reference "
                           << ref[c];
      if (ref[c] > 1e-3) {
        ++nonzero;
        EXPECT_GT(f[i][c], 0.0f) << m.name << " " << describe(s) << ": the diffuse part is lost";
      }
    }
  }
  std::printf("[ antiparallel ] %-18s %zu pairs x %zu sets: max rel err %.3g against the reference, %zu nonzero values\n",
              m.name.c_str(), pairs.size(), sets.size(), worst, nonzero);
}

// A pixel lit or seen at exact grazing, with a strong light: finite at every shading frequency,
// within half's range in an RGBA16F target and in the half EXR, and no value replaced.
TEST_P(BrdfEdges, PixelsAtExactGrazingAreFiniteAndWithinTheClamp)
{
  EXPECT_EQ(expectFiniteGrazingRenders(ctx(), model()), 0u) << model().name << ": non-finite lighting replaced";
}

INSTANTIATE_TEST_SUITE_P(AllModels, BrdfEdges, ::testing::ValuesIn(shadelab::testing::builtinModelNames()),
                         shadelab::testing::modelTestName);
INSTANTIATE_TEST_SUITE_P(HalfVectorModels, BrdfHalfVectorEdges,
                         ::testing::Values("blinn-phong", "torrance-sparrow", "cook-torrance", "ggx", "ward", "ashikhmin-shirley",
                                           "disney"),
                         shadelab::testing::modelTestName);

namespace {

class BrdfCorpusEdges : public shadelab::testing::GpuTest {};

}  // namespace

// Every corpus file (full BRDFs, components, diagnostics) over the same sweep at its defaults.
// A user's file is evaluated as written: `brdf eval` prints its NaN, and the renderer replaces a
// non-finite light sum by 0 and counts the pixel (docs/brdf-files.md, "NaN and Inf"). The files
// whose own formula is not finite somewhere in the sweep are listed, with the reason; the rest
// must be finite. Every file's grazing renders are finite and within the clamp either way.
TEST_F(BrdfCorpusEdges, EveryCorpusFileAtAndJustAboveTheHorizon)
{
  const auto files = shadelab::testing::corpusBrdfFiles();
  if (files.empty())
    GTEST_SKIP() << "no BRDF corpus: set SHADELAB_CORPUS to the folder holding brdf/*.brdf (configured: "
                 << SHADELAB_CORPUS_DEFAULT << ")";
  // The files whose formula gives NaN or Inf in the sweep, and why (at L = -V 1e-30 above the
  // horizon |L+V|^2 underflows to 0, and normalize gives NaN).
  const std::string normalizeLV = "normalize(L+V) of L = -V at 1e-30";
  const std::map<std::string, std::string> nonFiniteByFormula = {
    {"blinn", "its G's 1/(N.V) and divide_by_NdotL's 1/(N.L) overflow at 1e-30"},
    {"cooktorrance", "Beckmann's exp(-tan^2/m^2)/cos^4: cos^4 underflows, 0/0"},
    {"d_beckmann", "Beckmann's exp(-tan^2/m^2)/cos^4: cos^4 underflows, 0/0"},
    {"d_exponential", normalizeLV},
    {"d_gaussian", normalizeLV},
    {"d_ggx", "tan^2 = (1 - cos^2)/cos^2 overflows, then cos^2 (alpha^2 + Inf) = 0 Inf"},
    {"d_trowbridge_reitz", normalizeLV},
    {"disney", normalizeLV},
    {"f_cooktorrance", normalizeLV},
    {"f_schlick", normalizeLV},
    {"f_schlick_f0", normalizeLV},
    {"g_as00", normalizeLV + ", and 1/(H.L) there"},
    {"g_kelemen", "2/(1 + L.V) at L = -V"},
    {"orennayar", "normalize(V - N (V.N)) of V = N (and of L = N)"},
    {"walter", "4 (N.L)(N.V) underflows at 1e-30, and normalize(L+V)"},
    {"ward", "sqrt((N.L)(N.V)) underflows at 1e-30, and normalize(L+V)"},
  };
  const std::vector<BrdfSample> pairs = edgePairs();
  for (const auto& path : files) {
    const std::string stem = path.stem().string();
    SCOPED_TRACE(path.string());
    const BrdfModel m = loadBrdfFile(path);
    BrdfEvaluator eval(ctx(), m);
    const std::vector<glm::vec3> f = eval.evaluate(pairs, {defaultValues(m)});
    size_t bad = 0;
    std::string where;
    for (size_t i = 0; i < pairs.size(); ++i)
      if (!finite(f[i]) && ++bad <= 3) where += "\n  " + describe(pairs[i]) + ": " + std::to_string(f[i].x);
    const bool expected = nonFiniteByFormula.count(stem) > 0;
    if (expected)
      EXPECT_GT(bad, 0u) << stem << " is listed as non-finite by its formula but is finite: take it off the list";
    else
      EXPECT_EQ(bad, 0u) << stem << " is not finite at the horizon:" << where;
    const uint32_t replaced = expectFiniteGrazingRenders(ctx(), m);
    if (!expected) EXPECT_EQ(replaced, 0u) << stem << ": finite in the sweep, yet the renderer replaced values";
    std::printf("[ corpus edges ] %-18s %-10s non-finite %zu of %zu pairs%s; grazing renders: %u pixels replaced\n", stem.c_str(),
                toString(shadelab::testing::corpusKind(stem)), bad, pairs.size(),
                expected ? (" (" + nonFiniteByFormula.at(stem) + ")").c_str() : "", replaced);
  }
}
