// Which primitives of a directly traced scene a bundle of rays can hit (docs/raytrace.md,
// "Candidates"): the camera rays of a block of pixels, their mirror rays off a plane mirror, the
// shadow rays towards a light that cross one cell of its light buffer (Haines and Greenberg 1986),
// and the rays leaving a sphere in one cell of its cube of directions. Each bundle lies in a
// pyramid or a prism; a primitive wholly outside one of its side planes is no candidate, nor, for
// shadow rays, one that cannot lie between the light and a primitive of the cell.
#pragma once

#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "common/ray_layout.h"
#include "common/shared_layout.h"
#include "render/pixel_region.h"
#include "render/ray_scene.h"

namespace shadelab {

// GpuRayDirect's first `spheres` spheres and `triangles` triangles.
struct DirectScene {
  const gpu::GpuRayDirect& primitives;
  uint32_t spheres = 0, triangles = 0;
};

// The light buffers of every light as SL_BINDING_RAY_LIGHT_CELLS holds them, the directional
// lights' grid axes as SL_BINDING_RAY_LIGHT_GRIDS does (ray_layout.h), and their resolution: cells
// per cube face side (point and spot lights; directional lights have a grid of twice that per side).
struct LightCells {
  std::vector<glm::uvec4> texels;
  std::vector<glm::vec4> axes;  // 2 SL_MAX_LIGHTS
  uint32_t resolution = 0;
};
LightCells lightCells(const DirectScene& scene, std::span<const gpu::GpuLight> lights);

// The cells of SL_BINDING_RAY_SPHERE_CELLS, sphere by sphere: the candidates of the rays that leave
// from within the sphere in each cell's directions. No sphere, one empty cell.
std::vector<glm::uvec4> sphereCells(const DirectScene& scene);

// Per triangle of `scene` (whose primitives come from `rays`), the unit normal its mirror rays
// reflect about wherever they leave it where it is a plane mirror: its three normals are one, along
// its plane's, and its instance has no normal map. Else zero.
std::vector<glm::vec3> planeMirrorNormals(const DirectScene& scene, const RayScene& rays,
                                          std::span<const gpu::GpuInstance> instances);
// The triangles with a normal there as bits, as GpuRayFrame.mirrors holds them.
glm::uvec2 planeMirrorBits(std::span<const glm::vec3> normals);

// For each block of SL_RAY_CULL_BLOCK x SL_RAY_CULL_BLOCK pixels that `region` touches, row by row,
// two cells: the candidates of the camera rays of every sample of its pixels, as the shader makes
// them from `frame` (its camera, image size and pixel filter), and those of their mirror rays off
// the triangles that mirror as planes: `mirrorNormals` holds per triangle the unit normal its
// mirror rays reflect about wherever they leave it, or zero.
struct CameraCells {
  std::vector<glm::uvec4> texels;
  uint32_t firstX = 0, firstY = 0, countX = 0;  // in blocks
};
CameraCells cameraCells(const DirectScene& scene, const gpu::GpuRayFrame& frame, const PixelRegion& region,
                        std::span<const glm::vec3> mirrorNormals);

}  // namespace shadelab
