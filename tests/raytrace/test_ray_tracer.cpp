// The ray tracer's images against analytic answers: exact sphere silhouettes and normals, shadows
// where the light's projection of a sphere falls, mirror images where reflection puts them with
// Fresnel's weight, agreement with the raster path, and the anti-aliasing's determinism and
// convergence.
#include <algorithm>
#include <bit>
#include <cmath>
#include <functional>
#include <random>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>
#include <Imath/half.h>

#include "brdf/model_glsl.h"
#include "error.h"
#include "render/camera.h"
#include "render/ray_tracer.h"
#include "scene/builtin.h"
#include "scene/meshes.h"
#include "testing/models.h"

using namespace shadelab;
using shadelab::testing::builtinModelNames;
using shadelab::testing::modelTestName;

namespace {

// The camera ray through pixel (x, y)'s centre, in double precision, from the camera's matrices.
struct PixelRay {
  glm::dvec3 origin, direction;
};

PixelRay pixelRay(const Camera& camera, uint32_t w, uint32_t h, uint32_t x, uint32_t y)
{
  const CameraMatrices m = cameraMatrices(camera, float(w) / float(h));
  const glm::dmat4 clipToWorld = glm::inverse(glm::dmat4(m.worldToClip));
  const glm::dvec2 ndc((x + 0.5) / w * 2.0 - 1.0, (y + 0.5) / h * 2.0 - 1.0);
  const glm::dvec4 near = clipToWorld * glm::dvec4(ndc, 0.0, 1.0);
  const glm::dvec3 o = glm::dvec3(near) / near.w;
  const glm::dvec3 d = m.perspective ? glm::normalize(o - glm::dvec3(m.position)) : glm::dvec3(m.forward);
  return {o, d};
}

// The nearer intersection of a ray with a sphere, or -1; `margin` gets the discriminant over r^2
// (how far inside the silhouette the ray passes).
double hitSphere(const PixelRay& r, glm::dvec3 c, double radius, double* margin = nullptr)
{
  const glm::dvec3 f = r.origin - c;
  const double b = glm::dot(f, r.direction);
  const glm::dvec3 l = f - b * r.direction;
  const double disc = radius * radius - glm::dot(l, l);
  if (margin) *margin = disc / (radius * radius);
  if (disc < 0.0) return -1.0;
  const double t = -b - std::sqrt(disc);
  return t > 0.0 ? t : -1.0;
}

Material plainMaterial(glm::vec3 color, float metallic = 0.0f)
{
  Material m;
  m.baseColor = glm::vec4(color, 1.0f);
  m.metallic = metallic;
  m.roughness = 0.5f;
  return m;
}

// A floor (y = 0, 10 x 10, facing +y) and a sphere of radius r at `centre`, seen from above
// orthographically; materials 0 (floor) and 1 (sphere).
Scene floorAndSphere(glm::vec3 centre, float r)
{
  Scene s;
  s.name = "floor and sphere";
  s.materials = {plainMaterial(glm::vec3(0.8f)), plainMaterial(glm::vec3(0.8f, 0.2f, 0.2f))};
  s.meshes.push_back(makePlane(10.0f, 10.0f, 1, 0));
  s.meshes.push_back(makeSphere(r, 8, 1));
  s.instances.push_back(
    Instance{.mesh = 0, .transform = glm::rotate(glm::mat4(1.0f), -glm::half_pi<float>(), glm::vec3(1.0f, 0.0f, 0.0f))});
  s.instances.push_back(Instance{.mesh = 1, .transform = glm::translate(glm::mat4(1.0f), centre)});
  Camera c;
  c.type = Camera::Type::Orthographic;
  c.cameraToWorld = glm::inverse(glm::lookAt(glm::vec3(0.0f, 8.0f, 0.0f), glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, -1.0f)));
  c.ymag = 3.0f;
  c.znear = 0.1f;
  c.zfar = 20.0f;
  s.cameras.push_back(c);
  return s;
}

class RayTracerTest : public shadelab::testing::GpuTest {
protected:
  // The scenes here are small enough to be traced without their BVH: each is rendered that way and
  // through its BVH, and the two images must be the same, bit for bit.
  RenderedImage render(const Scene& scene, const BrdfModel& model, const std::vector<ParamValues>& params, const Camera& camera,
                       const RayRenderOptions& options)
  {
    RayTracer direct(ctx()), bvh(ctx(), 0);
    direct.setScene(scene, model, params);
    bvh.setScene(scene, model, params);
    EXPECT_TRUE(direct.tracesDirectly());
    EXPECT_FALSE(bvh.tracesDirectly());
    RenderedImage a = direct.render(camera, options);
    const RenderedImage b = bvh.render(camera, options);
    size_t differ = 0;
    for (size_t i = 0; i < a.rgba.size(); ++i)
      differ += std::bit_cast<uint32_t>(a.rgba[i]) != std::bit_cast<uint32_t>(b.rgba[i]);
    EXPECT_EQ(differ, 0u) << "channels that differ between the direct and the BVH traversal";
    EXPECT_EQ(a.nonFiniteCount, b.nonFiniteCount);
    // And in two levels, every mesh a record: the transforms' rounding moves values by a few ulps,
    // and may move a silhouette or a shadow's edge across a pixel's sample.
    RayTracer twoLevels(ctx(), 0, Instancing::On);
    twoLevels.setScene(scene, model, params);
    EXPECT_EQ(twoLevels.rayScene().instanced(), twoLevels.rayScene().triangles > 0);
    const RenderedImage c = twoLevels.render(camera, options);
    size_t pixels = 0;
    for (size_t i = 0; i < a.rgba.size(); i += 4) {
      bool near = true;
      for (size_t k = i; k < i + 4; ++k)
        near = near && std::abs(c.rgba[k] - a.rgba[k]) <= 1e-5f + 1e-4f * std::abs(a.rgba[k]);
      pixels += !near;
    }
    EXPECT_LE(pixels, a.rgba.size() / 4 / 500) << "pixels that differ between one BVH and two levels";
    EXPECT_EQ(a.nonFiniteCount, c.nonFiniteCount);
    return a;
  }
  RenderedImage render(const Scene& scene, const std::string& modelName, const RayRenderOptions& options,
                       const Camera* camera = nullptr)
  {
    const BrdfModel model = resolveModel(modelName);
    return render(scene, model, instanceParams(scene, model), camera ? *camera : scene.cameras.at(0), options);
  }
};

