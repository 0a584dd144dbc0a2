// The pixel reconstruction filters of the anti-aliased renders (common/pixel_sampling.glsl holds
// their weights; docs/raytrace.md, "Anti-aliasing").
#pragma once

#include <optional>
#include <string_view>

#include <glm/glm.hpp>

namespace shadelab {

enum class PixelFilter { Box, Tent, Gaussian, Mitchell };

std::optional<PixelFilter> parsePixelFilter(std::string_view name);
std::string_view toString(PixelFilter filter);

// (kind, radius in pixels, parameters) as the shaders read it: box of radius 0.5 (the pixel), tent
// of radius 1, Gaussian of radius 1.5 and standard deviation 0.5 (pbrt-v4's default), Mitchell-Netravali
// of radius 2 with B = C = 1/3.
glm::vec4 filterParameters(PixelFilter filter);

}  // namespace shadelab
