#version 460
// The auxiliary layers of a raster render (--aov, render/aov.h): at each pass's sample, the visible
// surface's world position and camera-space depth, its shading normal (interpolated, the normal map
// applied), the material's base colour, uv, and its ids, weighted like the radiance (mesh.frag)
// except the ids, which the last pass (the sample nearest the centre) writes. Drawn with the Phong
// variant's vertex stage, which passes the surface on unlit.
#include "raster/variants.glsl"
#include "common/shared_layout.h"
#include "common/math.glsl"
#include "sl_brdf_model.glsl"
#include "common/lighting.glsl"

#include "raster/bindings.glsl"
#include "raster/material.glsl"

layout(location = 0) SL_VARYING in vec3 vWorldPosition;
layout(location = 1) SL_VARYING in vec3 vNormal;
#if SL_NEEDS_TANGENT
layout(location = 2) SL_VARYING in vec4 vTangent;
#endif
layout(location = 3) SL_VARYING in vec2 vUv;
layout(location = 4) SL_VARYING in vec4 vColor;

layout(location = 0) out vec4 outPositionDepth;
layout(location = 1) out vec4 outNormalU;
layout(location = 2) out vec4 outAlbedoV;
layout(location = 3) out uvec2 outIds;
#if !SL_ALPHA_MASK
layout(early_fragment_tests) in;
#endif

void main()
{
  GpuInstance inst = slInstance;
  vec4 baseColor = slBaseColor(inst, vUv, vColor);
#if SL_ALPHA_MASK
  if (inst.indices.z == SL_ALPHA_MODE_MASK && baseColor.a < inst.material.z)
    discard;
#endif
  vec3 N = slNormalizeOr(vNormal, vec3(0.0, 0.0, 1.0));
#if SL_DOUBLE_SIDED
  if (!gl_FrontFacing)
    N = -N;
#endif
#if SL_NEEDS_TANGENT
  vec3 X = slTangentAlong(N, vTangent.xyz);
  vec3 Y = cross(N, X) * (vTangent.w < 0.0 ? -1.0 : 1.0);
  N = slMappedNormal(inst, vUv, N, X, Y);
#endif
  float depth = -(slFrame.worldToCamera * vec4(vWorldPosition, 1.0)).z;
  float w = slPush.weight;
  outPositionDepth = vec4(vWorldPosition, depth) * w;
  outNormalU = vec4(N, vUv.x) * w;
  outAlbedoV = vec4(baseColor.rgb, vUv.y) * w;
  outIds = inst.indices.xy;
}