// Checks a per-pixel classification against the image's, allowing a disagreement only where the
// expectation changes within one pixel (the edge of a shadow or an image).
void expectWithinOnePixel(const RenderedImage& img, const std::function<int(uint32_t, uint32_t)>& expected,
                          const std::function<int(glm::vec4)>& actual, const char* what, size_t* compared = nullptr)
{
  size_t wrong = 0, counted = 0;
  for (uint32_t y = 1; y + 1 < img.height; ++y) {
    for (uint32_t x = 1; x + 1 < img.width; ++x) {
      const int e = expected(x, y);
      if (e < 0) continue;  // not tested here
      ++counted;
      if (actual(img.at(x, y)) == e) continue;
      bool edge = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          edge = edge || expected(uint32_t(int(x) + dx), uint32_t(int(y) + dy)) != e;
      if (!edge && ++wrong <= 5) ADD_FAILURE() << what << ": pixel (" << x << ", " << y << ") is not " << e;
    }
  }
  EXPECT_EQ(wrong, 0u) << what;
  if (compared) *compared = counted;
}

}  // namespace

TEST_F(RayTracerTest, SphereSilhouetteIsTheAnalyticDiskAndItsNormalsAreExact)
{
  Scene s;
  s.materials.push_back(plainMaterial(glm::vec3(0.5f)));
  s.meshes.push_back(makeSphere(0.8f, 4));  // a coarse mesh: the ray tracer must not show it
  const glm::vec3 centre(0.3f, -0.2f, 0.0f);
  s.instances.push_back(Instance{.mesh = 0, .transform = glm::translate(glm::mat4(1.0f), centre)});
  const Camera camera = makeDefaultScene().cameras[0];
  const uint32_t w = 160, h = 120;
  const RenderedImage img = render(s, "lambert", {.width = w, .height = h, .output = Output::Normal}, &camera);
  size_t inside = 0;
  double worst = 0.0;
  for (uint32_t y = 0; y < h; ++y) {
    for (uint32_t x = 0; x < w; ++x) {
      const PixelRay r = pixelRay(camera, w, h, x, y);
      double margin = 0.0;
      const double t = hitSphere(r, glm::dvec3(centre), 0.8, &margin);
      const glm::vec4 p = img.at(x, y);
      if (std::abs(margin) < 1e-4) continue;  // within rounding of the silhouette
      ASSERT_EQ(p.a, t > 0.0 ? 1.0f : 0.0f) << "pixel (" << x << ", " << y << ")";
      // Near the silhouette the normal moves by the ray's rounding times t / (r sqrt(margin)): the
      // device's float ray and this double one differ by about 1e-7.
      if (t <= 0.0 || margin < 1e-2) continue;
      ++inside;
      const glm::dvec3 n = glm::normalize(r.origin + t * r.direction - glm::dvec3(centre));
      worst = std::max(worst, glm::length(glm::dvec3(p) * 2.0 - 1.0 - n));
    }
  }
  EXPECT_GT(inside, 1000u);
  EXPECT_LT(worst, 1e-5) << "largest normal error";
}

TEST_F(RayTracerTest, ShadowsFallWhereTheSpheresProjectionFalls)
{
  const glm::dvec3 centre(0.4, 1.0, -0.3);
  const double radius = 0.6;
  Scene s = floorAndSphere(glm::vec3(centre), float(radius));
  const uint32_t w = 192, h = 192;
  for (const bool directional : {false, true}) {
    SCOPED_TRACE(directional ? "directional light" : "point light");
    Light light;
    light.type = directional ? Light::Type::Directional : Light::Type::Point;
    light.position = glm::vec3(-1.0f, 3.5f, 0.8f);
    light.direction = glm::normalize(glm::vec3(0.5f, -1.0f, -0.3f));
    light.intensity = directional ? 2.0f : 20.0f;
    s.lights = {light};
    const RenderedImage lit = render(s, "lambert", {.width = w, .height = h});
    const RenderedImage unshadowed = render(s, "lambert", {.width = w, .height = h, .shadows = false});
    // -1: the pixel shows the sphere (not tested); 1: the floor point is lit; 0: in the shadow.
    auto expected = [&](uint32_t x, uint32_t y) {
      const PixelRay r = pixelRay(s.cameras[0], w, h, x, y);
      if (hitSphere(r, centre, radius) > 0.0) return -1;
      const glm::dvec3 p = r.origin + (-r.origin.y / r.direction.y) * r.direction;
      const glm::dvec3 toLight = directional ? -glm::dvec3(light.direction) : glm::normalize(glm::dvec3(light.position) - p);
      return hitSphere({p, toLight}, centre, radius) > 0.0 ? 0 : 1;
    };
    size_t compared = 0;
    expectWithinOnePixel(
      lit, expected, [](glm::vec4 v) { return v.r > 0.0f ? 1 : 0; }, "shadow", &compared);
    EXPECT_GT(compared, size_t(w) * h / 2);
    // No acne: away from the shadow's edge a lit floor pixel is exactly what it is without shadow rays.
    size_t shadowed = 0, clean = 0;
    for (uint32_t y = 1; y + 1 < h; ++y)
      for (uint32_t x = 1; x + 1 < w; ++x) {
        bool uniform = true;
        const int e = expected(x, y);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            uniform = uniform && expected(uint32_t(int(x) + dx), uint32_t(int(y) + dy)) == e;
        if (!uniform) continue;
        if (e == 0) ++shadowed;
        if (e != 1) continue;
        ++clean;
        ASSERT_EQ(lit.at(x, y), unshadowed.at(x, y)) << "acne at (" << x << ", " << y << ")";
      }
    EXPECT_GT(shadowed, 500u);
    EXPECT_GT(clean, 10000u);
  }
}

