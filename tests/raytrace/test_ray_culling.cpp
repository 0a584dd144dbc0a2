// The candidates of the ray tracer's camera blocks, light buffer cells and sphere cells
// (render/ray_culling.h): a primitive that a ray of the bundle hits, in double precision, is always
// one of them, and they are few. The images they give are tested against the BVH's in test_ray_tracer.cpp.
#include <algorithm>
#include <bit>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "render/camera.h"
#include "render/gpu_scene.h"
#include "render/pixel_filter.h"
#include "render/ray_culling.h"
#include "render/ray_scene.h"
#include "scene/builtin.h"

using namespace shadelab;

namespace {

struct Prims {
  gpu::GpuRayDirect d{};
  uint32_t spheres = 0, triangles = 0;
  DirectScene scene() const { return {d, spheres, triangles}; }
  void sphere(glm::vec3 c, float r) { d.spheres[spheres++] = glm::vec4(c, r); }
  void triangle(glm::vec3 a, glm::vec3 b, glm::vec3 c)
  {
    d.triangles[3 * triangles] = glm::vec4(a, 0.0f);
    d.triangles[3 * triangles + 1] = glm::vec4(b - a, 0.0f);
    d.triangles[3 * triangles + 2] = glm::vec4(c - a, 0.0f);
    ++triangles;
  }
};

Prims fromScene(const Scene& scene)
{
  const RayScene rs = buildRayScene(scene);
  Prims p;
  for (const gpu::GpuRayPrimitive& q : rs.primitives)
    if (q.ids.y == SL_RAY_SPHERE) p.sphere(glm::vec3(q.a), q.a.w);
  for (const gpu::GpuRayPrimitive& q : rs.primitives)
    if (q.ids.y != SL_RAY_SPHERE) {
      const glm::vec3 a(q.a);
      p.triangle(a, a + glm::vec3(q.b), a + glm::vec3(q.c));
    }
  return p;
}

// The nearest t in (0, tMax) at which the ray meets sphere s or triangle i, or -1.
double sphereT(glm::dvec3 o, glm::dvec3 d, double tMax, glm::dvec4 s)
{
  const glm::dvec3 f = o - glm::dvec3(s);
  const double a = glm::dot(d, d), b = glm::dot(f, d), c = glm::dot(f, f) - s.w * s.w, disc = b * b - a * c;
  if (disc < 0.0) return -1.0;
  const double t0 = (-b - std::sqrt(disc)) / a, t1 = (-b + std::sqrt(disc)) / a;
  return t0 > 0.0 && t0 < tMax ? t0 : t1 > 0.0 && t1 < tMax ? t1 : -1.0;
}

double triangleT(glm::dvec3 o, glm::dvec3 d, double tMax, const gpu::GpuRayDirect& p, uint32_t i)
{
  const glm::dvec3 a(glm::vec3(p.triangles[3 * i])), e1(glm::vec3(p.triangles[3 * i + 1])), e2(glm::vec3(p.triangles[3 * i + 2]));
  const glm::dvec3 q = glm::cross(d, e2);
  const double det = glm::dot(e1, q);
  if (det == 0.0) return -1.0;
  const glm::dvec3 s = o - a;
  const double u = glm::dot(s, q) / det;
  const glm::dvec3 r = glm::cross(s, e1);
  const double v = glm::dot(d, r) / det, t = glm::dot(e2, r) / det;
  return u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0 && t < tMax ? t : -1.0;
}

// The nearest hit's t and triangle (or -1: a sphere or nothing).
std::pair<double, int> nearest(const Prims& p, glm::dvec3 o, glm::dvec3 d)
{
  std::pair<double, int> best{1e30, -1};
  for (uint32_t i = 0; i < p.spheres; ++i)
    if (const double t = sphereT(o, d, best.first, glm::dvec4(p.d.spheres[i])); t > 0.0) best = {t, -1};
  for (uint32_t i = 0; i < p.triangles; ++i)
    if (const double t = triangleT(o, d, best.first, p.d, i); t > 0.0) best = {t, int(i)};
  return best;
}

bool has(const glm::uvec4& mask, int first, uint32_t i) { return (mask[first + int(i / 32)] >> (i % 32) & 1u) != 0; }

// Counts the primitives the ray hits that are not among the candidates.
int missed(const Prims& p, glm::dvec3 o, glm::dvec3 d, double tMax, const glm::uvec4& mask)
{
  int n = 0;
  for (uint32_t i = 0; i < p.spheres; ++i)
    n += sphereT(o, d, tMax, glm::dvec4(p.d.spheres[i])) > 0.0 && !has(mask, 0, i);
  for (uint32_t i = 0; i < p.triangles; ++i)
    n += triangleT(o, d, tMax, p.d, i) > 0.0 && !has(mask, 2, i);
  return n;
}

int count(const glm::uvec4& m) { return std::popcount(m.x) + std::popcount(m.y) + std::popcount(m.z) + std::popcount(m.w); }

// The cell of a cube of side x side cells per face that direction w leaves through, in float as
// slCubeCell (ray/raytrace.comp) finds it.
uint32_t cubeCell(glm::vec3 w, uint32_t side)
{
  const glm::vec3 a = glm::abs(w);
  const bool xMajor = a.x >= a.y && a.x >= a.z, yMajor = !xMajor && a.y >= a.z;
  const float major = xMajor ? w.x : yMajor ? w.y : w.z;
  const glm::vec2 uv = (xMajor ? glm::vec2(w.y, w.z) : yMajor ? glm::vec2(w.x, w.z) : glm::vec2(w.x, w.y)) / std::abs(major);
  const uint32_t face = (xMajor ? 0u : yMajor ? 2u : 4u) + (major < 0.0f ? 1u : 0u);
  const auto at = [&](float c) {
    return uint32_t(std::clamp(std::floor((c * 0.5f + 0.5f) * float(side)), 0.0f, float(side - 1)));
  };
  return (face * side + at(uv.y)) * side + at(uv.x);
}

// The cell slShadowCandidates (ray/raytrace.comp) takes for a shadow ray from o, in float as there.
uint32_t shaderCell(const LightCells& cells, size_t i, const gpu::GpuLight& light, glm::vec3 o)
{
  const uint32_t side = cells.resolution;
  const size_t first = i * SL_RAY_CULL_FACES * side * side;
  if (int(light.positionType.w) == SL_LIGHT_DIRECTIONAL) {
    const glm::vec4 U = cells.axes[2 * i], V = cells.axes[2 * i + 1];
    const float grid = float(2 * side);
    const auto at = [&](glm::vec4 a) {
      return uint32_t(std::clamp(std::floor(glm::dot(o, glm::vec3(a)) - a.w), 0.0f, grid - 1.0f));
    };
    return uint32_t(first) + at(V) * 2 * side + at(U);
  }
  return uint32_t(first) + cubeCell(o - glm::vec3(light.positionType), side);
}

gpu::GpuRayFrame frameFor(const Camera& camera, uint32_t w, uint32_t h, PixelFilter filter)
{
  const CameraMatrices cam = cameraMatrices(camera, float(w) / float(h));
  return {.clipToCamera = glm::mat4(glm::inverse(glm::dmat4(cam.projection))),
          .cameraToWorld = camera.cameraToWorld,
          .eye = glm::vec4(cam.position, cam.perspective ? 1.0f : 0.0f),
          .forward = glm::vec4(cam.forward, 0.0f),
          .image = glm::uvec4(w, h, 1, 1),
          .pixelFilter = filterParameters(filter)};
}

}  // namespace

