#version 460
#if SL_RAY_PACKETS
#extension GL_KHR_shader_subgroup_vote : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#endif
// The Whitted ray tracer (docs/raytrace.md): camera rays through the pixel's samples, the local term
// from the model's BRDF through the raster path's lighting loop (common/lighting.glsl) with a shadow
// ray per light, and a mirror ray weighted by Fresnel's reflectance up to the maximum depth.
#include "common/shared_layout.h"
#include "common/ray_layout.h"
layout(local_size_x = SL_RAY_LOCAL_SIZE_X, local_size_y = SL_RAY_LOCAL_SIZE_Y) in;
#define SL_SHADOW_RAYS 1
#ifndef SL_RAY_FLAT_TRIANGLES
#define SL_RAY_FLAT_TRIANGLES 0
#endif
// The traversal's loops take up to half of lavapipe's 65535 (samplesPerDispatch in ray_tracer.cpp):
// a model's loops get the other half.
#define SL_BRDF_LOOP_LIMIT 32000u
#define SL_BRDF_PARAMS_TEXELS
#include "common/math.glsl"
#include "sl_brdf_model.glsl"
#include "common/lighting.glsl"
#include "common/fresnel.glsl"
#include "common/pixel_sampling.h"
layout(constant_id = SL_SPEC_RAY_SHADOW_KINDS) const uint slRayShadowKinds = SL_RAY_SHADOW_SPHERES | SL_RAY_SHADOW_TRIANGLES;
#define SL_RAY_SHADOW_KINDS slRayShadowKinds
#include "ray/intersect.glsl"
#include "ray/textures.glsl"
#define SL_RAY_TEXTURES 1
#include "raster/material.glsl"

layout(std140, set = 0, binding = SL_BINDING_RAY_FRAME) uniform SlRayFrameBlock { GpuRayFrame slRay; };
// The instances and the vertices as texels (vec4s): llvmpipe fetches a texel for all lanes in one
// call, where it loads a storage buffer component by component, lane by lane.
layout(set = 0, binding = SL_BINDING_INSTANCES) uniform samplerBuffer slInstanceTexels;
layout(set = 0, binding = SL_BINDING_RAY_INSTANCE_UINTS) uniform usamplerBuffer slInstanceUintTexels;
layout(set = 0, binding = SL_BINDING_RAY_VERTICES) uniform samplerBuffer slVertexTexels;
layout(std430, set = 0, binding = SL_BINDING_RAY_ACCUM) buffer SlAccumBlock { vec4 slAccum[]; };
layout(std430, set = 0, binding = SL_BINDING_RAY_IMAGE) writeonly buffer SlImageBlock { vec4 slImage[]; };
// The same buffer holding half bits (SL_SPEC_RAY_HALF_IMAGE).
layout(std430, set = 0, binding = SL_BINDING_RAY_IMAGE) writeonly buffer SlImageHalfBlock { uvec2 slImageHalf[]; };
layout(std430, set = 0, binding = SL_BINDING_RAY_STATS) buffer SlStatsBlock { GpuRayStats slStats; };
layout(push_constant) uniform SlRayPushBlock { GpuRayPush slPush; };
#if SL_RAY_DIRECT
layout(set = 0, binding = SL_BINDING_RAY_LIGHT_CELLS) uniform usamplerBuffer slLightCells;
layout(set = 0, binding = SL_BINDING_RAY_CAMERA_CELLS) uniform usamplerBuffer slCameraCells;
layout(std140, set = 0, binding = SL_BINDING_RAY_LIGHT_GRIDS) uniform SlLightGridBlock { vec4 slLightGrids[2 * SL_MAX_LIGHTS]; };
layout(set = 0, binding = SL_BINDING_RAY_SPHERE_CELLS) uniform usamplerBuffer slSphereCells;
#endif
layout(constant_id = SL_SPEC_RAY_SHADOWS) const bool slRayShadows = true;
layout(constant_id = SL_SPEC_RAY_OUTPUT) const uint slRayOutput = SL_RAY_OUTPUT_RADIANCE;
layout(constant_id = SL_SPEC_RAY_FILTER) const int slRayFilter = SL_RAY_CENTRE_ONLY;
layout(constant_id = SL_SPEC_RAY_PERSPECTIVE) const bool slRayPerspective = true;
layout(constant_id = SL_SPEC_RAY_ONE_PASS) const bool slRayOnePass = true;
layout(constant_id = SL_SPEC_RAY_HALF_IMAGE) const bool slRayHalfImage = false;