TEST_F(RayTracerTest, AMirrorShowsTheSphereWhereReflectionPutsItWithFresnelsWeight)
{
  // An emissive sphere above a floor, no lights: the floor's radiance is only what its mirror ray
  // brings back, F(cos) times the sphere's emission.
  const glm::dvec3 centre(0.0, 0.8, -0.5);
  const double radius = 0.5;
  for (const float metallic : {1.0f, 0.0f}) {
    SCOPED_TRACE(metallic > 0.0f ? "metal floor" : "dielectric floor");
    Scene s = floorAndSphere(glm::vec3(centre), float(radius));
    s.materials[0] = plainMaterial(glm::vec3(1.0f), metallic);
    s.materials[1].emissive = glm::vec3(1.0f, 0.5f, 0.25f);
    Camera camera;
    camera.cameraToWorld =
      glm::inverse(glm::lookAt(glm::vec3(0.0f, 1.2f, 4.0f), glm::vec3(0.0f, 0.0f, 0.0f), glm::vec3(0.0f, 1.0f, 0.0f)));
    const uint32_t w = 200, h = 150;
    const RenderedImage img = render(s, "lambert", {.width = w, .height = h, .maxDepth = 2}, &camera);
    // -1: not the floor; 1: the floor mirrors the sphere; 0: it mirrors the black sky.
    std::vector<double> weight(size_t(w) * h, 0.0);
    auto expected = [&](uint32_t x, uint32_t y) {
      const PixelRay r = pixelRay(camera, w, h, x, y);
      if (hitSphere(r, centre, radius) > 0.0 || r.direction.y >= 0.0) return -1;
      const glm::dvec3 p = r.origin + (-r.origin.y / r.direction.y) * r.direction;
      if (std::abs(p.x) > 4.9 || std::abs(p.z) > 4.9) return -1;
      const glm::dvec3 m(r.direction.x, -r.direction.y, r.direction.z);
      const double c = -r.direction.y;  // cos between the view and the floor's normal
      const double f0 = metallic > 0.0f ? 1.0 : 0.04;
      weight[size_t(y) * w + x] = f0 + (1.0 - f0) * std::pow(1.0 - c, 5.0);
      return hitSphere({p, m}, centre, radius) > 0.0 ? 1 : 0;
    };
    size_t compared = 0;
    expectWithinOnePixel(
      img, expected, [](glm::vec4 v) { return v.r > 1e-6f ? 1 : 0; }, "mirror image", &compared);
    EXPECT_GT(compared, size_t(w) * h / 3);
    size_t mirrored = 0;
    for (uint32_t y = 1; y + 1 < h; ++y)
      for (uint32_t x = 1; x + 1 < w; ++x) {
        bool uniform = true;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            uniform = uniform && expected(uint32_t(int(x) + dx), uint32_t(int(y) + dy)) == 1;
        if (!uniform) continue;
        ++mirrored;
        const glm::vec4 v = img.at(x, y);
        const double f = weight[size_t(y) * w + x];
        EXPECT_NEAR(v.r, f * 1.0, 1e-4 + 1e-3 * f) << "(" << x << ", " << y << ")";
        EXPECT_NEAR(v.g, f * 0.5, 1e-4 + 1e-3 * f) << "(" << x << ", " << y << ")";
      }
    EXPECT_GT(mirrored, 200u);
  }
}

