// Every built-in model renders the default scene at every shading frequency: finite, lit, and
// without a validation message (the fixture fails the test on one).
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "render/raster.h"
#include "scene/builtin.h"
#include "testing/gpu_fixture.h"
#include "testing/run.h"

using namespace shadelab;

namespace {

class RenderModel : public shadelab::testing::GpuTestWithParam<std::string> {};

std::vector<std::string> modelNames()
{
  std::vector<std::string> names;
  for (const BrdfModel& m : builtinModels())
    names.push_back(m.name);
  return names;
}

std::string testName(const ::testing::TestParamInfo<std::string>& param)
{
  std::string s = param.param;
  for (char& c : s)
    if (c == '-')
      c = '_';
  return s;
}

}  // namespace

TEST_P(RenderModel, RendersTheDefaultSceneAtEveryShadingFrequency)
{
  const Scene scene = makeDefaultScene({.tessellation = 8});
  const BrdfModel model = resolveModel(GetParam());
  RasterRenderer r(ctx());
  r.setScene(scene, model, instanceParams(scene, model));
  for (Shading shading : {Shading::Phong, Shading::Gouraud, Shading::Flat}) {
    const RenderedImage img = r.render(scene.cameras[0], RenderOptions{.width = 48, .height = 48, .shading = shading});
    EXPECT_EQ(img.nonFiniteCount, 0u) << GetParam() << " " << toString(shading);
    double sum = 0.0;
    for (float v : img.rgba) {
      ASSERT_TRUE(std::isfinite(v)) << GetParam() << " " << toString(shading);
      sum += v;
    }
    EXPECT_GT(sum, 48.0 * 48.0 * 0.05) << GetParam() << " " << toString(shading) << " renders (nearly) black";
  }
}

INSTANTIATE_TEST_SUITE_P(AllModels, RenderModel, ::testing::ValuesIn(modelNames()), testName);

TEST(BrdfCli, BrdfsListsEveryModelWithItsParameters)
{
  const auto r = shadelab::testing::runShadelab("brdfs");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const BrdfModel& m : builtinModels()) {
    EXPECT_NE(("\n" + r.out).find("\n" + m.name + "\n"), std::string::npos) << m.name;
    for (const BrdfParam& p : m.params)
      EXPECT_NE(r.out.find(" " + p.name + " "), std::string::npos) << m.name << " " << p.name;
  }
}

TEST(BrdfCli, EvalPrintsCsv)
{
  const auto r = shadelab::testing::runShadelab("brdf eval lambert --param kd=1,0.5,0 --theta-in 0:60:30 --theta-out 45 --phi-out 180 --validate");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "theta_in,phi_in,theta_out,phi_out,r,g,b");
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    double ti, pi, to, po, red, green, blue;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &ti, &pi, &to, &po, &red, &green, &blue), 7) << line;
    EXPECT_NEAR(red, 1.0 / 3.14159265358979, 1e-6);
    EXPECT_NEAR(green, 0.5 / 3.14159265358979, 1e-6);
    EXPECT_EQ(blue, 0.0);
  }
  EXPECT_EQ(rows, 3);
}

TEST(BrdfCli, EvalUsageErrorsNameTheOption)
{
  auto r = shadelab::testing::runShadelab("brdf eval lambert --theta-in abc --theta-out 0 --phi-out 0");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--theta-in"), std::string::npos) << r.err;
  r = shadelab::testing::runShadelab("brdf eval lambert --theta-in 0:10:0 --theta-out 0 --phi-out 0");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--theta-in"), std::string::npos) << r.err;
  r = shadelab::testing::runShadelab("brdf eval lambert --theta-in 0 --theta-out 0 --phi-out 0 --param nope=1");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("nope"), std::string::npos) << r.err;
  r = shadelab::testing::runShadelab("brdf eval no-such-model --theta-in 0 --theta-out 0 --phi-out 0");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("ggx"), std::string::npos) << r.err;
}
