// Where a pixel's samples go and how much each weighs (docs/sampling.md), written once for both
// languages: the ray tracer calls it per pixel in GLSL, the raster renderer per pass in C++ (its
// passes share one sub-pixel offset, the pattern's value at pixel (0, 0)). A function of the pixel
// and the sample index alone, so tiles and reruns give the same image.
#ifndef SHADELAB_PIXEL_SAMPLING_H
#define SHADELAB_PIXEL_SAMPLING_H

// Pixel filters (the x of a filter vector, render/pixel_filter.h).
#define SL_FILTER_BOX 0
#define SL_FILTER_TENT 1
#define SL_FILTER_GAUSSIAN 2
#define SL_FILTER_MITCHELL 3

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
#include <glm/integer.hpp>
namespace shadelab::gpu {
using namespace glm;
using uint = uint32_t;
#define SL_SHARED inline
#else
#define SL_SHARED
#endif

// A 32-bit integer hash (Jarzynski and Olano 2020, "Hash Functions for GPU Rendering": pcg).
SL_SHARED uint slHash(uint v)
{
  uint state = v * 747796405u + 2891336453u;
  uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

SL_SHARED float slRadicalInverse2(uint i) { return float(bitfieldReverse(i)) * 2.3283064365386963e-10f; }

// Sample i of n in the unit square: the Hammersley set (stratified in every elementary interval),
// rotated toroidally by a per-pixel offset (Cranley-Patterson) so neighbouring pixels do not alias
// alike. One sample is the pixel's centre.
SL_SHARED vec2 slPixelSample(uvec2 pixel, uint i, uint n, uint seed)
{
  if (n <= 1u)
    return vec2(0.5f);
  uint h = slHash(pixel.x ^ slHash(pixel.y ^ slHash(seed)));
  vec2 shift = vec2(float(h & 0xffffu), float(h >> 16u)) / 65536.0f;
  return fract(vec2((float(i) + 0.5f) / float(n), slRadicalInverse2(i)) + shift);
}

SL_SHARED float slMitchell1D(float x, float B, float C)
{
  x = abs(x);
  if (x <= 1.0f)
    return ((12.0f - 9.0f * B - 6.0f * C) * x * x * x + (-18.0f + 12.0f * B + 6.0f * C) * x * x + (6.0f - 2.0f * B)) / 6.0f;
  if (x <= 2.0f)
    return ((-B - 6.0f * C) * x * x * x + (6.0f * B + 30.0f * C) * x * x + (-12.0f * B - 48.0f * C) * x + (8.0f * B + 24.0f * C)) /
           6.0f;
  return 0.0f;
}

// The filters themselves: the weight of a point at `offset` pixels from the pixel's centre (|offset|
// <= radius on both axes) under filter (kind, radius, a, b): box; tent; Gaussian of standard
// deviation a, less its value at the radius (pbrt-v4); Mitchell-Netravali with B = a, C = b over
// [-radius, radius]. Samples are drawn close to them (slFilterSample) rather than weighted by them.
SL_SHARED float slFilterWeight(vec2 offset, vec4 pixelFilter)
{
  int kind = int(pixelFilter.x);
  float r = pixelFilter.y;
  if (kind == SL_FILTER_TENT)
    return max(0.0f, 1.0f - abs(offset.x) / r) * max(0.0f, 1.0f - abs(offset.y) / r);
  if (kind == SL_FILTER_GAUSSIAN) {
    float k = -0.5f / (pixelFilter.z * pixelFilter.z), edge = exp(k * r * r);
    return max(0.0f, exp(k * offset.x * offset.x) - edge) * max(0.0f, exp(k * offset.y * offset.y) - edge);
  }
  if (kind == SL_FILTER_MITCHELL)
    return slMitchell1D(2.0f * offset.x / r, pixelFilter.z, pixelFilter.w) *
           slMitchell1D(2.0f * offset.y / r, pixelFilter.z, pixelFilter.w);
  return 1.0f;
}

// The inverse error function (Giles 2012, "Approximating the erfinv function", single precision).
SL_SHARED float slErfInv(float x)
{
  float w = -log(max((1.0f - x) * (1.0f + x), 1e-30f)), p;
  if (w < 5.0f) {
    w = w - 2.5f;
    p = 2.81022636e-08f;
    p = 3.43273939e-07f + p * w;
    p = -3.5233877e-06f + p * w;
    p = -4.39150654e-06f + p * w;
    p = 0.00021858087f + p * w;
    p = -0.00125372503f + p * w;
    p = -0.00417768164f + p * w;
    p = 0.246640727f + p * w;
    p = 1.50140941f + p * w;
  } else {
    w = sqrt(w) - 3.0f;
    p = -0.000200214257f;
    p = 0.000100950558f + p * w;
    p = 0.00134934322f + p * w;
    p = -0.00367342844f + p * w;
    p = 0.00573950773f + p * w;
    p = -0.0076224613f + p * w;
    p = 0.00943887047f + p * w;
    p = 1.00167406f + p * w;
    p = 2.83297682f + p * w;
  }
  return p * x;
}

// One axis of a filter sample: u in [0, 1) placed in [-radius, radius] with a density close to the
// filter's, and the sample's weight, the filter over that density (up to a constant), so that most
// samples weigh alike. Box: uniform. Tent: the tent itself (weight 1). Gaussian: the normal
// distribution truncated to the radius (pixelFilter.w holds erf(radius / (sigma sqrt 2))), weight 1
// less the filter's value at the radius over the density. Mitchell: the tent, weight Mitchell over
// tent, negative in the lobes.
SL_SHARED vec2 slFilterSample1D(float u, vec4 pixelFilter)
{
  int kind = int(pixelFilter.x);
  float r = pixelFilter.y;
  if (kind == SL_FILTER_GAUSSIAN) {
    float sigma = pixelFilter.z, x = sigma * 1.41421356f * slErfInv((2.0f * u - 1.0f) * pixelFilter.w);
    x = clamp(x, -r, r);
    float k = -0.5f / (sigma * sigma);
    return vec2(x, max(0.0f, 1.0f - exp(k * (r * r - x * x))));
  }
  if (kind == SL_FILTER_TENT || kind == SL_FILTER_MITCHELL) {
    float x = u < 0.5f ? r * (sqrt(2.0f * u) - 1.0f) : r * (1.0f - sqrt(2.0f - 2.0f * u));
    if (kind == SL_FILTER_TENT)
      return vec2(x, 1.0f);
    float tent = 1.0f - abs(x) / r;
    return vec2(x, tent > 0.0f ? slMitchell1D(2.0f * x / r, pixelFilter.z, pixelFilter.w) / tent : 0.0f);
  }
  return vec2((2.0f * u - 1.0f) * r, 1.0f);
}

// Sample i of n of a pixel under a filter (kind, radius, a, b): its offset in pixels from the
// pixel's centre (xy) and its weight (z); the centre with weight 1 for one sample. The pixel's value
// is the weighted samples' sum over the weights' sum.
SL_SHARED vec3 slFilterSample(uvec2 pixel, uint i, uint n, uint seed, vec4 pixelFilter)
{
  if (n <= 1u)
    return vec3(0.0f, 0.0f, 1.0f);
  vec2 u = slPixelSample(pixel, i, n, seed);
  vec2 x = slFilterSample1D(u.x, pixelFilter), y = slFilterSample1D(u.y, pixelFilter);
  return vec3(x.x, y.x, x.y * y.y);
}

#undef SL_SHARED
#ifdef __cplusplus
}  // namespace shadelab::gpu
#endif
#endif
