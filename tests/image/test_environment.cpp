// Environment maps read from OpenEXR and Radiance files (image/environment.h): values as written,
// and every way a file can be wrong refused with a line naming the file and what is wrong.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <gtest/gtest.h>
#include <stb_image_write.h>

#include "error.h"
#include "image/environment.h"
#include "image/exr.h"
#include "testing/temp_dir.h"

using namespace shadelab;
namespace fs = std::filesystem;

namespace {

class Environment : public shadelab::testing::TempDirTest {
protected:
  Environment() : TempDirTest("env") {}
};

// Radiance above 1 and across the channels, as RGBA floats.
std::vector<float> sky(uint32_t w, uint32_t h)
{
  std::vector<float> px(size_t(w) * h * 4);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      float* p = &px[(size_t(y) * w + x) * 4];
      p[0] = 0.1f + 20.0f * float(x) / float(w);
      p[1] = 0.2f + float(y) / float(h);
      p[2] = 0.5f + 0.01f * float(x + y);
      p[3] = 1.0f;
    }
  return px;
}

void writeMap(const fs::path& p, uint32_t w, uint32_t h, const std::vector<float>& px)
{
  writeExr(p, {ExrLayer{.name = "", .width = w, .height = h, .rgba = px.data()}}, ExrPixelType::Float, {});
}

// As it is, NaN and infinity included (writeExr replaces those, as every output of shadelab).
void writeRawExr(const fs::path& p, uint32_t w, uint32_t h, const std::vector<float>& px)
{
  Imf::Header header(static_cast<int>(w), static_cast<int>(h));
  Imf::FrameBuffer fb;
  const char* names[] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
    fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(px.data() + c), 4 * sizeof(float), 4 * sizeof(float) * w));
  }
  Imf::OutputFile file(p.c_str(), header);
  file.setFrameBuffer(fb);
  file.writePixels(int(h));
}

void writeHdr(const fs::path& p, uint32_t w, uint32_t h, const std::vector<float>& px)
{
  std::vector<float> rgb;
  for (size_t i = 0; i < px.size(); i += 4)
    rgb.insert(rgb.end(), {px[i], px[i + 1], px[i + 2]});
  ASSERT_NE(stbi_write_hdr(p.c_str(), int(w), int(h), 3, rgb.data()), 0);
}

std::string errorOf(const fs::path& p)
{
  try {
    loadEnvironment(p);
  } catch (const UsageError& e) {
    return std::string("usage: ") + e.what();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_F(Environment, ExrAndHdrMapsReadAsWritten)
{
  const uint32_t w = 64, h = 32;
  const std::vector<float> px = sky(w, h);
  writeMap(dir / "sky.exr", w, h, px);
  writeHdr(dir / "sky.hdr", w, h, px);
  const EnvironmentMap exr = loadEnvironment(dir / "sky.exr"), hdr = loadEnvironment(dir / "sky.hdr");
  for (const EnvironmentMap* m : {&exr, &hdr}) {
    ASSERT_EQ(m->width, w);
    ASSERT_EQ(m->height, h);
    ASSERT_EQ(m->radiance.size(), size_t(w) * h);
  }
  for (size_t i = 0; i < size_t(w) * h; ++i)
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(exr.radiance[i][c], px[4 * i + size_t(c)]) << i;
      // RGBE keeps 8 bits of mantissa under a shared exponent: within 1% of the largest channel.
      EXPECT_NEAR(hdr.radiance[i][c], px[4 * i + size_t(c)], 0.01f * std::max({px[4 * i], px[4 * i + 1], px[4 * i + 2]})) << i;
    }
  EXPECT_EQ(loadEnvironment(dir / "sky.exr").hash, exr.hash) << "the hash is the texels'";
  EXPECT_NE(exr.hash, hdr.hash);
}

TEST_F(Environment, BadMapsAreRefusedNamingTheFileAndTheFault)
{
  const uint32_t w = 64, h = 32;
  std::vector<float> px = sky(w, h);
  writeMap(dir / "square.exr", 32, 32, sky(32, 32));
  writeHdr(dir / "square.hdr", 48, 32, sky(48, 32));
  for (auto [value, name] : {std::pair{std::numeric_limits<float>::quiet_NaN(), "nan"},
                             std::pair{std::numeric_limits<float>::infinity(), "inf"}, std::pair{-0.5f, "negative"}}) {
    std::vector<float> bad = px;
    bad[(size_t(3) * w + 5) * 4 + 1] = value;
    writeRawExr(dir / (std::string(name) + ".exr"), w, h, bad);
  }
  writeMap(dir / "whole.exr", w, h, px);
  writeHdr(dir / "whole.hdr", w, h, px);
  for (const char* name : {"whole.exr", "whole.hdr"}) {
    const fs::path whole = dir / name, cut = dir / (std::string("cut") + fs::path(name).extension().string());
    std::ifstream in(whole, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 2 / 3);
  }
  // A header that claims 40000 x 20000 texels, refused before anything is allocated.
  std::ofstream(dir / "huge.hdr", std::ios::binary) << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 20000 +X 40000\n";
  std::ofstream(dir / "text.hdr") << "not an image\n";
  std::ofstream(dir / "sky.png") << "x";

  const std::pair<const char*, const char*> cases[] = {
    {"square.exr", "not an equirectangular map: 32 x 32 texels"},
    {"square.hdr", "not an equirectangular map: 48 x 32 texels"},
    {"nan.exr", "texel (5, 3): NaN radiance"},
    {"inf.exr", "texel (5, 3): infinite radiance"},
    {"negative.exr", "texel (5, 3): negative radiance -0.5"},
    {"cut.exr", "cut.exr: "},
    {"cut.hdr", "truncated or corrupt"},
    {"huge.hdr", "40000 x 20000 texels, more than the 16384 x 8192 read"},
    {"text.hdr", "not a Radiance .hdr file"},
    {"missing.exr", "no such file"},
    {"sky.png", "usage: "},
  };
  for (const auto& [name, message] : cases) {
    const std::string e = errorOf(dir / name);
    EXPECT_NE(e.find(message), std::string::npos) << name << ": " << e;
    EXPECT_NE(e.find(name), std::string::npos) << name << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << name << ": one line, " << e;
  }
}
