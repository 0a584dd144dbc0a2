// `shadelab merge`: the tiles of a split render (--tile, --region; docs/farm.md) assembled into the
// whole image, every channel copied in its own type, so the result equals a render of the whole
// image bit for bit.
#pragma once

#include <filesystem>
#include <vector>

namespace shadelab {

struct MergedImage {
  uint32_t width = 0, height = 0;
  std::vector<float> rgba;  // the main layer, for a PNG preview
};

// Checks that the tiles belong together and writes them as one EXR to `out` (atomically). Throws
// Error naming the tile at fault: unreadable, of another render (a header attribute other than the
// per-tile ones differs, or the channels or the whole image's size do), overlapping another tile,
// or, when pixels are left uncovered, which rows are missing.
MergedImage mergeExrTiles(const std::vector<std::filesystem::path>& tiles, const std::filesystem::path& out);

}  // namespace shadelab
