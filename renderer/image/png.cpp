#include "image/png.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <span>
#include <vector>

#include <zlib.h>

namespace {
// stb's PNG writer, with zlib's deflate for its own: at level 1 about three times as fast on a
// 1080p preview, for the same pixels.
unsigned char* zlibCompress(unsigned char* data, int size, int* outSize, int level)
{
  uLongf bound = compressBound(uLong(size));
  auto* out = static_cast<unsigned char*>(std::malloc(bound));
  if (!out || compress2(out, &bound, data, uLong(size), level) != Z_OK) {
    std::free(out);
    return nullptr;
  }
  *outSize = int(bound);
  return out;
}
}  // namespace

#define STBIW_ZLIB_COMPRESS zlibCompress
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>

#include <Imath/half.h>

#include "error.h"
#include "image/atomic_file.h"
#include "vk/resources.h"  // HostVector: large, not zeroed, in huge pages

namespace shadelab {

float linearToSrgb(float c)
{
  c = std::clamp(std::isfinite(c) ? c : 0.0f, 0.0f, 1.0f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

namespace {

void writeRgb8(const std::filesystem::path& path, uint32_t width, uint32_t height, std::span<const uint8_t> pixels)
{
  checkPngSize(path, width, height);
  // A fixed Sub filter at zlib level 1 is about twice as fast as stb's per-row filter search for
  // a few percent more bytes; a preview favours speed.
  stbi_write_force_png_filter = 1;
  stbi_write_png_compression_level = 1;
  int size = 0;
  std::unique_ptr<unsigned char, decltype(&std::free)> png(
    stbi_write_png_to_mem(pixels.data(), int(width * 3), int(width), int(height), 3, &size), &std::free);
  if (!png) throw Error(path.string() + ": cannot encode the PNG file (out of memory)");
  OutputWriter out(path);
  out.write(png.get(), size_t(size));
  out.commit();
}

}  // namespace

std::optional<ToneCurve> parseToneCurve(std::string_view name)
{
  for (ToneCurve c : {ToneCurve::Clamp, ToneCurve::Reinhard, ToneCurve::Aces})
    if (name == toString(c)) return c;
  return std::nullopt;
}

std::string_view toString(ToneCurve curve)
{
  switch (curve) {
    case ToneCurve::Clamp: return "clamp";
    case ToneCurve::Reinhard: return "reinhard";
    case ToneCurve::Aces: return "aces";
  }
  return "clamp";
}

float toneMapped(float x, ToneCurve curve)
{
  if (std::isnan(x) || x <= 0.0f) return 0.0f;
  if (std::isinf(x)) return 1.0f;
  switch (curve) {
    case ToneCurve::Clamp: return std::min(x, 1.0f);
    case ToneCurve::Reinhard: return x / (1.0f + x);
    case ToneCurve::Aces:
      // In double: x^2 overflows float for the largest radiances.
      return float(std::clamp(double(x) * (2.51 * x + 0.03) / (double(x) * (2.43 * x + 0.59) + 0.14), 0.0, 1.0));
  }
  return 0.0f;
}

void checkPngSize(const std::filesystem::path& path, uint64_t width, uint64_t height)
{
  // stb_image_write counts the encoded file in an int: the raw rows, plus zlib's margin, must fit.
  if (width > (1u << 20) || height > (1u << 20) || (width * 3 + 1) * height > uint64_t(INT32_MAX) / 2)
    throw UsageError(path.string() + ": a " + std::to_string(width) + "x" + std::to_string(height) +
                     " PNG is larger than the PNG encoder can write (about 350 million pixels); leave out --png");
}

void writePngPreview(const std::filesystem::path& path, uint32_t width, uint32_t height, const float* rgba,
                     const ToneMap& toneMap)
{
  const float scale = std::exp2(toneMap.exposure);
  // A 4096-entry table of the transfer function keeps 1080p previews to a few milliseconds.
  static const std::vector<uint8_t> table = [] {
    std::vector<uint8_t> t(4097);
    for (size_t i = 0; i < t.size(); ++i)
      t[i] = uint8_t(std::lround(linearToSrgb(float(i) / 4096.0f) * 255.0f));
    return t;
  }();
  HostVector<uint8_t> pixels(size_t(width) * height * 3);  // every byte is written
  for (size_t i = 0, n = size_t(width) * height; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      const float v = rgba[i * 4 + size_t(c)] * scale;
      // Clamp (the default) as it always was: a NaN or an Inf gives black.
      const float t =
        toneMap.curve == ToneCurve::Clamp ? (std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f) : toneMapped(v, toneMap.curve);
      pixels[i * 3 + size_t(c)] = table[size_t(t * 4096.0f)];
    }
  }
  writeRgb8(path, width, height, pixels);
}

void writePngPreview(const std::filesystem::path& path, uint32_t width, uint32_t height, const uint16_t* rgbaHalf,
                     const ToneMap& toneMap)
{
  // Every half value has its own entry: exposure, the curve and sRGB folded into one lookup.
  const float scale = std::exp2(toneMap.exposure);
  std::vector<uint8_t> table(65536);
  for (uint32_t bits = 0; bits < 65536; ++bits) {
    const float v = float(half(half::FromBits, uint16_t(bits))) * scale;
    table[bits] =
      uint8_t(std::lround(linearToSrgb(toneMap.curve == ToneCurve::Clamp ? v : toneMapped(v, toneMap.curve)) * 255.0f));
  }
  HostVector<uint8_t> pixels(size_t(width) * height * 3);  // every byte is written
  for (size_t i = 0, n = size_t(width) * height; i < n; ++i)
    for (int c = 0; c < 3; ++c)
      pixels[i * 3 + size_t(c)] = table[rgbaHalf[i * 4 + size_t(c)]];
  writeRgb8(path, width, height, pixels);
}

}  // namespace shadelab
