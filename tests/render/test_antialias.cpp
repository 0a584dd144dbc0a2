// The raster renderer's anti-aliasing (--spp, --filter; docs/sampling.md): the pixels of a slanted
// edge converge on the exactly filtered coverage as samples grow, at every shading frequency;
// shading away from edges is what one sample gives; the passes are deterministic.
#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "common/pixel_sampling.h"
#include "render/pixel_filter.h"
#include "render/raster.h"
#include "scene/builtin.h"
#include "scene/meshes.h"
#include "testing/gpu_fixture.h"

using namespace shadelab;

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr uint32_t kW = 64, kH = 32;
constexpr float kXmag = 2.0f, kYmag = 1.0f;  // 16 pixels per unit
constexpr float kAlbedo = 0.5f;

Camera orthoFront()
{
  Camera c;
  c.cameraToWorld = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, 5.0f));
  c.type = Camera::Type::Orthographic;
  c.xmag = kXmag;
  c.ymag = kYmag;
  c.znear = 0.1f;
  c.zfar = 10.0f;
  return c;
}

// The half-plane n . p <= d (world units, z = 0), as a 20x20 square facing the camera, lit head-on
// by a directional light: Lambert gives kAlbedo / pi wherever it is, at every shading frequency.
struct HalfPlane {
  glm::vec2 n;
  float d;
};

Scene halfPlaneScene(HalfPlane h)
{
  Scene s;
  s.name = "half-plane";
  Material m;
  m.baseColor = glm::vec4(glm::vec3(kAlbedo), 1.0f);
  s.materials.push_back(m);
  s.meshes.push_back(makePlane(20.0f, 20.0f, 4, 0));
  const float angle = std::atan2(h.n.y, h.n.x);
  const glm::vec2 t = (h.d - 10.0f) * h.n;
  s.instances.push_back(Instance{
    .mesh = 0, .transform = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(t, 0.0f)), angle, glm::vec3(0, 0, 1))});
  Light l;
  l.type = Light::Type::Directional;
  l.direction = glm::vec3(0.0f, 0.0f, -1.0f);
  l.intensity = 1.0f;
  s.lights.push_back(l);
  return s;
}

// The world point at `pixel` (pixel units, y down) of orthoFront's kW x kH image.
glm::vec2 worldAt(glm::vec2 pixel)
{
  return {-kXmag + pixel.x / float(kW) * 2.0f * kXmag, kYmag - pixel.y / float(kH) * 2.0f * kYmag};
}

// The coverage of pixel (x, y) under `filter`: the filter-weighted fraction of its support inside
// the half-plane, by a 256 x 256 midpoint rule.
float filteredCoverage(HalfPlane h, uint32_t x, uint32_t y, PixelFilter filter)
{
  const glm::vec4 f = filterParameters(filter);
  const int n = 256;
  double inside = 0.0, total = 0.0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const glm::vec2 o = (glm::vec2(float(i), float(j)) + 0.5f) / float(n) * (2.0f * f.y) - f.y;
      const double w = gpu::slFilterWeight(o, f);
      total += w;
      if (glm::dot(h.n, worldAt(glm::vec2(float(x), float(y)) + 0.5f + o)) <= h.d) inside += w;
    }
  }
  return float(inside / total);
}

struct EdgeError {
  float mean = 0.0f, max = 0.0f;
};

class AntiAliasing : public shadelab::testing::GpuTest {
protected:
  // The error of radiance / (kAlbedo / pi) and of alpha against the filtered coverage, over the
  // pixels within three of the edge.
  EdgeError edgeError(HalfPlane h, Shading shading, uint32_t spp, PixelFilter filter, bool allowMsaa = false)
  {
    const Scene scene = halfPlaneScene(h);
    const BrdfModel model = resolveModel("lambert");
    RasterRenderer r(ctx());
    r.setScene(scene, model, instanceParams(scene, model));
    const RenderOptions options{
      .width = kW, .height = kH, .shading = shading, .samplesPerPixel = spp, .filter = filter, .allowMsaa = allowMsaa};
    EXPECT_EQ(r.multisamples(options), allowMsaa) << "this device has 4x MSAA";
    const RenderedImage img = r.render(orthoFront(), options);
    EdgeError e;
    uint32_t count = 0;
    for (uint32_t y = 0; y < kH; ++y) {
      for (uint32_t x = 0; x < kW; ++x) {
        const float distance = (glm::dot(h.n, worldAt(glm::vec2(float(x), float(y)) + 0.5f)) - h.d) * 16.0f;
        if (std::abs(distance) > 3.0f) continue;
        const float want = filteredCoverage(h, x, y, filter);
        const glm::vec4 px = img.at(x, y);
        for (float got : {px.r / (kAlbedo / kPi), px.a}) {
          const float err = std::abs(got - want);
          e.mean += err;
          e.max = std::max(e.max, err);
          ++count;
        }
      }
    }
    e.mean /= float(count);
    return e;
  }
};

}  // namespace

