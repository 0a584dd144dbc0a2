// OpenEXR output and input. Channels are linear radiance; layers (for --compare) are named
// prefixes ("flat.R"); the unnamed layer is the main image.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <glm/glm.hpp>

namespace shadelab {

struct ExrLayer {
  std::string name;  // "" for the main RGBA
  uint32_t width = 0, height = 0;
  const float* rgba = nullptr;         // width * height * 4 floats, row 0 at the top, or
  const uint16_t* rgbaHalf = nullptr;  // the same as IEEE half bits (finite), written as they are
};

// One more channel beside the RGBA layers (the AOVs): its full name ("Depth.Z"), and its values,
// one per pixel `stride` apart, as floats (written in the file's type) or as uint32 (UINT).
struct ExrChannel {
  std::string name;
  const float* floats = nullptr;
  const uint32_t* uints = nullptr;
  size_t stride = 1;
};

enum class ExrPixelType { Half, Float };
enum class ExrCompression { None, Rle, Zip, Piz };

std::string_view toString(ExrCompression c);
std::optional<ExrCompression> parseExrCompression(std::string_view s);

// Header attributes: strings, doubles and 4x4 matrices (row-major as OpenEXR stores them).
using ExrAttribute = std::variant<std::string, double, glm::mat4>;
using ExrAttributes = std::map<std::string, ExrAttribute>;

// Where the layers' pixels lie in a larger image (a tile of a split render, docs/farm.md): the
// file's displayWindow is the whole displayWidth x displayHeight image, its dataWindow the layers'
// box at (x, y).
struct ExrWindow {
  uint32_t displayWidth = 0, displayHeight = 0;
  uint32_t x = 0, y = 0;
};

// Writes atomically (temporary file, then rename); throws Error naming the file on failure.
// All layers must share the first layer's size. The default, ZIP at zlib level 1 on every core,
// costs a few tens of milliseconds at 1080p for files within about 20% of level 6's size.
void writeExr(const std::filesystem::path& path, const std::vector<ExrLayer>& layers, ExrPixelType type,
              const ExrAttributes& attributes, ExrCompression compression = ExrCompression::Zip,
              const std::vector<ExrChannel>& channels = {}, const std::optional<ExrWindow>& window = std::nullopt);

struct ExrImage {
  uint32_t width = 0, height = 0;                    // of the dataWindow, whose pixels the layers hold
  ExrWindow window;                                  // the displayWindow's size and the dataWindow's corner in it
  std::map<std::string, std::vector<float>> layers;  // name -> rgba, the layers with an R channel
  // The other channels by their full names, as floats (UINT ones converted), and every channel's type.
  enum class ChannelType { Half, Float, Uint };
  std::map<std::string, std::vector<float>> channels;
  std::map<std::string, ChannelType> channelTypes;
  ExrAttributes attributes;
  ExrPixelType type = ExrPixelType::Half;
};

// Reads every RGBA layer and every channel of an EXR written by writeExr (and any plain RGBA EXR).
ExrImage readExr(const std::filesystem::path& path);

}  // namespace shadelab
