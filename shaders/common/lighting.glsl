// The lighting loop shared by every shading frequency: sums BRDF * radiance * (N.L) over the
// scene's punctual lights, adds the ambient term k_a * I_a and emission (docs/brdfs.md, "Ambient").
// Expects the model's `vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)` to be defined first.
// Names here carry an `sl` prefix because user .brdf code shares this compilation unit.
#ifndef SL_LIGHTING_GLSL
#define SL_LIGHTING_GLSL

#include "common/math.glsl"

layout(std140, set = 0, binding = SL_BINDING_FRAME) uniform SlFrameBlock { GpuFrame slFrame; };
layout(std140, set = 0, binding = SL_BINDING_LIGHTS) uniform SlLightBlock { GpuLight slLights[SL_MAX_LIGHTS]; };
// The scene's light count and the kinds of light it has (SL_LIGHTS_*), specialisation constants.
layout(constant_id = SL_SPEC_LIGHT_COUNT) const uint slLightCount = 0u;
layout(constant_id = SL_SPEC_LIGHT_KINDS) const uint slLightKinds = SL_LIGHTS_SPOT | SL_LIGHTS_RANGED;

// The first SL_BAKED_LIGHTS lights (a define, at most SL_MAX_BAKED_LIGHTS: slShade inlines the model
// once per baked light, so only as many as the scene has) are specialisation constants too
// (SL_SPEC_LIGHTS + 16 i + k, in GpuLight's order), so llvmpipe folds their type's branches and
// their arithmetic as if they were written into the shader; the rest are read from the buffer.
#ifndef SL_BAKED_LIGHTS
#define SL_BAKED_LIGHTS 0
#endif
#define SL_BAKED_FLOAT(i, k) layout(constant_id = SL_SPEC_LIGHTS + 16 * i + k) const float slBakedLight##i##_##k = 0.0;
#define SL_BAKED_VEC4(i, a, b, c, d) vec4(slBakedLight##i##_##a, slBakedLight##i##_##b, slBakedLight##i##_##c, slBakedLight##i##_##d)
#define SL_BAKED_LIGHT(i)                                                                                       \
  SL_BAKED_FLOAT(i, 0) SL_BAKED_FLOAT(i, 1) SL_BAKED_FLOAT(i, 2) SL_BAKED_FLOAT(i, 3)                           \
  SL_BAKED_FLOAT(i, 4) SL_BAKED_FLOAT(i, 5) SL_BAKED_FLOAT(i, 6) SL_BAKED_FLOAT(i, 7)                           \
  SL_BAKED_FLOAT(i, 8) SL_BAKED_FLOAT(i, 9) SL_BAKED_FLOAT(i, 10) SL_BAKED_FLOAT(i, 11)                         \
  SL_BAKED_FLOAT(i, 12) SL_BAKED_FLOAT(i, 13) SL_BAKED_FLOAT(i, 14) SL_BAKED_FLOAT(i, 15)                       \
  GpuLight slBakedLight##i()                                                                                    \
  {                                                                                                             \
    return GpuLight(SL_BAKED_VEC4(i, 0, 1, 2, 3), SL_BAKED_VEC4(i, 4, 5, 6, 7), SL_BAKED_VEC4(i, 8, 9, 10, 11), \
                    SL_BAKED_VEC4(i, 12, 13, 14, 15));                                                          \
  }
#if SL_BAKED_LIGHTS > 0
SL_BAKED_LIGHT(0)
#endif
#if SL_BAKED_LIGHTS > 1
SL_BAKED_LIGHT(1)
#endif
#if SL_BAKED_LIGHTS > 2
SL_BAKED_LIGHT(2)
#endif
#if SL_BAKED_LIGHTS > 3
SL_BAKED_LIGHT(3)
#endif
#if SL_BAKED_LIGHTS > 4
SL_BAKED_LIGHT(4)
#endif
#if SL_BAKED_LIGHTS > 5
SL_BAKED_LIGHT(5)
#endif
#if SL_BAKED_LIGHTS > 6
SL_BAKED_LIGHT(6)
#endif
#if SL_BAKED_LIGHTS > 7
SL_BAKED_LIGHT(7)
#endif
#if SL_MAX_BAKED_LIGHTS != 8 || SL_BAKED_LIGHTS > SL_MAX_BAKED_LIGHTS
#error "lighting.glsl bakes up to 8 lights"
#endif

// Set by slShade when it replaced a non-finite value; the raster shaders flag the pixel with it.
bool slNonFiniteReplaced = false;

float slWindow(float r2)
{
  float w = clamp(1.0 - r2 * r2, 0.0, 1.0);
  return w * w;
}

// The viewpoint: specialisation constants where the pipeline bakes it (SL_BAKED_VIEWER, on
// lavapipe, where every uniform a pixel reads costs; docs/bench.md), else the frame block's.
#ifndef SL_BAKED_VIEWER
#define SL_BAKED_VIEWER 0
#endif
#if SL_BAKED_VIEWER
layout(constant_id = SL_SPEC_VIEWER + 0) const float slViewerX = 0.0;
layout(constant_id = SL_SPEC_VIEWER + 1) const float slViewerY = 0.0;
layout(constant_id = SL_SPEC_VIEWER + 2) const float slViewerZ = 1.0;
layout(constant_id = SL_SPEC_VIEWER + 3) const float slViewerW = 0.0;
#endif

