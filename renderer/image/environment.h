// Reading an environment map: equirectangular linear radiance from OpenEXR (.exr) or Radiance
// RGBE (.hdr, stb_image's reader), validated before use (docs/lighting.md, "Environment files").
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

namespace shadelab {

// The largest map read: 16384 x 8192 texels (2 GiB as RGBA32F).
inline constexpr uint32_t kMaxEnvironmentWidth = 16384;

struct EnvironmentMap {
  uint32_t width = 0, height = 0;   // width = 2 height
  std::vector<glm::vec4> radiance;  // rows from the top (+y up), alpha 1
  uint64_t hash = 0;                // FNV-1a of the texels' floats, for the EXR header
};

// Throws UsageError for an extension other than .exr or .hdr, Error naming the file (and the texel
// where one is at fault) for a file that cannot be read, is truncated, is not equirectangular
// (width = 2 height), is larger than kMaxEnvironmentWidth, or holds a NaN, infinite or negative
// radiance.
EnvironmentMap loadEnvironment(const std::filesystem::path& path);

}  // namespace shadelab
