// Flat, Gouraud and Phong shading and the two interpolations against analytic scenes.
#include <cmath>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "image/exr.h"
#include "render/raster.h"
#include "scene/builtin.h"
#include "scene/meshes.h"
#include "testing/gpu_fixture.h"
#include "testing/models.h"
#include "testing/run.h"

using namespace shadelab;

namespace {

constexpr vk::Format kFloat = vk::Format::eR32G32B32A32Sfloat;

Camera lookingDownZ(float distance, float yfovDegrees = 45.0f)
{
  Camera c;
  c.cameraToWorld = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, distance));
  c.yfov = glm::radians(yfovDegrees);
  c.znear = 0.05f;
  c.zfar = 100.0f;
  return c;
}

// One mesh, one instance, one light, no ambient light.
Scene singleMeshScene(Mesh mesh, Light light, glm::mat4 transform = glm::mat4(1.0f), glm::vec3 baseColor = glm::vec3(1.0f))
{
  Scene s;
  s.name = "test";
  Material m;
  m.baseColor = glm::vec4(baseColor, 1.0f);
  m.roughness = 0.5f;
  s.materials.push_back(m);
  mesh.material = 0;
  s.meshes.push_back(std::move(mesh));
  s.instances.push_back(Instance{.mesh = 0, .transform = transform});
  s.lights.push_back(light);
  return s;
}

Light directional(glm::vec3 towardsLight, float irradiance)
{
  Light l;
  l.type = Light::Type::Directional;
  l.direction = -glm::normalize(towardsLight);
  l.intensity = irradiance;
  return l;
}

// The world-space ray through the centre of pixel (x, y) for a camera built by lookingDownZ.
glm::vec3 pixelRay(const Camera& c, uint32_t x, uint32_t y, uint32_t w, uint32_t h)
{
  const float t = std::tan(c.yfov * 0.5f), aspect = float(w) / float(h);
  const float nx = (float(x) + 0.5f) / float(w) * 2.0f - 1.0f, ny = (float(y) + 0.5f) / float(h) * 2.0f - 1.0f;
  return glm::normalize(glm::vec3(nx * t * aspect, -ny * t, -1.0f));
}

class ShadingTest : public shadelab::testing::GpuTest {
protected:
  RenderedImage render(const Scene& scene, const BrdfModel& model, const std::vector<std::string>& params, RenderOptions options,
                       const Camera& camera)
  {
    RasterRenderer r(ctx());
    r.setScene(scene, model, instanceParams(scene, model, params));
    options.colorFormat = kFloat;
    return r.render(camera, options);
  }
};

}  // namespace

// Flat: each face is lit once, at its centroid with its geometric normal, so every pixel it covers
// has exactly one value. Faces of a coarse sphere are tens of pixels wide; pixels within 1.5 px of
// an edge are left out (they may belong to the neighbour).
TEST_F(ShadingTest, FlatGivesEveryPixelOfAFaceTheSameValue)
{
  Light point;
  point.position = glm::vec3(-2.0f, 3.0f, 4.0f);
  point.intensity = 20.0f;
  const Mesh sphere = makeSphere(1.0f, 4);
  const Scene scene = singleMeshScene(sphere, point, glm::mat4(1.0f), glm::vec3(0.7f, 0.5f, 0.3f));
  const Camera camera = lookingDownZ(3.5f);
  const uint32_t w = 256, h = 256;
  const RenderedImage img =
    render(scene, resolveModel("blinn-phong"), {"n=20"}, {.width = w, .height = h, .shading = Shading::Flat}, camera);
  const CameraMatrices cam = cameraMatrices(camera, 1.0f);
  int checkedFaces = 0;
  for (size_t f = 0; f + 2 < sphere.indices.size(); f += 3) {
    glm::vec2 p[3];
    for (int k = 0; k < 3; ++k) {
      const glm::vec4 clip = cam.worldToClip * glm::vec4(sphere.positions[sphere.indices[f + size_t(k)]], 1.0f);
      p[k] = (glm::vec2(clip) / clip.w * 0.5f + 0.5f) * glm::vec2(w, h);
    }
    const glm::vec3 a = sphere.positions[sphere.indices[f]], b = sphere.positions[sphere.indices[f + 1]],
                    c = sphere.positions[sphere.indices[f + 2]];
    if (glm::dot(glm::cross(b - a, c - a), cam.position - (a + b + c) / 3.0f) <= 0.0f)
      continue;  // back faces are hidden behind front ones
    const float area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
    if (std::abs(area) < 200.0f) continue;  // tiny (grazing) faces hold few pixels
    std::optional<glm::vec4> value;
    int pixels = 0;
    for (uint32_t y = 0; y < h; ++y) {
      for (uint32_t x = 0; x < w; ++x) {
        const glm::vec2 c(float(x) + 0.5f, float(y) + 0.5f);
        bool inside = true;
        for (int k = 0; k < 3 && inside; ++k) {
          const glm::vec2 a = p[k], b = p[(k + 1) % 3];
          const float edge = ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y)) / glm::length(b - a);
          inside = (area > 0 ? edge : -edge) > 1.5f;
        }
        if (!inside) continue;
        const glm::vec4 v = img.at(x, y);
        if (!value) value = v;
        ASSERT_EQ(v, *value) << "face " << f / 3 << " pixel " << x << "," << y;
        ++pixels;
      }
    }
    if (pixels > 0) {
      EXPECT_EQ(value->a, 1.0f) << "face " << f / 3 << " is covered";
      ++checkedFaces;
    }
  }
  EXPECT_GE(checkedFaces, 10);
}