// Unit vector from the surface towards the viewer, one formula for both projections (a select on
// the camera type would run both sides per pixel). At the eye itself it is 0, which lights nothing.
vec3 slViewDirection(vec3 P)
{
#if SL_BAKED_VIEWER
  vec3 d = vec3(slViewerX, slViewerY, slViewerZ) - slViewerW * P;
#else
  vec3 d = slFrame.viewer.xyz - slFrame.viewer.w * P;
#endif
  return d * inversesqrt(max(dot(d, d), 1e-30));
}

// Radiance-like factor E arriving at P from light i (so that L_o = f_r * E * N.L) and the unit
// direction L towards the light. KHR_lights_punctual: inverse-square falloff with the smooth range
// window (1 - (d/range)^4)^2, spot cone with a squared linear ramp in cos between outer and inner.
vec3 slIncident(GpuLight light, vec3 P, out vec3 L)
{
  int type = int(light.positionType.w);
  if (type == SL_LIGHT_DIRECTIONAL) {
    L = -light.directionRange.xyz;
    return light.radiance.rgb;
  }
  vec3 d = light.positionType.xyz - P;
  float dist2 = max(dot(d, d), 1e-8);
  L = d * inversesqrt(dist2);
  float attenuation = 1.0 / dist2;
  float range = light.directionRange.w;
  if ((slLightKinds & SL_LIGHTS_RANGED) != 0u && range > 0.0) {
    float r = dist2 / (range * range);  // (d/range)^2
    attenuation *= slWindow(r);
  }
  if ((slLightKinds & SL_LIGHTS_SPOT) != 0u && type == SL_LIGHT_SPOT) {
    float t = clamp((dot(light.directionRange.xyz, -L) - light.cone.x) * light.cone.y, 0.0, 1.0);
    attenuation *= t * t;
  }
  return light.radiance.rgb * attenuation;
}

// The ray tracer (SL_SHADOW_RAYS 1) defines whether light reaches P from direction L: its shadow ray.
#ifndef SL_SHADOW_RAYS
#define SL_SHADOW_RAYS 0
#endif
#if SL_SHADOW_RAYS
bool slLightVisible(GpuLight light, vec3 P, vec3 L);
// The index of the light slLightVisible is asked about.
uint slShadowLight = 0u;
#endif

// Adds light's contribution to sum. Not tested for NaN and Inf here: slShade tests the total once.
void slAddLight(GpuLight light, vec3 P, vec3 N, vec3 V, vec3 X, vec3 Y, inout vec3 sum)
{
  vec3 L;
  vec3 E = slIncident(light, P, L);
  float NdotL = dot(N, L);
  if (NdotL <= 0.0)
    return;
#if SL_SHADOW_RAYS
  if (!slLightVisible(light, P, L))
    return;
#endif
  sum += BRDF(L, V, N, X, Y) * E * NdotL;
}

// Outgoing radiance at P towards V: `unlit` (the ambient term k_a I_a plus emission) and the lights.
// N, X, Y: unit shading normal, tangent, bitangent. Where the lights give a NaN or an Inf, the
// point keeps only `unlit` (the scene's finite factors) and slNonFiniteReplaced is set, so no NaN
// reaches the image.
vec3 slShadeToward(vec3 P, vec3 N, vec3 X, vec3 Y, vec3 V, vec3 unlit)
{
  vec3 lit = vec3(0.0);
  // Seen from behind its shading normal the surface reflects nothing but the ambient term.
  if (dot(N, V) > 0.0) {
    // The baked lights one by one (preprocessed out beyond SL_BAKED_LIGHTS: glslang emits the
    // code of a constant-false branch), then the rest from the buffer.
#define SL_ADD_BAKED(i) slAddLight(slBakedLight##i(), P, N, V, X, Y, lit);
#if SL_BAKED_LIGHTS > 0
    SL_ADD_BAKED(0)
#endif
#if SL_BAKED_LIGHTS > 1
    SL_ADD_BAKED(1)
#endif
#if SL_BAKED_LIGHTS > 2
    SL_ADD_BAKED(2)
#endif
#if SL_BAKED_LIGHTS > 3
    SL_ADD_BAKED(3)
#endif
#if SL_BAKED_LIGHTS > 4
    SL_ADD_BAKED(4)
#endif
#if SL_BAKED_LIGHTS > 5
    SL_ADD_BAKED(5)
#endif
#if SL_BAKED_LIGHTS > 6
    SL_ADD_BAKED(6)
#endif
#if SL_BAKED_LIGHTS > 7
    SL_ADD_BAKED(7)
#endif
    for (uint i = SL_BAKED_LIGHTS; i < slLightCount; ++i) {
#if SL_SHADOW_RAYS
      slShadowLight = i;
#endif
      slAddLight(slLights[i], P, N, V, X, Y, lit);
    }
  }
  // One test per point, not one per light, and the ambient term added after it: on lavapipe each
  // test and branch costs more than its arithmetic (docs/bench.md).
  bool nonFinite = false;
  if (!slIsFinite(lit)) {
    nonFinite = true;
    lit = vec3(0.0);
  }
  slNonFiniteReplaced = slNonFiniteReplaced || nonFinite;
  return unlit + lit;
}

// The same towards the viewer (the raster path).
vec3 slShade(vec3 P, vec3 N, vec3 X, vec3 Y, vec3 unlit) { return slShadeToward(P, N, X, Y, slViewDirection(P), unlit); }

#endif
