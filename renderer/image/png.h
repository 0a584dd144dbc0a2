// The PNG preview: linear radiance scaled by 2^exposure, a tone curve into [0, 1], the sRGB
// transfer, 8 bits.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string_view>

namespace shadelab {

// The tone curves, each applied to the red, green and blue values alike (docs/cli.md): clamp to 1
// (the default: the radiance as it is, clipped where above 1), Reinhard's x / (1 + x), and
// Narkowicz's fit of the ACES filmic curve, x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14).
enum class ToneCurve { Clamp, Reinhard, Aces };
std::optional<ToneCurve> parseToneCurve(std::string_view name);
std::string_view toString(ToneCurve curve);

struct ToneMap {
  float exposure = 0.0f;  // stops
  ToneCurve curve = ToneCurve::Clamp;
};

// The curve at one linear value (exposure applied), in [0, 1]; 0 for NaN.
float toneMapped(float linear, ToneCurve curve);

// Writes atomically; throws Error naming the file on failure. From float or IEEE-half RGBA.
void writePngPreview(const std::filesystem::path& path, uint32_t width, uint32_t height, const float* rgba,
                     const ToneMap& toneMap = {});
void writePngPreview(const std::filesystem::path& path, uint32_t width, uint32_t height, const uint16_t* rgbaHalf,
                     const ToneMap& toneMap = {});

// Throws UsageError when a width x height preview is beyond the encoder's limits; checked before
// rendering so no work is wasted.
void checkPngSize(const std::filesystem::path& path, uint64_t width, uint64_t height);

// The sRGB transfer function of one linear value in [0, 1].
float linearToSrgb(float linear);

}  // namespace shadelab
