#version 460
// The environment distribution's sampling entry point, for tests and tools: each query's u to a
// point of the unit square and its densities (common/env_sampling.glsl).
#include "common/env_layout.h"
layout(local_size_x = SL_ENV_LOCAL_SIZE) in;

layout(std430, set = 0, binding = SL_BINDING_ENV_CONDITIONAL) readonly buffer SlEnvConditional { float slEnvConditional[]; };
layout(std430, set = 0, binding = SL_BINDING_ENV_MARGINAL) readonly buffer SlEnvMarginal { float slEnvMarginal[]; };
layout(std430, set = 0, binding = SL_BINDING_ENV_QUERIES) buffer SlEnvQueries { GpuEnvQuery slQueries[]; };
layout(push_constant) uniform SlEnvPushBlock { GpuEnvPush slPush; };
#include "common/env_sampling.glsl"

void main()
{
  uint i = slPush.first + gl_GlobalInvocationID.x;
  if (i >= slPush.pass)
    return;
  float pdf;
  vec2 p = slSampleEnvironment(slQueries[i].u.xy, slPush.width, slPush.height, pdf);
  slQueries[i].result = vec4(p, pdf, slEnvSolidAnglePdf(pdf, p.y));
}
