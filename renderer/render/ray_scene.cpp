#include "render/ray_scene.h"

#include <chrono>
#include <cmath>

#include "render/bvh.h"

namespace shadelab {

namespace {

// The uniform scale of a similarity transform's upper 3x3, or 0 when it is not one.
float similarityScale(const glm::mat4& m)
{
  const glm::vec3 x(m[0]), y(m[1]), z(m[2]);
  const float sx = glm::length(x), sy = glm::length(y), sz = glm::length(z);
  if (!(sx > 0.0f) || std::abs(sx - sy) > 1e-5f * sx || std::abs(sx - sz) > 1e-5f * sx) return 0.0f;
  const float tolerance = 1e-5f * sx * sx;
  if (std::abs(glm::dot(x, y)) > tolerance || std::abs(glm::dot(y, z)) > tolerance || std::abs(glm::dot(z, x)) > tolerance)
    return 0.0f;
  return sx;
}

}  // namespace

RayScene buildRayScene(const Scene& scene)
{
  RayScene rs;
  std::vector<gpu::GpuRayPrimitive> primitives;
  std::vector<Aabb> boxes;
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    if (inst.mesh >= scene.meshes.size()) continue;
    const Mesh& mesh = scene.meshes[inst.mesh];
    const uint32_t id = uint32_t(i);
    const float scale = mesh.sphereRadius ? similarityScale(inst.transform) : 0.0f;
    if (scale > 0.0f) {
      const glm::vec3 centre(inst.transform[3]);
      const float radius = *mesh.sphereRadius * scale;
      primitives.push_back({glm::vec4(centre, radius), glm::vec4(0.0f), glm::vec4(0.0f), glm::uvec4(id, SL_RAY_SPHERE, 0u, 0u)});
      boxes.push_back({centre - radius, centre + radius});
      ++rs.spheres;
      continue;
    }
    const glm::mat3 linear(inst.transform);
    const glm::mat3 normalToWorld = glm::transpose(glm::inverse(linear));
    const uint32_t base = uint32_t(rs.vertices.size());
    for (size_t v = 0; v < mesh.vertexCount(); ++v) {
      const glm::vec3 p = glm::vec3(inst.transform * glm::vec4(mesh.positions[v], 1.0f));
      const glm::vec2 uv = mesh.uv(v);
      const glm::vec4 tangent = mesh.tangent(v);
      rs.vertices.push_back({glm::vec4(p, uv.x), glm::vec4(normalToWorld * mesh.normals[v], uv.y),
                             glm::vec4(linear * glm::vec3(tangent), tangent.w), mesh.color(v)});
    }
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const uint32_t a = base + mesh.indices[t], b = base + mesh.indices[t + 1], c = base + mesh.indices[t + 2];
      const glm::vec3 p0(rs.vertices[a].position), p1(rs.vertices[b].position), p2(rs.vertices[c].position);
      const glm::vec3 e1 = p1 - p0, e2 = p2 - p0;
      const glm::vec3 n(glm::cross(glm::dvec3(e1), glm::dvec3(e2)));
      if (!(glm::dot(n, n) > 0.0f) || !std::isfinite(glm::dot(n, n))) continue;
      primitives.push_back({glm::vec4(p0, n.x), glm::vec4(e1, n.y), glm::vec4(e2, n.z), glm::uvec4(id, a, b, c)});
      Aabb box;
      box.grow(p0);
      box.grow(p1);
      box.grow(p2);
      boxes.push_back(box);
      ++rs.triangles;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  Bvh bvh = buildBvh(boxes);
  rs.buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  rs.nodes = std::move(bvh.nodes);
  rs.depth = bvh.depth;
  rs.primitives.reserve(primitives.size());
  for (uint32_t p : bvh.order)
    rs.primitives.push_back(primitives[p]);
  return rs;
}

}  // namespace shadelab