TEST(PassSamples, WeightsSumToOneAndOneSampleIsTheCentre)
{
  const std::vector<PassSample> one = passSamples(1, PixelFilter::Mitchell, 0);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].offset, glm::vec2(0.0f));
  EXPECT_EQ(one[0].weight, 1.0f);
  for (PixelFilter f : {PixelFilter::Box, PixelFilter::Tent, PixelFilter::Gaussian, PixelFilter::Mitchell}) {
    const float radius = filterParameters(f).y;
    for (uint32_t n : {2u, 3u, 4u, 9u, 16u, 64u, 256u}) {
      if (f == PixelFilter::Mitchell && n < kMinMitchellSamples) continue;
      double sum = 0.0;
      for (const PassSample& p : passSamples(n, f, 0)) {
        sum += p.weight;
        EXPECT_LE(std::abs(p.offset.x), radius);
        EXPECT_LE(std::abs(p.offset.y), radius);
      }
      EXPECT_NEAR(sum, 1.0, 1e-5) << toString(f) << " " << n;
    }
  }
}

// Mitchell's negative lobes never cancel a pixel's weights from 4 samples on (fewer are refused,
// kMinMitchellSamples): over 400 pixels' patterns, the sum is at least a third of its expected
// value n / 4 (Mitchell's integral over the tent's, per axis) at every count up to 256.
TEST(PassSamples, MitchellWeightsNeverCancel)
{
  EXPECT_EQ(kMinMitchellSamples, 4u);
  const glm::vec4 f = filterParameters(PixelFilter::Mitchell);
  for (uint32_t n = kMinMitchellSamples; n <= 256; ++n) {
    for (uint32_t p = 0; p < 400; ++p) {
      double sum = 0.0;
      for (uint32_t i = 0; i < n; ++i)
        sum += gpu::slFilterSample(glm::uvec2(p % 20, p / 20), i, n, 0, f).z;
      ASSERT_GT(sum, n / 12.0) << n << " samples, pixel " << p;
    }
  }
}

// A slanted edge: the error against the exactly filtered coverage falls from 1 to 4 to 16 samples
// at all three shading frequencies, for the box and the default (Gaussian) filter.
TEST_F(AntiAliasing, EdgeErrorFallsWithSamples)
{
  const HalfPlane h{glm::normalize(glm::vec2(1.0f, 0.35f)), 0.03f};
  for (PixelFilter filter : {PixelFilter::Box, PixelFilter::Gaussian}) {
    for (Shading s : {Shading::Flat, Shading::Gouraud, Shading::Phong}) {
      const EdgeError e1 = edgeError(h, s, 1, filter), e4 = edgeError(h, s, 4, filter), e16 = edgeError(h, s, 16, filter);
      const std::string what = std::string(toString(filter)) + ", " + std::string(toString(s));
      std::printf("%s: mean error %.4f / %.4f / %.4f, max %.4f / %.4f / %.4f at 1 / 4 / 16 spp\n", what.c_str(), e1.mean, e4.mean,
                  e16.mean, e1.max, e4.max, e16.max);
      EXPECT_LT(e4.mean, 0.6f * e1.mean) << what;
      EXPECT_LT(e16.mean, 0.6f * e4.mean) << what;
      EXPECT_LT(e16.mean, 0.02f) << what;
      EXPECT_LT(e16.max, 0.12f) << what;
    }
  }
}

