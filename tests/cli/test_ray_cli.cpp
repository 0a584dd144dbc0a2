// shadelab render --renderer ray as a user meets it: the README's command, the header attributes,
// --compare's two panels, a glTF scene, and every bad option a usage error with no file written.
#include <chrono>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "image/exr.h"
#include "testing/corpus.h"
#include "testing/run.h"
#include "testing/temp_dir.h"

using namespace shadelab;
using shadelab::testing::runShadelab;
using shadelab::testing::TempDirTest;
namespace fs = std::filesystem;

namespace {

class RayCli : public TempDirTest {
protected:
  RayCli() : TempDirTest("ray-cli") {}
};

}  // namespace

TEST_F(RayCli, RendersTheDefaultSceneWithItsAttributes)
{
  const auto r = runShadelab("render --renderer ray -o " + path("ray.exr") + " --png " + path("ray.png") +
                             " -W 96 -H 54 --spp 4 --filter mitchell --max-depth 3 --validate");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const ExrImage img = readExr(path("ray.exr"));
  EXPECT_EQ(img.width, 96u);
  EXPECT_EQ(std::get<std::string>(img.attributes.at("renderer")), "ray");
  EXPECT_EQ(std::get<double>(img.attributes.at("spp")), 4.0);
  EXPECT_EQ(std::get<double>(img.attributes.at("maxDepth")), 3.0);
  EXPECT_EQ(std::get<std::string>(img.attributes.at("filter")), "mitchell");
  EXPECT_EQ(std::get<std::string>(img.attributes.at("shadows")), "on");
  EXPECT_TRUE(fs::exists(path("ray.png")));
}

TEST_F(RayCli, CompareShowsRasterPhongAndRayWithTheirDifference)
{
  const auto r = runShadelab("render --renderer ray --compare -o " + path("c.exr") + " -W 64 -H 36 --validate");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const ExrImage img = readExr(path("c.exr"));
  EXPECT_EQ(img.width, 128u);
  ASSERT_EQ(img.layers.count("difference"), 1u);
  EXPECT_EQ(std::get<std::string>(img.attributes.at("renderer")), "raster|ray");
  // The raster panel is the reference: its half of the difference layer is zero; the ray panel's
  // is not (shadows and reflections).
  const std::vector<float>& d = img.layers.at("difference");
  double left = 0.0, right = 0.0;
  for (uint32_t y = 0; y < 36; ++y)
    for (uint32_t x = 0; x < 128; ++x)
      (x < 64 ? left : right) += std::abs(d[(size_t(y) * 128 + x) * 4]);
  EXPECT_EQ(left, 0.0);
  EXPECT_GT(right, 0.1);
}

TEST_F(RayCli, RendersAGltfScene)
{
  const auto corpus = shadelab::testing::corpusDir();
  if (!corpus) GTEST_SKIP() << "no corpus (../shared/corpus or SHADELAB_CORPUS)";
  const fs::path box = *corpus / "gltf" / "samples" / "BoxVertexColors.gltf";
  if (!fs::exists(box)) GTEST_SKIP() << box << " is missing";
  const auto r = runShadelab("render " + box.string() + " --renderer ray -o " + path("box.exr") + " -W 64 -H 64 --validate");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const ExrImage img = readExr(path("box.exr"));
  double covered = 0.0;
  for (size_t i = 3; i < img.layers.at("").size(); i += 4)
    covered += img.layers.at("")[i];
  EXPECT_GT(covered, 100.0);
}

// --instancing on traces the default scene in two levels (its wall a record, the spheres under the
// world record), says so with -v, and gives the image of one BVH to a few ulps.
TEST_F(RayCli, InstancingOnTracesTheDefaultSceneInTwoLevelsWithTheSameImage)
{
  const std::string size = " -W 96 -H 54 --exr-type float --validate";
  const auto on = runShadelab("render --renderer ray --instancing on -v -o " + path("on.exr") + size);
  ASSERT_EQ(on.exitCode, 0) << on.err;
  EXPECT_NE(on.err.find("two-level BVH: 2 instances over 1 meshes' bottom BVHs"), std::string::npos) << on.err;
  const auto off = runShadelab("render --renderer ray --instancing off -o " + path("off.exr") + size);
  ASSERT_EQ(off.exitCode, 0) << off.err;
  const ExrImage twoLevels = readExr(path("on.exr")), oneBvh = readExr(path("off.exr"));
  const std::vector<float>&a = twoLevels.layers.at(""), &b = oneBvh.layers.at("");
  ASSERT_EQ(a.size(), b.size());
  size_t differ = 0;
  for (size_t i = 0; i < a.size(); ++i)
    differ += std::abs(a[i] - b[i]) > 1e-5f + 1e-4f * std::abs(b[i]);
  EXPECT_LE(differ, a.size() / 1000);
}

TEST_F(RayCli, BadOptionsAreUsageErrorsAndWriteNothing)
{
  const std::pair<const char*, const char*> cases[] = {
    {"--renderer ray --max-depth 0", "--max-depth 0"},
    {"--renderer ray --max-depth -3", "--max-depth -3"},
    {"--renderer ray --max-depth 100000", "--max-depth 100000"},
    {"--renderer ray --spp 0", "--spp 0"},
    {"--renderer ray --filter lanczos", "--filter lanczos"},
    {"--renderer pathtracer", "--renderer pathtracer"},
    {"--max-depth 3", "apply to --renderer ray"},
    {"--instancing on", "apply to --renderer ray"},
    {"--renderer ray --instancing sometimes", "--instancing sometimes"},
    {"--renderer ray --spp 3 --filter mitchell", "--filter mitchell with --spp 3"},
    {"--renderer ray --shading flat", "apply to --renderer raster"},
  };
  for (const auto& [args, message] : cases) {
    const auto r = runShadelab(std::string("render ") + args + " -o " + path("x.exr") + " -W 16 -H 16");
    EXPECT_EQ(r.exitCode, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_TRUE(fs::is_empty(dir)) << args;
  }
}

TEST_F(RayCli, AnEndlessModelStopsAtTheTimeoutWithNoFile)
{
  // Each tile is one submission waited on with --timeout, so a model that never returns ends the
  // run (exit 1) instead of hanging it.
  const std::string brdf = path("endless.brdf");
  std::ofstream(brdf) << "analytic\n::begin parameters\nfloat step_ 0 1 0.5\n::end parameters\n::begin shader\n"
                         "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
                         "    float x = 0.0;\n    for (uint i = 0u; ; i++) {\n        x += step_ * sin(float(i));\n"
                         "        if (x > 1e30) break;\n    }\n    return vec3(x);\n}\n::end shader\n";
  const auto start = std::chrono::steady_clock::now();
  const auto r =
    runShadelab("render --renderer ray --brdf " + brdf + " -o " + path("x.exr") + " -W 1024 -H 1024 --timeout 2 --validate");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("did not finish within 2 s"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("x.exr")));
  EXPECT_LT(seconds, 30.0);
}
