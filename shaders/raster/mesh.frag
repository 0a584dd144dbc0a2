#version 460
// The one fragment shader of every raster variant (raster/variants.glsl). Phong: re-normalise the
// interpolated normal, apply the normal map and light the pixel. Gouraud and flat: output the
// interpolated (or the face's) radiance. All: alpha-mask cut-outs.
#include "raster/variants.glsl"
#include "common/shared_layout.h"
// Before the model's code, so that macros a model defines do not reach it (lighting.glsl uses it).
#include "common/math.glsl"
#include "sl_brdf_model.glsl"
#include "common/lighting.glsl"

#include "raster/bindings.glsl"
#include "raster/material.glsl"

#if SL_SHADING == SL_SHADING_PHONG
layout(location = 0) SL_VARYING in vec3 vWorldPosition;
layout(location = 1) SL_VARYING in vec3 vNormal;
#if SL_NEEDS_TANGENT
layout(location = 2) SL_VARYING in vec4 vTangent;
#endif
#if SL_NEEDS_UV
layout(location = 3) SL_VARYING in vec2 vUv;
#endif
#if SL_NEEDS_COLOR
layout(location = 4) SL_VARYING in vec4 vColor;
#endif
#else
layout(location = 0) SL_VARYING in vec3 vRadiance;
layout(location = 1) SL_VARYING in vec3 vNormal;
layout(location = 2) SL_VARYING in float vNonFinite;
#if SL_DOUBLE_SIDED
layout(location = 5) SL_VARYING in vec4 vBack;  // the back of a double-sided face
#endif
#if SL_NEEDS_UV
layout(location = 3) SL_VARYING in vec2 vUv;
#endif
#if SL_NEEDS_COLOR
layout(location = 4) SL_VARYING in vec4 vColor;
#endif
#endif

layout(location = 0) out vec4 outRadiance;
#if !SL_ALPHA_MASK
layout(early_fragment_tests) in;
#endif

// What the pass's sample adds to the pixel: its weighted value, and its weight as coverage plus the
// non-finite flag (SL_ALPHA_NONFINITE).
vec4 slSampleValue(vec3 value, bool nonFinite)
{
  return vec4(value * slPush.weight, slPush.weight + (nonFinite ? SL_ALPHA_NONFINITE : 0.0));
}

void main()
{
  GpuInstance inst = slInstance;
#if SL_MATERIAL_INPUTS
  vec4 baseColor = slBaseColor(inst, vUv, vColor);
#else
  vec4 baseColor = inst.baseColor;
#endif
#if SL_ALPHA_MASK
  if (inst.indices.z == SL_ALPHA_MODE_MASK && baseColor.a < inst.material.z)
    discard;
#endif
#if SL_OUTPUT == SL_OUTPUT_UV
  outRadiance = slSampleValue(vec3(vUv, 0.0), false);
#elif SL_OUTPUT == SL_OUTPUT_NORMAL
  outRadiance = slSampleValue(slNormalizeOr(vNormal, vec3(0.0)) * 0.5 + 0.5, false);
#elif SL_SHADING == SL_SHADING_PHONG
  vec3 N = slNormalizeOr(vNormal, vec3(0.0, 0.0, 1.0));
#if SL_DOUBLE_SIDED
  if (!gl_FrontFacing)
    N = -N;  // the back of a double-sided surface
#endif
#if SL_NEEDS_TANGENT
  vec3 T = vTangent.xyz;
  vec3 X = slTangentAlong(N, T);
  vec3 Y = cross(N, X) * (vTangent.w < 0.0 ? -1.0 : 1.0);
#else
  const vec3 X = vec3(0.0), Y = vec3(0.0);  // nothing reads them
#endif
#if SL_MATERIAL_INPUTS
#if SL_NEEDS_TANGENT
  N = slMappedNormal(inst, vUv, N, X, Y);
  X = slNormalizeOr(X - N * dot(N, X), X);
  Y = cross(N, X) * (vTangent.w < 0.0 ? -1.0 : 1.0);
#endif
  slSetMaterial(inst, vUv, baseColor);
  vec3 unlit = slUnlit(inst, vUv);
#else
  slMaterial = SlMaterialPoint(baseColor.rgb, slFactors(inst).x, slFactors(inst).y);
  vec3 unlit = inst.unlit.rgb;
#endif
  slLoadBrdfParams(0u);  // the draw's parameter set (dynamic offset)
  outRadiance = slSampleValue(slShade(vWorldPosition, N, X, Y, unlit), slNonFiniteReplaced);
#else
  vec3 radiance = vRadiance;
  float nonFinite = vNonFinite;
#if SL_DOUBLE_SIDED
  if (!gl_FrontFacing) {
    radiance = vBack.rgb;
    nonFinite = vBack.w;
  }
#endif
  outRadiance = slSampleValue(radiance, nonFinite > 0.0);
#endif
}
