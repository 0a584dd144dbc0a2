#include "image/environment.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <string>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <stb_image.h>

#include "error.h"

namespace shadelab {

namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) { throw Error(path.string() + ": " + what); }

void checkSize(const std::filesystem::path& path, int64_t width, int64_t height)
{
  if (width <= 0 || height <= 0) fail(path, "an empty image");
  if (width != 2 * height)
    fail(path, "not an equirectangular map: " + std::to_string(width) + " x " + std::to_string(height) +
                 " texels, where the width must be twice the height");
  if (width > kMaxEnvironmentWidth)
    fail(path, std::to_string(width) + " x " + std::to_string(height) + " texels, more than the " +
                 std::to_string(kMaxEnvironmentWidth) + " x " + std::to_string(kMaxEnvironmentWidth / 2) + " read");
}

EnvironmentMap readExrMap(const std::filesystem::path& path)
{
  EnvironmentMap map;
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
    checkSize(path, w, h);
    for (const char* c : {"R", "G", "B"})
      if (!file.header().channels().findChannel(c)) fail(path, std::string("no ") + c + " channel (an RGB image is needed)");
    map.width = uint32_t(w);
    map.height = uint32_t(h);
    map.radiance.assign(size_t(w) * h, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
    // The slices point at the vector as if it began at the data window's corner.
    char* base =
      reinterpret_cast<char*>(map.radiance.data()) - (int64_t(dw.min.x) + int64_t(dw.min.y) * w) * int64_t(sizeof(glm::vec4));
    Imf::FrameBuffer fb;
    const char* names[] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c)
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), sizeof(glm::vec4), sizeof(glm::vec4) * size_t(w)));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail(path, e.what());
  }
  return map;
}

// The end of a Radiance file's pixels from `at` (stb_image's reading of them: flat RGBE, or per
// scanline run-length encoded), or SIZE_MAX where the file ends first: stb_image reads past the end
// as zeros, so a truncated file would load without a word.
size_t hdrPixelsEnd(const std::vector<unsigned char>& bytes, size_t at, uint32_t width, uint32_t height)
{
  const size_t n = bytes.size();
  const size_t flat = size_t(width) * height * 4;
  if (width < 8 || width >= 32768) return at + flat <= n ? at + flat : SIZE_MAX;
  for (uint32_t y = 0; y < height; ++y) {
    if (at + 4 > n) return SIZE_MAX;
    if (bytes[at] != 2 || bytes[at + 1] != 2 || (bytes[at + 2] & 0x80)) {
      // Not run-length encoded: stb_image then reads the whole image flat from this scanline's start
      // as if it were the first (its goto); so does this.
      return at + flat <= n ? at + flat : SIZE_MAX;
    }
    at += 4;
    for (int channel = 0; channel < 4; ++channel)
      for (uint32_t x = 0; x < width;) {
        if (at >= n) return SIZE_MAX;
        const unsigned count = bytes[at++];
        const unsigned run = count > 128 ? count - 128 : count;
        if (run == 0 || x + run > width) return SIZE_MAX;  // stb_image: "bad RLE data"
        at += count > 128 ? 1 : run;
        if (at > n) return SIZE_MAX;
        x += run;
      }
  }
  return at;
}

EnvironmentMap readHdrMap(const std::filesystem::path& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot be opened: " + std::string(std::strerror(errno)));
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The header: lines up to an empty one, then "-Y height +X width".
  size_t at = 0;
  auto line = [&]() {
    std::string s;
    while (at < bytes.size() && bytes[at] != '\n')
      s += char(bytes[at++]);
    if (at >= bytes.size()) fail(path, "truncated in its header");
    ++at;
    return s;
  };
  const std::string magic = line();
  if (magic != "#?RADIANCE" && magic != "#?RGBE") fail(path, "not a Radiance .hdr file (its first line is not #?RADIANCE)");
  bool rgbe = false;
  for (std::string s = line(); !s.empty(); s = line())
    rgbe = rgbe || s == "FORMAT=32-bit_rle_rgbe";
  if (!rgbe) fail(path, "not in 32-bit_rle_rgbe format");
  const std::string size = line();
  long long h = 0, w = 0;
  if (std::sscanf(size.c_str(), "-Y %lld +X %lld", &h, &w) != 2)
    fail(path, "resolution line '" + size + "': only -Y height +X width (rows from the top) is read");
  checkSize(path, w, h);
  if (hdrPixelsEnd(bytes, at, uint32_t(w), uint32_t(h)) == SIZE_MAX)
    fail(path, "truncated or corrupt: the file ends before its " + std::to_string(w) + " x " + std::to_string(h) + " texels do");
  int x = 0, y = 0, comp = 0;
  float* data = stbi_loadf_from_memory(bytes.data(), int(bytes.size()), &x, &y, &comp, 3);
  if (!data) fail(path, std::string("cannot be decoded: ") + stbi_failure_reason());
  EnvironmentMap map{.width = uint32_t(x), .height = uint32_t(y)};
  map.radiance.resize(size_t(x) * y);
  for (size_t i = 0; i < map.radiance.size(); ++i)
    map.radiance[i] = glm::vec4(data[3 * i], data[3 * i + 1], data[3 * i + 2], 1.0f);
  stbi_image_free(data);
  return map;
}

}  // namespace

EnvironmentMap loadEnvironment(const std::filesystem::path& path)
{
  std::string ext = path.extension().string();
  for (char& c : ext)
    c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".exr" && ext != ".hdr")
    throw UsageError(path.string() + ": an environment map is an .exr or .hdr file, not '" + ext + "'");
  if (!std::filesystem::is_regular_file(path)) fail(path, "no such file");
  EnvironmentMap map = ext == ".exr" ? readExrMap(path) : readHdrMap(path);
  uint64_t hash = 1469598103934665603ull;
  for (uint32_t y = 0; y < map.height; ++y)
    for (uint32_t x = 0; x < map.width; ++x) {
      const glm::vec4& t = map.radiance[size_t(y) * map.width + x];
      for (int c = 0; c < 3; ++c) {
        const char* what = std::isnan(t[c]) ? "NaN" : std::isinf(t[c]) ? "infinite" : t[c] < 0.0f ? "negative" : nullptr;
        if (what)
          fail(path, "texel (" + std::to_string(x) + ", " + std::to_string(y) + "): " + what + " radiance " +
                       std::to_string(t[c]) + " in channel " + "RGB"[c]);
        uint32_t bits;
        std::memcpy(&bits, &t[c], 4);
        for (int b = 0; b < 4; ++b)
          hash = (hash ^ ((bits >> (8 * b)) & 0xffu)) * 1099511628211ull;
      }
    }
  map.hash = hash;
  return map;
}

}  // namespace shadelab