// A directly traced scene's camera and shadow rays test only the candidates of their pixel block and
// of their light buffer cell (render/ray_culling.h). In a crowded scene, with spheres and triangles
// across the blocks' and cells' edges, a point light among them, a spot and a directional light,
// mirror rays, a wide filter's samples reaching into the next block, and a region whose blocks do
// not start at its corner, that finds what testing every primitive through the BVH finds, to the bit.
TEST_F(RayTracerTest, CulledRaysFindWhatTestingEveryPrimitiveFinds)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f), radius(0.05f, 0.45f);
  Scene s = floorAndSphere(glm::vec3(0.0f, 0.3f, 0.0f), 0.3f);
  s.materials.push_back(plainMaterial(glm::vec3(0.3f, 0.6f, 0.9f), 1.0f));  // a mirror, for secondary rays
  for (int i = 0; i < 36; ++i) {
    s.meshes.push_back(makeSphere(radius(rng), 8, i % 2 == 0 ? 1 : 2));
    s.instances.push_back(
      Instance{.mesh = uint32_t(s.meshes.size() - 1),
               .transform = glm::translate(glm::mat4(1.0f), glm::vec3(2.0f * unit(rng), 1.1f + unit(rng), 2.0f * unit(rng)))});
  }
  Mesh triangles;
  triangles.material = 0;
  for (int i = 0; i < 18; ++i) {
    const glm::vec3 c(2.0f * unit(rng), 1.2f + unit(rng), 2.0f * unit(rng));
    const glm::vec3 a = c + 0.4f * glm::vec3(unit(rng), unit(rng), unit(rng)),
                    b = c + 0.4f * glm::vec3(unit(rng), unit(rng), unit(rng));
    const glm::vec3 n = glm::normalize(glm::cross(a - c, b - c));
    for (const glm::vec3& p : {c, a, b}) {
      triangles.indices.push_back(uint32_t(triangles.positions.size()));
      triangles.positions.push_back(p);
      triangles.normals.push_back(n);
    }
  }
  s.meshes.push_back(std::move(triangles));
  s.instances.push_back(Instance{.mesh = uint32_t(s.meshes.size() - 1)});
  Light point, spot, sun;
  point.position = glm::vec3(0.1f, 1.0f, 0.2f);  // among the spheres
  point.intensity = 2.0f;
  spot.type = Light::Type::Spot;
  spot.position = glm::vec3(1.5f, 4.0f, 1.0f);
  spot.direction = glm::normalize(glm::vec3(-0.3f, -1.0f, -0.2f));
  spot.intensity = 12.0f;
  sun.type = Light::Type::Directional;
  sun.direction = glm::normalize(glm::vec3(0.4f, -1.0f, -0.6f));
  s.lights = {point, spot, sun};
  Camera wide;
  wide.yfov = 1.4f;
  wide.cameraToWorld =
    glm::inverse(glm::lookAt(glm::vec3(2.6f, 2.2f, 2.9f), glm::vec3(0.0f, 0.8f, 0.0f), glm::vec3(0.0f, 1.0f, 0.0f)));
  const uint32_t w = 160, h = 120;
  for (const Camera& camera : {wide, s.cameras[0]}) {
    SCOPED_TRACE(camera.type == Camera::Type::Perspective ? "perspective" : "orthographic");
    const RenderedImage whole = render(s, "blinn-phong", {.width = w, .height = h, .maxDepth = 3}, &camera);
    size_t lit = 0;
    for (size_t i = 0; i < whole.rgba.size(); i += 4)
      lit += whole.rgba[i] > 0.0f;
    EXPECT_GT(lit, size_t(w) * h / 2);
    render(
      s, "blinn-phong",
      {.width = w, .height = h, .samplesPerPixel = 4, .filter = PixelFilter::Mitchell, .region = PixelRegion{13, 7, 150, 101}},
      &camera);
  }
}

class RayRasterAgreement : public shadelab::testing::BuiltinModelTest {};

TEST_P(RayRasterAgreement, DefaultSceneWithoutSecondaryRaysMatchesRasterPhongAwayFromSilhouettes)
{
  const Scene raster = makeDefaultScene({.tessellation = 256});
  const BrdfModel& m = model();
  const auto params = instanceParams(raster, m);
  const uint32_t w = 192, h = 108;
  RasterRenderer r(ctx());
  r.setScene(raster, m, params);
  const RenderedImage a = r.render(raster.cameras[0], RenderOptions{.width = w, .height = h});
  RayTracer t(ctx());
  t.setScene(raster, m, params);
  const RenderedImage b = t.render(raster.cameras[0], {.width = w, .height = h, .maxDepth = 1, .shadows = false});
  size_t compared = 0, outside = 0;
  double worst = 0.0;
  for (uint32_t y = 1; y + 1 < h; ++y)
    for (uint32_t x = 1; x + 1 < w; ++x) {
      bool interior = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const uint32_t u = uint32_t(int(x) + dx), v = uint32_t(int(y) + dy);
          interior = interior && a.at(u, v).a == 1.0f && b.at(u, v).a == 1.0f &&
                     std::abs(a.at(u, v).r - a.at(x, y).r) < 0.05f + 0.5f * a.at(x, y).r;  // not a silhouette
        }
      if (!interior) continue;
      ++compared;
      for (int k = 0; k < 3; ++k) {
        const double d = std::abs(double(a.at(x, y)[k]) - double(b.at(x, y)[k]));
        const double tolerance = 2e-3 + 1e-2 * std::abs(double(a.at(x, y)[k]));
        worst = std::max(worst, d / tolerance);
        outside += d > tolerance;
      }
    }
  EXPECT_GT(compared, size_t(w) * h / 2);
  // A 256-ring sphere's facets and interpolated normals still differ from the sphere's: within 1%
  // (plus 0.002 absolute) everywhere but at a few sharp highlights.
  EXPECT_LE(outside, compared * 3 / 1000) << "worst difference / tolerance: " << worst;
}

INSTANTIATE_TEST_SUITE_P(EveryModel, RayRasterAgreement, ::testing::ValuesIn(builtinModelNames()), modelTestName);

TEST_F(RayTracerTest, SamplesPerPixelAreDeterministicAndConvergeAtEdges)
{
  const Scene scene = makeDefaultScene();
  const Camera camera = scene.cameras[0];
  const uint32_t w = 96, h = 54;
  const RenderedImage reference = render(scene, "blinn-phong", {.width = w, .height = h, .samplesPerPixel = 256}, &camera);
  double previous = 1e30, centre = 0.0;
  for (uint32_t spp : {1u, 4u, 16u, 64u}) {
    const RenderedImage a = render(scene, "blinn-phong", {.width = w, .height = h, .samplesPerPixel = spp}, &camera);
    const RenderedImage b = render(scene, "blinn-phong", {.width = w, .height = h, .samplesPerPixel = spp}, &camera);
    ASSERT_TRUE(std::equal(a.rgba.begin(), a.rgba.end(), b.rgba.begin())) << spp << " spp differs between runs";
    double error = 0.0;
    for (size_t i = 0; i < a.rgba.size(); ++i)
      error += (double(a.rgba[i]) - reference.rgba[i]) * (double(a.rgba[i]) - reference.rgba[i]);
    error = std::sqrt(error / double(a.rgba.size()));
    // One sample is the pixel's centre, unfiltered, a different estimator: the filtered ones
    // converge from 4 on (2 samples under a 1.5-pixel Gaussian are noisier than the centre).
    if (spp == 1) {
      centre = error;
      continue;
    }
    EXPECT_LT(error, previous) << spp << " spp";
    previous = error;
  }
  EXPECT_LT(previous, centre / 4.0) << "64 spp against the centre sample";
}