GpuInstance slInstance(uint i)
{
  int t = 16 * int(i);
#define SL_F(k) texelFetch(slInstanceTexels, t + k)
  return GpuInstance(mat4(SL_F(0), SL_F(1), SL_F(2), SL_F(3)), mat4(SL_F(4), SL_F(5), SL_F(6), SL_F(7)), SL_F(8), SL_F(9),
                     SL_F(10), SL_F(11), texelFetch(slInstanceUintTexels, t + 12), SL_F(13),
                     texelFetch(slInstanceUintTexels, t + 14), SL_F(15));
#undef SL_F
}

GpuRayVertex slVertex(uint i)
{
  int t = 4 * int(i);
  return GpuRayVertex(texelFetch(slVertexTexels, t), texelFetch(slVertexTexels, t + 1), texelFetch(slVertexTexels, t + 2),
                      texelFetch(slVertexTexels, t + 3));
}

// A triangle's uv at barycentric weights w of its vertices.
vec2 slRayUv(GpuRayVertex a, GpuRayVertex b, GpuRayVertex c, vec3 w)
{
  return w.x * vec2(a.position.w, a.normal.w) + w.y * vec2(b.position.w, b.normal.w) + w.z * vec2(c.position.w, c.normal.w);
}

#if SL_RAY_ALPHA_MASK
// As the raster path's discard (raster/mesh.frag): on a material whose alphaMode is MASK, the base
// colour's alpha (raster/material.glsl's slBaseColor: factor times texture times COLOR_0) below the
// cutoff cuts the surface out, for camera, secondary and shadow rays alike.
bool slRayAlphaPasses(GpuRayPrimitive p, uint instance, vec2 uv)
{
  GpuInstance inst = slInstance(instance);
  if (inst.indices.z != SL_ALPHA_MODE_MASK)
    return true;
  GpuRayVertex a = slVertex(p.ids.y), b = slVertex(p.ids.z), c = slVertex(p.ids.w);
  vec3 w = vec3(1.0 - uv.x - uv.y, uv);
  vec4 color = w.x * a.color + w.y * b.color + w.z * c.color;
#if SL_RAY_TEXTURED
  uvec4 shaded = slSlotTextures;  // the slots of the point being shaded, if any
  slSlotTextures = slInstanceTextureSlots(instance);
  float alpha = slBaseColor(inst, slRayUv(a, b, c, w), color).a;
  slSlotTextures = shaded;
#else
  float alpha = inst.baseColor.a * color.a;
#endif
  return alpha >= inst.material.z;
}
#endif

// The geometric normal of the point being shaded, on the side the ray came from: shadow rays leave
// the surface on its side towards the light.
vec3 slShadedNg = vec3(0.0, 0.0, 1.0);

// The candidates of a shadow ray from o to light i: those of its light buffer's cell (ray_layout.h).
// The cell is found in float, within a hundredth of a cell of the exact one: each cell's candidates
// are those of the cell grown by that much (render/ray_culling.cpp).
#if SL_RAY_DIRECT
// The cell of a cube of side x side cells per face (+x, -x, +y, -y, +z, -z) that direction w leaves
// it through.
uint slCubeCell(vec3 w, uint side)
{
  vec3 a = abs(w);
  bool xMajor = a.x >= a.y && a.x >= a.z, yMajor = !xMajor && a.y >= a.z;
  float major = xMajor ? w.x : yMajor ? w.y : w.z;
  vec2 uv = (xMajor ? w.yz : yMajor ? w.xz : w.xy) / abs(major);
  uint face = (xMajor ? 0u : yMajor ? 2u : 4u) + (major < 0.0 ? 1u : 0u);
  uvec2 c = uvec2(clamp(floor((uv * 0.5 + 0.5) * float(side)), vec2(0.0), vec2(float(side - 1u))));
  return (face * side + c.y) * side + c.x;
}
#endif

