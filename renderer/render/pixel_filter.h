// The pixel reconstruction filters of the anti-aliased renders (common/pixel_sampling.h holds the
// sample pattern and the filters' weights; docs/sampling.md).
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace shadelab {

enum class PixelFilter { Box, Tent, Gaussian, Mitchell };

std::optional<PixelFilter> parsePixelFilter(std::string_view name);
std::string_view toString(PixelFilter filter);

// (kind, radius in pixels, parameters) as the shaders read it: box of radius 0.5 (the pixel), tent
// of radius 1, Gaussian of radius 1.5 and standard deviation 0.5 (pbrt-v4's default; w: erf(radius /
// (sigma sqrt 2)), for its sampling), Mitchell-Netravali of radius 2 with B = C = 1/3.
glm::vec4 filterParameters(PixelFilter filter);

// The most samples per pixel a render takes.
inline constexpr uint32_t kMaxSamplesPerPixel = 65536;

// Mitchell's negative lobes can cancel a pixel's weights with 2 or 3 samples: it needs at least
// this many (or 1, the pixel's centre).
inline constexpr uint32_t kMinMitchellSamples = 4;

// Throws UsageError (naming --spp and --filter) where the pair cannot be rendered.
void checkSampling(int64_t samplesPerPixel, PixelFilter filter);

// The raster renderer's passes: pass i draws the image once with every pixel's sample at `offset`
// pixels from its centre (slFilterSample at pixel (0, 0)), and adds it with `weight`, the sample's
// weight over the sum of all n samples' (one pass of weight 1 at the centre for n = 1).
struct PassSample {
  glm::vec2 offset;
  float weight;
};
std::vector<PassSample> passSamples(uint32_t n, PixelFilter filter, uint32_t seed);

}  // namespace shadelab
