// A box of an image's pixels, [x0, x1) x [y0, y1): what a tile of a split render computes
// (--tile, --region; docs/farm.md). Every pixel's value is a function of the pixel alone, so the
// box's pixels equal the same pixels of the whole image, bit for bit.
#pragma once

#include <cstdint>

namespace shadelab {

struct PixelRegion {
  uint32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  uint32_t width() const { return x1 - x0; }
  uint32_t height() const { return y1 - y0; }
  bool operator==(const PixelRegion&) const = default;
};

}  // namespace shadelab
