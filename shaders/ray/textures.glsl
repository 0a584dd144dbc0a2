// The ray tracer's texture lookups (docs/raytrace.md, "Textures"): the scene's RGBA8 textures in one
// texel buffer, sampled at the top level with the file's wrap modes and magnification filter, the
// colour slots decoded from sRGB texel by texel before filtering, as sRGB image views do.
#ifndef SL_RAY_TEXTURES_GLSL
#define SL_RAY_TEXTURES_GLSL

layout(set = 0, binding = SL_BINDING_RAY_TEXELS) uniform samplerBuffer slTexels;
// The texture table and each instance's slots as texels (uvec4s), as raytrace.comp reads its buffers.
layout(set = 0, binding = SL_BINDING_RAY_TEXTURES) uniform usamplerBuffer slTextureTexels;
layout(set = 0, binding = SL_BINDING_RAY_INSTANCE_TEXTURES) uniform usamplerBuffer slInstanceTextureTexels;

uvec4 slInstanceTextureSlots(uint instance) { return texelFetch(slInstanceTextureTexels, int(instance)); }

// The shaded instance's textures, by slot (slUseMaterial sets them).
uvec4 slSlotTextures = uvec4(0u);

int slWrap(int i, int n, uint mode)
{
  if (mode == SL_RAY_WRAP_CLAMP)
    return clamp(i, 0, n - 1);
  if (mode == SL_RAY_WRAP_MIRRORED) {
    int m = ((i % (2 * n)) + 2 * n) % (2 * n);
    return m < n ? m : 2 * n - 1 - m;
  }
  return ((i % n) + n) % n;
}

vec3 slSrgbToLinear(vec3 c)
{
  return mix(c / 12.92, slPrecisePow(max((c + 0.055) / 1.055, vec3(1e-30)), vec3(2.4)), greaterThan(c, vec3(0.04045)));
}

vec4 slTexel(GpuRayTexture t, int x, int y, bool srgb)
{
  vec4 c = texelFetch(slTexels, int(t.info.x) + y * int(t.info.y) + x);
  return srgb ? vec4(slSrgbToLinear(c.rgb), c.a) : c;
}

// Slot 0 (base colour) and 3 (emissive) hold sRGB colour.
vec4 slRaySample(uint slot, vec2 uv)
{
  GpuRayTexture t = GpuRayTexture(texelFetch(slTextureTexels, int(slSlotTextures[slot])));
  bool srgb = slot == 0u || slot == 3u;
  int w = int(t.info.y), h = int(t.info.z);
  uint wrapS = t.info.w & 3u, wrapT = (t.info.w >> 2u) & 3u;
  vec2 p = uv * vec2(w, h);
  if ((t.info.w & SL_RAY_TEXTURE_LINEAR) == 0u)
    return slTexel(t, slWrap(int(floor(p.x)), w, wrapS), slWrap(int(floor(p.y)), h, wrapT), srgb);
  p -= 0.5;
  vec2 f = fract(p);
  int x0 = int(floor(p.x)), y0 = int(floor(p.y));
  int xa = slWrap(x0, w, wrapS), xb = slWrap(x0 + 1, w, wrapS), ya = slWrap(y0, h, wrapT), yb = slWrap(y0 + 1, h, wrapT);
  return mix(mix(slTexel(t, xa, ya, srgb), slTexel(t, xb, ya, srgb), f.x), mix(slTexel(t, xa, yb, srgb), slTexel(t, xb, yb, srgb), f.x),
             f.y);
}

#endif
