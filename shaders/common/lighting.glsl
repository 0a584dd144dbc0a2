// The lighting loop shared by every shading frequency: sums BRDF * radiance * (N.L) over the
// scene's punctual lights, adds the lecture's ambient term k_a * I_a and emission.
// Expects the model's `vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)` to be defined first.
// Names here carry an `sl` prefix because user .brdf code shares this compilation unit.
#ifndef SHADELAB_LIGHTING_GLSL
#define SHADELAB_LIGHTING_GLSL

layout(std140, set = 0, binding = BINDING_FRAME) uniform SlFrameBlock { GpuFrame slFrame; };
layout(std140, set = 0, binding = BINDING_LIGHTS) uniform SlLightBlock { GpuLight slLights[SL_MAX_LIGHTS]; };
// The scene's light count, a specialisation constant: with a constant trip count llvmpipe unrolls
// the loop and reads every light at a constant offset, once per draw instead of per pixel.
layout(constant_id = SL_SPEC_LIGHT_COUNT) const uint slLightCount = 0u;
// The first lights' types and whether they have a range, so their branches fold too.
layout(constant_id = SL_SPEC_LIGHT_KINDS) const uint slLightKinds = 0u;

// Set by slShade when it replaced a non-finite value; the raster shaders flag the pixel with it.
bool slNonFiniteReplaced = false;

vec3 slNormalizeOr(vec3 v, vec3 fallback)
{
  float len2 = dot(v, v);
  return len2 > 1e-30 ? v * inversesqrt(len2) : fallback;
}

float slWindow(float r2)
{
  float w = clamp(1.0 - r2 * r2, 0.0, 1.0);
  return w * w;
}

bool slIsFinite(vec3 v) { return !any(isnan(v)) && !any(isinf(v)); }

// Unit vector from the surface towards the viewer.
vec3 slViewDirection(vec3 P)
{
  return slFrame.cameraPosition.w > 0.5 ? slNormalizeOr(slFrame.cameraPosition.xyz - P, -slFrame.cameraForward.xyz)
                                        : -slFrame.cameraForward.xyz;
}

// Radiance-like factor E arriving at P from light i (so that L_o = f_r * E * N.L) and the unit
// direction L towards the light. KHR_lights_punctual: inverse-square falloff with the smooth range
// window (1 - (d/range)^4)^2, spot cone with a squared linear ramp in cos between outer and inner.
vec3 slIncident(GpuLight light, uint kind, vec3 P, out vec3 L)
{
  int type = kind == 0u ? int(light.positionType.w) : int((kind - 1u) % 3u);
  bool ranged = kind == 0u ? light.directionRange.w > 0.0 : kind > 3u;
  if (type == LIGHT_DIRECTIONAL) {
    L = -light.directionRange.xyz;
    return light.radiance.rgb;
  }
  vec3 d = light.positionType.xyz - P;
  float dist2 = max(dot(d, d), 1e-8);
  L = d * inversesqrt(dist2);
  float attenuation = 1.0 / dist2;
  float range = light.directionRange.w;
  if (ranged) {
    float r = dist2 / (range * range);  // (d/range)^2
    attenuation *= slWindow(r);
  }
  if (type == LIGHT_SPOT) {
    float t = clamp((dot(light.directionRange.xyz, -L) - light.cone.x) * light.cone.y, 0.0, 1.0);
    attenuation *= t * t;
  }
  return light.radiance.rgb * attenuation;
}

// Outgoing radiance at P. N, X, Y: unit shading normal, tangent, bitangent. Non-finite BRDF values
// are replaced by 0 and slNonFiniteReplaced is set, so no NaN reaches the image.
vec3 slShade(vec3 P, vec3 N, vec3 X, vec3 Y, vec3 ambientReflectance, vec3 emitted)
{
  vec3 V = slViewDirection(P);
  vec3 sum = ambientReflectance * slFrame.ambientLight.rgb + emitted;
  bool nonFinite = false;
  // Seen from behind its shading normal the surface reflects nothing but the ambient term.
  if (dot(N, V) > 0.0) {
    for (uint i = 0u; i < slLightCount; ++i) {
      vec3 L;
      uint kind = i < SL_LIGHT_KINDS_KNOWN ? (slLightKinds >> (SL_LIGHT_KIND_BITS * i)) & ((1u << SL_LIGHT_KIND_BITS) - 1u) : 0u;
      vec3 E = slIncident(slLights[i], kind, P, L);
      float NdotL = dot(N, L);
      if (NdotL <= 0.0)
        continue;
      vec3 contribution = BRDF(L, V, N, X, Y) * E * NdotL;
      if (!slIsFinite(contribution)) {
        nonFinite = true;
        continue;
      }
      sum += contribution;
    }
  }
  if (!slIsFinite(sum)) {
    nonFinite = true;
    sum = vec3(0.0);
  }
  slNonFiniteReplaced = slNonFiniteReplaced || nonFinite;
  return sum;
}

#endif
