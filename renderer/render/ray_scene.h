// The scene as the ray tracer holds it: triangles and analytic spheres in BVHs, and the vertices
// their hits interpolate (docs/raytrace.md). Flat, every instance in world space in one BVH; or in
// two levels (instancing), each mesh's triangles once in its object space under a BVH of instances.
#pragma once

#include <cstdint>
#include <vector>

#include "common/ray_layout.h"
#include "scene/scene.h"
#include "vk/resources.h"

namespace shadelab {

// Whether meshes are traced in two levels (Auto: where twoLevelsPay).
enum class Instancing { Auto, Off, On };

// Whether a scene of `triangles` in world space, `copies` of them copies of a mesh already counted,
// is set up in two levels by default: where the copies are at least half and flattening would hold
// at least 2^21 triangles. Two levels draw 7 to 17% slower per sample on lavapipe and set up far
// faster in far less memory (docs/raytrace.md, "Instancing").
constexpr bool twoLevelsPay(uint64_t triangles, uint64_t copies) { return 2 * copies >= triangles && triangles >= (1u << 21); }

// Host memory the device imports where it can (HostVector): the ray tracer's buffers are these.
struct RayScene {
  // Flat: one BVH, nodes[0] its root. Two levels: the top BVH first, over `records`, then the
  // bottom ones, each record's root a node of this array.
  HostVector<gpu::GpuBvhNode> nodes;
  HostVector<gpu::GpuRayPrimitive> primitives;  // in each BVH's leaf order
  HostVector<gpu::GpuRayVertex> vertices;
  std::vector<gpu::GpuRayRecord> records;  // in the top BVH's leaf order; empty when flat
  uint64_t triangles = 0, spheres = 0;     // in the scene, every instance's
  uint64_t storedTriangles = 0;            // in the BVHs: a mesh's once in two levels
  uint64_t meshes = 0;                     // two levels: the meshes' bottom BVHs
  uint32_t depth = 0;                      // the deepest leaf's; in two levels the top's and a bottom's added
  double buildSeconds = 0.0;               // the BVHs' builds alone
  bool instanced() const { return !records.empty(); }
};

// A mesh with a sphereRadius under a similarity transform (rotation, uniform scale, translation)
// becomes one analytic sphere, every other mesh its triangles (degenerate ones dropped: no ray hits
// them). Flat, every instance is moved into world space; in two levels, an instance of a mesh under
// an invertible transform is a record of the mesh's bottom BVH, and the spheres and the rest are in
// world space under the identity's record. Then builds the BVHs (buildBvh).
RayScene buildRayScene(const Scene& scene, Instancing instancing = Instancing::Auto);

}  // namespace shadelab
