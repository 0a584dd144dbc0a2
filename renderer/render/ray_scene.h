// The scene as the ray tracer holds it: world-space triangles and analytic spheres in one BVH, the
// world-space vertices their hits interpolate (docs/raytrace.md).
#pragma once

#include <cstdint>
#include <vector>

#include "common/ray_layout.h"
#include "scene/scene.h"
#include "vk/resources.h"

namespace shadelab {

// Host memory the device imports where it can (HostVector): the ray tracer's buffers are these.
struct RayScene {
  HostVector<gpu::GpuBvhNode> nodes;
  HostVector<gpu::GpuRayPrimitive> primitives;  // in BVH leaf order
  HostVector<gpu::GpuRayVertex> vertices;
  uint64_t triangles = 0, spheres = 0;
  uint32_t depth = 0;         // the BVH's
  double buildSeconds = 0.0;  // the BVH build alone
};

// Flattens every instance into world space: a mesh with a sphereRadius under a similarity transform
// (rotation, uniform scale, translation) becomes one analytic sphere, every other mesh its
// triangles (degenerate ones dropped: no ray hits them). Then builds the BVH (buildBvh).
RayScene buildRayScene(const Scene& scene);

}  // namespace shadelab
