// GPU data layouts shared by C++ and GLSL: written once, included by both (std430 / std140 rules;
// every member of a buffer struct is a vec4 or mat4, or one of a run of four 4-byte scalars, so no
// language pads differently, which the static_asserts at the end check on the C++ side).
#ifndef SHADELAB_SHARED_LAYOUT_H
#define SHADELAB_SHARED_LAYOUT_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace shadelab::gpu {
using uint = uint32_t;
using vec4 = glm::vec4;
using mat4 = glm::mat4;
using uvec4 = glm::uvec4;
#endif

// The lights live in a uniform buffer of this many entries (16 KiB, the smallest
// maxUniformBufferRange Vulkan allows): llvmpipe loads uniform buffers at uniform offsets once per
// draw, storage buffers once per pixel and lane.
#define SL_MAX_LIGHTS 256

// Specialisation constant ids of the raster pipelines (docs/architecture.md, "Per-draw data"):
// what every draw of a scene shares is a compile-time constant, so llvmpipe folds it.
#define SL_SPEC_LIGHT_COUNT 0
// 1 when every instance has the same metallic and roughness factors, then those two.
#define SL_SPEC_SHARED_FACTORS 1
#define SL_SPEC_METALLIC 2
#define SL_SPEC_ROUGHNESS 3
// The viewpoint: V at P is normalize(xyz - w P) with (xyz, w) = (camera position, 1) in
// perspective, (direction opposite the view, 0) in orthographic projection.
#define SL_SPEC_VIEWER 4
// Which kinds of light the scene has (SL_LIGHTS_*): the code of a kind it lacks folds away.
#define SL_SPEC_LIGHT_KINDS 15
#define SL_LIGHTS_SPOT 1u    // a spot light
#define SL_LIGHTS_RANGED 2u  // a light with a range (KHR_lights_punctual's window)
// The first SL_MAX_BAKED_LIGHTS lights, as GpuLight's 16 floats each: SL_SPEC_LIGHTS + 16 i + k.
#define SL_SPEC_LIGHTS 16
#define SL_MAX_BAKED_LIGHTS 8
// Per model parameter i: its {map} tag (or SL_MAP_BAKED, SL_MAP_PER_INSTANCE) at SL_SPEC_PARAM_TAGS + i,
// its value's components at SL_SPEC_PARAM_VALUES + 3 i + k when the tag is SL_MAP_BAKED. glslang
// takes ids below 2048, hence the parameter limit.
#define SL_MAX_PARAMS 256
#define SL_SPEC_PARAM_TAGS 256
#define SL_SPEC_PARAM_VALUES 512

// A raster sample whose lighting had a non-finite value replaced adds this to its alpha, which is
// otherwise the sample's weight (1 at one sample per pixel; the pixel's alpha sums its samples'
// weights, within [-4, 12) for every filter); the readback counts the flagged pixels and removes it.
#define SL_ALPHA_NONFINITE 16.0

// Light types in GpuLight.positionType.w.
#define SL_LIGHT_DIRECTIONAL 0
#define SL_LIGHT_POINT 1
#define SL_LIGHT_SPOT 2

// Descriptor bindings of the raster pipelines (set 0); the evaluation pipelines share
// SL_BINDING_BRDF_PARAMS (their own bindings are in eval_layout.h). In the raster pipelines
// SL_BINDING_INSTANCES and SL_BINDING_BRDF_PARAMS are dynamic uniform buffers: each draw's offsets select its instance
// and its parameter set, so the shaders read them at constant offsets.
#define SL_BINDING_FRAME 0
#define SL_BINDING_INSTANCES 1
#define SL_BINDING_LIGHTS 2
#define SL_BINDING_BRDF_PARAMS 3
// Where the loop guard of a user model's code reports (GpuLoopReport), in every pipeline that
// evaluates a model.
#define SL_BINDING_BRDF_LOOPS 4
// A measured model's table (shaders/brdf/merl.glsl, brdf/merl.h), in every pipeline that evaluates
// a model: a storage buffer of floats, a placeholder for analytic models.
#define SL_BINDING_MEASURED 5
// Set 1 of the raster pipelines: the drawn material's textures, bound per draw (lavapipe cannot
// index sampler arrays dynamically).
#define SL_BINDING_BASE_COLOR_TEXTURE 0
#define SL_BINDING_METALLIC_ROUGHNESS_TEXTURE 1
#define SL_BINDING_NORMAL_TEXTURE 2
#define SL_BINDING_EMISSIVE_TEXTURE 3
// Set 2 of the raster pipelines: the drawn mesh's indices and positions (vec3s as floats), from
// which flat shading pulls its face's corners; bound per mesh.
#define SL_BINDING_INDICES 0
#define SL_BINDING_POSITIONS 1

