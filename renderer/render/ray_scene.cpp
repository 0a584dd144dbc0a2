#include "render/ray_scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <tuple>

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

// The inverse of an affine transform, where it has a finite one.
std::optional<glm::mat4> affineInverse(const glm::mat4& m)
{
  const glm::dmat4 d(m);
  const double det = glm::determinant(glm::dmat3(d));
  if (!std::isfinite(det) || !(std::abs(det) > 1e-30)) return std::nullopt;
  const glm::mat4 inverse(glm::inverse(d));
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(inverse[c][r])) return std::nullopt;
  return inverse;
}

// The three rows of an affine transform, as GpuRayRecord holds them.
void affineRows(const glm::mat4& m, glm::vec4* rows)
{
  for (int r = 0; r < 3; ++r)
    rows[r] = glm::vec4(m[0][r], m[1][r], m[2][r], m[3][r]);
}

// What one BVH is built over: each primitive's (instance, three vertices) or (instance,
// SL_RAY_SPHERE, sphere, 0), and its box.
struct Primitives {
  std::vector<glm::uvec4> sources;
  std::vector<Aabb> boxes;
};

// Appends `mesh`'s triangles whose vertices are rs.vertices[base + index], less the degenerate ones;
// `mirrored`: the second and third vertex swapped, so that e1 x e2 is the front's side (glTF: a
// transform of negative determinant turns the front faces' winding).
void addTriangles(const HostVector<gpu::GpuRayVertex>& vertices, uint32_t instance, uint32_t base, const Mesh& mesh,
                  bool mirrored, Primitives& out)
{
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const uint32_t a = base + mesh.indices[t], b = base + mesh.indices[t + (mirrored ? 2 : 1)],
                   c = base + mesh.indices[t + (mirrored ? 1 : 2)];
    const glm::vec3 p0(vertices[a].position), p1(vertices[b].position), p2(vertices[c].position);
    const glm::vec3 n(glm::cross(glm::dvec3(p1 - p0), glm::dvec3(p2 - p0)));
    if (!(glm::dot(n, n) > 0.0f) || !std::isfinite(glm::dot(n, n))) continue;  // no ray hits it
    out.sources.emplace_back(instance, a, b, c);
    Aabb box;
    box.grow(p0);
    box.grow(p1);
    box.grow(p2);
    out.boxes.push_back(box);
  }
}

// A BVH appended to rs.nodes, its interior links moved by where it starts, its primitives appended
// to rs.primitives in its leaf order. Returns its root and depth.
std::pair<uint32_t, uint32_t> appendBvh(RayScene& rs, Primitives&& in, const std::vector<glm::vec4>& spheres)
{
  const auto start = std::chrono::steady_clock::now();
  Bvh bvh = buildBvh(in.boxes);
  rs.buildSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  in.boxes = {};
  const uint32_t root = uint32_t(rs.nodes.size()), first = uint32_t(rs.primitives.size());
  if (root == 0 && first == 0)
    rs.nodes = std::move(bvh.nodes);
  else
    for (const gpu::GpuBvhNode& n : bvh.nodes)
      rs.nodes.push_back(
        bvhNode(glm::vec3(n.lo), glm::vec3(n.hi), nodeLink(n) + (nodeCount(n) ? first : root), nodeCount(n), nodeAxis(n)));
  rs.primitives.resize(first + bvh.order.size());
  tbb::parallel_for(size_t(0), bvh.order.size(), [&](size_t k) {
    const glm::uvec4 id = in.sources[bvh.order[k]];
    gpu::GpuRayPrimitive& out = rs.primitives[first + k];
    if (id.y == SL_RAY_SPHERE) {
      out = {spheres[id.z], glm::vec4(0.0f), glm::vec4(0.0f), glm::uvec4(id.x, SL_RAY_SPHERE, 0u, 0u)};
      return;
    }
    const glm::vec3 p0(rs.vertices[id.y].position), p1(rs.vertices[id.z].position), p2(rs.vertices[id.w].position);
    const glm::vec3 e1 = p1 - p0, e2 = p2 - p0;
    const glm::vec3 n(glm::cross(glm::dvec3(e1), glm::dvec3(e2)));
    out = {glm::vec4(p0, n.x), glm::vec4(e1, n.y), glm::vec4(e2, n.z), id};
  });
  return {root, bvh.depth};
}

}  // namespace

