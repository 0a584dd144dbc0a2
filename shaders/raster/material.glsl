// The glTF material at a shaded point: factors times textures times COLOR_0 (base colour decoded
// from sRGB by the sRGB views, metallic in B and roughness in G of the metallic-roughness texture).
// Both renderers use it: the raster shaders and the ray tracer (SL_RAY_TEXTURES).
#ifndef SHADELAB_MATERIAL_GLSL
#define SHADELAB_MATERIAL_GLSL
#ifndef SL_RAY_TEXTURES
#define SL_RAY_TEXTURES 0
#endif

// The ray tracer (SL_RAY_TEXTURES) names the four slots by number and samples them itself
// (ray/textures.glsl); the raster shaders bind the drawn material's textures as set 1.
#if SL_RAY_TEXTURES
#define slBaseColorTexture 0u
#define slMetallicRoughnessTexture 1u
#define slNormalTexture 2u
#define slEmissiveTexture 3u
#else
layout(set = 1, binding = SL_BINDING_BASE_COLOR_TEXTURE) uniform sampler2D slBaseColorTexture;        // sRGB view
layout(set = 1, binding = SL_BINDING_METALLIC_ROUGHNESS_TEXTURE) uniform sampler2D slMetallicRoughnessTexture;
layout(set = 1, binding = SL_BINDING_NORMAL_TEXTURE) uniform sampler2D slNormalTexture;
layout(set = 1, binding = SL_BINDING_EMISSIVE_TEXTURE) uniform sampler2D slEmissiveTexture;         // sRGB view
#endif

// The instance's metallic and roughness factors: specialisation constants when every instance has
// the same (SL_SPEC_SHARED_FACTORS), so the parameters mapped from them fold to constants.
layout(constant_id = SL_SPEC_SHARED_FACTORS) const bool slSharedFactors = false;
layout(constant_id = SL_SPEC_METALLIC) const float slSharedMetallic = 0.0;
layout(constant_id = SL_SPEC_ROUGHNESS) const float slSharedRoughness = 0.5;

vec2 slFactors(GpuInstance inst) { return slSharedFactors ? vec2(slSharedMetallic, slSharedRoughness) : inst.material.xy; }

// Vertex shaders have no derivatives, so they read the top mip level.
#if SL_RAY_TEXTURES
#define SL_SAMPLE(slot, uv) slRaySample(slot, uv)
#elif defined(SL_VERTEX_STAGE)
#define SL_SAMPLE(tex, uv) textureLod(tex, uv, 0.0)
#else
#define SL_SAMPLE(tex, uv) texture(tex, uv)
#endif

vec4 slBaseColor(GpuInstance inst, vec2 uv, vec4 vertexColor)
{
  vec4 c = inst.baseColor * vertexColor;
  if (inst.textures.x != 0u)
    c *= SL_SAMPLE(slBaseColorTexture, uv);
  return c;
}

// Sets slMaterial (common/material_map.glsl) for the model's mapped parameters.
void slSetMaterial(GpuInstance inst, vec2 uv, vec4 baseColor)
{
  vec2 factors = slFactors(inst);
  float metallic = factors.x, roughness = factors.y;
  if (inst.textures.y != 0u) {
    vec4 mr = SL_SAMPLE(slMetallicRoughnessTexture, uv);
    roughness *= mr.g;
    metallic *= mr.b;
  }
  slMaterial = SlMaterialPoint(baseColor.rgb, metallic, roughness);
}

// The ambient term plus emission, the emissive texture applied.
vec3 slUnlit(GpuInstance inst, vec2 uv)
{
  vec3 e = inst.emissive.rgb;
  if (inst.textures.w == 0u || !any(greaterThan(e, vec3(0.0))))
    return inst.unlit.rgb;
  return inst.ambient.rgb + e * SL_SAMPLE(slEmissiveTexture, uv).rgb;
}

// The normal map's normal in the frame (X, Y, N), or N without one.
vec3 slMappedNormal(GpuInstance inst, vec2 uv, vec3 N, vec3 X, vec3 Y)
{
  if (inst.textures.z == 0u)
    return N;
  vec3 t = SL_SAMPLE(slNormalTexture, uv).xyz * 2.0 - 1.0;
  t.xy *= inst.material.w;
  return slNormalizeOr(X * t.x + Y * t.y + N * t.z, N);
}

#endif