uvec4 slShadowCandidates(uint i, GpuLight light, vec3 o)
{
#if SL_RAY_DIRECT
  uint side = slRay.cull.w;
  int cells = int(i * SL_RAY_CULL_FACES * side * side);
  // A point or spot light: the cell of its cube the direction from it to o leaves through.
  uint cell = slCubeCell(o - light.positionType.xyz, side);
  // A directional light: the grid across it, its axes in cells per unit.
  vec4 U = slLightGrids[2u * i], V = slLightGrids[2u * i + 1u];
  uint grid = 2u * side;
  uvec2 g = uvec2(clamp(floor(vec2(dot(o, U.xyz) - U.w, dot(o, V.xyz) - V.w)), vec2(0.0), vec2(float(grid - 1u))));
  cell = int(light.positionType.w) == SL_LIGHT_DIRECTIONAL ? g.y * grid + g.x : cell;
  return texelFetch(slLightCells, cells + int(cell));
#else
  return SL_RAY_EVERY;
#endif
}

bool slLightVisible(GpuLight light, vec3 P, vec3 L)
{
  if (!slRayShadows)
    return true;
  vec3 o = slOffsetRay(P, dot(slShadedNg, L) >= 0.0 ? slShadedNg : -slShadedNg);
  float tMax = int(light.positionType.w) == SL_LIGHT_DIRECTIONAL ? 3.0e38 : distance(light.positionType.xyz, o);
  SlHit h;
  return !slTraceAmong(o, L, 0.0, tMax, true, slShadowCandidates(slShadowLight, light, o), h);
}

// The candidates of the pixel's camera rays, and of the mirror rays of those that hit a flat
// triangle: its block's (ray_layout.h).
uvec4 slCameraCandidates = SL_RAY_EVERY, slMirrorCandidates = SL_RAY_EVERY;

// Whether a camera ray's hit h is on a triangle whose mirror rays its block's mirror candidates hold.
bool slMirrorsFlat(SlHit h)
{
#if SL_RAY_DIRECT && SL_RAY_DIRECT_TRIANGLES > 0
  uint k = h.candidate - SL_RAY_DIRECT_SPHERES;
  return h.candidate >= SL_RAY_DIRECT_SPHERES && ((k < 32u ? slRay.mirrors.x >> (k & 31u) : slRay.mirrors.y >> (k & 31u)) & 1u) != 0u;
#else
  return false;
#endif
}

// The candidates of the mirror ray along r off hit h (at any depth): its block's mirror candidates
// off a plane mirror that the camera ray hit, its cell's off a sphere, else every primitive.
uvec4 slMirrorRayCandidates(SlHit h, uint depth, vec3 r)
{
  uvec4 other = depth == 1u && slMirrorsFlat(h) ? slMirrorCandidates : SL_RAY_EVERY;
#if SL_RAY_DIRECT && SL_RAY_DIRECT_SPHERES > 0
  // Fetched for every hit (llvmpipe runs both sides), so a triangle's index is clamped into the buffer.
  const uint perSphere = SL_RAY_CULL_FACES * SL_RAY_SPHERE_CELLS * SL_RAY_SPHERE_CELLS;
  uint k = min(h.candidate, SL_RAY_DIRECT_SPHERES - 1u);
  uvec4 sphere = texelFetch(slSphereCells, int(k * perSphere + slCubeCell(r, SL_RAY_SPHERE_CELLS)));
  return h.candidate < SL_RAY_DIRECT_SPHERES ? sphere : other;
#else
  return other;
#endif
}