// Away from edges (silhouettes, and for flat shading the faces' edges) 16 samples give what one
// gives: the filter reconstructs the pixel; it does not blur its shading. At 1080p, where a sphere
// is 150 pixels wide, of the pixels more than 8 pixels inside a silhouette half are within 1e-4
// relative and 90% within 1e-3, for both the box and the Gaussian filter; the rest lie where shading
// changes within a pixel (highlights, rims, Gouraud's triangle edges), as the filter's width makes them.
TEST_F(AntiAliasing, ShadingAwayFromEdgesIsUnchanged)
{
  Scene scene = makeDefaultScene();
  scene.instances.pop_back();  // the backdrop: the spheres' silhouettes are then where alpha ends
  const BrdfModel model = resolveModel("blinn-phong");
  RasterRenderer r(ctx());
  r.setScene(scene, model, instanceParams(scene, model));
  constexpr uint32_t w = 1920, h = 1080;
  for (Shading s : {Shading::Flat, Shading::Gouraud, Shading::Phong}) {
    const RenderedImage one = r.render(scene.cameras[0], RenderOptions{.width = w, .height = h, .shading = s});
    // Covered, 8 pixels from any uncovered one (eight 3x3 erosions), and for flat shading inside a
    // face (the same value in the 7x7 around it).
    std::vector<uint8_t> inside(size_t(w) * h);
    for (size_t i = 0; i < inside.size(); ++i)
      inside[i] = one.rgba[i * 4 + 3] == 1.0f;
    for (int pass = 0; pass < 8; ++pass) {
      std::vector<uint8_t> next(inside.size(), 0);
      for (uint32_t y = 1; y + 1 < h; ++y)
        for (uint32_t x = 1; x + 1 < w; ++x) {
          bool all = true;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
              all = all && inside[(y + dy) * w + x + dx];
          next[size_t(y) * w + x] = all;
        }
      inside.swap(next);
    }
    // The relative differences from `one` of an image's interior pixels, sorted.
    auto differences = [&](auto&& value) {
      std::vector<float> diffs;
      for (uint32_t y = 3; y + 3 < h; ++y) {
        for (uint32_t x = 3; x + 3 < w; ++x) {
          if (!inside[size_t(y) * w + x]) continue;
          const glm::vec4 c = one.at(x, y);
          bool interior = true;
          for (int dy = -3; dy <= 3 && interior && s == Shading::Flat; ++dy)
            for (int dx = -3; dx <= 3 && interior; ++dx)
              interior = one.at(x + dx, y + dy) == c;
          if (!interior) continue;
          const glm::vec4 m = value(x, y);
          float d = 0.0f;
          for (int k = 0; k < 3; ++k)
            d = std::max(d, std::abs(m[k] - c[k]) / std::max(c[k], 1e-3f));
          diffs.push_back(d);
        }
      }
      std::sort(diffs.begin(), diffs.end());
      return diffs;
    };
    auto unchanged = [](const std::vector<float>& d) { return d[d.size() / 2] < 1e-4f && d[d.size() * 9 / 10] < 1e-3f; };
    for (PixelFilter f : {PixelFilter::Box, PixelFilter::Gaussian}) {
      const RenderedImage many =
        r.render(scene.cameras[0], RenderOptions{.width = w, .height = h, .shading = s, .samplesPerPixel = 16, .filter = f});
      const std::vector<float> d = differences([&](uint32_t x, uint32_t y) { return many.at(x, y); });
      const std::string what = std::string(toString(s)) + ", " + std::string(toString(f));
      ASSERT_GT(d.size(), 10000u) << what;
      std::printf("%s: %zu interior pixels, relative difference median %.2e, 90th percentile %.2e, 99th %.2e, largest %.2e\n",
                  what.c_str(), d.size(), d[d.size() / 2], d[d.size() * 9 / 10], d[d.size() * 99 / 100], d.back());
      EXPECT_TRUE(unchanged(d)) << what;
      for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x)
          if (inside[size_t(y) * w + x]) ASSERT_FLOAT_EQ(many.at(x, y).a, 1.0f) << what;
    }
    // The criterion has teeth: the one-sample image blurred by its neighbours (1 2 1)^2 / 16 fails it
    // where shading varies (flat shading's faces have no variation to blur).
    if (s != Shading::Flat) {
      const std::vector<float> blurred = differences([&](uint32_t x, uint32_t y) {
        glm::vec4 sum(0.0f);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            sum += float((2 - std::abs(dx)) * (2 - std::abs(dy))) / 16.0f * one.at(x + dx, y + dy);
        return sum;
      });
      EXPECT_FALSE(unchanged(blurred)) << toString(s) << ": median " << blurred[blurred.size() / 2];
    }
  }
}

