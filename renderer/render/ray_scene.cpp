#include "render/ray_scene.h"

#include <chrono>
#include <cmath>

#include <tbb/parallel_for.h>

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
  // Each instance is a sphere or its mesh's vertices at a known offset: the instances are
  // flattened in parallel, each into its own slice of the vertices and its own list of triangles.
  // A primitive is first only what names it (16 bytes: instance, and three vertices or
  // SL_RAY_SPHERE and the sphere's index), its record written once, in the BVH's leaf order.
  struct Part {
    bool sphere = false;
    size_t firstVertex = 0;
    std::vector<glm::uvec4> sources;
    std::vector<Aabb> boxes;
  };
  RayScene rs;
  std::vector<Part> parts(scene.instances.size());
  std::vector<glm::vec4> spheres;  // centre, radius
  size_t vertexCount = 0;
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    if (inst.mesh >= scene.meshes.size()) continue;
    const Mesh& mesh = scene.meshes[inst.mesh];
    const float scale = mesh.sphereRadius ? similarityScale(inst.transform) : 0.0f;
    if (scale > 0.0f) {
      const glm::vec3 centre(inst.transform[3]);
      const float radius = *mesh.sphereRadius * scale;
      parts[i].sphere = true;
      parts[i].sources.emplace_back(uint32_t(i), SL_RAY_SPHERE, uint32_t(spheres.size()), 0u);
      parts[i].boxes.push_back({centre - radius, centre + radius});
      spheres.emplace_back(centre, radius);
      continue;
    }
    parts[i].firstVertex = vertexCount;
    vertexCount += mesh.vertexCount();
  }
  rs.vertices.resize(vertexCount);
  tbb::parallel_for(size_t(0), scene.instances.size(), [&](size_t i) {
    const Instance& inst = scene.instances[i];
    Part& part = parts[i];
    if (part.sphere || inst.mesh >= scene.meshes.size()) return;
    const Mesh& mesh = scene.meshes[inst.mesh];
    const glm::mat3 linear(inst.transform);
    const glm::mat3 normalToWorld = glm::transpose(glm::inverse(linear));
    gpu::GpuRayVertex* out = rs.vertices.data() + part.firstVertex;
    for (size_t v = 0; v < mesh.vertexCount(); ++v) {
      const glm::vec3 p = glm::vec3(inst.transform * glm::vec4(mesh.positions[v], 1.0f));
      const glm::vec2 uv = mesh.uv(v);
      const glm::vec4 tangent = mesh.tangent(v);
      out[v] = {glm::vec4(p, uv.x), glm::vec4(normalToWorld * mesh.normals[v], uv.y),
                glm::vec4(linear * glm::vec3(tangent), tangent.w), mesh.color(v)};
    }
    const uint32_t base = uint32_t(part.firstVertex);
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const uint32_t a = base + mesh.indices[t], b = base + mesh.indices[t + 1], c = base + mesh.indices[t + 2];
      const glm::vec3 p0(rs.vertices[a].position), p1(rs.vertices[b].position), p2(rs.vertices[c].position);
      const glm::vec3 n(glm::cross(glm::dvec3(p1 - p0), glm::dvec3(p2 - p0)));
      if (!(glm::dot(n, n) > 0.0f) || !std::isfinite(glm::dot(n, n))) continue;  // no ray hits it
      part.sources.emplace_back(uint32_t(i), a, b, c);
      Aabb box;
      box.grow(p0);
      box.grow(p1);
      box.grow(p2);
      part.boxes.push_back(box);
    }
  });
  std::vector<glm::uvec4> sources;
  std::vector<Aabb> boxes;
  for (Part& part : parts) {
    (part.sphere ? rs.spheres : rs.triangles) += part.sources.size();
    sources.insert(sources.end(), part.sources.begin(), part.sources.end());
    boxes.insert(boxes.end(), part.boxes.begin(), part.boxes.end());
    part = Part();
  }
  const auto start = std::chrono::steady_clock::now();
  Bvh bvh = buildBvh(boxes);
  rs.buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  boxes = {};
  rs.nodes = std::move(bvh.nodes);
  rs.depth = bvh.depth;
  rs.primitives.resize(bvh.order.size());
  tbb::parallel_for(size_t(0), bvh.order.size(), [&](size_t k) {
    const glm::uvec4 id = sources[bvh.order[k]];
    if (id.y == SL_RAY_SPHERE) {
      rs.primitives[k] = {spheres[id.z], glm::vec4(0.0f), glm::vec4(0.0f), glm::uvec4(id.x, SL_RAY_SPHERE, 0u, 0u)};
      return;
    }
    const glm::vec3 p0(rs.vertices[id.y].position), p1(rs.vertices[id.z].position), p2(rs.vertices[id.w].position);
    const glm::vec3 e1 = p1 - p0, e2 = p2 - p0;
    const glm::vec3 n(glm::cross(glm::dvec3(e1), glm::dvec3(e2)));
    rs.primitives[k] = {glm::vec4(p0, n.x), glm::vec4(e1, n.y), glm::vec4(e2, n.z), id};
  });
  return rs;
}

}  // namespace shadelab