struct SlSurface {
  vec3 P;
  vec3 Ng;  // geometric normal
  vec3 N;   // shading normal: exact on spheres, interpolated on triangles
  vec3 X, Y;
  vec2 uv;
  vec4 color;
  uint instance;
  bool entering;  // the ray arrived on the front of the surface (its outward normal's side)
};

SlSurface slSurfaceAt(SlHit h, vec3 o, vec3 d)
{
  GpuRayPrimitive p = slPrimitive(h.primitive);
  SlSurface s;
  s.instance = SL_RAY_INSTANCED != 0 ? h.instance : p.ids.x;
  if (p.ids.y == SL_RAY_SPHERE) {
    // The hit once more from the first estimate, where |P - c| is about r: without the cancellation
    // of a distant origin, the normal is exact to a few ulps but within a hair of the silhouette.
    vec3 f = o + h.t * d - p.a.xyz;
    float b = dot(f, d);
    vec3 l = f - b * d;
    float root = sqrt(max(p.a.w * p.a.w - dot(l, l), 0.0));
    s.P = p.a.xyz + f + (b < 0.0 ? -b - root : -b + root) * d;
    s.Ng = slNormalizeOr(s.P - p.a.xyz, vec3(0.0, 0.0, 1.0));
    s.N = s.Ng;
    // makeSphere's parametrisation in the object's frame: u along phi, v from the +y pole.
    GpuInstance inst = slInstance(s.instance);
    vec3 m = slNormalizeOr(transpose(mat3(inst.normalToWorld)) * s.N, vec3(0.0, 1.0, 0.0));
    float phi = atan(-m.z, m.x);
    phi = phi < 0.0 ? phi + 2.0 * SL_PI : phi;
    s.uv = vec2(phi / (2.0 * SL_PI), acos(clamp(m.y, -1.0, 1.0)) / SL_PI);
    s.X = slTangentAlong(s.N, mat3(inst.objectToWorld) * vec3(-sin(phi), 0.0, -cos(phi)));
    s.Y = cross(s.N, s.X) * inst.normalToWorld[3][3];  // turned by a mirror (shared_layout.h)
    s.color = vec4(1.0);
  } else {
    GpuRayVertex a = slVertex(p.ids.y), b = slVertex(p.ids.z), c = slVertex(p.ids.w);
    // Where every triangle's vertices share their normal, tangent and colour (SL_RAY_FLAT_TRIANGLES),
    // those of the first stand for all three: the same values, fewer fetches (the others' serve the uv).
    GpuRayVertex sb = SL_RAY_FLAT_TRIANGLES != 0 ? a : b, sc = SL_RAY_FLAT_TRIANGLES != 0 ? a : c;
    vec3 w = vec3(1.0 - h.barycentrics.x - h.barycentrics.y, h.barycentrics);
    vec3 P = p.a.xyz + h.barycentrics.x * p.b.xyz + h.barycentrics.y * p.c.xyz;
    vec3 Ng = cross(p.b.xyz, p.c.xyz);
    vec3 N = w.x * a.normal.xyz + w.y * sb.normal.xyz + w.z * sc.normal.xyz;
    vec3 T = w.x * a.tangent.xyz + w.y * sb.tangent.xyz + w.z * sc.tangent.xyz;
    float bitangentSign = a.tangent.w < 0.0 ? -1.0 : 1.0;
#if SL_RAY_INSTANCED
    // From its record's object space: points and tangents by the transform, normals by its
    // cofactor matrix (the inverse's transpose times the determinant; three fetches fewer than
    // reading the inverse) times the determinant's sign. A mirroring transform turns the winding,
    // which glTF takes to turn the front faces with it, and the bitangent's cross product. The
    // world record's maps are the identity, which changes no bit.
    int r = 7 * int(h.record);
    vec4 o0 = texelFetch(slRecordTexels, r + 3), o1 = texelFetch(slRecordTexels, r + 4), o2 = texelFetch(slRecordTexels, r + 5);
    vec3 c0 = vec3(o0.x, o1.x, o2.x), c1 = vec3(o0.y, o1.y, o2.y), c2 = vec3(o0.z, o1.z, o2.z);
    mat3 cofactor = mat3(cross(c1, c2), cross(c2, c0), cross(c0, c1));
    P = vec3(dot(o0, vec4(P, 1.0)), dot(o1, vec4(P, 1.0)), dot(o2, vec4(P, 1.0)));
    float handed = dot(c0, cofactor[0]) < 0.0 ? -1.0 : 1.0;  // the determinant's sign
    Ng = cofactor * Ng * handed;
    N = cofactor * N * handed;
    T = vec3(dot(o0.xyz, T), dot(o1.xyz, T), dot(o2.xyz, T));
    bitangentSign *= handed;
#endif
    s.P = P;
    s.Ng = slNormalizeOr(Ng, vec3(0.0, 0.0, 1.0));
    s.N = slNormalizeOr(N, s.Ng);
    s.uv = slRayUv(a, b, c, w);
    s.color = w.x * a.color + w.y * sb.color + w.z * sc.color;
    s.X = slTangentAlong(s.N, T);
    s.Y = cross(s.N, s.X) * bitangentSign;
  }
  // Seen from behind, a surface is shaded as its back (double-sided; closed meshes never show it).
  s.entering = dot(s.Ng, d) <= 0.0;
  if (!s.entering) {
    s.Ng = -s.Ng;
    s.N = -s.N;
    s.Y = -s.Y;
  }
  return s;
}

