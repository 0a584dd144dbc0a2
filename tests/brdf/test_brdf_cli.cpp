// The lighting-model commands of the CLI: `shadelab brdfs` and `shadelab brdf eval`. (Every model
// rendering the default scene is EveryVariant in tests/render/test_shading.cpp.)
#include <cstdio>
#include <sstream>

#include <gtest/gtest.h>

#include "brdf/model.h"
#include "testing/run.h"

using namespace shadelab;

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
  const auto r = shadelab::testing::runShadelab(
    "brdf eval lambert --param kd=1,0.5,0 --theta-in 0:60:30 --theta-out 45 --phi-out 180 --validate");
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
  // A value says why it is refused: beyond a float, not finite, or not a number at all.
  const std::pair<const char*, const char*> values[] = {
    {"-1e300", "'-1e300' is beyond a float's range"}, {"nan", "'nan' is not finite"}, {"half", "'half' is not a number"}};
  for (const auto& [value, message] : values) {
    r =
      shadelab::testing::runShadelab(std::string("brdf eval lambert --theta-in 0 --theta-out 0 --phi-out 0 --param kd=") + value);
    EXPECT_EQ(r.exitCode, 2) << value;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
}
