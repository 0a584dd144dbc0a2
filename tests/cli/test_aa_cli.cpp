// shadelab render --spp / --filter on the raster path as a user meets it: the attributes, clean
// silhouettes at every shading frequency, identical files from two runs, and every bad value a usage
// error with nothing written.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "image/exr.h"
#include "testing/run.h"
#include "testing/temp_dir.h"

using namespace shadelab;
using shadelab::testing::runShadelab;
using shadelab::testing::TempDirTest;
namespace fs = std::filesystem;

namespace {

class AntiAliasCli : public TempDirTest {
protected:
  AntiAliasCli() : TempDirTest("aa-cli") {}
};

}  // namespace

TEST_F(AntiAliasCli, SixteenSamplesAtEveryShadingFrequency)
{
  for (const char* shading : {"flat", "gouraud", "phong"}) {
    const std::string out = path(std::string(shading) + ".exr");
    const auto r = runShadelab(std::string("render --spp 16 --shading ") + shading + " -o " + out + " --png " +
                               path(std::string(shading) + ".png") + " --tonemap aces -W 160 -H 90 --validate");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "");
    const ExrImage img = readExr(out);
    EXPECT_EQ(std::get<double>(img.attributes.at("spp")), 16.0);
    EXPECT_EQ(std::get<std::string>(img.attributes.at("filter")), "gaussian");
    EXPECT_EQ(std::get<std::string>(img.attributes.at("renderer")), "raster");
    for (float v : img.layers.at(""))
      ASSERT_TRUE(std::isfinite(v) && v >= 0.0f);
  }
}

TEST_F(AntiAliasCli, TwoRunsWriteTheSamePixels)
{
  for (const char* run : {"a", "b"}) {
    const auto r = runShadelab("render --spp 9 --filter tent --exr-type float -o " + path(std::string(run) + ".exr") +
                               " -W 96 -H 54 --validate");
    ASSERT_EQ(r.exitCode, 0) << r.err;
  }
  EXPECT_EQ(readExr(path("a.exr")).layers, readExr(path("b.exr")).layers);
}

// --compare's Phong panel is the anti-aliased Phong render itself.
TEST_F(AntiAliasCli, CompareRendersEachFrequencyWithTheSamples)
{
  auto r = runShadelab("render --compare --spp 4 -o " + path("c.exr") + " -W 64 -H 36 --exr-type float --validate");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  r = runShadelab("render --spp 4 -o " + path("p.exr") + " -W 64 -H 36 --exr-type float --validate");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const ExrImage c = readExr(path("c.exr")), p = readExr(path("p.exr"));
  ASSERT_EQ(c.width, 192u);
  EXPECT_EQ(std::get<double>(c.attributes.at("spp")), 4.0);
  EXPECT_TRUE(c.layers.contains("difference"));
  const std::vector<float>&cp = c.layers.at(""), &pp = p.layers.at("");
  for (uint32_t y = 0; y < 36; ++y)
    for (uint32_t x = 0; x < 64 * 4; ++x)
      ASSERT_EQ(cp[(size_t(y) * 192 + 128) * 4 + x], pp[size_t(y) * 64 * 4 + x]) << x << "," << y;
}

// --aov on both renderers: the layers under their names, the ids as UINT, beside the beauty pass.
TEST_F(AntiAliasCli, AovLayersOfBothRenderers)
{
  for (const char* renderer : {"raster", "ray"}) {
    const std::string out = path(std::string(renderer) + ".exr");
    const auto r = runShadelab(std::string("render --renderer ") + renderer +
                               " --spp 4 --aov depth,position,normal,albedo,uv,instance,material,nonfinite -o " + out +
                               " -W 64 -H 36 --validate");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const ExrImage img = readExr(out);
    for (const char* name :
         {"R", "G", "B", "A", "Depth.Z", "Position.X", "Position.Y", "Position.Z", "Normal.X", "Normal.Y", "Normal.Z", "Albedo.R",
          "Albedo.G", "Albedo.B", "UV.U", "UV.V", "InstanceId.id", "MaterialId.id", "NonFinite.Y"})
      EXPECT_TRUE(img.channelTypes.contains(name)) << renderer << " " << name;
    EXPECT_EQ(img.channelTypes.at("InstanceId.id"), ExrImage::ChannelType::Uint);
    EXPECT_EQ(img.channelTypes.at("Depth.Z"), ExrImage::ChannelType::Half);
    // The default scene's back plane is the last of its 26 instances, 7 units from the camera.
    const std::vector<float>& ids = img.channels.at("InstanceId.id");
    EXPECT_EQ(ids[0], 26.0f) << renderer;
    EXPECT_NEAR(img.channels.at("Depth.Z")[0], 7.0f, 0.01f) << renderer;
    EXPECT_EQ(*std::max_element(ids.begin(), ids.end()), 26.0f);
    EXPECT_EQ(*std::min_element(ids.begin(), ids.end()), 1.0f);
    // OpenEXR's own exrheader (tools/setup installs it) lists the layers with their types.
    if (std::system("command -v exrheader >/dev/null 2>&1") != 0) {
      std::printf("exrheader not found; skipping its check\n");
      continue;
    }
    std::string listing;
    if (FILE* p = ::popen(("exrheader " + out).c_str(), "r")) {
      char buf[4096];
      for (size_t n; (n = std::fread(buf, 1, sizeof(buf), p)) > 0;)
        listing.append(buf, n);
      EXPECT_EQ(::pclose(p), 0);
    }
    for (const char* line : {"Depth.Z, 16-bit floating-point", "InstanceId.id, 32-bit unsigned integer",
                             "MaterialId.id, 32-bit unsigned integer", "Normal.X, 16-bit floating-point",
                             "UV.V, 16-bit floating-point", "NonFinite.Y, 16-bit floating-point"})
      EXPECT_NE(listing.find(line), std::string::npos) << renderer << ": " << line << " in\n" << listing;
  }
}

TEST_F(AntiAliasCli, BadSamplingIsAUsageErrorAndWritesNothing)
{
  const std::pair<const char*, const char*> cases[] = {
    {"--spp 0", "--spp 0"},
    {"--spp -2", "--spp -2"},
    {"--spp 70000", "--spp 70000"},
    {"--spp many", "--spp"},
    {"--spp 2 --filter mitchell", "--filter mitchell with --spp 2"},
    {"--spp 4 --filter lanczos", "--filter lanczos"},
    {"--tonemap filmic", "--tonemap filmic"},
    {"--aov depth,zbuffer", "unknown layer 'zbuffer'"},
    {"--aov normal,normal", "'normal' is named twice"},
    {"--aov depth --compare", "--aov"},
  };
  for (const auto& [args, message] : cases) {
    const auto r =
      runShadelab(std::string("render ") + args + " -o " + path("x.exr") + " --png " + path("x.png") + " -W 16 -H 16");
    EXPECT_EQ(r.exitCode, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
    // One line; CLI11's own parse errors (a value that is not a number) add where help is.
    const std::string firstLine = r.err.substr(0, r.err.find('\n') + 1);
    EXPECT_TRUE(r.err == firstLine || r.err == firstLine + "Run with --help for usage.\n") << args << ": " << r.err;
    EXPECT_TRUE(fs::is_empty(dir)) << args;
  }
}
