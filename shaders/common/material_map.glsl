// The one definition of the glTF metallic-roughness -> model parameter mapping (docs/brdfs.md):
// each {map} tag as a function of the material at the shaded point (factors times textures times
// COLOR_0), so textured materials map per pixel. Included by the generated sl_brdf_model.glsl.
#ifndef SHADELAB_MATERIAL_MAP_GLSL
#define SHADELAB_MATERIAL_MAP_GLSL

#include "common/material_map.h"

struct SlMaterialPoint {
  vec3 baseColor;   // linear
  float metallic;
  float roughness;  // perceptual; alpha = roughness^2
};

// Set by the shader before slLoadBrdfParams; the evaluation pipelines never map, so any value does.
SlMaterialPoint slMaterial = SlMaterialPoint(vec3(0.8), 0.0, 0.5);

vec3 slMaterialValue(uint tag)
{
  vec3 base = slMaterial.baseColor;
  float metallic = clamp(slMaterial.metallic, 0.0, 1.0);
  float roughness = clamp(slMaterial.roughness, 0.0, 1.0);
  float alpha = max(roughness * roughness, 1e-3);
  vec3 specular = mix(vec3(0.04), base, metallic);
  float f0 = dot(specular, vec3(1.0 / 3.0));
  switch (tag) {
  case MAP_BASE_COLOR: return base;
  case MAP_DIFFUSE_COLOR: return base * (1.0 - metallic);
  case MAP_SPECULAR_COLOR: return specular;
  case MAP_METALLIC: return vec3(metallic);
  case MAP_ROUGHNESS: return vec3(roughness);
  case MAP_ALPHA: return vec3(alpha);
  case MAP_BLINN_EXPONENT: return vec3(2.0 / (alpha * alpha) - 2.0);  // Beckmann alpha -> Blinn-Phong n
  case MAP_PHONG_EXPONENT: return vec3((2.0 / (alpha * alpha) - 2.0) / 4.0);  // a Phong lobe as wide
  case MAP_SPECULAR_F0: return vec3(f0);
  case MAP_IOR: {  // the dielectric index with that F0
    float s = clamp(sqrt(f0), 0.0, 0.9999);
    return vec3((1.0 + s) / (1.0 - s));
  }
  case MAP_SLOPE_SIGMA: return vec3(atan(alpha / sqrt(2.0)));  // one axis of a Beckmann surface, m = alpha
  }
  return vec3(0.0);
}

#endif