TEST(RayCulling, EveryPrimitiveAShadowRayHitsIsACandidateOfItsCell)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f), radius(0.02f, 0.5f);
  Prims p;
  for (int i = 0; i < 40; ++i)
    p.sphere(glm::vec3(3.0f * unit(rng), 3.0f * unit(rng), 3.0f * unit(rng)), radius(rng));
  for (int i = 0; i < 22; ++i) {
    const glm::vec3 c(3.0f * unit(rng), 3.0f * unit(rng), 3.0f * unit(rng));
    p.triangle(c, c + glm::vec3(unit(rng), unit(rng), unit(rng)), c + glm::vec3(unit(rng), unit(rng), unit(rng)));
  }
  // A floor of two triangles in one plane across y, which the shadow rays leaving it never meet.
  p.triangle({-4.0f, -3.5f, -4.0f}, {4.0f, -3.5f, -4.0f}, {4.0f, -3.5f, 4.0f});
  p.triangle({-4.0f, -3.5f, -4.0f}, {4.0f, -3.5f, 4.0f}, {-4.0f, -3.5f, 4.0f});
  std::vector<gpu::GpuLight> lights(3);
  lights[0].positionType = glm::vec4(0.2f, 0.1f, -0.3f, float(SL_LIGHT_POINT));  // among the primitives
  lights[1].positionType = glm::vec4(1.0f, 9.0f, 2.0f, float(SL_LIGHT_SPOT));
  lights[2].positionType = glm::vec4(0.0f, 0.0f, 0.0f, float(SL_LIGHT_DIRECTIONAL));
  lights[2].directionRange = glm::vec4(glm::normalize(glm::vec3(0.3f, -1.0f, 0.5f)), 0.0f);
  const LightCells cells = lightCells(p.scene(), lights);
  ASSERT_EQ(cells.resolution, 32u);
  ASSERT_EQ(cells.texels.size(), lights.size() * SL_RAY_CULL_FACES * 32 * 32);
  ASSERT_EQ(cells.axes.size(), 2u * SL_MAX_LIGHTS);
  // Shadow rays start on a surface (a primitive can shadow only what lies beyond it from the
  // light): on the spheres, and on the triangles just off them on the light's side.
  int wrong = 0, rays = 0;
  double candidates = 0;
  for (int k = 0; k < 60000; ++k) {
    glm::vec3 o, normal(0.0f);
    if (k % 2 == 0) {
      const glm::vec4 s = p.d.spheres[k / 2 % p.spheres];
      o = glm::vec3(s) + s.w * 1.0001f * glm::normalize(glm::vec3(unit(rng), unit(rng), unit(rng)));
    } else {
      const uint32_t t = k / 2 % p.triangles;
      float u = 0.5f * (unit(rng) + 1.0f), v = 0.5f * (unit(rng) + 1.0f);
      if (u + v > 1.0f) u = 1.0f - u, v = 1.0f - v;
      const glm::vec3 a(p.d.triangles[3 * t]), b(p.d.triangles[3 * t + 1]), c(p.d.triangles[3 * t + 2]);
      o = a + u * b + v * c;
      normal = glm::normalize(glm::cross(b, c));
    }
    for (size_t i = 0; i < lights.size(); ++i) {
      const bool directional = i == 2;
      const glm::dvec3 to = directional ? -glm::dvec3(glm::vec3(lights[i].directionRange))
                                        : glm::dvec3(glm::vec3(lights[i].positionType)) - glm::dvec3(o);
      const double tMax = directional ? 1e30 : glm::length(to);
      const glm::vec3 from = o + 1e-4f * normal * (glm::dot(glm::vec3(to), normal) < 0.0f ? -1.0f : 1.0f);
      const glm::uvec4 mask = cells.texels.at(shaderCell(cells, i, lights[i], from));
      candidates += count(mask);
      ++rays;
      wrong += missed(p, glm::dvec3(from), glm::normalize(to), tMax, mask);
    }
  }
  EXPECT_EQ(wrong, 0) << "hits that were not candidates";
  // Culled: a shadow ray tests a fraction of the 64 primitives.
  EXPECT_LT(candidates / rays, 16.0);
}

