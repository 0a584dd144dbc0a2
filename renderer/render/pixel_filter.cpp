#include "render/pixel_filter.h"

#include "common/ray_layout.h"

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
    case PixelFilter::Gaussian: return {float(SL_FILTER_GAUSSIAN), 1.5f, 0.5f, 0.0f};
    case PixelFilter::Mitchell: return {float(SL_FILTER_MITCHELL), 2.0f, 1.0f / 3.0f, 1.0f / 3.0f};
  }
  return {float(SL_FILTER_BOX), 0.5f, 0.0f, 0.0f};
}

}  // namespace shadelab
