// The ray tracer's layouts (render/ray_tracer.cpp, shaders/ray/*), shared by C++ and GLSL: vec4,
// uvec4 and mat4 members only, so std140, std430 and C++ agree (docs/raytrace.md).
#ifndef SHADELAB_RAY_LAYOUT_H
#define SHADELAB_RAY_LAYOUT_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace shadelab::gpu {
using uint = uint32_t;
using vec4 = glm::vec4;
using uvec4 = glm::uvec4;
using mat4 = glm::mat4;
#endif

// Descriptor bindings of the ray-tracing programs (set 0). The frame, the lights, the instances and
// the model's parameter sets use the raster pipelines' numbers (shared_layout.h).
#define SL_BINDING_RAY_FRAME 10
// The nodes and the primitives are read as texel buffers: the nodes through an RGBA32F view, the
// primitives through that and an RGBA32UI view for their ids (llvmpipe fetches texels with vector
// gathers; storage buffers it loads lane by lane, component by component).
#define SL_BINDING_RAY_NODES 11
#define SL_BINDING_RAY_PRIMITIVES 12
#define SL_BINDING_RAY_PRIMITIVE_IDS 19
// The scene's textures: every texel of every texture in one RGBA8 texel buffer, a GpuRayTexture per
// texture (the last one a white texel), and per instance the textures of its four material slots.
#define SL_BINDING_RAY_TEXELS 20
#define SL_BINDING_RAY_TEXTURES 21
#define SL_BINDING_RAY_INSTANCE_TEXTURES 22
// The ray tracer reads the instances (SL_BINDING_INSTANCES), the vertices, the model's parameter sets
// and the texture tables as texel buffers too: the instances' floats through an RGBA32F view, their
// uvec4 members through this RGBA32UI one.
#define SL_BINDING_RAY_INSTANCE_UINTS 24

// GpuRayTexture.info.w: wrap S (bits 0-1) and T (bits 2-3) as Texture::Wrap, 16 for linear
// magnification.
#define SL_RAY_WRAP_REPEAT 0u
#define SL_RAY_WRAP_MIRRORED 1u
#define SL_RAY_WRAP_CLAMP 2u
#define SL_RAY_TEXTURE_LINEAR 16u
#define SL_BINDING_RAY_VERTICES 13
// vec4s per pixel of the tile's sums and of its filtered pixels: 2 and 1, or with AOVs (SL_RAY_AOVS)
// these: the sums, then position-depth, normal-u, albedo-v sums and the ids of the sample nearest
// the centre (x, y as uint bits, z its squared distance); the pixel, then the three filtered AOVs
// and (ids, 1 where a sample was non-finite).
#define SL_RAY_ACCUM_VEC4S_AOVS 6
#define SL_RAY_IMAGE_VEC4S_AOVS 5
#define SL_BINDING_RAY_ACCUM 14
#define SL_BINDING_RAY_IMAGE 15
#define SL_BINDING_RAY_STATS 16
#define SL_BINDING_RAY_QUERIES 17

// Invocations per workgroup: 8 x 8 pixels (render) or 64 rays (queries).
#define SL_RAY_LOCAL_SIZE_X 8
#define SL_RAY_LOCAL_SIZE_Y 8
#define SL_RAY_QUERY_LOCAL_SIZE 64

// The traversal stack's depth; the BVH builder keeps every leaf at most this deep.
#define SL_RAY_STACK_SIZE 64
// Rays waiting in a ray tree (scenes with transmission, SL_RAY_REFRACTION).
#define SL_RAY_BRANCHES 8

// Scenes of at most SL_RAY_DIRECT_MAX primitives are traced without the BVH (SL_RAY_DIRECT): a ray
// tests its candidates (below) in turn, read from a GpuRayDirect through an RGBA32F and an RGBA32UI
// view. Below that size the BVH's traversal costs more than the tests it saves (docs/raytrace.md).
#define SL_BINDING_RAY_DIRECT 23
#define SL_BINDING_RAY_DIRECT_IDS 25
#define SL_RAY_DIRECT_MAX 64
// GpuRayDirect's texels: its triangles' first and its ids' first.
#define SL_RAY_DIRECT_TRIANGLES_AT SL_RAY_DIRECT_MAX
#define SL_RAY_DIRECT_IDS (4u * SL_RAY_DIRECT_MAX)