TEST_F(RayTracerTest, OptionsOutOfRangeAreRefused)
{
  const Scene scene = makeDefaultScene({.tessellation = 4});
  EXPECT_THROW(render(scene, "lambert", {.width = 8, .height = 8, .samplesPerPixel = 0}), UsageError);
  EXPECT_THROW(render(scene, "lambert", {.width = 8, .height = 8, .maxDepth = 0}), UsageError);
  EXPECT_THROW(render(scene, "lambert", {.width = 8, .height = 8, .maxDepth = kMaxRayDepth + 1}), UsageError);
}

TEST_F(RayTracerTest, ModelsThatReturnNaNAreReplacedAndCounted)
{
  // A model that returns NaN everywhere: every lit pixel keeps only its ambient term and is counted.
  const BrdfModel nan = parseBrdf(
    "analytic\n::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(0.0 / 0.0); }\n::end shader\n",
    "nan.brdf", "nan");
  const Scene scene = makeDefaultScene({.tessellation = 4});
  RayTracer tracer(ctx());
  tracer.setScene(scene, nan, instanceParams(scene, nan));
  const RenderedImage img = tracer.render(scene.cameras[0], {.width = 64, .height = 36});
  EXPECT_GT(img.nonFiniteCount, 100u);
  for (float v : img.rgba)
    ASSERT_TRUE(std::isfinite(v));
}

TEST_F(RayTracerTest, AHalfImageHoldsTheFloatImageAsHalves)
{
  // One light bright enough that the lit spheres pass half's largest value, and one model that
  // returns NaN: the half image is the float one as writeExr stores it (clamped to 65504, then
  // rounded to nearest), bit for bit, with the same count of replaced pixels.
  Scene scene = makeDefaultScene({.tessellation = 4});
  scene.lights.resize(1);
  scene.lights[0].intensity = 1e7f;
  for (const char* name : {"blinn-phong", "nan"}) {
    const BrdfModel model =
      std::string(name) == "nan"
        ? parseBrdf(
            "analytic\n::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(0.0 / 0.0); }\n"
            "::end shader\n",
            "nan.brdf", "nan")
        : resolveModel(name);
    RayTracer tracer(ctx());
    tracer.setScene(scene, model, instanceParams(scene, model));
    const RenderedImage f = tracer.render(scene.cameras[0], {.width = 64, .height = 36, .samplesPerPixel = 4});
    const RenderedImage h = tracer.render(scene.cameras[0], {.width = 64, .height = 36, .samplesPerPixel = 4, .halfImage = true});
    ASSERT_EQ(h.rgbaHalf.size(), f.rgba.size()) << name;
    EXPECT_TRUE(h.rgba.empty());
    EXPECT_EQ(h.nonFiniteCount, f.nonFiniteCount) << name;
    size_t differ = 0, clamped = 0;
    for (size_t i = 0; i < f.rgba.size(); ++i) {
      clamped += f.rgba[i] > 65504.0f;
      differ += half(std::min(f.rgba[i], 65504.0f)).bits() != h.rgbaHalf[i];
    }
    EXPECT_EQ(differ, 0u) << name;
    if (std::string(name) == "blinn-phong") { EXPECT_GT(clamped, 0u) << "no value above half's largest"; }
  }
  const Scene plain = makeDefaultScene({.tessellation = 4});
  const BrdfModel lambert = resolveModel("lambert");
  RayTracer tracer(ctx());
  tracer.setScene(plain, lambert, instanceParams(plain, lambert));
  EXPECT_THROW(tracer.render(plain.cameras[0], {.width = 8, .height = 8, .aovs = uint32_t(Aov::Depth), .halfImage = true}),
               Error);
}

namespace {

// Unpolarised Fresnel reflectance of a dielectric boundary, eta = n_t / n_i, in double precision;
// 1 under total internal reflection.
double fresnel(double cosI, double eta)
{
  const double sin2T = (1.0 - cosI * cosI) / (eta * eta);
  if (sin2T >= 1.0) return 1.0;
  const double cosT = std::sqrt(1.0 - sin2T);
  const double rs = (cosI - eta * cosT) / (cosI + eta * cosT), rp = (eta * cosI - cosT) / (eta * cosI + cosT);
  return 0.5 * (rs * rs + rp * rp);
}

// Snell's law for unit d and unit n facing against d; false under total internal reflection.
bool refractRay(glm::dvec3 d, glm::dvec3 n, double etaRatio /* n_i / n_t */, glm::dvec3& out)
{
  const double c = -glm::dot(d, n);
  const double k = 1.0 - etaRatio * etaRatio * (1.0 - c * c);
  if (k < 0.0) return false;
  out = etaRatio * d + (etaRatio * c - std::sqrt(k)) * n;
  return true;
}

// Where the raster image `a` covers a pixel and its four neighbours, the ray tracer's `b` matches
// it within 0.01 + 2% per channel (the first mismatch is reported). Returns how many pixels.
size_t expectNearAwayFromEdges(const RenderedImage& a, const RenderedImage& b)
{
  size_t compared = 0, wrong = 0;
  for (uint32_t y = 1; y + 1 < a.height; ++y)
    for (uint32_t x = 1; x + 1 < a.width; ++x) {
      if (a.at(x, y).a != 1.0f || a.at(x - 1, y).a != 1.0f || a.at(x + 1, y).a != 1.0f || a.at(x, y - 1).a != 1.0f ||
          a.at(x, y + 1).a != 1.0f)
        continue;
      ++compared;
      for (int k = 0; k < 3; ++k) {
        const bool near = std::abs(b.at(x, y)[k] - a.at(x, y)[k]) <= 0.01f + 0.02f * a.at(x, y)[k];
        if (!near && wrong++ == 0)
          ADD_FAILURE() << "(" << x << ", " << y << ") channel " << k << ": " << b.at(x, y)[k] << " against " << a.at(x, y)[k];
      }
    }
  EXPECT_EQ(wrong, 0u) << "values off the raster path's";
  return compared;
}

}  // namespace

