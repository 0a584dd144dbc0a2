#version 460
// The environment's sampling distribution, built on the device (docs/lighting.md): the function is
// the radiance's luminance (negative channels as 0) times sin(theta) of each row's centre, the
// equirectangular map's solid angle. Pass 0, one invocation a row: the row's CDF and integral.
// Pass 1, one invocation: the marginal CDF over the rows and the whole integral. A row (or map)
// whose function is 0 everywhere gets a uniform CDF: sampling it then picks uniformly, and its
// density is 0 where the marginal gives it no probability.
#include "common/env_layout.h"
layout(local_size_x = SL_ENV_LOCAL_SIZE) in;
#include "common/math.glsl"

layout(std430, set = 0, binding = SL_BINDING_ENV_RADIANCE) readonly buffer SlEnvRadiance { vec4 slEnvRadiance[]; };
layout(std430, set = 0, binding = SL_BINDING_ENV_CONDITIONAL) buffer SlEnvConditional { float slEnvConditional[]; };
layout(std430, set = 0, binding = SL_BINDING_ENV_MARGINAL) buffer SlEnvMarginal { float slEnvMarginal[]; };
layout(push_constant) uniform SlEnvPushBlock { GpuEnvPush slPush; };

void main()
{
  uint W = slPush.width, H = slPush.height;
  uint i = slPush.first + gl_GlobalInvocationID.x;
  if (slPush.pass == 0u) {
    if (i >= H)
      return;
    float t = (float(i) + 0.5) / float(H);
    float s = sin(SL_PI * min(t, 1.0 - t));
    uint first = i * (W + 1u);
    float sum = 0.0;
    slEnvConditional[first] = 0.0;
    for (uint x = 0u; x < W; ++x) {
      vec3 c = max(slEnvRadiance[i * W + x].rgb, vec3(0.0));
      sum += dot(c, vec3(0.2126, 0.7152, 0.0722)) * s;
      slEnvConditional[first + x + 1u] = sum;
    }
    for (uint x = 1u; x <= W; ++x)
      slEnvConditional[first + x] = sum > 0.0 ? slEnvConditional[first + x] / sum : float(x) / float(W);
    slEnvConditional[first + W] = 1.0;
    slEnvMarginal[H + 1u + i] = sum / float(W);
    return;
  }
  if (i != 0u)
    return;
  float sum = 0.0;
  slEnvMarginal[0] = 0.0;
  for (uint y = 0u; y < H; ++y) {
    sum += slEnvMarginal[H + 1u + y];
    slEnvMarginal[y + 1u] = sum;
  }
  for (uint y = 1u; y <= H; ++y)
    slEnvMarginal[y] = sum > 0.0 ? slEnvMarginal[y] / sum : float(y) / float(H);
  slEnvMarginal[H] = 1.0;
  slEnvMarginal[2u * H + 1u] = sum / float(H);
}
