#include "render/ray_culling.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>

#include <tbb/parallel_for.h>

namespace shadelab {

namespace {

// Inside where dot(xyz, p) + w >= 0, xyz a unit vector.
using Plane = glm::dvec4;
using Planes = std::array<Plane, 5>;  // the fifth one culls nothing unless set

// Every light's cells together: 2 MiB of candidates. Their count per side falls with many lights.
constexpr double kLightCellBudget = 131072;
constexpr uint32_t kMaxLightResolution = 32, kMinLightResolution = 4;

// How far past its cell's edge a lookup may land, in cell sides: the shader rounds in float.
constexpr double kCellSlack = 0.01;

// The plane that culls nothing.
constexpr Plane kEverywhere(0.0, 0.0, 0.0, 1.0);

Plane plane(glm::dvec3 n, double w)
{
  const double length = glm::length(n);
  return length > 0.0 ? Plane(n / length, w / length) : kEverywhere;  // degenerate
}

// The rays from `apex` with directions inside the quadrilateral `corners` (in order around it).
Planes pyramid(glm::dvec3 apex, const std::array<glm::dvec3, 4>& corners)
{
  const glm::dvec3 axis = corners[0] + corners[1] + corners[2] + corners[3];
  Planes planes;
  planes[4] = kEverywhere;
  for (int k = 0; k < 4; ++k) {
    glm::dvec3 n = glm::cross(corners[k], corners[(k + 1) % 4]);
    if (glm::dot(n, axis) < 0.0) n = -n;
    planes[k] = plane(n, -glm::dot(n, apex));
  }
  return planes;
}

// The lines along `direction` through the quadrilateral `corners` (in order around it).
Planes prism(const std::array<glm::dvec3, 4>& corners, glm::dvec3 direction)
{
  const glm::dvec3 centre = 0.25 * (corners[0] + corners[1] + corners[2] + corners[3]);
  Planes planes;
  planes[4] = kEverywhere;
  for (int k = 0; k < 4; ++k) {
    glm::dvec3 n = glm::cross(corners[(k + 1) % 4] - corners[k], direction);
    if (glm::dot(n, centre - corners[k]) < 0.0) n = -n;
    planes[k] = plane(n, -glm::dot(n, corners[k]));
  }
  return planes;
}

double distance(const Plane& p, glm::dvec3 x) { return glm::dot(glm::dvec3(p), x) + p.w; }

glm::dvec3 sphereCentre(const DirectScene& s, uint32_t i) { return glm::dvec3(glm::vec3(s.primitives.spheres[i])); }

// A triangle's corners as the shader's test spans them: a, a + b, a + c.
std::array<glm::dvec3, 3> triangleCorners(const DirectScene& s, uint32_t i)
{
  const glm::dvec3 a(glm::vec3(s.primitives.triangles[3 * i])), b(glm::vec3(s.primitives.triangles[3 * i + 1])),
    c(glm::vec3(s.primitives.triangles[3 * i + 2]));
  return {a, a + b, a + c};
}

void setBit(glm::uvec4& mask, int first, uint32_t i) { mask[first + int(i / 32)] |= 1u << (i % 32); }

// The primitives not wholly outside one of the planes, each grown by `margin`.
glm::uvec4 candidates(const DirectScene& s, const Planes& planes, double margin)
{
  glm::uvec4 mask(0u);
  for (uint32_t i = 0; i < s.spheres; ++i) {
    const glm::dvec3 c = sphereCentre(s, i);
    const double r = double(s.primitives.spheres[i].w) + margin;
    if (std::none_of(planes.begin(), planes.end(), [&](const Plane& p) { return distance(p, c) < -r; })) setBit(mask, 0, i);
  }
  for (uint32_t i = 0; i < s.triangles; ++i) {
    const auto v = triangleCorners(s, i);
    if (std::none_of(planes.begin(), planes.end(), [&](const Plane& p) {
          return distance(p, v[0]) < -margin && distance(p, v[1]) < -margin && distance(p, v[2]) < -margin;
        }))
      setBit(mask, 2, i);
  }
  return mask;
}

// The largest coordinate of the primitives and of `more`.
double sceneScale(const DirectScene& s, std::span<const glm::dvec3> more)
{
  double scale = 0.0;
  auto add = [&](glm::dvec3 p, double r) { scale = std::max({scale, std::abs(p.x) + r, std::abs(p.y) + r, std::abs(p.z) + r}); };
  for (uint32_t i = 0; i < s.spheres; ++i)
    add(sphereCentre(s, i), std::abs(double(s.primitives.spheres[i].w)));
  for (uint32_t i = 0; i < s.triangles; ++i)
    for (glm::dvec3 v : triangleCorners(s, i))
      add(v, 0.0);
  for (glm::dvec3 p : more)
    add(p, 0.0);
  return scale;
}

// How far a ray of the bundle may stray from it: the shadow ray leaves its surface a few hundred
// ulps off it (slOffsetRay), and float rounding moves every ray by a few ulps of the coordinates.
double marginFor(double scale) { return 1e-4 * (scale + 1.0); }

// Which primitives can stand between the light and a point of each primitive: a shadow ray from a
// point can meet only what lies nearer the light than the point. Per receiver (spheres, then
// triangles) the mask of its possible occluders.
std::vector<glm::uvec4> occluders(const DirectScene& s, const gpu::GpuLight& light, double margin)
{
  const bool directional = int(light.positionType.w) == SL_LIGHT_DIRECTIONAL;
  const glm::dvec3 position(glm::vec3(light.positionType));
  const glm::dvec3 along = directional ? glm::normalize(glm::dvec3(glm::vec3(light.directionRange))) : glm::dvec3(0.0);
  // How far from the light, or how far along its direction, a point is.
  auto depth = [&](glm::dvec3 x) { return directional ? glm::dot(x, along) : glm::length(x - position); };
  const uint32_t n = s.spheres + s.triangles;
  std::vector<double> farthest(n);
  for (uint32_t i = 0; i < s.spheres; ++i)
    farthest[i] = depth(sphereCentre(s, i)) + double(s.primitives.spheres[i].w);
  for (uint32_t i = 0; i < s.triangles; ++i) {
    const auto v = triangleCorners(s, i);
    farthest[s.spheres + i] = std::max({depth(v[0]), depth(v[1]), depth(v[2])});
  }
  // The axis a triangle lies across exactly, in float as the shader has it (edges with a zero
  // component), or -1.
  auto exactAxis = [&](uint32_t i) {
    const glm::vec4 b = s.primitives.triangles[3 * i + 1], c = s.primitives.triangles[3 * i + 2];
    for (int k = 0; k < 3; ++k)
      if (b[k] == 0.0f && c[k] == 0.0f) return k;
    return -1;
  };
  std::vector<glm::uvec4> out(n, glm::uvec4(0u));
  // A sphere occludes only points farther from the light than its nearest point (itself too: a
  // point inside it may be shaded).
  for (uint32_t o = 0; o < s.spheres; ++o) {
    const double nearest = depth(sphereCentre(s, o)) - double(s.primitives.spheres[o].w) - margin;
    for (uint32_t r = 0; r < n; ++r)
      if (farthest[r] > nearest) setBit(out[r], 0, o);
  }
  // A triangle occludes only points on the far side of its plane from the light. A shadow ray
  // leaves its surface towards the light's side, so a triangle in exactly the same plane across an
  // axis (edges without that component, the same coordinate on it) never meets it: in float the
  // ray's origin is then strictly on the light's side of that plane.
  for (uint32_t o = 0; o < s.triangles; ++o) {
    const auto v = triangleCorners(s, o);
    const glm::dvec3 normal = glm::cross(v[1] - v[0], v[2] - v[0]);
    const double length = glm::length(normal);
    const glm::dvec3 unit = length > 0.0 ? normal / length : glm::dvec3(0.0);
    const double lightSide = directional ? -glm::dot(unit, along) : glm::dot(unit, position - v[0]);
    const double tolerance = directional ? 1e-6 : margin;
    const int axis = exactAxis(o);
    for (uint32_t r = 0; r < n; ++r) {
      bool behind = true;  // where unsure
      if (length > 0.0 && std::abs(lightSide) > tolerance) {
        auto beyond = [&](glm::dvec3 x) { return glm::dot(unit, x - v[0]) * (lightSide > 0.0 ? 1.0 : -1.0); };
        if (r < s.spheres) {
          behind = beyond(sphereCentre(s, r)) - double(s.primitives.spheres[r].w) < margin;
        } else {
          const uint32_t t = r - s.spheres;
          const auto w = triangleCorners(s, t);
          const bool samePlane =
            axis >= 0 && exactAxis(t) == axis && s.primitives.triangles[3 * t][axis] == s.primitives.triangles[3 * o][axis];
          behind = !samePlane && std::min({beyond(w[0]), beyond(w[1]), beyond(w[2])}) < margin;
        }
      }
      if (behind) setBit(out[r], 2, o);
    }
  }
  return out;
}

// Of the primitives in a light's cell, those that can shadow one of them.
glm::uvec4 shadowing(const DirectScene& s, glm::uvec4 inCell, const std::vector<glm::uvec4>& occluders)
{
  glm::uvec4 any(0u);
  for (uint32_t r = 0; r < s.spheres + s.triangles; ++r) {
    const bool sphere = r < s.spheres;
    const uint32_t i = sphere ? r : r - s.spheres;
    if ((inCell[(sphere ? 0 : 2) + int(i / 32)] >> (i % 32) & 1u) != 0) any |= occluders[r];
  }
  return inCell & any;
}

// Cube face f's direction at face coordinates (u, v), as slShadowCandidates reads it.
glm::dvec3 faceDirection(int face, double u, double v)
{
  const double s = face % 2 == 0 ? 1.0 : -1.0;
  switch (face / 2) {
    case 0: return {s, u, v};
    case 1: return {u, s, v};
    default: return {u, v, s};
  }
}

// Two unit vectors perpendicular to unit d and to each other (Duff et al. 2017).
std::array<glm::dvec3, 2> basisAcross(glm::dvec3 d)
{
  const double sign = std::copysign(1.0, d.z), a = -1.0 / (sign + d.z), b = d.x * d.y * a;
  return {glm::dvec3(1.0 + sign * d.x * d.x * a, sign * b, -sign * d.x), glm::dvec3(b, sign + d.y * d.y * a, -d.y)};
}

// A directional light's cells: the grid across its direction over the primitives' shadows.
void directionalCells(const DirectScene& s, const gpu::GpuLight& light, uint32_t side, double margin, glm::vec4* gridAxes,
                      glm::uvec4* cells)
{
  const std::vector<glm::uvec4> occluding = occluders(s, light, margin);
  const glm::dvec3 d = glm::normalize(glm::dvec3(glm::vec3(light.directionRange)));
  const auto axes = basisAcross(d);
  std::array<glm::dvec2, 2> range;  // per axis: lowest, highest
  range.fill(glm::dvec2(HUGE_VAL, -HUGE_VAL));
  auto extend = [&](glm::dvec3 p, double r) {
    for (int k = 0; k < 2; ++k) {
      const double x = glm::dot(axes[k], p);
      range[k] = glm::dvec2(std::min(range[k].x, x - r), std::max(range[k].y, x + r));
    }
  };
  for (uint32_t i = 0; i < s.spheres; ++i)
    extend(sphereCentre(s, i), double(s.primitives.spheres[i].w) + margin);
  for (uint32_t i = 0; i < s.triangles; ++i)
    for (glm::dvec3 v : triangleCorners(s, i))
      extend(v, margin);
  // The shader finds the cell from these float axes (cells per unit) and offsets; the cells are
  // slabs of them, not of the exact axes.
  std::array<glm::vec4, 2> grid;
  for (int k = 0; k < 2; ++k) {
    const double extent = std::max(range[k].y - range[k].x, margin), perUnit = side / extent;
    grid[k] = glm::vec4(glm::vec3(axes[k] * perUnit), float(range[k].x * perUnit));
    gridAxes[k] = grid[k];
  }
  for (uint32_t y = 0; y < side; ++y)
    for (uint32_t x = 0; x < side; ++x) {
      // Cell (x, y) holds the points with dot(U, p) - U.w in [x, x + 1], likewise V.
      Planes planes;
      planes[4] = kEverywhere;
      for (int k = 0; k < 2; ++k) {
        const glm::dvec3 n(glm::vec3(grid[k]));
        const double lo = double(k == 0 ? x : y) - kCellSlack + double(grid[k].w), hi = lo + 1.0 + 2.0 * kCellSlack;
        planes[2 * k] = plane(n, -lo);
        planes[2 * k + 1] = plane(-n, hi);
      }
      cells[y * side + x] = shadowing(s, candidates(s, planes, margin), occluding);
    }
}

// The rays from `apex` through each cell of a cube of `side` x `side` cells per face around it, as
// slCubeCell finds a direction's: f(cell, its pyramid, its middle direction), face by face, row by row.
template <typename F>
void forEachCubeCell(glm::dvec3 apex, uint32_t side, F&& f)
{
  const double slack = 2.0 * kCellSlack / side;
  for (int face = 0; face < SL_RAY_CULL_FACES; ++face)
    for (uint32_t y = 0; y < side; ++y)
      for (uint32_t x = 0; x < side; ++x) {
        const double u0 = -1.0 + 2.0 * x / side - slack, u1 = -1.0 + 2.0 * (x + 1) / side + slack;
        const double v0 = -1.0 + 2.0 * y / side - slack, v1 = -1.0 + 2.0 * (y + 1) / side + slack;
        const glm::dvec3 middle = faceDirection(face, -1.0 + (2.0 * x + 1.0) / side, -1.0 + (2.0 * y + 1.0) / side);
        f((face * side + y) * side + x,
          pyramid(apex, {faceDirection(face, u0, v0), faceDirection(face, u1, v0), faceDirection(face, u1, v1),
                         faceDirection(face, u0, v1)}),
          middle);
      }
}

// A point or spot light's cells: its cube's.
void pointCells(const DirectScene& s, const gpu::GpuLight& light, uint32_t side, double margin, glm::uvec4* cells)
{
  const std::vector<glm::uvec4> occluding = occluders(s, light, margin);
  forEachCubeCell(glm::dvec3(glm::vec3(light.positionType)), side, [&](uint32_t cell, const Planes& planes, glm::dvec3) {
    cells[cell] = shadowing(s, candidates(s, planes, margin), occluding);
  });
}

}  // namespace

LightCells lightCells(const DirectScene& scene, std::span<const gpu::GpuLight> lights)
{
  LightCells out;
  const size_t n = lights.size();
  out.resolution = uint32_t(std::clamp(std::floor(std::sqrt(kLightCellBudget / (SL_RAY_CULL_FACES * std::max<size_t>(n, 1)))),
                                       double(kMinLightResolution), double(kMaxLightResolution)));
  const uint32_t side = out.resolution, perLight = SL_RAY_CULL_FACES * side * side;
  out.texels.assign(std::max<size_t>(n * perLight, 1), glm::uvec4(0u));
  out.axes.assign(2 * SL_MAX_LIGHTS, glm::vec4(0.0f));
  std::vector<glm::dvec3> positions;
  for (const gpu::GpuLight& l : lights)
    positions.emplace_back(glm::vec3(l.positionType));
  const double margin = marginFor(sceneScale(scene, positions));
  for (size_t i = 0; i < n; ++i) {
    glm::uvec4* cells = out.texels.data() + i * perLight;
    if (int(lights[i].positionType.w) == SL_LIGHT_DIRECTIONAL)
      directionalCells(scene, lights[i], 2 * side, margin, out.axes.data() + 2 * i, cells);
    else
      pointCells(scene, lights[i], side, margin, cells);
  }
  return out;
}

std::vector<glm::uvec4> sphereCells(const DirectScene& scene)
{
  constexpr uint32_t side = SL_RAY_SPHERE_CELLS, perSphere = SL_RAY_CULL_FACES * side * side;
  std::vector<glm::uvec4> out(std::max<size_t>(size_t(scene.spheres) * perSphere, 1), glm::uvec4(0u));
  const double margin = marginFor(sceneScale(scene, {}));
  // The sphere cells would be a third of the default scene's set-up on one thread.
  tbb::parallel_for(uint32_t(0), scene.spheres, [&](uint32_t i) {
    // A ray from a point within the sphere meets a primitive only if the ray from its centre in
    // the same direction meets the primitive grown by the sphere's radius (its Minkowski sum).
    const double grown = std::abs(double(scene.primitives.spheres[i].w)) + margin;
    const glm::dvec3 centre = sphereCentre(scene, i);
    forEachCubeCell(centre, side, [&](uint32_t cell, Planes planes, glm::dvec3 middle) {
      // A cell's directions are within 90 degrees of its middle one: the rays go forwards of the
      // plane across it.
      const glm::dvec3 axis = glm::normalize(middle);
      planes[4] = Plane(axis, -glm::dot(axis, centre));
      out[size_t(i) * perSphere + cell] = candidates(scene, planes, grown);
    });
  });
  return out;
}

std::vector<glm::vec3> planeMirrorNormals(const DirectScene& scene, const RayScene& rays,
                                          std::span<const gpu::GpuInstance> instances)
{
  std::vector<glm::vec3> normals(scene.triangles, glm::vec3(0.0f));
  for (uint32_t t = 0; t < scene.triangles; ++t) {
    const uint32_t k = scene.spheres + t;
    const gpu::GpuRayPrimitive& p = rays.primitives[scene.primitives.ids[k / 4][int(k % 4)]];
    const glm::vec3 n = glm::vec3(rays.vertices[p.ids.y].normal);
    if (n != glm::vec3(rays.vertices[p.ids.z].normal) || n != glm::vec3(rays.vertices[p.ids.w].normal)) continue;
    if (instances[p.ids.x].textures.z != 0u) continue;
    const glm::dvec3 unit = glm::normalize(glm::dvec3(n)),
                     across = glm::normalize(glm::cross(glm::dvec3(glm::vec3(p.b)), glm::dvec3(glm::vec3(p.c))));
    if (glm::length(glm::cross(unit, across)) < 1e-6) normals[t] = glm::vec3(unit);
  }
  return normals;
}

glm::uvec2 planeMirrorBits(std::span<const glm::vec3> normals)
{
  glm::uvec2 bits(0u);
  for (uint32_t t = 0; t < normals.size(); ++t)
    if (normals[t] != glm::vec3(0.0f)) bits[int(t / 32)] |= 1u << (t % 32);
  return bits;
}

CameraCells cameraCells(const DirectScene& scene, const gpu::GpuRayFrame& frame, const PixelRegion& region,
                        std::span<const glm::vec3> mirrorNormals)
{
  constexpr uint32_t B = SL_RAY_CULL_BLOCK;
  CameraCells out;
  out.firstX = region.x0 / B;
  out.firstY = region.y0 / B;
  out.countX = (region.x1 - 1) / B - out.firstX + 1;
  const uint32_t countY = (region.y1 - 1) / B - out.firstY + 1;
  const glm::dvec3 eye(glm::vec3(frame.eye));
  const bool perspective = frame.eye.w > 0.5f;
  const glm::dmat4 clipToCamera(frame.clipToCamera), cameraToWorld(frame.cameraToWorld);
  const glm::dvec2 image(frame.image.x, frame.image.y);
  const double margin = marginFor(sceneScale(scene, std::array{eye}));
  // A pixel's samples lie within the filter's radius of its centre; half a pixel more of slack.
  const double reach = double(frame.pixelFilter.y) + 0.5;
  out.texels.resize(2 * size_t(out.countX) * countY);
  const glm::dvec3 forward(glm::vec3(frame.forward));
  for (uint32_t by = 0; by < countY; ++by)
    for (uint32_t bx = 0; bx < out.countX; ++bx) {
      const double x0 = double((out.firstX + bx) * B) - reach, x1 = double((out.firstX + bx + 1) * B) + reach;
      const double y0 = double((out.firstY + by) * B) - reach, y1 = double((out.firstY + by + 1) * B) + reach;
      std::array<glm::dvec3, 4> corners;
      const std::array<glm::dvec2, 4> at{glm::dvec2(x0, y0), glm::dvec2(x1, y0), glm::dvec2(x1, y1), glm::dvec2(x0, y1)};
      for (int k = 0; k < 4; ++k) {
        // As slRadiance makes the ray through a pixel position.
        const glm::dvec4 near = clipToCamera * glm::dvec4(at[k] / image * 2.0 - 1.0, 0.0, 1.0);
        const glm::dvec3 p = glm::dvec3(near) / near.w;
        corners[k] = perspective ? glm::dmat3(cameraToWorld) * p : glm::dvec3(cameraToWorld * glm::dvec4(p.x, p.y, 0.0, 1.0));
      }
      const glm::uvec4 camera = candidates(scene, perspective ? pyramid(eye, corners) : prism(corners, forward), margin);
      // A camera ray that hits a plane mirror at X goes on as the ray from the eye's mirror image
      // through X: the mirror rays off it lie in the block's mirrored pyramid, on the eye's side.
      glm::uvec4 mirrored(0u);
      for (uint32_t t = 0; t < scene.triangles && t < mirrorNormals.size(); ++t) {
        if ((camera[2 + int(t / 32)] >> (t % 32) & 1u) == 0 || mirrorNormals[t] == glm::vec3(0.0f)) continue;
        const glm::dvec3 n(mirrorNormals[t]), a(glm::vec3(scene.primitives.triangles[3 * t]));
        auto point = [&](glm::dvec3 x) { return x - 2.0 * glm::dot(n, x - a) * n; };
        auto direction = [&](glm::dvec3 d) { return d - 2.0 * glm::dot(n, d) * n; };
        std::array<glm::dvec3, 4> reflected;
        for (int k = 0; k < 4; ++k)
          reflected[k] = perspective ? direction(corners[k]) : point(corners[k]);
        Planes planes = perspective ? pyramid(point(eye), reflected) : prism(reflected, direction(forward));
        const double side = glm::dot(n, (perspective ? eye : corners[0]) - a) < 0.0 ? -1.0 : 1.0;
        planes[4] = plane(side * n, -side * glm::dot(n, a));
        mirrored |= candidates(scene, planes, margin);
      }
      const size_t cell = 2 * (size_t(by) * out.countX + bx);
      out.texels[cell] = camera;
      out.texels[cell + 1] = mirrored;
    }
  return out;
}

}  // namespace shadelab
