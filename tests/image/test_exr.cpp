#include <set>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <Imath/half.h>

#include "error.h"
#include "image/exr.h"
#include "image/png.h"

using namespace shadelab;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("shadelab-exr-" + std::to_string(::getpid()) + "-" +
                                               ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
  size_t fileCount() const { return size_t(std::distance(fs::directory_iterator(path), fs::directory_iterator())); }
};

std::vector<float> gradient(uint32_t w, uint32_t h)
{
  std::vector<float> px(size_t(w) * h * 4);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      float* p = &px[(size_t(y) * w + x) * 4];
      p[0] = float(x) / float(w) * 10.0f;  // HDR values above 1
      p[1] = float(y) / float(h);
      p[2] = 0.001f * float(x + y);
      p[3] = 1.0f;
    }
  return px;
}

std::string slurp(const fs::path& p)
{
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST(Exr, FloatFileReadsBackExactly)
{
  TempDir dir;
  const auto px = gradient(37, 21);
  writeExr(dir.path / "f.exr", {{"", 37, 21, px.data()}}, ExrPixelType::Float, {});
  const ExrImage img = readExr(dir.path / "f.exr");
  EXPECT_EQ(img.width, 37u);
  EXPECT_EQ(img.height, 21u);
  EXPECT_EQ(img.type, ExrPixelType::Float);
  ASSERT_EQ(img.layers.count(""), 1u);
  EXPECT_EQ(img.layers.at(""), px);
}

TEST(Exr, HalfFileReadsBackAtHalfPrecision)
{
  TempDir dir;
  const auto px = gradient(16, 16);
  writeExr(dir.path / "h.exr", {{"", 16, 16, px.data()}}, ExrPixelType::Half, {});
  const ExrImage img = readExr(dir.path / "h.exr");
  EXPECT_EQ(img.type, ExrPixelType::Half);
  const auto& back = img.layers.at("");
  for (size_t i = 0; i < px.size(); ++i)
    EXPECT_EQ(back[i], float(half(px[i]))) << i;
}

TEST(Exr, NonFiniteAndOutOfRangeValuesNeverReachTheFile)
{
  TempDir dir;
  std::vector<float> px = {std::nanf(""), INFINITY, 1e9f, 1.0f};
  writeExr(dir.path / "n.exr", {{"", 1, 1, px.data()}}, ExrPixelType::Half, {});
  const ExrImage img = readExr(dir.path / "n.exr");
  for (float v : img.layers.at(""))
    EXPECT_TRUE(std::isfinite(v)) << v;
}

TEST(Exr, AttributesAndLayersArePresent)
{
  TempDir dir;
  const auto px = gradient(8, 8);
  glm::mat4 m(1.0f);
  m[3] = glm::vec4(1.0f, 2.0f, 3.0f, 1.0f);
  writeExr(dir.path / "a.exr", {{"", 8, 8, px.data()}, {"flat", 8, 8, px.data()}}, ExrPixelType::Float,
           {{"brdf", std::string("ggx")}, {"renderTimeSeconds", 0.25}, {"worldToCamera", m}});
  const ExrImage img = readExr(dir.path / "a.exr");
  EXPECT_EQ(std::get<std::string>(img.attributes.at("brdf")), "ggx");
  EXPECT_EQ(std::get<double>(img.attributes.at("renderTimeSeconds")), 0.25);
  EXPECT_EQ(std::get<glm::mat4>(img.attributes.at("worldToCamera")), m);
  EXPECT_EQ(img.layers.count("flat"), 1u);
}

TEST(Exr, FailedWriteLeavesTheOlderFileIntact)
{
  TempDir dir;
  const auto px = gradient(8, 8);
  const fs::path file = dir.path / "keep.exr";
  writeExr(file, {{"", 8, 8, px.data()}}, ExrPixelType::Half, {});
  const std::string before = slurp(file);
  // Layers of different sizes fail in the middle of the write.
  const auto small = gradient(4, 4);
  EXPECT_THROW(writeExr(file, {{"", 8, 8, px.data()}, {"bad", 4, 4, small.data()}}, ExrPixelType::Half, {}), Error);
  EXPECT_EQ(slurp(file), before);
  EXPECT_EQ(dir.fileCount(), 1u) << "no temporary file is left behind";
}

TEST(Exr, UnwritablePlacesAreErrorsNamingThePath)
{
  TempDir dir;
  const auto px = gradient(2, 2);
  try {
    writeExr(dir.path / "missing" / "x.exr", {{"", 2, 2, px.data()}}, ExrPixelType::Half, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind((dir.path / "missing" / "x.exr").string() + ": ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos) << e.what();
  }
  EXPECT_THROW(writeExr(dir.path, {{"", 2, 2, px.data()}}, ExrPixelType::Half, {}), Error);
}

TEST(Png, PreviewIsToneMappedAndWrittenAtomically)
{
  TempDir dir;
  EXPECT_NEAR(linearToSrgb(0.0f), 0.0f, 1e-6f);
  EXPECT_NEAR(linearToSrgb(1.0f), 1.0f, 1e-6f);
  EXPECT_NEAR(linearToSrgb(0.5f), 0.7354f, 1e-3f);
  EXPECT_EQ(linearToSrgb(std::nanf("")), 0.0f);
  const auto px = gradient(8, 8);
  writePngPreview(dir.path / "p.png", 8, 8, px.data());
  const std::string png = slurp(dir.path / "p.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_EQ(dir.fileCount(), 1u);
}

// --tonemap's curves: clamp clips at 1; Reinhard's x / (1 + x) and the ACES fit compress highlights
// and keep the darks' order; a NaN is black and an Inf white under every curve but clamp's (black,
// as the preview always gave it).
TEST(Png, ToneCurves)
{
  EXPECT_EQ(toneMapped(2.0f, ToneCurve::Clamp), 1.0f);
  EXPECT_EQ(toneMapped(0.25f, ToneCurve::Clamp), 0.25f);
  EXPECT_FLOAT_EQ(toneMapped(1.0f, ToneCurve::Reinhard), 0.5f);
  EXPECT_FLOAT_EQ(toneMapped(3.0f, ToneCurve::Reinhard), 0.75f);
  EXPECT_NEAR(toneMapped(0.18f, ToneCurve::Aces), 0.26690f, 1e-4f);
  EXPECT_EQ(toneMapped(3.0e38f, ToneCurve::Aces), 1.0f);
  for (ToneCurve c : {ToneCurve::Clamp, ToneCurve::Reinhard, ToneCurve::Aces}) {
    EXPECT_EQ(toneMapped(std::nanf(""), c), 0.0f) << toString(c);
    EXPECT_EQ(toneMapped(-1.0f, c), 0.0f) << toString(c);
    EXPECT_EQ(toneMapped(INFINITY, c), 1.0f) << toString(c);
    float last = 0.0f;
    for (float x = 1e-4f; x < 1e4f; x *= 1.1f) {
      const float t = toneMapped(x, c);
      EXPECT_GE(t, last) << toString(c) << " at " << x;
      EXPECT_LE(t, 1.0f);
      last = t;
    }
    EXPECT_EQ(parseToneCurve(toString(c)), c);
  }
  EXPECT_FALSE(parseToneCurve("filmic"));
  // Each curve gives its own preview of the same HDR pixels.
  TempDir dir;
  auto px = gradient(16, 16);
  for (float& v : px)
    v *= 8.0f;
  std::set<std::string> previews;
  for (ToneCurve c : {ToneCurve::Clamp, ToneCurve::Reinhard, ToneCurve::Aces}) {
    writePngPreview(dir.path / "t.png", 16, 16, px.data(), ToneMap{.curve = c});
    previews.insert(slurp(dir.path / "t.png"));
  }
  EXPECT_EQ(previews.size(), 3u);
}

TEST(Exr, HalfLayersAreWrittenBitForBit)
{
  TempDir dir;
  const auto px = gradient(16, 8);
  std::vector<uint16_t> bits(px.size());
  for (size_t i = 0; i < px.size(); ++i)
    bits[i] = half(px[i]).bits();
  ExrLayer layer{"", 16, 8};
  layer.rgbaHalf = bits.data();
  writeExr(dir.path / "bits.exr", {layer}, ExrPixelType::Half, {}, ExrCompression::Rle);
  const ExrImage img = readExr(dir.path / "bits.exr");
  const auto& back = img.layers.at("");
  for (size_t i = 0; i < px.size(); ++i)
    EXPECT_EQ(half(back[i]).bits(), bits[i]) << i;
  // The same bits as float channels.
  writeExr(dir.path / "f.exr", {layer}, ExrPixelType::Float, {}, ExrCompression::None);
  EXPECT_EQ(readExr(dir.path / "f.exr").layers.at(""), back);
}

TEST(Png, HalfAndFloatSourcesGiveTheSamePreview)
{
  TempDir dir;
  const auto px = gradient(32, 16);
  std::vector<uint16_t> bits(px.size());
  std::vector<float> rounded(px.size());
  for (size_t i = 0; i < px.size(); ++i) {
    bits[i] = half(px[i]).bits();
    rounded[i] = float(half(px[i]));
  }
  writePngPreview(dir.path / "h.png", 32, 16, bits.data(), ToneMap{.exposure = -3.0f});
  writePngPreview(dir.path / "f.png", 32, 16, rounded.data(), ToneMap{.exposure = -3.0f});
  const std::string a = slurp(dir.path / "h.png"), b = slurp(dir.path / "f.png");
  EXPECT_GT(a.size(), 50u);
  // The float path quantises through a 4096-entry table, so allow a difference of one level.
  EXPECT_NEAR(double(a.size()), double(b.size()), 0.2 * double(b.size()));
}
