// Where a pixel's samples go and how much each weighs (docs/raytrace.md, "Anti-aliasing"): a
// function of the pixel and the sample index alone, so tiles and reruns give the same image.
#ifndef SL_PIXEL_SAMPLING_GLSL
#define SL_PIXEL_SAMPLING_GLSL

// A 32-bit integer hash (Jarzynski and Olano 2020, "Hash Functions for GPU Rendering": pcg).
uint slHash(uint v)
{
  uint state = v * 747796405u + 2891336453u;
  uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

float slRadicalInverse2(uint i) { return float(bitfieldReverse(i)) * 2.3283064365386963e-10; }

// Sample i of n in the unit square: the Hammersley set (stratified in every elementary interval),
// rotated toroidally by a per-pixel offset (Cranley-Patterson) so neighbouring pixels do not alias
// alike. One sample is the pixel's centre.
vec2 slPixelSample(uvec2 pixel, uint i, uint n, uint seed)
{
  if (n <= 1u)
    return vec2(0.5);
  uint h = slHash(pixel.x ^ slHash(pixel.y ^ slHash(seed)));
  vec2 shift = vec2(float(h & 0xffffu), float(h >> 16u)) / 65536.0;
  return fract(vec2((float(i) + 0.5) / float(n), slRadicalInverse2(i)) + shift);
}

float slMitchell1D(float x, float B, float C)
{
  x = abs(x);
  if (x <= 1.0)
    return ((12.0 - 9.0 * B - 6.0 * C) * x * x * x + (-18.0 + 12.0 * B + 6.0 * C) * x * x + (6.0 - 2.0 * B)) / 6.0;
  if (x <= 2.0)
    return ((-B - 6.0 * C) * x * x * x + (6.0 * B + 30.0 * C) * x * x + (-12.0 * B - 48.0 * C) * x + (8.0 * B + 24.0 * C)) / 6.0;
  return 0.0;
}

// The weight of a sample at `offset` pixels from the pixel's centre (|offset| <= radius on both axes)
// under filter (kind, radius, a, b): box; tent; Gaussian of standard deviation a, less its value at the
// radius (pbrt-v4); Mitchell-Netravali with B = a, C = b over [-radius, radius].
float slFilterWeight(vec2 offset, vec4 pixelFilter)
{
  int kind = int(pixelFilter.x);
  float r = pixelFilter.y;
  if (kind == SL_FILTER_TENT)
    return max(0.0, 1.0 - abs(offset.x) / r) * max(0.0, 1.0 - abs(offset.y) / r);
  if (kind == SL_FILTER_GAUSSIAN) {
    float k = -0.5 / (pixelFilter.z * pixelFilter.z), edge = exp(k * r * r);
    return max(0.0, exp(k * offset.x * offset.x) - edge) * max(0.0, exp(k * offset.y * offset.y) - edge);
  }
  if (kind == SL_FILTER_MITCHELL)
    return slMitchell1D(2.0 * offset.x / r, pixelFilter.z, pixelFilter.w) * slMitchell1D(2.0 * offset.y / r, pixelFilter.z, pixelFilter.w);
  return 1.0;
}

#endif