RayScene buildRayScene(const Scene& scene, Instancing instancing)
{
  // Each instance is a sphere, a record of its mesh's bottom BVH (two levels), or its mesh's
  // vertices in world space at a known offset: those are flattened in parallel, each into its own
  // slice of the vertices and its own list of triangles. A primitive is first only what names it
  // (16 bytes), its record written once, in its BVH's leaf order.
  struct Part {
    bool sphere = false;
    size_t firstVertex = 0;
    std::optional<glm::mat4> worldToObject;  // two levels: a record of its mesh's bottom BVH
    Primitives primitives;
  };
  RayScene rs;
  std::vector<Part> parts(scene.instances.size());
  std::vector<glm::vec4> spheres;  // centre, radius
  std::vector<uint32_t> uses(scene.meshes.size(), 0);
  uint64_t instanceable = 0, saved = 0, primitives = 0;
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    if (inst.mesh >= scene.meshes.size()) continue;
    const Mesh& mesh = scene.meshes[inst.mesh];
    const float scale = mesh.sphereRadius ? similarityScale(inst.transform) : 0.0f;
    if (scale > 0.0f) {
      const glm::vec3 centre(inst.transform[3]);
      const float radius = *mesh.sphereRadius * scale;
      parts[i].sphere = true;
      parts[i].primitives.sources.emplace_back(uint32_t(i), SL_RAY_SPHERE, uint32_t(spheres.size()), 0u);
      parts[i].primitives.boxes.push_back({centre - radius, centre + radius});
      spheres.emplace_back(centre, radius);
      ++primitives;
      continue;
    }
    const uint64_t triangles = mesh.indices.size() / 3;
    primitives += triangles;
    if (instancing == Instancing::Off) continue;
    parts[i].worldToObject = affineInverse(inst.transform);
    if (!parts[i].worldToObject) continue;
    instanceable += triangles;
    if (uses[inst.mesh]++ > 0) saved += triangles;
  }
  const bool twoLevels =
    instancing == Instancing::On ? instanceable > 0 : instancing == Instancing::Auto && twoLevelsPay(primitives, saved);
  size_t vertexCount = 0;
  std::vector<size_t> meshFirstVertex(scene.meshes.size(), 0);
  if (twoLevels)
    for (size_t m = 0; m < scene.meshes.size(); ++m)
      if (uses[m] > 0) {
        meshFirstVertex[m] = vertexCount;
        vertexCount += scene.meshes[m].vertexCount();
      }
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    Part& part = parts[i];
    if (!twoLevels) part.worldToObject.reset();
    if (part.sphere || part.worldToObject || scene.instances[i].mesh >= scene.meshes.size()) continue;
    part.firstVertex = vertexCount;
    vertexCount += scene.meshes[scene.instances[i].mesh].vertexCount();
  }
  rs.vertices.resize(vertexCount);
  // The meshes' vertices in object space, once each.
  std::vector<Primitives> meshPrimitives(twoLevels ? scene.meshes.size() : 0);
  tbb::parallel_for(size_t(0), meshPrimitives.size(), [&](size_t m) {
    if (uses[m] == 0) return;
    const Mesh& mesh = scene.meshes[m];
    gpu::GpuRayVertex* out = rs.vertices.data() + meshFirstVertex[m];
    for (size_t v = 0; v < mesh.vertexCount(); ++v) {
      const glm::vec2 uv = mesh.uv(v);
      out[v] = {glm::vec4(mesh.positions[v], uv.x), glm::vec4(mesh.normals[v], uv.y), mesh.tangent(v), mesh.color(v)};
    }
    addTriangles(rs.vertices, 0u, uint32_t(meshFirstVertex[m]), mesh, false, meshPrimitives[m]);
  });
  // The rest in world space.
  tbb::parallel_for(size_t(0), scene.instances.size(), [&](size_t i) {
    const Instance& inst = scene.instances[i];
    Part& part = parts[i];
    if (part.sphere || part.worldToObject || inst.mesh >= scene.meshes.size()) return;
    const Mesh& mesh = scene.meshes[inst.mesh];
    const glm::mat3 linear(inst.transform);
    const glm::mat3 normalToWorld = glm::transpose(glm::inverse(linear));
    // A mirroring transform turns the front faces' winding and the bitangent's cross product.
    const bool mirrored = inst.mirrored();
    gpu::GpuRayVertex* out = rs.vertices.data() + part.firstVertex;
    for (size_t v = 0; v < mesh.vertexCount(); ++v) {
      const glm::vec3 p = glm::vec3(inst.transform * glm::vec4(mesh.positions[v], 1.0f));
      const glm::vec2 uv = mesh.uv(v);
      const glm::vec4 tangent = mesh.tangent(v);
      out[v] = {glm::vec4(p, uv.x), glm::vec4(normalToWorld * mesh.normals[v], uv.y),
                glm::vec4(linear * glm::vec3(tangent), mirrored ? -tangent.w : tangent.w), mesh.color(v)};
    }
    addTriangles(rs.vertices, uint32_t(i), uint32_t(part.firstVertex), mesh, mirrored, part.primitives);
  });
  Primitives world;
  for (Part& part : parts) {
    if (part.sphere)
      rs.spheres += part.primitives.sources.size();
    else
      rs.triangles += part.primitives.sources.size();
    world.sources.insert(world.sources.end(), part.primitives.sources.begin(), part.primitives.sources.end());
    world.boxes.insert(world.boxes.end(), part.primitives.boxes.begin(), part.primitives.boxes.end());
    part.primitives = Primitives();
  }
  rs.storedTriangles = rs.triangles;
  if (!twoLevels) {
    rs.depth = appendBvh(rs, std::move(world), spheres).second;
    return rs;
  }

  // Two levels: the top BVH over the records' world-space boxes first, then the bottom ones, which
  // the records then point at.
  std::vector<gpu::GpuRayRecord> records;
  std::vector<Aabb> recordBoxes;
  const bool worldRecord = !world.sources.empty();
  if (worldRecord) {
    Aabb box;
    for (const Aabb& b : world.boxes)
      box.grow(b);
    gpu::GpuRayRecord r{};
    affineRows(glm::mat4(1.0f), r.worldToObject);
    affineRows(glm::mat4(1.0f), r.objectToWorld);
    r.ids = glm::uvec4(0u, SL_RAY_PER_PRIMITIVE, 0u, 0u);
    records.push_back(r);
    recordBoxes.push_back(box);
  }
  const size_t meshRecords = records.size();
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    if (!parts[i].worldToObject) continue;
    gpu::GpuRayRecord r{};
    affineRows(*parts[i].worldToObject, r.worldToObject);
    affineRows(scene.instances[i].transform, r.objectToWorld);
    r.ids = glm::uvec4(0u, uint32_t(i), 0u, 0u);
    records.push_back(r);
  }
  // A record's box is its mesh's vertices' in world space: tighter than its bottom root's box moved.
  recordBoxes.resize(records.size());
  tbb::parallel_for(meshRecords, records.size(), [&](size_t k) {
    const Instance& inst = scene.instances[records[k].ids.y];
    Aabb box;
    for (const glm::vec3& p : scene.meshes[inst.mesh].positions)
      box.grow(glm::vec3(inst.transform * glm::vec4(p, 1.0f)));
    recordBoxes[k] = box;
  });
  const auto start = std::chrono::steady_clock::now();
  Bvh top = buildBvh(recordBoxes);
  rs.buildSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  rs.nodes = std::move(top.nodes);
  uint32_t bottomDepth = 1, worldRoot = 0;
  if (worldRecord) std::tie(worldRoot, bottomDepth) = appendBvh(rs, std::move(world), spheres);
  std::vector<uint32_t> meshRoot(scene.meshes.size(), 0);
  for (size_t m = 0; m < meshPrimitives.size(); ++m) {
    if (uses[m] == 0) continue;
    const uint64_t stored = meshPrimitives[m].sources.size();
    rs.storedTriangles += stored;
    rs.triangles += stored * uses[m];
    ++rs.meshes;
    const auto [root, depth] = appendBvh(rs, std::move(meshPrimitives[m]), spheres);
    meshRoot[m] = root;
    bottomDepth = std::max(bottomDepth, depth);
  }
  rs.records.resize(records.size());
  for (size_t k = 0; k < top.order.size(); ++k) {
    gpu::GpuRayRecord& r = rs.records[k];
    r = records[top.order[k]];
    r.ids.x = r.ids.y == SL_RAY_PER_PRIMITIVE ? worldRoot : meshRoot[scene.instances[r.ids.y].mesh];
  }
  rs.depth = top.depth + bottomDepth;
  return rs;
}

}  // namespace shadelab