TEST(RayCulling, EveryPrimitiveARayLeavingASphereHitsIsACandidateOfItsCell)
{
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f), radius(0.02f, 0.8f);
  Prims p;
  for (int i = 0; i < 40; ++i)
    p.sphere(glm::vec3(3.0f * unit(rng), 3.0f * unit(rng), 3.0f * unit(rng)), radius(rng));
  for (int i = 0; i < 24; ++i) {
    const glm::vec3 c(3.0f * unit(rng), 3.0f * unit(rng), 3.0f * unit(rng));
    p.triangle(c, c + glm::vec3(unit(rng), unit(rng), unit(rng)), c + glm::vec3(unit(rng), unit(rng), unit(rng)));
  }
  const std::vector<glm::uvec4> cells = sphereCells(p.scene());
  constexpr uint32_t side = SL_RAY_SPHERE_CELLS, perSphere = SL_RAY_CULL_FACES * side * side;
  ASSERT_EQ(cells.size(), size_t(p.spheres) * perSphere);
  // Mirror rays leave a sphere's surface just off it, outwards; refracted ones (and mirror rays
  // inside a glass sphere) start within it and go any way.
  int wrong = 0, rays = 0;
  double candidates = 0;
  for (int k = 0; k < 200000; ++k) {
    const uint32_t i = uint32_t(k) % p.spheres;
    const glm::vec4 s = p.d.spheres[i];
    const glm::vec3 n = glm::normalize(glm::vec3(unit(rng), unit(rng), unit(rng)));
    const bool outwards = k % 4 != 0;
    const glm::vec3 o = glm::vec3(s) + s.w * (outwards ? 1.0001f : 0.5f * (unit(rng) + 1.0f)) * n;
    glm::vec3 d = glm::normalize(glm::vec3(unit(rng), unit(rng), unit(rng)));
    if (outwards && glm::dot(d, n) < 0.0f) d = -d;
    const glm::uvec4 mask = cells.at(i * perSphere + cubeCell(d, side));
    candidates += count(mask);
    ++rays;
    wrong += missed(p, glm::dvec3(o), glm::dvec3(d), 1e30, mask);
  }
  EXPECT_EQ(wrong, 0) << "hits that were not candidates";
  EXPECT_LT(candidates / rays, 32.0);
  // No sphere: one empty cell.
  EXPECT_EQ(sphereCells(Prims{}.scene()), std::vector<glm::uvec4>{glm::uvec4(0u)});
}