// A plane under a directional light: Lambert's value is the same everywhere, so per-vertex and
// per-pixel lighting agree to rounding.
TEST_F(ShadingTest, GouraudEqualsPhongForLambertOnAPlaneUnderADirectionalLight)
{
  const Scene scene = singleMeshScene(makePlane(3.0f, 3.0f, 4), directional({0.3f, 0.5f, 1.0f}, glm::pi<float>()),
                                      glm::mat4(1.0f), glm::vec3(0.6f));
  const Camera camera = lookingDownZ(3.0f);
  const BrdfModel lambert = resolveModel("lambert");
  const RenderedImage g = render(scene, lambert, {}, {.width = 96, .height = 96, .shading = Shading::Gouraud}, camera);
  const RenderedImage p = render(scene, lambert, {}, {.width = 96, .height = 96, .shading = Shading::Phong}, camera);
  const float expected = 0.6f * glm::normalize(glm::vec3(0.3f, 0.5f, 1.0f)).z;  // k_d/pi * E * N.L with E = pi
  int covered = 0;
  for (uint32_t y = 0; y < 96; ++y)
    for (uint32_t x = 0; x < 96; ++x) {
      if (p.at(x, y).a != 1.0f) continue;
      ++covered;
      ASSERT_NEAR(g.at(x, y).r, p.at(x, y).r, 1e-5f) << x << "," << y;
      ASSERT_NEAR(p.at(x, y).r, expected, 1e-5f) << x << "," << y;
    }
  EXPECT_GT(covered, 96 * 96 / 2);
}

// A sharp Blinn-Phong highlight at the centre of one large triangle (point light beside the eye,
// so H = N at the origin): per-pixel lighting reaches the analytic peak, per-vertex lighting,
// whose vertices see N.H far from 1, misses it entirely.
TEST_F(ShadingTest, PhongFindsTheHighlightGouraudMisses)
{
  Mesh tri;
  for (glm::vec3 p : {glm::vec3(-4.0f, -3.0f, 0.0f), glm::vec3(4.0f, -3.0f, 0.0f), glm::vec3(0.0f, 5.0f, 0.0f)}) {
    tri.positions.push_back(p);
    tri.normals.push_back(glm::vec3(0.0f, 0.0f, 1.0f));
  }
  tri.indices = {0, 1, 2};
  Light point;
  point.position = glm::vec3(0.0f, 0.0f, 3.0f);
  point.intensity = 9.0f;  // 1 W/m^2 at the origin, 3 m away
  const Scene scene = singleMeshScene(tri, point);
  const Camera camera = lookingDownZ(3.0f, 90.0f);
  const BrdfModel model = resolveModel("blinn-phong");
  const std::vector<std::string> params = {"kd=0", "ks=1", "n=500", "normalized=1"};
  const float n = 500.0f, peak = (n + 8.0f) / (8.0f * glm::pi<float>());  // f_r at H = N, times E = 1, N.L = 1
  // 65 x 65: the centre pixel's centre is exactly the origin.
  const RenderedImage p = render(scene, model, params, {.width = 65, .height = 65, .shading = Shading::Phong}, camera);
  const RenderedImage g = render(scene, model, params, {.width = 65, .height = 65, .shading = Shading::Gouraud}, camera);
  EXPECT_NEAR(p.at(32, 32).r, peak, 0.01f * peak);
  EXPECT_LT(g.at(32, 32).r, 0.01f * peak) << "Gouraud interpolates three vertex values that see almost no highlight";
  float brightestGouraud = 0.0f;
  for (size_t i = 0; i < g.rgba.size(); ++i)
    if (i % 4 != 3) brightestGouraud = std::max(brightestGouraud, g.rgba[i]);
  EXPECT_LT(brightestGouraud, 0.5f) << "no pixel of the Gouraud image carries the highlight";
}