TEST_F(RayTracerTest, AGlassSphereInvertsTheImageBehindItAsSnellsLawPredicts)
{
  // A glass sphere (transmission 1, ior 1.5) before a wall whose left half glows red and right half
  // green; no lights. Through the sphere's middle the halves swap.
  Scene s;
  Material glass = plainMaterial(glm::vec3(1.0f));
  glass.transmission = 1.0f;
  glass.ior = 1.5f;
  Material red = plainMaterial(glm::vec3(0.0f)), green = red;
  red.emissive = glm::vec3(1.0f, 0.0f, 0.0f);
  green.emissive = glm::vec3(0.0f, 1.0f, 0.0f);
  s.materials = {glass, red, green};
  s.meshes.push_back(makeSphere(0.5f, 8, 0));
  s.meshes.push_back(makePlane(6.0f, 6.0f, 1, 1));
  s.meshes.push_back(makePlane(6.0f, 6.0f, 1, 2));
  s.instances.push_back(Instance{.mesh = 0});
  s.instances.push_back(Instance{.mesh = 1, .transform = glm::translate(glm::mat4(1.0f), glm::vec3(-3.0f, 0.0f, -2.0f))});
  s.instances.push_back(Instance{.mesh = 2, .transform = glm::translate(glm::mat4(1.0f), glm::vec3(3.0f, 0.0f, -2.0f))});
  Camera camera;
  camera.cameraToWorld = glm::inverse(glm::lookAt(glm::vec3(0.0f, 0.0f, 3.0f), glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f)));
  camera.yfov = glm::radians(30.0f);
  const uint32_t w = 160, h = 160;
  const RenderedImage img = render(s, "lambert", {.width = w, .height = h, .maxDepth = 6}, &camera);

  // The double-precision path through the sphere: in, across, out, to the wall (z = -2).
  // 1: the wall's red half, 2: its green half, 0: no wall or total internal reflection, -1: not
  // through the sphere (not tested).
  std::vector<double> weight(size_t(w) * h, 0.0);
  auto expected = [&](uint32_t x, uint32_t y) {
    const PixelRay r = pixelRay(camera, w, h, x, y);
    double margin = 0.0;
    const double t = hitSphere(r, glm::dvec3(0.0), 0.5, &margin);
    if (t <= 0.0 || margin < 0.05) return -1;
    const glm::dvec3 p = r.origin + t * r.direction, n = glm::normalize(p);
    glm::dvec3 inside, out;
    if (!refractRay(r.direction, n, 1.0 / 1.5, inside)) return 0;
    const double chord = -2.0 * glm::dot(p, inside);  // |p + s inside| = 0.5 again
    const glm::dvec3 q = p + chord * inside, m = glm::normalize(q);
    if (!refractRay(inside, -m, 1.5, out)) return 0;
    const double f = (1.0 - fresnel(-glm::dot(r.direction, n), 1.5)) * (1.0 - fresnel(glm::dot(inside, m), 1.0 / 1.5));
    weight[size_t(y) * w + x] = f;
    if (out.z >= 0.0) return 0;
    const glm::dvec3 wall = q + ((-2.0 - q.z) / out.z) * out;
    if (std::abs(wall.x) > 5.9 || std::abs(wall.y) > 2.9) return 0;
    return wall.x < 0.0 ? 1 : 2;
  };
  auto actual = [](glm::vec4 v) { return v.r > 0.05f && v.r > v.g ? 1 : v.g > 0.05f && v.g > v.r ? 2 : 0; };
  size_t compared = 0;
  expectWithinOnePixel(img, expected, actual, "through the glass", &compared);
  EXPECT_GT(compared, 2000u);
  // Inverted: left of the sphere's centre the green half shows, right of it the red one.
  EXPECT_EQ(actual(img.at(w / 2 - 8, h / 2)), 2);
  EXPECT_EQ(actual(img.at(w / 2 + 8, h / 2)), 1);
  // The light that comes through is Fresnel's transmittance in and out; internal reflections add
  // a few percent at most.
  size_t checked = 0;
  for (uint32_t y = 1; y + 1 < h; ++y)
    for (uint32_t x = 1; x + 1 < w; ++x) {
      const int e = expected(x, y);
      if (e <= 0) continue;
      bool uniform = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          uniform = uniform && expected(uint32_t(int(x) + dx), uint32_t(int(y) + dy)) == e;
      if (!uniform) continue;
      ++checked;
      const glm::vec4 v = img.at(x, y);
      EXPECT_NEAR(e == 1 ? v.r : v.g, weight[size_t(y) * w + x], 0.05) << "(" << x << ", " << y << ")";
    }
  EXPECT_GT(checked, 1000u);
}

