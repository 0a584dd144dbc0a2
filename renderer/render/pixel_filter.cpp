#include "render/pixel_filter.h"

#include <cmath>
#include <string>

#include "error.h"

#include "common/pixel_sampling.h"

namespace shadelab {

std::optional<PixelFilter> parsePixelFilter(std::string_view name)
{
  for (PixelFilter f : {PixelFilter::Box, PixelFilter::Tent, PixelFilter::Gaussian, PixelFilter::Mitchell})
    if (name == toString(f)) return f;
  return std::nullopt;
}

std::string_view toString(PixelFilter filter)
{
  switch (filter) {
    case PixelFilter::Box: return "box";
    case PixelFilter::Tent: return "tent";
    case PixelFilter::Gaussian: return "gaussian";
    case PixelFilter::Mitchell: return "mitchell";
  }
  return "box";
}

glm::vec4 filterParameters(PixelFilter filter)
{
  switch (filter) {
    case PixelFilter::Box: return {float(SL_FILTER_BOX), 0.5f, 0.0f, 0.0f};
    case PixelFilter::Tent: return {float(SL_FILTER_TENT), 1.0f, 0.0f, 0.0f};
    case PixelFilter::Gaussian: return {float(SL_FILTER_GAUSSIAN), 1.5f, 0.5f, float(std::erf(1.5 / (0.5 * std::sqrt(2.0))))};
    case PixelFilter::Mitchell: return {float(SL_FILTER_MITCHELL), 2.0f, 1.0f / 3.0f, 1.0f / 3.0f};
  }
  return {float(SL_FILTER_BOX), 0.5f, 0.0f, 0.0f};
}

void checkSampling(int64_t samplesPerPixel, PixelFilter filter)
{
  if (samplesPerPixel < 1 || samplesPerPixel > kMaxSamplesPerPixel)
    throw UsageError("--spp " + std::to_string(samplesPerPixel) + ": expected 1 to " + std::to_string(kMaxSamplesPerPixel));
  if (filter == PixelFilter::Mitchell && samplesPerPixel > 1 && samplesPerPixel < kMinMitchellSamples)
    throw UsageError("--filter mitchell with --spp " + std::to_string(samplesPerPixel) + ": expected 1 or at least " +
                     std::to_string(kMinMitchellSamples) + " samples (fewer can cancel in its negative lobes)");
}

std::vector<PassSample> passSamples(uint32_t n, PixelFilter filter, uint32_t seed)
{
  const glm::vec4 f = filterParameters(filter);
  std::vector<PassSample> passes(n);
  double sum = 0.0;
  for (uint32_t i = 0; i < n; ++i) {
    const glm::vec3 sample = gpu::slFilterSample(glm::uvec2(0), i, n, seed, f);
    passes[i] = {glm::vec2(sample), sample.z};
    sum += sample.z;
  }
  // The sum is positive: Mitchell's negative lobes weigh little from 4 samples on
  // (tests/render/test_antialias.cpp). The pattern is moved so that its weighted mean offset is
  // zero: a gradient across the pixel (Gouraud's, inside a triangle) then averages to the centre's
  // value, as it would under the filter itself.
  glm::dvec2 mean(0.0);
  for (const PassSample& p : passes)
    mean += glm::dvec2(p.offset) * double(p.weight / sum);
  for (PassSample& p : passes) {
    p.weight = float(p.weight / sum);
    if (n > 1) p.offset -= glm::vec2(mean);
  }
  return passes;
}

}  // namespace shadelab