// On a sphere the Gouraud error against the exact per-pixel value falls as the tessellation rises,
// about quadratically in the edge length; Phong shading of a fine sphere matches the exact sphere.
TEST_F(ShadingTest, GouraudConvergesQuadraticallyAndPhongMatchesTheExactSphere)
{
  const glm::vec3 towardsLight = glm::normalize(glm::vec3(0.3f, 0.4f, 1.0f));
  const Camera camera = lookingDownZ(4.0f);
  const uint32_t w = 160, h = 160;
  const BrdfModel lambert = resolveModel("lambert");
  // Radiance is N.L exactly: k_d = 1, E = pi.
  auto errors = [&](uint32_t rings, Shading shading) {
    const Scene scene = singleMeshScene(makeSphere(1.0f, rings), directional(towardsLight, glm::pi<float>()));
    const RenderedImage img = render(scene, lambert, {}, {.width = w, .height = h, .shading = shading}, camera);
    double sum = 0.0, maxError = 0.0;
    int count = 0;
    const glm::vec3 eye(0.0f, 0.0f, 4.0f);
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x) {
        const glm::vec3 d = pixelRay(camera, x, y, w, h);
        const float b = glm::dot(eye, d), disc = b * b - (glm::dot(eye, eye) - 1.0f);
        if (disc <= 0.0f) continue;
        const glm::vec3 normal = glm::normalize(eye + d * (-b - std::sqrt(disc)));
        const float NdotL = glm::dot(normal, towardsLight);
        // Away from the silhouette and the terminator, where the polygon and the sphere differ in coverage.
        if (glm::dot(normal, -d) < 0.3f || NdotL < 0.2f || img.at(x, y).a != 1.0f) continue;
        const double e = double(img.at(x, y).r) - double(NdotL);
        sum += e * e;
        maxError = std::max(maxError, std::abs(e));
        ++count;
      }
    EXPECT_GT(count, 2000);
    return std::pair{std::sqrt(sum / count), maxError};
  };
  std::vector<double> rms;
  for (uint32_t rings : {8u, 16u, 32u, 64u}) {
    rms.push_back(errors(rings, Shading::Gouraud).first);
    std::printf("gouraud, %u rings: rms error %.3e\n", rings, rms.back());
  }
  for (size_t i = 1; i < rms.size(); ++i) {
    EXPECT_LT(rms[i], rms[i - 1]);
    const double order = std::log2(rms[i - 1] / rms[i]);  // edge length halves each step
    EXPECT_GT(order, 1.5) << "between " << (8u << (i - 1)) << " and " << (8u << i) << " rings";
    EXPECT_LT(order, 2.6);
  }
  const auto [phongRms, phongMax] = errors(256, Shading::Phong);
  std::printf("phong, 256 rings: rms %.3e, max %.3e\n", phongRms, phongMax);
  EXPECT_LT(phongMax, 1e-3);
}