TEST_F(RayTracerTest, TexturesMatchTheRasterPath)
{
  // A quad facing the camera with a 4 x 4 base-colour and emissive texture, magnified (the raster
  // path reads the top level there too), under a directional light: the ray tracer's texture lookup
  // and sRGB decoding match the raster path's sampler within 8-bit filtering's rounding.
  Scene s;
  Texture t;
  t.width = t.height = 4;
  for (uint32_t i = 0; i < 16; ++i)
    t.rgba8.insert(t.rgba8.end(), {uint8_t(40 + 13 * i), uint8_t(255 - 15 * i), uint8_t((i % 3) * 100), 255});
  t.wrapS = Texture::Wrap::MirroredRepeat;
  s.textures = {t};
  Material m = plainMaterial(glm::vec3(1.0f));
  m.baseColorTexture.texture = 0;
  m.emissive = glm::vec3(0.2f, 0.1f, 0.0f);
  m.emissiveTexture.texture = 0;
  s.materials = {m};
  Mesh quad = makePlane(2.0f, 2.0f, 1, 0);
  ASSERT_EQ(quad.uvs.size(), quad.vertexCount());
  for (glm::vec2& uv : quad.uvs)
    uv = uv * glm::vec2(1.5f, 1.0f) - glm::vec2(0.25f, 0.0f);  // past the edge: the wrap modes
  s.meshes.push_back(quad);
  s.instances.push_back(Instance{.mesh = 0});
  Light sun;
  sun.type = Light::Type::Directional;
  sun.direction = glm::normalize(glm::vec3(0.2f, -0.3f, -1.0f));
  sun.intensity = 2.0f;
  s.lights = {sun};
  Camera camera;
  camera.cameraToWorld = glm::inverse(glm::lookAt(glm::vec3(0.0f, 0.0f, 3.0f), glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f)));
  const BrdfModel model = resolveModel("lambert");
  const auto params = instanceParams(s, model);
  const uint32_t w = 96, h = 96;
  RasterRenderer raster(ctx());
  raster.setScene(s, model, params);
  const RenderedImage a = raster.render(camera, RenderOptions{.width = w, .height = h});
  const RenderedImage b = render(s, model, params, camera, {.width = w, .height = h, .maxDepth = 1, .shadows = false});
  EXPECT_GT(expectNearAwayFromEdges(a, b), 2000u);
}

// A quad whose corners differ in colour (COLOR_0) and normal, under a directional light: the ray
// tracer interpolates both across each triangle as the raster path does at Phong shading (a flat
// triangle's vertices alike would be read from its first vertex alone, SL_RAY_FLAT_TRIANGLES).
TEST_F(RayTracerTest, VertexColoursAndNormalsThatDifferAreInterpolatedAsTheRasterPathDoes)
{
  Scene s;
  s.materials = {plainMaterial(glm::vec3(1.0f))};
  Mesh quad = makePlane(2.0f, 2.0f, 1, 0);
  ASSERT_EQ(quad.vertexCount(), 4u);
  const glm::vec4 corners[4] = {
    {1.0f, 0.2f, 0.1f, 1.0f}, {0.1f, 1.0f, 0.2f, 1.0f}, {0.2f, 0.1f, 1.0f, 1.0f}, {1.0f, 1.0f, 1.0f, 1.0f}};
  quad.colors.assign(corners, corners + 4);
  for (size_t v = 0; v < 4; ++v)
    quad.normals[v] = glm::normalize(glm::vec3(0.4f * quad.positions[v].x, 0.4f * quad.positions[v].y, 1.0f));
  s.meshes.push_back(quad);
  s.instances.push_back(Instance{.mesh = 0});
  Light sun;
  sun.type = Light::Type::Directional;
  sun.direction = glm::normalize(glm::vec3(0.5f, -0.3f, -1.0f));
  sun.intensity = 2.0f;
  s.lights = {sun};
  Camera camera;
  camera.cameraToWorld = glm::inverse(glm::lookAt(glm::vec3(0.0f, 0.0f, 3.0f), glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f)));
  const BrdfModel model = resolveModel("blinn-phong");
  const auto params = instanceParams(s, model);
  const uint32_t w = 96, h = 96;
  RasterRenderer raster(ctx());
  raster.setScene(s, model, params);
  const RenderedImage a = raster.render(camera, RenderOptions{.width = w, .height = h, .shading = Shading::Phong});
  const RenderedImage b = render(s, model, params, camera, {.width = w, .height = h, .maxDepth = 1, .shadows = false});
  EXPECT_GT(expectNearAwayFromEdges(a, b), 2000u);
  glm::vec3 lowest(1e30f), highest(0.0f);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x)
      if (a.at(x, y).a == 1.0f) {
        lowest = glm::min(lowest, glm::vec3(b.at(x, y)));
        highest = glm::max(highest, glm::vec3(b.at(x, y)));
      }
  // The colours vary across the quad: each channel spans more than a factor of two.
  for (int k = 0; k < 3; ++k)
    EXPECT_GT(highest[k], 2.0f * lowest[k]) << "channel " << k;
}