float slMax(vec3 v) { return max(v.r, max(v.g, v.b)); }

// A path's weight below which it ends, as POV-Ray's adc_bailout by default: what it could still add
// is below one step of an 8-bit white.
const float SL_RAY_BAILOUT = 1.0 / 255.0;

// What the hit of a ray along d gives: the local term (the model's BRDF under the lights, the
// ambient term and emission), the mirror ray's weight, and where the material transmits
// (KHR_materials_transmission) the refracted ray's weight and direction. The mirror weight is
// Schlick's Fresnel of the material's F0, and for the transmitted share the exact dielectric
// Fresnel of its index, whose remainder refracts (tinted by the base colour, as glTF's transmission
// is); the local term keeps the share that does not transmit. Total internal reflection gives the
// refracted ray no weight.
void slScatter(SlSurface s, vec3 d, GpuInstance inst, vec3 unlit, out vec3 local, out vec3 mirror, out vec3 transmitted,
               out vec3 refracted)
{
  vec3 V = -d;
  float c = max(dot(s.N, V), 0.0);
#if SL_RAY_REFRACTION
  float T = clamp(inst.optics.x, 0.0, 1.0) * (1.0 - clamp(slMaterial.metallic, 0.0, 1.0));
#else
  const float T = 0.0;  // no material transmits: the instance's optics need no fetch
#endif
  local = (1.0 - T) * slShadeToward(s.P, s.N, s.X, s.Y, V, unlit);
  mirror = slFresnelSchlick(c, slMaterialValue(SL_MAP_SPECULAR_COLOR));
  transmitted = vec3(0.0);
  refracted = vec3(0.0);
#if SL_RAY_REFRACTION
  if (T > 0.0) {
    float ior = inst.optics.y;
    float eta = s.entering ? ior : 1.0 / ior;  // n_t / n_i
    float F = ior == 0.0 ? 1.0 : slFresnelDielectric(c, eta);
    mirror = mix(mirror, vec3(F), T);
    refracted = ior == 0.0 ? vec3(0.0) : refract(d, s.N, 1.0 / eta);
    transmitted = dot(refracted, refracted) > 0.0 ? T * (1.0 - F) * slMaterial.baseColor : vec3(0.0);
  }
#endif
}

