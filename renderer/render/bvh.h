// A bounding volume hierarchy over boxes, built on the CPU with the binned surface area heuristic
// and flattened depth first into the ray tracer's node layout (docs/raytrace.md, "The BVH").
#pragma once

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

struct Bvh {
  // nodes[0] is the root; an interior node's left child follows it, link.x is its right child.
  HostVector<gpu::GpuBvhNode> nodes;  // the ray tracer's buffer on devices that import host memory
  // Leaf order: node.link.x and .y index this, which holds the input boxes' indices.
  std::vector<uint32_t> order;
  uint32_t depth = 0;  // the deepest leaf's depth, the root's being 1
};

// Builds the BVH over `boxes` (one per primitive): binned SAH with 16 bins on the axis of the
// centroids' largest extent, leaves of at most 4 primitives where the SAH does not prefer fewer
// splits, subtrees built in parallel (oneTBB). Every leaf is at most SL_RAY_STACK_SIZE - 1 deep.
// An empty input gives one empty leaf.
Bvh buildBvh(std::span<const Aabb> boxes);

}  // namespace shadelab