TEST(RayCulling, EveryPrimitiveACameraRayHitsIsACandidateOfItsBlock)
{
  Scene scene = makeDefaultScene();
  const Prims p = fromScene(scene);
  ASSERT_EQ(p.spheres, 25u);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Camera ortho = scene.cameras[0];
  ortho.type = Camera::Type::Orthographic;
  ortho.xmag = ortho.ymag = 3.0f;
  for (const Camera& camera : {scene.cameras[0], ortho})
    for (const PixelFilter filter : {PixelFilter::Box, PixelFilter::Mitchell}) {
      SCOPED_TRACE(std::string(camera.type == Camera::Type::Perspective ? "perspective, " : "orthographic, ") +
                   std::string(toString(filter)));
      const uint32_t w = 640, h = 360;
      const gpu::GpuRayFrame frame = frameFor(camera, w, h, filter);
      const PixelRegion region{21, 5, 600, 333};
      // The wall's two triangles are plane mirrors.
      const std::vector<glm::vec3> mirrors(p.triangles, glm::vec3(0.0f, 0.0f, 1.0f));
      const CameraCells blocks = cameraCells(p.scene(), frame, region, mirrors);
      EXPECT_EQ(blocks.firstX, 1u);
      EXPECT_EQ(blocks.firstY, 0u);
      EXPECT_EQ(blocks.countX, 37u);
      ASSERT_EQ(blocks.texels.size(), 2u * 37u * 21u);
      const CameraMatrices m = cameraMatrices(camera, float(w) / float(h));
      const glm::dmat4 clipToWorld = glm::inverse(glm::dmat4(m.worldToClip));
      const double reach = frame.pixelFilter.y;
      int wrong = 0, wrongMirror = 0, mirrored = 0;
      for (int k = 0; k < 100000; ++k) {
        const uint32_t x = region.x0 + uint32_t(unit(rng) * region.width()),
                       y = region.y0 + uint32_t(unit(rng) * region.height());
        const glm::dvec2 at = glm::dvec2(x, y) + 0.5 + reach * (2.0 * glm::dvec2(unit(rng), unit(rng)) - 1.0);
        const glm::dvec4 near = clipToWorld * glm::dvec4(at / glm::dvec2(w, h) * 2.0 - 1.0, 0.0, 1.0);
        const glm::dvec3 o = glm::dvec3(near) / near.w;
        const glm::dvec3 d = m.perspective ? glm::normalize(o - glm::dvec3(m.position)) : glm::dvec3(m.forward);
        const size_t block =
          size_t(y / SL_RAY_CULL_BLOCK - blocks.firstY) * blocks.countX + (x / SL_RAY_CULL_BLOCK - blocks.firstX);
        wrong += missed(p, o, d, 1e30, blocks.texels.at(2 * block));
        const auto [t, triangle] = nearest(p, o, d);
        if (triangle < 0) continue;
        // Its mirror ray, just off the wall on the camera's side.
        const glm::dvec3 n(0.0, 0.0, 1.0), r = d - 2.0 * glm::dot(n, d) * n;
        ++mirrored;
        wrongMirror += missed(p, o + t * d + 1e-6 * n, r, 1e30, blocks.texels.at(2 * block + 1));
      }
      EXPECT_EQ(wrong, 0) << "camera ray hits that were not candidates";
      EXPECT_EQ(wrongMirror, 0) << "mirror ray hits that were not candidates";
      EXPECT_GT(mirrored, 30000);
    }
}

