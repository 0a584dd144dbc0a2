// A bounding volume hierarchy over boxes, built on the CPU with the binned surface area heuristic
// and flattened depth first into the ray tracer's node layout (docs/raytrace.md, "The BVH").
#pragma once

#include <bit>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "common/ray_layout.h"
#include "vk/resources.h"

namespace shadelab {

struct Aabb {
  glm::vec3 lo{3.0e38f}, hi{-3.0e38f};
  void grow(glm::vec3 p)
  {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void grow(const Aabb& b)
  {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  bool empty() const { return lo.x > hi.x; }
  float area() const;  // half the surface area; 0 when empty
};

// A GpuBvhNode's packed words (ray_layout.h): the right child (interior) or first primitive (leaf),
// the primitive count (0: interior) and the split axis.
inline uint32_t nodeLink(const gpu::GpuBvhNode& n) { return std::bit_cast<uint32_t>(n.lo.w); }
inline uint32_t nodeCount(const gpu::GpuBvhNode& n) { return std::bit_cast<uint32_t>(n.hi.w) & SL_BVH_COUNT_MASK; }
inline uint32_t nodeAxis(const gpu::GpuBvhNode& n) { return std::bit_cast<uint32_t>(n.hi.w) >> SL_BVH_AXIS_SHIFT; }
inline gpu::GpuBvhNode bvhNode(glm::vec3 lo, glm::vec3 hi, uint32_t link, uint32_t count, uint32_t axis)
{
  return {glm::vec4(lo, std::bit_cast<float>(link)), glm::vec4(hi, std::bit_cast<float>(count | axis << SL_BVH_AXIS_SHIFT))};
}

struct Bvh {
  // nodes[0] is the root; an interior node's left child follows it, nodeLink is its right child.
  HostVector<gpu::GpuBvhNode> nodes;  // the ray tracer's buffer on devices that import host memory
  // Leaf order: a leaf's nodeLink and nodeCount index this, which holds the input boxes' indices.
  std::vector<uint32_t> order;
  uint32_t depth = 0;  // the deepest leaf's depth, the root's being 1
};

// Builds the BVH over `boxes` (one per primitive): binned SAH with 16 bins on the axis of the
// centroids' largest extent, leaves of at most 4 primitives where the SAH does not prefer fewer
// splits, subtrees built in parallel (oneTBB). Every leaf is at most SL_RAY_STACK_SIZE - 1 deep.
// An empty input gives one empty leaf.
Bvh buildBvh(std::span<const Aabb> boxes);

}  // namespace shadelab