// Sets the material at the surface point (factors times textures times COLOR_0, raster/material.glsl),
// bends the shading frame by the normal map, loads the model's parameters of the surface's instance,
// and returns the instance and the point's ambient term plus emission.
GpuInstance slUseMaterial(inout SlSurface s, out vec3 unlit)
{
  GpuInstance inst = slInstance(s.instance);
#if SL_RAY_TEXTURED
  slSlotTextures = slInstanceTextureSlots(s.instance);
  slSetMaterial(inst, s.uv, slBaseColor(inst, s.uv, s.color));
  unlit = slUnlit(inst, s.uv);
  if (inst.textures.z != 0u) {
    float sign = dot(cross(s.N, s.X), s.Y) < 0.0 ? -1.0 : 1.0;
    s.N = slMappedNormal(inst, s.uv, s.N, s.X, s.Y);
    s.X = slNormalizeOr(s.X - s.N * dot(s.N, s.X), s.X);
    s.Y = cross(s.N, s.X) * sign;
  }
#else
  // No texture in the scene: the factors alone (llvmpipe would run every slot's lookup anyway).
  slMaterial = SlMaterialPoint(inst.baseColor.rgb * s.color.rgb, slFactors(inst).x, slFactors(inst).y);
  unlit = inst.unlit.rgb;
#endif
  slLoadBrdfParams(s.instance * slRay.options.y);
  slShadedNg = s.Ng;
  return inst;
}

// Where a ray from P along dir starts: off the surface on the side dir goes to.
vec3 slLeave(SlSurface s, vec3 dir) { return slOffsetRay(s.P, dot(dir, s.Ng) >= 0.0 ? s.Ng : -s.Ng); }

#if SL_RAY_AOVS
// The camera ray's hit as the AOV layers take it (render/aov.h): position and depth along the
// view, shading normal and u, base colour and v; and its ids. Zero where the ray misses.
vec4 slAov[3];
uvec2 slAovIds;
#endif