// 4 samples with the box filter are one 4x multisampled pass (docs/sampling.md, "MSAA"): its edges
// are about as good as the four supersampling passes', and inside the silhouettes it stays close to
// the one-sample image (at 320x180, where shading changes fast from pixel to pixel).
TEST_F(AntiAliasing, MultisamplingMatchesSupersamplingAtEdgesAndKeepsInteriors)
{
  const HalfPlane h{glm::normalize(glm::vec2(1.0f, 0.35f)), 0.03f};
  for (Shading s : {Shading::Flat, Shading::Gouraud, Shading::Phong}) {
    const EdgeError one = edgeError(h, s, 1, PixelFilter::Box), passes = edgeError(h, s, 4, PixelFilter::Box),
                    msaa = edgeError(h, s, 4, PixelFilter::Box, true);
    std::printf("%s: mean edge error 1 spp %.4f, 4 passes %.4f, 4x MSAA %.4f (max %.3f / %.3f / %.3f)\n",
                std::string(toString(s)).c_str(), one.mean, passes.mean, msaa.mean, one.max, passes.max, msaa.max);
    EXPECT_LT(msaa.mean, 0.6f * one.mean) << toString(s);
    EXPECT_LT(msaa.mean, 1.5f * passes.mean) << toString(s);
    EXPECT_LT(msaa.max, 0.3f) << toString(s);
  }
  Scene scene = makeDefaultScene();
  scene.instances.pop_back();  // the backdrop
  const BrdfModel model = resolveModel("blinn-phong");
  RasterRenderer r(ctx());
  r.setScene(scene, model, instanceParams(scene, model));
  for (Shading s : {Shading::Gouraud, Shading::Phong}) {
    const RenderedImage one = r.render(scene.cameras[0], RenderOptions{.width = 320, .height = 180, .shading = s});
    const RenderedImage msaa =
      r.render(scene.cameras[0],
               RenderOptions{.width = 320, .height = 180, .shading = s, .samplesPerPixel = 4, .filter = PixelFilter::Box});
    uint32_t partial = 0;
    std::vector<float> diffs;
    for (uint32_t y = 3; y + 3 < 180; ++y)
      for (uint32_t x = 3; x + 3 < 320; ++x) {
        const glm::vec4 m = msaa.at(x, y);
        partial += m.a > 0.0f && m.a < 1.0f;
        bool inside = true;
        for (int dy = -3; dy <= 3; ++dy)
          for (int dx = -3; dx <= 3; ++dx)
            inside = inside && one.at(x + dx, y + dy).a == 1.0f;
        if (!inside) continue;
        float d = 0.0f;
        for (int k = 0; k < 3; ++k)
          d = std::max(d, std::abs(m[k] - one.at(x, y)[k]) / std::max(one.at(x, y)[k], 1e-2f));
        diffs.push_back(d);
      }
    std::sort(diffs.begin(), diffs.end());
    ASSERT_GT(diffs.size(), 5000u) << toString(s);
    const float p50 = diffs[diffs.size() / 2], p90 = diffs[diffs.size() * 9 / 10];
    std::printf(
      "%s: 4x MSAA against 1 spp inside the silhouettes: relative difference median %.2e, 90th percentile %.2e, "
      "largest %.2e\n",
      std::string(toString(s)).c_str(), p50, p90, diffs.back());
    EXPECT_LT(p50, 1e-3f) << toString(s);
    EXPECT_LT(p90, 2e-2f) << toString(s);
    EXPECT_GT(partial, 500u) << toString(s) << ": the silhouettes are anti-aliased";
  }
}

TEST_F(AntiAliasing, TwoRendersAreIdentical)
{
  const Scene scene = makeDefaultScene();
  const BrdfModel model = resolveModel("blinn-phong");
  RasterRenderer r(ctx());
  r.setScene(scene, model, instanceParams(scene, model));
  for (PixelFilter f : {PixelFilter::Tent, PixelFilter::Mitchell}) {
    const RenderOptions o{.width = 96, .height = 54, .samplesPerPixel = 9, .filter = f};
    const RenderedImage a = r.render(scene.cameras[0], o), b = r.render(scene.cameras[0], o);
    ASSERT_EQ(a.rgba.size(), b.rgba.size());
    EXPECT_EQ(std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)), 0) << toString(f);
    for (size_t i = 0; i < a.rgba.size(); ++i)
      ASSERT_TRUE(std::isfinite(a.rgba[i]) && a.rgba[i] >= 0.0f) << "value " << i;
  }
}

// An anti-aliased render counts the pixels whose model returned NaN or Inf as one sample does.
TEST_F(AntiAliasing, NonFinitePixelsAreCountedAsWithOneSample)
{
  const Scene scene = makeDefaultScene();
  // NaN where the normal faces right: part of every sphere.
  const BrdfModel nan = parseBrdf(
    "analytic\n::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return N.x > 0.3 ? vec3(0.0 / 0.0) : "
    "vec3(0.2); }\n::end shader\n",
    "nan.brdf", "nan");
  RasterRenderer r(ctx());
  r.setScene(scene, nan, instanceParams(scene, nan));
  const RenderedImage one = r.render(scene.cameras[0], RenderOptions{.width = 96, .height = 54});
  EXPECT_GT(one.nonFiniteCount, 100u);
  // Four passes, and one 4x multisampled pass.
  for (bool msaa : {false, true}) {
    const RenderedImage many =
      r.render(scene.cameras[0],
               RenderOptions{.width = 96, .height = 54, .samplesPerPixel = 4, .filter = PixelFilter::Box, .allowMsaa = msaa});
    // A pixel counts where any of its samples was replaced: the region grows by up to half a pixel.
    EXPECT_GE(many.nonFiniteCount, one.nonFiniteCount * 9 / 10) << msaa;
    EXPECT_LE(many.nonFiniteCount, one.nonFiniteCount * 2) << msaa;
    for (size_t i = 3; i < many.rgba.size(); i += 4)
      ASSERT_TRUE(many.rgba[i] >= 0.0f && many.rgba[i] <= 1.0f) << "alpha " << many.rgba[i] << " " << msaa;
  }
}
