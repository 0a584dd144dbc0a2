// The key of a raster pipeline variant: which model, at which shading frequency, with which
// interpolation. It turns into the defines of shaders/raster/variants.glsl.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace shadelab {

enum class Shading { Flat, Gouraud, Phong };
enum class Interpolation { Perspective, Affine };

std::string_view toString(Shading s);
std::string_view toString(Interpolation i);
std::optional<Shading> parseShading(std::string_view s);
std::optional<Interpolation> parseInterpolation(std::string_view s);

// The defines that select the variant in mesh.vert and mesh.frag.
std::vector<std::pair<std::string, std::string>> variantDefines(Shading s, Interpolation i);

}  // namespace shadelab
