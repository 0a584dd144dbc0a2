// Split renders through the CLI (docs/farm.md): tiles merged by `shadelab merge` equal the whole
// render bit for bit at every shading frequency, with anti-aliasing and on the ray tracer; a region
// is the same pixels; merge refuses tiles that do not belong together; frames of a sequence equal
// the same frames rendered alone.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "image/exr.h"
#include "testing/run.h"
#include "testing/temp_dir.h"

using namespace shadelab;
using shadelab::testing::runShadelab;

namespace {

constexpr int kW = 40, kH = 14;

class Tiles : public shadelab::testing::TempDirTest {
protected:
  Tiles() : TempDirTest("tiles") {}

  std::string size() const { return " -W " + std::to_string(kW) + " -H " + std::to_string(kH) + " "; }

  // Renders the whole image and N tiles, merges them, and compares every layer and channel.
  void expectTilesMergeToTheWhole(const std::string& settings, int n)
  {
    SCOPED_TRACE(settings + " in " + std::to_string(n) + " tiles");
    const std::string whole = path("whole.exr"), merged = path("merged.exr");
    auto r = runShadelab("render --validate " + settings + size() + "-o " + whole);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::string tiles;
    for (int k = 1; k <= n; ++k) {
      const std::string t = path("t" + std::to_string(k) + ".exr");
      std::string args = "render --validate " + settings + size();  // (one long concatenation trips GCC 12's -Wstringop-overflow)
      args += "--tile " + std::to_string(k) + "/" + std::to_string(n) + " -o " + t;
      r = runShadelab(args);
      ASSERT_EQ(r.exitCode, 0) << r.err;
      tiles += " " + t;
    }
    r = runShadelab("merge" + tiles + " -o " + merged);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const ExrImage a = readExr(whole), b = readExr(merged);
    ASSERT_EQ(b.width, uint32_t(kW));
    ASSERT_EQ(b.height, uint32_t(kH));
    EXPECT_EQ(a.layers, b.layers);
    EXPECT_EQ(a.channels, b.channels);
    EXPECT_EQ(a.channelTypes, b.channelTypes);
    EXPECT_EQ(std::get<double>(b.attributes.at("shadelabMergedTiles")), double(n));
    EXPECT_FALSE(b.attributes.contains("shadelabTile"));
    for (const char* key : {"brdf", "shading", "renderer", "shadelabSettings", "filter"})
      EXPECT_EQ(a.attributes.at(key), b.attributes.at(key)) << key;
  }
};

TEST_F(Tiles, RasterTilesMergeToTheWholeImageAtEveryShading)
{
  for (const char* shading : {"flat", "gouraud", "phong"})
    for (int n : {1, 2, 7})
      expectTilesMergeToTheWhole(std::string("--shading ") + shading + " --tessellation 8 --exr-type float", n);
}

TEST_F(Tiles, AntiAliasedAndHalfTilesMergeToTheWholeImage)
{
  for (int n : {2, 7})
    expectTilesMergeToTheWhole("--spp 4 --filter mitchell --tessellation 8 --aov depth,normal,instance", n);
  // One pixel row per tile.
  expectTilesMergeToTheWhole("--spp 4 --tessellation 8", kH);
}

TEST_F(Tiles, RayTracedTilesMergeToTheWholeImage)
{
  for (int n : {1, 2, 7})
    expectTilesMergeToTheWhole("--renderer ray --spp 2 --exr-type float --aov depth,instance", n);
  expectTilesMergeToTheWhole("--renderer ray", kH);
}

TEST_F(Tiles, ARegionIsTheSamePixelsOfTheWholeImage)
{
  for (const char* renderer : {"raster", "ray"}) {
    const std::string settings = std::string("--renderer ") + renderer + " --spp 2 --exr-type float" + size();
    auto r = runShadelab("render --validate " + settings + "-o " + path("whole.exr"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = runShadelab("render --validate " + settings + "--region 7,3,29,11 -o " + path("box.exr"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const ExrImage whole = readExr(path("whole.exr")), box = readExr(path("box.exr"));
    ASSERT_EQ(box.width, 22u);
    ASSERT_EQ(box.height, 8u);
    EXPECT_EQ(box.window.displayWidth, uint32_t(kW));
    EXPECT_EQ(box.window.displayHeight, uint32_t(kH));
    EXPECT_EQ(box.window.x, 7u);
    EXPECT_EQ(box.window.y, 3u);
    EXPECT_EQ(std::get<std::string>(box.attributes.at("shadelabRegion")), "7,3,29,11");
    const std::vector<float>&w = whole.layers.at(""), &b = box.layers.at("");
    for (uint32_t y = 0; y < 8; ++y)
      for (uint32_t x = 0; x < 22; ++x)
        for (int c = 0; c < 4; ++c)
          ASSERT_EQ(b[(y * 22 + x) * 4 + c], w[((y + 3) * kW + x + 7) * 4 + c]) << renderer << " at " << x << "," << y;
  }
}

TEST_F(Tiles, MergeRefusesTilesThatDoNotBelongTogether)
{
  for (int k = 1; k <= 3; ++k) {
    const auto r = runShadelab("render --validate" + size() + "--tile " + std::to_string(k) + "/3 -o " +
                               path("t" + std::to_string(k) + ".exr"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
  }
  auto r = runShadelab("render --validate --brdf lambert" + size() + "--tile 3/3 -o " + path("lambert3.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  r = runShadelab("render --validate -W 40 -H 15 --tile 3/3 -o " + path("taller3.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  r = runShadelab("render --validate" + size() + "--tile 2/2 -o " + path("half2.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::ofstream(path("out.exr")) << "old";
  const std::string t1 = path("t1.exr"), t2 = path("t2.exr"), t3 = path("t3.exr");
  const std::pair<std::string, std::string> cases[] = {
    {t1 + " " + t2, "no tile covers pixels in rows 9-13"},
    {t1 + " " + t3, "rows 4-8"},
    {t1 + " " + t2 + " " + t3 + " " + t2, "t2.exr: overlaps"},
    {t1 + " " + t2 + " " + path("half2.exr"), "half2.exr: overlaps"},
    {t1 + " " + t2 + " " + path("lambert3.exr"), "lambert3.exr: brdf 'lambert' differs from"},
    {t1 + " " + t2 + " " + path("taller3.exr"), "taller3.exr: its whole image is 40x15"},
    {t1 + " " + t2 + " " + path("missing.exr"), "missing.exr"},
  };
  for (const auto& [tiles, what] : cases) {
    r = runShadelab("merge " + tiles + " -o " + path("out.exr"));
    EXPECT_EQ(r.exitCode, 1) << tiles;
    EXPECT_NE(r.err.find(what), std::string::npos) << tiles << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    std::ifstream in(path("out.exr"));
    std::stringstream s;
    s << in.rdbuf();
    EXPECT_EQ(s.str(), "old") << tiles;
  }
  // Any order will do.
  r = runShadelab("merge " + t3 + " " + t1 + " " + t2 + " -o " + path("out.exr") + " --png " + path("out.png"));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(std::filesystem::is_regular_file(path("out.png")));
}

TEST_F(Tiles, EachFrameOfASequenceEqualsTheFrameRenderedAlone)
{
  auto r = runShadelab("render --validate" + size() + "--frames 0:2 --orbit 30 -o " + path("f.####.exr") + " --png " +
                       path("f.####.png"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (int f = 0; f <= 2; ++f) {
    EXPECT_TRUE(std::filesystem::is_regular_file(path("f.000" + std::to_string(f) + ".png")));
    r = runShadelab("render --validate" + size() + "--frames " + std::to_string(f) + ":" + std::to_string(f) + " --orbit 30 -o " +
                    path("alone.exr"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const ExrImage seq = readExr(path("f.000" + std::to_string(f) + ".exr")), alone = readExr(path("alone.exr"));
    EXPECT_EQ(seq.layers, alone.layers) << "frame " << f;
    EXPECT_EQ(std::get<double>(seq.attributes.at("frame")), double(f));
    EXPECT_EQ(std::get<double>(seq.attributes.at("orbitDegreesPerFrame")), 30.0);
  }
  EXPECT_NE(readExr(path("f.0000.exr")).layers, readExr(path("f.0001.exr")).layers);
  // A sweep runs over the sequence: --frame picks one frame of it.
  r = runShadelab("render --validate --brdf ggx" + size() + "--frames 0:2 --sweep roughness=0.1:0.9 -o " + path("s##.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  r = runShadelab("render --validate --brdf ggx" + size() + "--frames 0:2 --frame 1 --sweep roughness=0.1:0.9 -o " +
                  path("one.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(readExr(path("s01.exr")).layers, readExr(path("one.exr")).layers);
  r = runShadelab("render --validate --brdf ggx --param roughness=0.5" + size() + "-o " + path("mid.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(readExr(path("s01.exr")).layers, readExr(path("mid.exr")).layers);
}

TEST_F(Tiles, BadSplitsAreUsageErrors)
{
  const std::pair<std::string, std::string> cases[] = {
    {"--tile 0/3", "--tile 0/3"},
    {"--tile 4/3", "--tile 4/3"},
    {"--tile 3", "--tile 3"},
    {"--tile 1/15", "at most one band per row"},
    {"--tile 1/2 --region 0,0,1,1", "give one"},
    {"--region 0,0,41,2", "--region 0,0,41,2"},
    {"--region 5,5,5,6", "--region 5,5,5,6"},
    {"--region 1,2,3", "--region 1,2,3"},
    {"--tile 1/2 --png " + path("p.png"), "--png previews a whole image"},
    {"--tile 1/2 --compare", "--compare"},
    {"--frames 3:1", "--frames 3:1"},
    {"--frames a:b", "--frames a:b"},
    {"--orbit 10", "needs --frames"},
    {"--frame 1", "--frame F picks one frame"},
    {"--frames 0:2 --frame 3", "--frame 3 is not in --frames 0:2"},
  };
  for (const auto& [args, what] : cases) {
    const auto r = runShadelab("render --validate" + size() + args + " -o " + path("x.exr"));
    EXPECT_EQ(r.exitCode, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(path("x.exr"))) << args;
  }
  const auto r = runShadelab("render --validate" + size() + "--frames 0:1 -o " + path("x.exr"));
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("needs a run of #"), std::string::npos) << r.err;
}

}  // namespace