// Radiance (rgb) and coverage (a) along the camera ray through `pixelPosition` (in pixels).
vec4 slRadiance(vec2 pixelPosition)
{
#if SL_RAY_AOVS
  slAov = vec4[3](vec4(0.0), vec4(0.0), vec4(0.0));
  slAovIds = uvec2(0u);
#endif
  // The point on the near plane in camera space, where it is small and exact to a few ulps; the
  // ray starts there (tMin), as the raster path clips there. Perspective rays leave the eye itself.
  vec2 ndc = pixelPosition / vec2(slRay.image.xy) * 2.0 - 1.0;
  vec4 near = slRay.clipToCamera * vec4(ndc, 0.0, 1.0);
  vec3 p = near.xyz / near.w;
  const bool perspective = slRayPerspective;
  vec3 o = perspective ? slRay.eye.xyz : vec3(slRay.cameraToWorld * vec4(p.xy, 0.0, 1.0));
  vec3 toNear = mat3(slRay.cameraToWorld) * (perspective ? p : vec3(0.0, 0.0, p.z));
  vec3 d = perspective ? normalize(toNear) : slRay.forward.xyz;
  float tMin = length(toNear);
  vec3 radiance = vec3(0.0);
  float coverage = 0.0;
#if SL_RAY_REFRACTION
  // A ray tree: each hit may send a mirror and a refracted ray; the pending ones wait here (a full
  // stack drops the new ray, documented in docs/raytrace.md).
  vec3 stackO[SL_RAY_BRANCHES], stackD[SL_RAY_BRANCHES], stackW[SL_RAY_BRANCHES];
  uint stackDepth[SL_RAY_BRANCHES];
  int top = 0;
  stackO[0] = o;
  stackD[0] = d;
  stackW[0] = vec3(1.0);
  stackDepth[0] = 1u;
  top = 1;
  while (top > 0) {
    --top;
    o = stackO[top];
    d = stackD[top];
    vec3 weight = stackW[top];
    uint depth = stackDepth[top];
#else
  // One path: the mirror ray of each hit. Its camera ray's and, off a flat triangle, its first
  // mirror ray's candidates are its block's; a mirror ray's off a sphere, its cell's.
  vec3 weight = vec3(1.0);
  uvec4 candidates = slCameraCandidates;
  for (uint depth = 1u; depth <= slRay.image.w; ++depth) {
#endif
    SlHit h;
#if SL_RAY_REFRACTION
    uvec4 candidates = depth == 1u ? slCameraCandidates : SL_RAY_EVERY;
#endif
    if (!slTraceAmong(o, d, depth == 1u ? tMin : 0.0, 3.0e38, false, candidates, h)) {
#if SL_RAY_REFRACTION
      continue;
#else
      break;
#endif
    }
    SlSurface s = slSurfaceAt(h, o, d);
    if (depth == 1u) {
      coverage = 1.0;
      if (slRayOutput == SL_RAY_OUTPUT_UV)
        return vec4(s.uv, 0.0, 1.0);
      if (slRayOutput == SL_RAY_OUTPUT_NORMAL)
        return vec4(s.N * 0.5 + 0.5, 1.0);
    }
    vec3 unlit;
    GpuInstance inst = slUseMaterial(s, unlit);
#if SL_RAY_AOVS
    if (depth == 1u) {
      slAov[0] = vec4(s.P, dot(s.P - slRay.eye.xyz, slRay.forward.xyz));
      slAov[1] = vec4(s.N, s.uv.x);
      slAov[2] = vec4(slMaterial.baseColor, s.uv.y);
      slAovIds = inst.indices.xy;
    }
#endif
    vec3 local, mirror, transmitted, refracted;
    slScatter(s, d, inst, unlit, local, mirror, transmitted, refracted);
    radiance += weight * local;
#if SL_RAY_REFRACTION
    if (depth >= slRay.image.w)
      continue;
    vec3 wt = weight * transmitted, wm = weight * mirror;
    if (slMax(wt) >= SL_RAY_BAILOUT && top < SL_RAY_BRANCHES) {
      stackO[top] = slLeave(s, refracted);
      stackD[top] = refracted;
      stackW[top] = wt;
      stackDepth[top] = depth + 1u;
      ++top;
    }
    vec3 r = reflect(d, s.N);
    if (slMax(wm) >= SL_RAY_BAILOUT && top < SL_RAY_BRANCHES) {
      stackO[top] = slLeave(s, r);
      stackD[top] = r;
      stackW[top] = wm;
      stackDepth[top] = depth + 1u;
      ++top;
    }
#else
    weight *= mirror;
    if (!(slMax(weight) >= SL_RAY_BAILOUT))
      break;
    d = reflect(d, s.N);
    o = slLeave(s, d);
    candidates = slMirrorRayCandidates(h, depth, d);
#endif
  }
  return vec4(radiance, coverage);
}

#if SL_RAY_AOVS
#define SL_ACCUM_VEC4S SL_RAY_ACCUM_VEC4S_AOVS
#define SL_IMAGE_VEC4S SL_RAY_IMAGE_VEC4S_AOVS
#else
#define SL_ACCUM_VEC4S 2u
#define SL_IMAGE_VEC4S 1u
#endif

void main()
{
  uvec2 local = uvec2(slPush.baseX, slPush.baseY) + gl_GlobalInvocationID.xy;
  if (local.x >= slPush.tileWidth || local.y >= slPush.tileHeight)
    return;
  uvec2 pixel = uvec2(slPush.tileX, slPush.tileY) + local;
#if SL_RAY_DIRECT
  uvec2 block = pixel / SL_RAY_CULL_BLOCK - slRay.cull.xy;
  int cell = 2 * int(block.y * slRay.cull.z + block.x);
  slCameraCandidates = texelFetch(slCameraCells, cell);
  slMirrorCandidates = texelFetch(slCameraCells, cell + 1);
#endif
  uint slot = local.y * slPush.tileWidth + local.x, at0 = SL_ACCUM_VEC4S * slot;
  // sum: filter-weighted radiance and coverage; extra: x the weights' sum, y non-finite samples.
  vec4 sum = vec4(0.0), extra = vec4(0.0);
#if SL_RAY_AOVS
  vec4 aov[3] = vec4[3](vec4(0.0), vec4(0.0), vec4(0.0));
  vec4 nearest = vec4(0.0, 0.0, 3.0e38, 0.0);  // ids (uint bits) and squared distance of the nearest sample
#endif
  if (!slRayOnePass && slPush.firstSample > 0u) {
    sum = slAccum[at0];
    extra = slAccum[at0 + 1u];
#if SL_RAY_AOVS
    for (uint k = 0u; k < 3u; ++k)
      aov[k] = slAccum[at0 + 2u + k];
    nearest = slAccum[at0 + 5u];
#endif
  }
  // The filter's kind a constant, so only its code runs, and none for one sample.
  uint spp = slRayFilter == SL_RAY_CENTRE_ONLY ? 1u : slRay.image.z;
  vec4 pixelFilter = vec4(float(slRayFilter), slRay.pixelFilter.yzw);
  uint first = slRayOnePass ? 0u : slPush.firstSample, count = slRayOnePass ? spp : slPush.sampleCount;
  for (uint i = first; i < first + count; ++i) {
    vec3 at = slFilterSample(pixel, i, spp, slRay.options.z, pixelFilter);  // offset, weight
    vec2 offset = at.xy;
    float w = at.z;
    slNonFiniteReplaced = false;
    vec4 L = slRadiance(vec2(pixel) + 0.5 + offset);
    sum += w * L;
    extra += vec4(w, slNonFiniteReplaced ? 1.0 : 0.0, 0.0, 0.0);
#if SL_RAY_AOVS
    for (uint k = 0u; k < 3u; ++k)
      aov[k] += w * slAov[k];
    if (dot(offset, offset) < nearest.z)
      nearest = vec4(uintBitsToFloat(slAovIds), dot(offset, offset), 0.0);
#endif
  }
  if (!slRayOnePass && slPush.last == 0u) {
    slAccum[at0] = sum;
    slAccum[at0 + 1u] = extra;
#if SL_RAY_AOVS
    for (uint k = 0u; k < 3u; ++k)
      slAccum[at0 + 2u + k] = aov[k];
    slAccum[at0 + 5u] = nearest;
#endif
    return;
  }
  // Mitchell's negative lobes can make a pixel's weights sum to about 0 or its value negative.
  float norm = abs(extra.x) > 1e-6 ? 1.0 / extra.x : 0.0;
  vec4 value = sum * norm;
  value = vec4(max(value.rgb, vec3(0.0)), clamp(value.a, 0.0, 1.0));
  uint out0 = SL_IMAGE_VEC4S * (slPush.imageFirst + local.y * slPush.imageStride + local.x);
  value = slIsFinite(value.rgb) ? value : vec4(0.0, 0.0, 0.0, value.a);
  if (slRayHalfImage) {
    value = min(value, vec4(65504.0));  // half's largest finite value
    slImageHalf[out0] = uvec2(packHalf2x16(value.rg), packHalf2x16(value.ba));
  } else
    slImage[out0] = value;
#if SL_RAY_AOVS
  for (uint k = 0u; k < 3u; ++k) {
    vec4 v = aov[k] * norm;
    slImage[out0 + 1u + k] = slIsFinite(v.xyz) && !isnan(v.w) && !isinf(v.w) ? v : vec4(0.0);
  }
  slImage[out0 + 4u] = vec4(nearest.xy, extra.y > 0.0 ? 1.0 : 0.0, 0.0);
#endif
  if (extra.y > 0.0)
    atomicAdd(slStats.nonFinitePixels, 1u);
}