TEST(RayCulling, TheDefaultScenesRaysTestAFewOfItsPrimitives)
{
  const Scene scene = makeDefaultScene();
  const Prims p = fromScene(scene);
  const uint32_t all = p.spheres + p.triangles;
  ASSERT_EQ(all, 27u);
  const CameraCells blocks =
    cameraCells(p.scene(), frameFor(scene.cameras[0], 1920, 1080, PixelFilter::Gaussian), {0, 0, 1920, 1080}, {});
  double camera = 0;
  for (size_t i = 0; i < blocks.texels.size(); i += 2)
    camera += count(blocks.texels[i]);
  camera /= double(blocks.texels.size() / 2);
  const std::vector<gpu::GpuLight> lights = gpuLights(scene);
  const LightCells cells = lightCells(p.scene(), lights);
  double shadow = 0, used = 0;
  const size_t side = cells.resolution;
  for (size_t i = 0; i < lights.size(); ++i) {
    // A directional light's grid is 2N x 2N of the 6 N^2 cells.
    const size_t first = i * SL_RAY_CULL_FACES * side * side;
    const size_t n = int(lights[i].positionType.w) == SL_LIGHT_DIRECTIONAL ? 4 * side * side : SL_RAY_CULL_FACES * side * side;
    for (size_t k = first; k < first + n; ++k)
      shadow += count(cells.texels[k]);
    used += double(n);
  }
  shadow /= used;
  double mirror = 0;
  for (const glm::uvec4& m : sphereCells(p.scene()))
    mirror += count(m);
  mirror /= double(p.spheres * SL_RAY_CULL_FACES * SL_RAY_SPHERE_CELLS * SL_RAY_SPHERE_CELLS);
  // Measured 2.5, 1.0 and 5.2 (the sphere itself among them) of 27.
  EXPECT_LT(camera, 4.0);
  EXPECT_LT(shadow, 2.0);
  EXPECT_LT(mirror, 7.0);
}
