// The environment map's sampling distribution (render/env_distribution.cpp,
// compute/env_distribution.comp, compute/env_sample.comp), shared by C++ and GLSL: uint and vec4
// members only, so std430 and C++ agree (docs/lighting.md, "The environment's distribution").
#ifndef SHADELAB_ENV_LAYOUT_H
#define SHADELAB_ENV_LAYOUT_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace shadelab::gpu {
using uint = uint32_t;
using vec4 = glm::vec4;
#endif

#define SL_ENV_LOCAL_SIZE 64

// Set 0 of both programs: the equirectangular radiance (vec4 per texel, rows from the top, +y up);
// per row the CDF of its texels (width + 1 floats a row, 0 to 1); the marginal CDF over the rows
// (height + 1 floats), then each row's integral (height floats), then the whole function's
// integral over the unit square (1 float); and the sampling program's queries.
#define SL_BINDING_ENV_RADIANCE 0
#define SL_BINDING_ENV_CONDITIONAL 1
#define SL_BINDING_ENV_MARGINAL 2
#define SL_BINDING_ENV_QUERIES 3

// Pass 0 builds each row's CDF (one invocation a row), pass 1 the marginal (one invocation).
struct GpuEnvPush {
  uint first;  // global index of this dispatch's first invocation (ComputeProgram::dispatch)
  uint width;
  uint height;
  uint pass;  // the distribution's; the sampling program's query count
};

// In: u in xy. Out: the sampled point of the unit square in xy, its density there in z, and over
// solid angle (the equirectangular map's) in w.
struct GpuEnvQuery {
  vec4 u;
  vec4 result;
};

#ifdef __cplusplus
static_assert(sizeof(GpuEnvPush) == 16);
static_assert(sizeof(GpuEnvQuery) == 32);
}  // namespace shadelab::gpu
#endif
#endif
