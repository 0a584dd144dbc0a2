// The auxiliary layers beside the beauty pass (--aov; docs/sampling.md, "AOV layers"): what both
// renderers deliver per pixel, and the one place that names them as EXR channels.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "image/exr.h"

namespace shadelab {

enum class Aov : uint32_t {
  Depth = 1u << 0,
  Position = 1u << 1,
  Normal = 1u << 2,
  Albedo = 1u << 3,
  Uv = 1u << 4,
  Instance = 1u << 5,
  Material = 1u << 6,
  NonFinite = 1u << 7,
};
using AovSet = uint32_t;  // a mask of Aov

inline bool has(AovSet set, Aov a) { return (set & uint32_t(a)) != 0; }

// --aov LIST: comma-separated names (depth, position, normal, albedo, uv, instance, material,
// nonfinite). Throws UsageError naming an unknown or repeated one.
AovSet parseAovList(std::string_view list);
std::string_view aovName(Aov a);

// A pixel's layers as the renderers leave them. The float ones are filtered with the pixel's
// samples like the radiance, so premultiplied by coverage (0 where nothing was hit), as pbrt-v4's
// G-buffer film; the ids are the surface at the sample nearest the pixel's centre, unfiltered.
struct AovImage {
  uint32_t width = 0, height = 0;
  std::vector<glm::vec4> positionDepth;  // world position xyz, w camera-space depth (-z, positive in front)
  std::vector<glm::vec4> normalU;        // world shading normal xyz, w texture u
  std::vector<glm::vec4> albedoV;        // the material's base colour rgb, w texture v
  std::vector<glm::uvec2> ids;           // 1 + instance index, 1 + material index; 0 where nothing was hit
  std::vector<float> nonFinite;          // 1 where a sample's lighting had a NaN or Inf replaced
};

// The EXR channels of the layers in `set`, pointing into `image`: Depth.Z, Position.X/Y/Z,
// Normal.X/Y/Z, Albedo.R/G/B, UV.U/V (float, the file's type), InstanceId.id and MaterialId.id
// (UINT) and NonFinite.Y (float).
std::vector<ExrChannel> aovChannels(const AovImage& image, AovSet set);

}  // namespace shadelab