// A directly traced scene's camera rays, shadow rays, first mirror rays off a plane mirror and
// mirror rays off a sphere test only their candidates (render/ray_culling.h): a uvec4 of bits, the
// spheres' in x (0-31) and y (32-63), the triangles' in z and w.
// - SL_BINDING_RAY_LIGHT_CELLS: per light SL_RAY_CULL_FACES N^2 cells (N = GpuRayFrame.cull.w): a
//   point or spot light's cube of N x N cells per face (+x, -x, +y, -y, +z, -z) around it, a
//   directional light's grid of 2N x 2N across it;
// - SL_BINDING_RAY_LIGHT_GRIDS: a directional light i's grid axes (in cells per unit, w the
//   offset), vec4s 2i and 2i + 1 of a uniform buffer, which llvmpipe reads without a call;
// - SL_BINDING_RAY_CAMERA_CELLS: two cells per block of SL_RAY_CULL_BLOCK x SL_RAY_CULL_BLOCK
//   pixels, row by row from GpuRayFrame.cull.xy: its camera rays' candidates, and those of the
//   mirror rays of its camera rays that hit a plane mirror (GpuRayFrame.mirrors);
// - SL_BINDING_RAY_SPHERE_CELLS: per sphere SL_RAY_CULL_FACES SL_RAY_SPHERE_CELLS^2 cells, a cube
//   of directions as a point light's: the candidates of the rays that leave from within the sphere
//   in the cell's directions (its mirror rays).
#define SL_BINDING_RAY_LIGHT_CELLS 26
#define SL_BINDING_RAY_CAMERA_CELLS 27
#define SL_BINDING_RAY_LIGHT_GRIDS 28
#define SL_BINDING_RAY_SPHERE_CELLS 29
#define SL_RAY_CULL_BLOCK 16
#define SL_RAY_CULL_FACES 6
#define SL_RAY_SPHERE_CELLS 8

// Scenes that draw meshes many times are traced through two levels (SL_RAY_INSTANCED,
// render/ray_scene.h): the nodes' first BVH, the top, has GpuRayRecords in its leaves, each a
// bottom BVH (its root a node of the same buffer) under a transform. A mesh's bottom BVH holds its
// triangles in its object space once for all its instances; the world record, its transforms the
// identity, holds the analytic spheres and what is not instanced, in world space.
#define SL_BINDING_RAY_RECORDS 30
#define SL_BINDING_RAY_RECORD_IDS 31
// GpuRayRecord.ids.y of the world record: its primitives' ids.x name their instances.
#define SL_RAY_PER_PRIMITIVE 0xffffffffu

// GpuRayPrimitive.ids.y for an analytic sphere (a triangle holds its first vertex index there).
#define SL_RAY_SPHERE 0xffffffffu

// Specialisation constants of the render program (ids free in shared_layout.h's list): whether it
// traces shadow rays (bool), what it writes (SL_RAY_OUTPUT_*), the pixel filter's kind
// (SL_FILTER_*, pixel_sampling.h; SL_RAY_CENTRE_ONLY for one sample per pixel, the centre), whether
// the camera is a perspective one (bool), and whether each tile takes one dispatch (bool: its first
// sample 0, and the last). Constants, because llvmpipe runs both sides of every other branch.
#define SL_SPEC_RAY_SHADOWS 8
#define SL_SPEC_RAY_OUTPUT 9
#define SL_SPEC_RAY_FILTER 10
#define SL_SPEC_RAY_PERSPECTIVE 11
#define SL_SPEC_RAY_ONE_PASS 12
// Whether the image takes IEEE half bits (bool; no AOVs): what a half EXR holds, so the host
// converts nothing.
#define SL_SPEC_RAY_HALF_IMAGE 13
// What a directly traced scene's shadow rays can meet, from its light cells (SL_RAY_SHADOW_* bits):
// the loop over a kind that no cell holds is left out, since llvmpipe runs a loop's body once even
// where no lane has a candidate.
#define SL_SPEC_RAY_SHADOW_KINDS 14
#define SL_RAY_SHADOW_SPHERES 1u
#define SL_RAY_SHADOW_TRIANGLES 2u
#define SL_RAY_CENTRE_ONLY (-1)

// What a render writes (SL_SPEC_RAY_OUTPUT), as RenderOptions::output.
#define SL_RAY_OUTPUT_RADIANCE 0
#define SL_RAY_OUTPUT_UV 1
#define SL_RAY_OUTPUT_NORMAL 2

// A BVH node in two texels: the box, and as uint bits in lo.w the right child (interior; the left
// child follows the node) or the first primitive (leaf), in hi.w the primitive count (0: interior)
// below SL_BVH_AXIS_SHIFT and the split axis above it. Two fetches a node, not three: on llvmpipe
// each fetch is a call.
#define SL_BVH_AXIS_SHIFT 30u
#define SL_BVH_COUNT_MASK ((1u << SL_BVH_AXIS_SHIFT) - 1u)
struct GpuBvhNode {
  vec4 lo;
  vec4 hi;
};

// A primitive in BVH leaf order. Triangle: a = p0, b = p1 - p0, c = p2 - p0 (world space, or its
// record's object space), (a.w, b.w, c.w) = b x c, ids = (instance, or 0 in a mesh's bottom BVH,
// first vertex, second, third) into the vertex buffer. Sphere: a = (world centre, radius), ids = (instance,
// SL_RAY_SPHERE, 0, 0).
struct GpuRayPrimitive {
  vec4 a;
  vec4 b;
  vec4 c;
  uvec4 ids;
};

