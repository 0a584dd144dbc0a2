#include "render/variant.h"

namespace shadelab {

std::string_view toString(Shading s)
{
  switch (s) {
  case Shading::Flat: return "flat";
  case Shading::Gouraud: return "gouraud";
  case Shading::Phong: return "phong";
  }
  return "?";
}

std::string_view toString(Interpolation i)
{
  return i == Interpolation::Perspective ? "perspective" : "affine";
}

std::optional<Shading> parseShading(std::string_view s)
{
  for (Shading v : {Shading::Flat, Shading::Gouraud, Shading::Phong})
    if (toString(v) == s)
      return v;
  return std::nullopt;
}

std::optional<Interpolation> parseInterpolation(std::string_view s)
{
  for (Interpolation v : {Interpolation::Perspective, Interpolation::Affine})
    if (toString(v) == s)
      return v;
  return std::nullopt;
}

std::vector<std::pair<std::string, std::string>> variantDefines(Shading s, Interpolation i)
{
  const char* shading = s == Shading::Flat ? "SHADING_FLAT" : s == Shading::Gouraud ? "SHADING_GOURAUD" : "SHADING_PHONG";
  return {{"SHADING", shading}, {"INTERPOLATION", i == Interpolation::Affine ? "INTERP_AFFINE" : "INTERP_PERSPECTIVE"}};
}

}  // namespace shadelab