// One single-sided quad whose normals tilt across it, drawn as it is and mirrored about x = 0 (a
// negative scale, which turns its winding: glTF takes the front faces to turn with it), lit and
// seen along the mirror plane: both renderers show the two copies as each other's mirror image.
// In two levels the normals go through the record's cofactor matrix (render's comparison).
TEST_F(RayTracerTest, AMirroredInstanceIsTheMirrorImageOfItsCopyInBothRenderers)
{
  Scene s;
  s.materials = {plainMaterial(glm::vec3(0.9f, 0.6f, 0.3f))};
  Mesh quad = makePlane(1.0f, 1.0f, 1, 0);
  for (size_t v = 0; v < quad.vertexCount(); ++v)
    quad.normals[v] = glm::normalize(glm::vec3(0.5f * quad.positions[v].x + 0.3f, 0.4f * quad.positions[v].y, 1.0f));
  s.meshes.push_back(quad);
  const glm::mat4 right = glm::translate(glm::mat4(1.0f), glm::vec3(0.6f, 0.0f, 0.0f));
  s.instances = {Instance{.mesh = 0, .transform = glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f)) * right},
                 Instance{.mesh = 0, .transform = right}};
  Light sun;
  sun.type = Light::Type::Directional;
  sun.direction = glm::normalize(glm::vec3(0.0f, -0.2f, -1.0f));
  sun.intensity = 2.0f;
  s.lights = {sun};
  Camera camera;
  camera.cameraToWorld = glm::inverse(glm::lookAt(glm::vec3(0.0f, 0.0f, 3.0f), glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f)));
  const uint32_t w = 96, h = 48;
  const BrdfModel model = resolveModel("blinn-phong");
  const auto params = instanceParams(s, model);
  RasterRenderer raster(ctx());
  raster.setScene(s, model, params);
  const RenderedImage images[] = {render(s, model, params, camera, {.width = w, .height = h, .maxDepth = 1, .shadows = false}),
                                  raster.render(camera, RenderOptions{.width = w, .height = h, .shading = Shading::Phong})};
  for (const RenderedImage& img : images) {
    SCOPED_TRACE(&img == &images[0] ? "ray tracer" : "raster");
    double lit[2] = {0.0, 0.0};
    size_t asymmetric = 0;
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w / 2; ++x) {
        const glm::vec4 a = img.at(x, y), b = img.at(w - 1 - x, y);
        lit[0] += a.r;
        lit[1] += b.r;
        for (int k = 0; k < 4; ++k)
          asymmetric += std::abs(a[k] - b[k]) > 1e-3f + 1e-3f * std::abs(b[k]);
      }
    EXPECT_GT(lit[0], 100.0) << "the mirrored copy is lit";
    EXPECT_GT(lit[1], 100.0);
    EXPECT_LE(asymmetric, size_t(h)) << "channels unlike their mirror image's (a column of edge pixels allowed)";
  }
}

// An alpha-masked quad (a 4 x 4 checker of alpha 0 and 1 in its base-colour texture, cutoff 0.5)
// in front of a green wall, lit along the view: the ray tracer cuts out the same cells as the
// raster path's discard, and its shadow rays pass through them, so the wall behind a hole is lit
// as the raster path (which has no shadows) lights it.
TEST_F(RayTracerTest, AlphaMasksCutOutWhatTheRasterPathCutsOutForEveryRay)
{
  Scene s;
  Texture checker;
  checker.width = checker.height = 4;
  for (uint32_t i = 0; i < 16; ++i)
    checker.rgba8.insert(checker.rgba8.end(), {255, 0, 0, uint8_t(((i % 4) + (i / 4)) % 2 ? 255 : 0)});
  checker.magFilter = checker.minFilter = Texture::Filter::Nearest;
  checker.mipmaps = false;
  s.textures = {checker};
  Material masked = plainMaterial(glm::vec3(1.0f));
  masked.baseColorTexture.texture = 0;
  masked.alphaMode = Material::AlphaMode::Mask;
  masked.alphaCutoff = 0.5f;
  s.materials = {masked, plainMaterial(glm::vec3(0.1f, 0.9f, 0.1f))};
  s.meshes = {makePlane(2.0f, 2.0f, 1, 0), makePlane(6.0f, 6.0f, 1, 1)};
  s.instances = {Instance{.mesh = 0}, Instance{.mesh = 1, .transform = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, -1))}};
  Light sun;
  sun.type = Light::Type::Directional;
  sun.direction = glm::vec3(0.0f, 0.0f, -1.0f);
  sun.intensity = 2.0f;
  s.lights = {sun};
  Camera camera;
  camera.type = Camera::Type::Orthographic;
  camera.cameraToWorld = glm::inverse(glm::lookAt(glm::vec3(0.0f, 0.0f, 3.0f), glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f)));
  camera.xmag = camera.ymag = 1.5f;
  camera.znear = 0.1f;
  camera.zfar = 10.0f;
  const BrdfModel model = resolveModel("lambert");
  const auto params = instanceParams(s, model);
  const uint32_t w = 96, h = 96;
  RasterRenderer raster(ctx());
  raster.setScene(s, model, params);
  const RenderedImage a = raster.render(camera, RenderOptions{.width = w, .height = h});
  const RenderedImage b = render(s, model, params, camera, {.width = w, .height = h, .maxDepth = 1, .shadows = true});
  // 1: the red quad, 0: the green wall.
  auto surface = [](glm::vec4 c) { return c.r > c.g ? 1 : 0; };
  size_t holes = 0, cells = 0;
  for (uint32_t y = 1; y + 1 < h; ++y)
    for (uint32_t x = 1; x + 1 < w; ++x) {
      bool edge = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          edge = edge || surface(a.at(x + dx, y + dy)) != surface(a.at(x, y));
      if (edge) continue;
      const int expected = surface(a.at(x, y));
      ASSERT_EQ(surface(b.at(x, y)), expected) << "(" << x << ", " << y << ")";
      (expected ? cells : holes) += 1;
      if (!expected) {  // the wall, lit through the holes and around the quad
        ASSERT_NEAR(b.at(x, y).g, a.at(x, y).g, 0.01 + 0.02 * a.at(x, y).g) << "(" << x << ", " << y << ")";
      }
    }
  // The quad covers 2/3 of the view, half of it cut out.
  EXPECT_GT(cells, 1500u);
  EXPECT_GT(holes, 1500u + 3000u);
}