// The primitives of a directly traced scene, spheres then triangles (counts SL_RAY_DIRECT_SPHERES
// and SL_RAY_DIRECT_TRIANGLES): a sphere is (centre, radius), a triangle three vec4s as
// GpuRayPrimitive's a, b, c. ids[k / 4][k % 4] is the k-th one's index in the primitives (leaf order).
struct GpuRayDirect {
  vec4 spheres[SL_RAY_DIRECT_MAX];
  vec4 triangles[3 * SL_RAY_DIRECT_MAX];
  uvec4 ids[SL_RAY_DIRECT_MAX / 4];
};

// A bottom BVH under a transform: the rows of the affine maps from world to object space and back
// (p' = (dot(row0, (p, 1)), dot(row1, (p, 1)), dot(row2, (p, 1)))), ids = (the bottom BVH's root
// node, the scene instance or SL_RAY_PER_PRIMITIVE, 0, 0). Read as texels through an RGBA32F and
// an RGBA32UI view.
struct GpuRayRecord {
  vec4 worldToObject[3];
  vec4 objectToWorld[3];
  uvec4 ids;
};

// A vertex in world space (in a record's object space for a mesh's bottom BVH): position (w: u), normal (w: v), tangent (w: bitangent sign), COLOR_0.
struct GpuRayVertex {
  vec4 position;
  vec4 normal;
  vec4 tangent;
  vec4 color;
};

struct GpuRayFrame {
  mat4 clipToCamera;   // inverse of the raster path's projection
  mat4 cameraToWorld;  // the camera's rigid transform
  vec4 eye;          // xyz camera position; w 1 perspective, 0 orthographic
  vec4 forward;      // xyz the view direction (orthographic rays)
  uvec4 image;       // x width, y height, z samples per pixel, w maximum depth (1: camera rays only)
  vec4 pixelFilter;  // x kind (SL_FILTER_*), y radius in pixels, z, w the kind's parameters
  uvec4 options;     // y paramsPerSet, z the sample pattern's seed (x, w unused)
  uvec4 cull;        // directly traced: x, y the first camera block, z blocks per row, w light cells per side
  uvec4 mirrors;     // directly traced: x, y the triangles (bits) that mirror as planes (z, w unused)
};

// Push constants of the render program: one dispatch adds samples [firstSample, firstSample +
// sampleCount) of every pixel of a tile to the tile's sums (SL_BINDING_RAY_ACCUM, two vec4 per
// pixel); the last one writes the filtered pixels (SL_BINDING_RAY_IMAGE): the tile's pixel (x, y)
// at imageFirst + y imageStride + x, in SL_RAY_IMAGE_VEC4S per pixel. That buffer is the tile's
// own, or without AOVs, where the device imports host memory, the rendered image itself. baseX and
// baseY are ComputeProgram's (ComputeProgramInfo::basePushOffset).
struct GpuRayPush {
  uint baseX;
  uint baseY;
  uint tileX;  // the tile's first pixel in the image
  uint tileY;
  uint tileWidth;
  uint tileHeight;
  uint firstSample;
  uint sampleCount;
  uint last;  // 1 in the tile's last dispatch
  uint imageFirst;
  uint imageStride;
  uint pad0;
};

// x the first texel in SL_BINDING_RAY_TEXELS, y width, z height, w wrap and filter.
struct GpuRayTexture {
  uvec4 info;
};

// The render program's counters (SL_BINDING_RAY_STATS).
struct GpuRayStats {
  uint nonFinitePixels;  // pixels whose lighting had a NaN or Inf replaced
  uint pad0;
  uint pad1;
  uint pad2;
};

// One query of the trace entry point: in, origin (w tMin) and direction (w tMax); out, hit = (t or -1
// for a miss, the triangle's barycentrics of its second and third vertex, 0) and ids = (primitive in
// leaf order, instance, 0, 0).
struct GpuRayQuery {
  vec4 origin;
  vec4 direction;
  vec4 hit;
  uvec4 ids;
};

struct GpuRayQueryPush {
  uint base;
  uint count;
  uint anyHit;
  uint pad;
};

#ifdef __cplusplus
static_assert(sizeof(GpuBvhNode) == 32);
static_assert(sizeof(GpuRayPrimitive) == 64);
static_assert(sizeof(GpuRayVertex) == 64);
static_assert(sizeof(GpuRayRecord) == 7 * sizeof(vec4));
static_assert(sizeof(GpuRayFrame) == 2 * sizeof(mat4) + 7 * sizeof(vec4));
static_assert(sizeof(GpuRayQuery) == 64);
static_assert(sizeof(GpuRayDirect) == 16 * 17 * SL_RAY_DIRECT_MAX / 4);
static_assert(sizeof(GpuRayPush) == 12 * sizeof(uint));
}  // namespace shadelab::gpu
#endif
#endif