// UV on a plane seen at a steep angle: perspective-correct interpolation matches the exact UV of
// the surface point under each pixel; screen-space (affine) interpolation does not. On a plane
// parallel to the image both are exact.
TEST_F(ShadingTest, PerspectiveCorrectInterpolationMatchesTheSurfaceAffineDoesNot)
{
  const uint32_t w = 128, h = 128;
  const Camera camera = lookingDownZ(3.0f, 60.0f);
  const BrdfModel model = resolveModel("blinn-phong");
  auto uvErrors = [&](float tiltDegrees, Interpolation interpolation) {
    const glm::mat4 transform = glm::rotate(glm::mat4(1.0f), glm::radians(-tiltDegrees), glm::vec3(1, 0, 0));
    const Scene scene = singleMeshScene(makePlane(2.0f, 2.0f, 1), directional({0, 0, 1}, 1.0f), transform);
    const RenderedImage img =
      render(scene, model, {},
             {.width = w, .height = h, .shading = Shading::Phong, .interpolation = interpolation, .output = Output::Uv}, camera);
    const glm::mat4 worldToPlane = glm::inverse(transform);
    const glm::vec3 eye(0.0f, 0.0f, 3.0f);
    double maxError = 0.0;
    int count = 0;
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x) {
        // Intersect the pixel's ray with the plane z = 0 in the plane's own frame.
        const glm::vec3 o = glm::vec3(worldToPlane * glm::vec4(eye, 1.0f));
        const glm::vec3 d = glm::vec3(worldToPlane * glm::vec4(pixelRay(camera, x, y, w, h), 0.0f));
        if (std::abs(d.z) < 1e-6f) continue;
        const glm::vec3 hit = o + d * (-o.z / d.z);
        const glm::vec2 uv(hit.x / 2.0f + 0.5f, 1.0f - (hit.y / 2.0f + 0.5f));
        if (uv.x < 0.02f || uv.x > 0.98f || uv.y < 0.02f || uv.y > 0.98f || img.at(x, y).a != 1.0f) continue;
        maxError = std::max({maxError, double(std::abs(img.at(x, y).r - uv.x)), double(std::abs(img.at(x, y).g - uv.y))});
        ++count;
      }
    EXPECT_GT(count, 1000);
    return maxError;
  };
  const double steepPerspective = uvErrors(70.0f, Interpolation::Perspective);
  const double steepAffine = uvErrors(70.0f, Interpolation::Affine);
  std::printf("70 degree plane: max uv error perspective %.2e, affine %.2e\n", steepPerspective, steepAffine);
  EXPECT_LT(steepPerspective, 1e-3);
  EXPECT_GT(steepAffine, 0.05);
  EXPECT_LT(uvErrors(0.0f, Interpolation::Perspective), 1e-3);
  EXPECT_LT(uvErrors(0.0f, Interpolation::Affine), 1e-3);
}

// Every (model x shading x interpolation) pipeline compiles and renders the default scene with no
// NaN and no validation message.
class EveryVariant : public shadelab::testing::GpuTestWithParam<std::string> {};

TEST_P(EveryVariant, RendersTheDefaultScene)
{
  const Scene scene = makeDefaultScene({.tessellation = 12});
  const BrdfModel model = resolveModel(GetParam());
  RasterRenderer r(ctx());
  r.setScene(scene, model, instanceParams(scene, model));
  for (Shading s : {Shading::Flat, Shading::Gouraud, Shading::Phong})
    for (Interpolation i : {Interpolation::Perspective, Interpolation::Affine}) {
      const RenderedImage img = r.render(scene.cameras[0], {.width = 48, .height = 32, .shading = s, .interpolation = i});
      int lit = 0;
      for (size_t k = 0; k < img.rgba.size(); ++k) {
        ASSERT_TRUE(std::isfinite(img.rgba[k])) << toString(s) << " " << toString(i);
        lit += k % 4 != 3 && img.rgba[k] > 0.0f;
      }
      EXPECT_EQ(img.nonFiniteCount, 0u) << toString(s) << " " << toString(i);
      EXPECT_GT(lit, 100) << toString(s) << " " << toString(i);
    }
  EXPECT_EQ(r.pipelinesBuilt(), 6u * r.drawGroups());
}

INSTANTIATE_TEST_SUITE_P(Models, EveryVariant, ::testing::ValuesIn(shadelab::testing::builtinModelNames()),
                         shadelab::testing::modelTestName);

TEST(CompareCli, WritesFlatGouraudPhongSideBySideWithDifferenceLayers)
{
  const auto dir = std::filesystem::temp_directory_path() / ("shadelab-compare-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto r = shadelab::testing::runShadelab("render --compare -W 64 -H 48 --tessellation 6 --validate -o " +
                                                (dir / "c.exr").string() + " --png " + (dir / "c.png").string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const ExrImage img = readExr(dir / "c.exr");
  EXPECT_EQ(img.width, 3u * 64u);
  EXPECT_EQ(img.height, 48u);
  ASSERT_EQ(img.layers.count("difference"), 1u);
  const auto &main = img.layers.at(""), &diff = img.layers.at("difference");
  float flatDifference = 0.0f;
  for (uint32_t y = 0; y < 48; ++y)
    for (uint32_t x = 0; x < 64; ++x)
      for (int c = 0; c < 3; ++c) {
        const size_t flat = (size_t(y) * 192 + x) * 4 + size_t(c), phong = flat + 128 * 4;
        EXPECT_EQ(diff[phong], 0.0f) << "phong minus phong";
        EXPECT_NEAR(diff[flat], main[flat] - main[phong], 2e-3f);  // half precision in the file
        flatDifference += std::abs(diff[flat]);
      }
  EXPECT_GT(flatDifference, 1.0f) << "a 6-ring sphere is visibly faceted";
  std::filesystem::remove_all(dir);
}