// GpuInstance.indices.z: the material's alpha mode.
#define SL_ALPHA_MODE_OPAQUE 0
#define SL_ALPHA_MODE_MASK 1

struct GpuLight {
  vec4 positionType;    // xyz world position (point, spot), w type
  vec4 directionRange;  // xyz direction the light travels (directional, spot), w range (0: infinite)
  vec4 radiance;        // rgb colour * intensity (W/m^2 directional, W/sr point and spot)
  vec4 cone;            // x cos(outer), y 1 / max(cos(inner) - cos(outer), 1e-4)
};

struct GpuFrame {
  mat4 worldToClip;
  mat4 worldToCamera;
  // The viewpoint as SL_SPEC_VIEWER holds it, read by pipelines that do not bake it (BakePolicy).
  vec4 viewer;
};

// The push constants of both raster stages, the pass's sample: the shift of clip space's x and y
// per unit of w that moves the sample to the pixels' centres, and the sample's weight (its filter
// weight over the sum of all passes'; 1 at one sample per pixel).
struct GpuRasterPush {
  float jitterX;
  float jitterY;
  float weight;
};

struct GpuInstance {
  mat4 objectToWorld;
  mat4 normalToWorld;   // inverse transpose of objectToWorld's upper 3x3, in a mat4; [3][3] -1 where it mirrors, else 1
  vec4 baseColor;       // linear rgba (for alpha and COLOR_0 only; BRDF colours live in params)
  vec4 emissive;        // rgb emitted radiance (the factor; times the emissive texture where there is one)
  vec4 ambient;         // rgb the ambient term k_a I_a, the scene's I_a applied
  // rgb ambient + emissive: all the radiance the lights do not give, where no emissive texture
  // changes it. One value, because on lavapipe every uniform a pixel reads costs (docs/bench.md).
  vec4 unlit;
  uvec4 indices;        // x 1 + the instance's index, y 1 + its material's (0: none), z alpha mode (w unused)
  vec4 material;        // x metallic, y roughness factors, z alpha cutoff, w normal-map scale
  uvec4 textures;       // 1 where the material has a base colour, metallic-roughness, normal, emissive texture
  vec4 optics;          // x transmission, y index of refraction (0: infinite) (the ray tracer's)
};

// What shaders/common/loop_guard.glsl writes when it stops a loop: how many invocations it stopped,
// the lowest id (brdfCompat's loopLines index) of a loop it stopped, and the shader's bound
// (SL_BRDF_LOOP_LIMIT), so the host's message names it without a copy of it. Cleared to {0, ~0u, 0}.
struct GpuLoopReport {
  uint stops;
  uint firstLoop;
  uint limit;
  uint unused;
};

#ifdef __cplusplus
// std140 and std430 agree with C++ where every member is 16 bytes or a multiple; push constants
// (std430) where every member is 4.
static_assert(sizeof(GpuLight) == 4 * sizeof(vec4) && alignof(GpuLight) <= 16);
static_assert(sizeof(GpuFrame) == 2 * sizeof(mat4) + sizeof(vec4));
static_assert(sizeof(GpuInstance) == 2 * sizeof(mat4) + 8 * sizeof(vec4));
static_assert(sizeof(GpuRasterPush) == 3 * sizeof(uint));
static_assert(sizeof(GpuLoopReport) == 4 * sizeof(uint));
}  // namespace shadelab::gpu
#endif
#endif
