// Constants and small helpers shared by every shader.
#ifndef SHADELAB_MATH_GLSL
#define SHADELAB_MATH_GLSL

const float PI = 3.14159265358979323846;
const float INV_PI = 0.31830988618379067154;

float saturate(float x) { return clamp(x, 0.0, 1.0); }
float sqr(float x) { return x * x; }

// Normalises v, or returns `fallback` when v has no usable length (avoids 0/0 = NaN).
vec3 safeNormalize(vec3 v, vec3 fallback)
{
  float len2 = dot(v, v);
  return len2 > 1e-30 ? v * inversesqrt(len2) : fallback;
}

bool isFinite(vec3 v) { return !any(isnan(v)) && !any(isinf(v)); }

#endif
