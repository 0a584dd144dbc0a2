#version 460
// The one vertex shader of every raster variant (raster/variants.glsl). Phong: pass the surface
// frame on. Gouraud: light the vertex. Flat: light the face's centroid with its geometric normal,
// identically in all three vertices (vertex pulling with gl_VertexIndex / 3 as the face).
#define SL_VERTEX_STAGE
#include "raster/variants.glsl"
#include "common/shared_layout.h"
// Before the model's code, so that macros a model defines do not reach it (lighting.glsl uses it).
#include "common/math.glsl"
#include "sl_brdf_model.glsl"
#include "common/lighting.glsl"

#include "raster/bindings.glsl"
#include "raster/material.glsl"

#if SL_SHADING == SL_SHADING_FLAT
layout(std430, set = 2, binding = SL_BINDING_INDICES) readonly buffer SlIndexBlock { uint slIndices[]; };
layout(std430, set = 2, binding = SL_BINDING_POSITIONS) readonly buffer SlPositionBlock { float slPositionFloats[]; };

// Object-space position of the draw's v-th vertex, pulled through the mesh's index stream.
vec3 slFlatPosition(uint v)
{
  uint base = slIndices[v] * 3u;
  return vec3(slPositionFloats[base], slPositionFloats[base + 1u], slPositionFloats[base + 2u]);
}
#else
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inTangent;
layout(location = 3) in vec2 inUv;
layout(location = 4) in vec4 inColor;
#endif

#if SL_SHADING == SL_SHADING_PHONG
layout(location = 0) SL_VARYING out vec3 vWorldPosition;
layout(location = 1) SL_VARYING out vec3 vNormal;
#if SL_NEEDS_TANGENT
layout(location = 2) SL_VARYING out vec4 vTangent;
#endif
#if SL_NEEDS_UV
layout(location = 3) SL_VARYING out vec2 vUv;
#endif
#if SL_NEEDS_COLOR
layout(location = 4) SL_VARYING out vec4 vColor;
#endif
#else
layout(location = 0) SL_VARYING out vec3 vRadiance;
layout(location = 1) SL_VARYING out vec3 vNormal;
// 1 where the vertex's lighting had a non-finite value replaced: interpolated, so every pixel of a
// triangle with such a corner is flagged.
layout(location = 2) SL_VARYING out float vNonFinite;
#if SL_DOUBLE_SIDED
// The same for the back of a double-sided face, lit with the flipped normal (rgb, w the flag); the
// fragment shader picks by gl_FrontFacing, which a vertex cannot know.
layout(location = 5) SL_VARYING out vec4 vBack;
#endif
#if SL_NEEDS_UV
layout(location = 3) SL_VARYING out vec2 vUv;
#endif
#if SL_NEEDS_COLOR
layout(location = 4) SL_VARYING out vec4 vColor;
#endif
#endif

#if SL_SHADING != SL_SHADING_PHONG
// Lights the vertex at P into vRadiance and vNonFinite, and where surfaces are double-sided its
// back too (the flipped normal and bitangent) into vBack.
void slLightVertex(vec3 P, vec3 N, vec3 X, vec3 Y, vec3 unlit)
{
  vRadiance = slShade(P, N, X, Y, unlit);
  vNonFinite = slNonFiniteReplaced ? 1.0 : 0.0;
#if SL_DOUBLE_SIDED
  slNonFiniteReplaced = false;
  vBack = vec4(slShade(P, -N, X, -Y, unlit), slNonFiniteReplaced ? 1.0 : 0.0);
#endif
}
#endif

void main()
{
  GpuInstance inst = slInstance;
  mat3 normalToWorld = mat3(inst.normalToWorld);

#if SL_SHADING == SL_SHADING_FLAT
  // A face has one material value: the factors (textures would need a point to sample). Each
  // corner pulls the face's three positions and computes its centroid and geometric normal by
  // the same instructions, so all three light the same point with the same normal.
  uint corner = uint(gl_VertexIndex), first = corner - corner % 3u;
  vec3 p0 = slFlatPosition(first), p1 = slFlatPosition(first + 1u), p2 = slFlatPosition(first + 2u);
  vec3 position = corner == first ? p0 : corner == first + 1u ? p1 : p2;
  vec3 center = vec3(inst.objectToWorld * vec4((p0 + p1 + p2) / 3.0, 1.0));
  vec3 faceNormal = slNormalizeOr(cross(p1 - p0, p2 - p0), vec3(0.0, 0.0, 1.0));
  vec3 N = slNormalizeOr(normalToWorld * faceNormal, vec3(0.0, 0.0, 1.0));
  // Any tangent frame around the face normal: a flat face has no preferred direction.
  vec3 X = slNormalizeOr(cross(abs(N.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0), N), vec3(1.0, 0.0, 0.0));
  vec3 Y = cross(N, X);
  slMaterial = SlMaterialPoint(inst.baseColor.rgb, slFactors(inst).x, slFactors(inst).y);
  slLoadBrdfParams(0u);  // the draw's parameter set (dynamic offset)
  slLightVertex(center, N, X, Y, inst.unlit.rgb);
  vNormal = N;
#if SL_NEEDS_UV
  vUv = vec2(0.0);
#endif
#if SL_NEEDS_COLOR
  vColor = vec4(1.0);
#endif
  gl_Position = slFrame.worldToClip * (inst.objectToWorld * vec4(position, 1.0));
#else
  vec3 worldPosition = vec3(inst.objectToWorld * vec4(inPosition, 1.0));
  vec3 N = slNormalizeOr(normalToWorld * inNormal, vec3(0.0, 0.0, 1.0));
  vec3 T = mat3(inst.objectToWorld) * inTangent.xyz;
  // The bitangent is cross(N, T) times the tangent's w in object space; a mirroring transform turns
  // the cross product in world space, so the sign takes the determinant's too.
  float bitangentSign = (inTangent.w < 0.0 ? -1.0 : 1.0) * inst.normalToWorld[3][3];
  gl_Position = slFrame.worldToClip * vec4(worldPosition, 1.0);
#if SL_NEEDS_UV
  vUv = inUv;
#endif
#if SL_NEEDS_COLOR
  vColor = inColor;
#endif
#if SL_SHADING == SL_SHADING_PHONG
  vWorldPosition = worldPosition;
  vNormal = N;
#if SL_NEEDS_TANGENT
  vTangent = vec4(T, bitangentSign);
#endif
#else
  vec3 X = slTangentAlong(N, T);
  vec3 Y = cross(N, X) * bitangentSign;
#if SL_MATERIAL_INPUTS
  slSetMaterial(inst, inUv, slBaseColor(inst, inUv, inColor));
  vec3 unlit = slUnlit(inst, inUv);
#else
  slMaterial = SlMaterialPoint(inst.baseColor.rgb, slFactors(inst).x, slFactors(inst).y);
  vec3 unlit = inst.unlit.rgb;
#endif
  slLoadBrdfParams(0u);  // the draw's parameter set (dynamic offset)
  slLightVertex(worldPosition, N, X, Y, unlit);
  vNormal = N;
#endif
#endif
  // The pass's sub-pixel sample (GpuRasterPush): lighting stays where it is, coverage moves.
  gl_Position.xy += vec2(slPush.jitterX, slPush.jitterY) * gl_Position.w;
}
