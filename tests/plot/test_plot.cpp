// shadelab brdf plot through the CLI: the plotted samples (--csv) against brdf eval, the shapes
// the theory predicts, every file format decoded back, and bad input.
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <stb_image.h>

#include "image/exr.h"
#include "testing/run.h"
#include "testing/temp_dir.h"

using shadelab::testing::runShadelab;

namespace {

struct Row {
  std::string model;
  double thetaIn, phiIn, thetaOut, phiOut, x, y, r, g, b, value;
  std::string rgb;  // r,g,b as printed, for exact comparison with brdf eval
};

std::string slurp(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<Row> readCsv(const std::string& path)
{
  std::istringstream in(slurp(path));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "model,theta_in,phi_in,theta_out,phi_out,x,y,r,g,b,value");
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    Row row;
    size_t rest = 0;
    if (line[0] == '"') {
      for (rest = 1; rest < line.size(); ++rest) {
        if (line[rest] == '"' && rest + 1 < line.size() && line[rest + 1] == '"') {
          row.model += '"';
          ++rest;
        } else if (line[rest] == '"') {
          break;
        } else {
          row.model += line[rest];
        }
      }
      rest += 1;
    } else {
      rest = line.find(',');
      row.model = line.substr(0, rest);
    }
    const std::string numbers = line.substr(rest + 1);
    EXPECT_EQ(std::sscanf(numbers.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &row.thetaIn, &row.phiIn, &row.thetaOut,
                          &row.phiOut, &row.x, &row.y, &row.r, &row.g, &row.b, &row.value),
              10)
      << line;
    size_t comma = 0;
    for (int i = 0; i < 6; ++i)
      comma = numbers.find(',', comma) + 1;
    row.rgb = numbers.substr(comma, numbers.rfind(',') - comma);
    rows.push_back(row);
  }
  return rows;
}

// brdf eval's rows, keyed by "theta_in,phi_in,theta_out,phi_out" as it prints them -> "r,g,b".
std::map<std::string, std::string> evalRows(const std::string& args)
{
  const auto r = runShadelab("brdf eval --validate " + args);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  std::map<std::string, std::string> rows;
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    size_t comma = 0;
    for (int i = 0; i < 4; ++i)
      comma = line.find(',', comma) + 1;
    rows[line.substr(0, comma - 1)] = line.substr(comma);
  }
  return rows;
}

std::string key(double a, double b, double c, double d)
{
  char buf[160];
  std::snprintf(buf, sizeof(buf), "%.9g,%.9g,%.9g,%.9g", a, b, c, d);
  return buf;
}

class PlotTest : public shadelab::testing::TempDirTest {
protected:
  PlotTest() : TempDirTest("plot") {}
};

TEST_F(PlotTest, PolarAndCartesianSamplesEqualBrdfEvalInTheIncidencePlane)
{
  for (const char* kind : {"polar", "cartesian"}) {
    const auto r = runShadelab(std::string("brdf plot --validate ggx --param roughness=0.3 --kind ") + kind +
                               " --theta-in 40 --phi-in 30 -o " + path("p.png") + " --csv " + path("p.csv") + "");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::vector<Row> rows = readCsv(path("p.csv"));
    ASSERT_EQ(rows.size(), 721u);
    // The mirror side is phi_in + 180, the light's side phi_in.
    auto eval = evalRows("ggx --param roughness=0.3 --theta-in 40 --phi-in 30 --theta-out 0:90:0.25 --phi-out 210");
    const auto lightSide = evalRows("ggx --param roughness=0.3 --theta-in 40 --phi-in 30 --theta-out 0:90:0.25 --phi-out 30");
    eval.insert(lightSide.begin(), lightSide.end());
    for (const Row& row : rows) {
      EXPECT_EQ(row.model, "ggx (roughness=0.3)");
      EXPECT_DOUBLE_EQ(row.thetaOut, std::abs(row.x));
      EXPECT_DOUBLE_EQ(row.phiOut, row.x >= 0.0 ? 210.0 : 30.0);
      const auto it = eval.find(key(row.thetaIn, row.phiIn, row.thetaOut, row.phiOut));
      ASSERT_NE(it, eval.end()) << key(row.thetaIn, row.phiIn, row.thetaOut, row.phiOut);
      EXPECT_EQ(row.rgb, it->second) << "at " << row.x;
      // f_r cos theta_out of the luminance.
      const double lum = 0.2126 * row.r + 0.7152 * row.g + 0.0722 * row.b;
      EXPECT_NEAR(row.value, lum * std::cos(row.thetaOut * M_PI / 180.0), 1e-6 * std::max(1.0, lum));
    }
  }
}

TEST_F(PlotTest, Lobe3dAndSliceSamplesEqualBrdfEval)
{
  auto r = runShadelab("brdf plot --validate blinn-phong --kind lobe3d --theta-in 30 --quantity fr -o " + path("l.png") +
                       " --csv " + path("l.csv") + "");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::vector<Row> rows = readCsv(path("l.csv"));
  ASSERT_EQ(rows.size(), 31u * 61u);
  const auto eval = evalRows("blinn-phong --theta-in 30 --theta-out 0:90:3 --phi-out 0:360:6");
  for (const Row& row : rows) {
    const auto it = eval.find(key(row.thetaIn, row.phiIn, row.thetaOut, row.phiOut));
    ASSERT_NE(it, eval.end());
    EXPECT_EQ(row.rgb, it->second);
    EXPECT_NEAR(row.value, 0.2126 * row.r + 0.7152 * row.g + 0.0722 * row.b, 1e-6);  // --quantity fr
  }
  r = runShadelab("brdf plot --validate cook-torrance --kind slice --channel g -o " + path("s.png") + " --csv " + path("s.csv"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  rows = readCsv(path("s.csv"));
  ASSERT_EQ(rows.size(), 180u * 180u);
  // A few cells, each by the angles the CSV gives (17 digits: the same float directions).
  for (size_t i : {0u, 181u, 9000u, 20000u, 32399u}) {
    const Row& row = rows[i];
    char args[256];
    std::snprintf(args, sizeof(args), "cook-torrance --theta-in %.17g --phi-in %.17g --theta-out %.17g --phi-out %.17g",
                  row.thetaIn, row.phiIn, row.thetaOut, row.phiOut);
    const auto one = evalRows(args);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_EQ(row.rgb, one.begin()->second) << "cell " << i;
    EXPECT_DOUBLE_EQ(row.value, row.g);
  }
}

TEST_F(PlotTest, LambertPolarPlotIsACircleThroughTheOrigin)
{
  const auto r = runShadelab("brdf plot --validate lambert --param kd=0.6 --kind polar --theta-in 50 -o " + path("p.svg") +
                             " --csv " + path("p.csv") + "");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const double diameter = 0.6 / M_PI;
  for (const Row& row : readCsv(path("p.csv"))) {
    const double t = row.x * M_PI / 180.0, x = row.value * std::sin(t), y = row.value * std::cos(t);
    EXPECT_NEAR(std::hypot(x, y - diameter / 2), diameter / 2, 1e-6) << "at " << row.x;
  }
}

TEST_F(PlotTest, BlinnPhongLobePeaksAtTheMirrorDirection)
{
  // The specular lobe alone (no diffuse term), as f_r: its maximum is where H = N.
  const auto r = runShadelab(
    "brdf plot --validate blinn-phong --param kd=0 --param n=200 --kind lobe3d --theta-in 45 --phi-in 0 --quantity fr -o " +
    path("l.png") + " --csv " + path("l.csv"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::vector<Row> rows = readCsv(path("l.csv"));
  const Row* best = &rows[0];
  for (const Row& row : rows)
    if (row.value > best->value) best = &row;
  EXPECT_DOUBLE_EQ(best->thetaOut, 45.0);
  EXPECT_DOUBLE_EQ(best->phiOut, 180.0);
  const auto c =
    runShadelab("brdf plot --validate blinn-phong --param kd=0 --param n=200 --kind cartesian --theta-in 45 --quantity fr -o " +
                path("c.png") + " --csv " + path("c.csv"));
  ASSERT_EQ(c.exitCode, 0) << c.err;
  const std::vector<Row> curve = readCsv(path("c.csv"));
  best = &curve[0];
  for (const Row& row : curve)
    if (row.value > best->value) best = &row;
  EXPECT_DOUBLE_EQ(best->x, 45.0);
}

TEST_F(PlotTest, SliceOfAModelOfThetaHAloneIsConstantAlongThetaD)
{
  std::ofstream(path("half.brdf")) << "analytic\n::begin shader\n"
                                      "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n"
                                      "{\n  return vec3(pow(max(dot(N, normalize(L + V)), 0.0), 20.0));\n}\n::end shader\n";
  const auto r = runShadelab("brdf plot --validate " + path("half.brdf") + " --kind slice -o " + path("s.png") + " -o " +
                             path("s.exr") + " --csv " + path("s.csv") + "");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::vector<Row> rows = readCsv(path("s.csv"));
  ASSERT_EQ(rows.size(), 180u * 180u);
  const shadelab::ExrImage exr = shadelab::readExr(path("s.exr"));
  ASSERT_EQ(exr.width, 180u);
  ASSERT_EQ(exr.height, 180u);
  const std::vector<float>& rgba = exr.layers.at("");
  for (uint32_t column = 0; column < 180; ++column) {
    const double expected = std::pow(std::cos(rows[column].x * M_PI / 180.0), 20.0);
    for (uint32_t row = 0; row < 180; ++row) {
      const Row& cell = rows[row * 180 + column];
      EXPECT_NEAR(cell.value, expected, 2e-5 * std::max(expected, 1e-3)) << cell.x << " " << cell.y;
      // The EXR: theta_d upwards, so row 0 of the file is the last theta_d.
      EXPECT_EQ(rgba[((179 - row) * 180 + column) * 4], float(cell.r));
    }
  }
}

TEST_F(PlotTest, AlbedoOfLambertIsItsReflectance)
{
  const auto r = runShadelab("brdf plot --validate lambert --param kd=0.25,0.5,0.75 --kind albedo --channel b -o " +
                             path("a.pdf") + " --csv " + path("a.csv"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::vector<Row> rows = readCsv(path("a.csv"));
  ASSERT_EQ(rows.size(), 37u);
  // The quadrature's error (4 replicas of 128 x 128, its GGX-lobe strategies wasted on a diffuse
  // model) is about 1e-3 of the albedo, larger towards grazing, where most of those samples fall
  // below the horizon.
  for (const Row& row : rows) {
    const double tolerance = row.x <= 80.0 ? 1.5e-3 : 6e-3;
    EXPECT_NEAR(row.r / 0.25, 1.0, tolerance) << row.x;
    EXPECT_NEAR(row.value / 0.75, 1.0, tolerance) << row.x;
  }
}

TEST_F(PlotTest, EveryFormatIsWrittenAtTheRequestedSize)
{
  auto r = runShadelab("brdf plot --validate ggx blinn-phong --kind polar --theta-in 45 -W 320 -H 200 -o " + path("a.png") +
                       " -o " + path("a.svg") + " -o " + path("a.pdf"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  int w = 0, h = 0, channels = 0;
  unsigned char* pixels = stbi_load(path("a.png").c_str(), &w, &h, &channels, 3);
  ASSERT_NE(pixels, nullptr) << stbi_failure_reason();
  EXPECT_EQ(w, 320);
  EXPECT_EQ(h, 200);
  // Not blank: some pixels are not the white background.
  size_t ink = 0;
  for (int i = 0; i < w * h * 3; ++i)
    ink += pixels[i] < 128;
  EXPECT_GT(ink, 100u);
  stbi_image_free(pixels);
  const std::string svg = slurp(path("a.svg"));
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("width=\"320"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  const std::string pdf = slurp(path("a.pdf"));
  EXPECT_EQ(pdf.rfind("%PDF-", 0), 0u);
  EXPECT_NE(pdf.find("%%EOF", pdf.size() - 8), std::string::npos);
  // Panels side by side: the slice and the lobe take a width per model.
  for (const char* kind : {"slice", "lobe3d --theta-in 20"}) {
    r = runShadelab(std::string("brdf plot --validate ggx lambert --kind ") + kind + " -W 300 -H 240 -o " + path("b.png"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    ASSERT_NE(stbi_info(path("b.png").c_str(), &w, &h, &channels), 0);
    EXPECT_EQ(w, 600) << kind;
    EXPECT_EQ(h, 240) << kind;
  }
}

TEST_F(PlotTest, ParametersAreScopedByPositionOrName)
{
  const auto r = runShadelab(
    "brdf plot --validate ggx ggx lambert --param 1:roughness=0.2 --param 2:roughness=0.6 --param lambert:kd=0.5 "
    "--kind cartesian --theta-in 30 -o " +
    path("c.png") + " --csv " + path("c.csv"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::map<std::string, size_t> labels;
  for (const Row& row : readCsv(path("c.csv")))
    ++labels[row.model];
  EXPECT_EQ(labels, (std::map<std::string, size_t>{
                      {"ggx (roughness=0.2)", 721}, {"ggx (roughness=0.6)", 721}, {"lambert (kd=0.5)", 721}}));
  // Unscoped, a parameter goes to every model that has it; a colour value keeps its commas.
  const auto u = runShadelab("brdf plot --validate ggx blinn-phong --param kd=0.1,0.2,0.3 --kind albedo -o " + path("a.png") +
                             " --csv " + path("a.csv"));
  ASSERT_EQ(u.exitCode, 0) << u.err;
  for (const Row& row : readCsv(path("a.csv")))
    EXPECT_TRUE(row.model == "blinn-phong (kd=0.1,0.2,0.3)" || row.model.rfind("ggx", 0) == 0) << row.model;
}

TEST_F(PlotTest, NonFiniteValuesArePlottedAsGapsWithAWarningSayingWhere)
{
  // NaN where theta_out > 60 degrees (log of a negative number).
  std::ofstream(path("nan.brdf")) << "analytic\n::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n"
                                     "{\n  return vec3(log(dot(V, N) - 0.5) + 2.0);\n}\n::end shader\n";
  const auto r = runShadelab("brdf plot --validate " + path("nan.brdf") + " --kind cartesian --theta-in 10 -o " + path("n.png") +
                             " --csv " + path("n.csv"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("warning: model 'nan' returned NaN or Inf at theta_out -90 to -60"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(", 60"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("to 90 degrees"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::is_regular_file(path("n.png")));
}

TEST_F(PlotTest, BadInputIsAClearErrorAndWritesNothing)
{
  std::ofstream(path("old.png")) << "old";
  const std::string out = " -o " + path("old.png");
  const std::pair<std::string, std::string> usage[] = {
    {"ggx --kind pie --theta-in 10", "--kind pie"},
    {"ggx --kind polar --theta-in 10 --channel alpha", "--channel alpha"},
    {"ggx --kind polar --theta-in 91", "--theta-in"},
    {"ggx --kind polar --theta-in -1", "--theta-in"},
    {"ggx --kind polar", "needs --theta-in"},
    {"ggx --kind slice --theta-in 10", "does not apply"},
    {"ggx --kind albedo --quantity fr", "--quantity"},
    {"ggx --kind polar --theta-in 10 --quantity fr2", "--quantity fr2"},
    {"ggx --kind polar --theta-in 10 --param nope=1", "nope"},
    {"ggx --kind polar --theta-in 10 --param 2:roughness=0.1", "position 2"},
    {"ggx --kind polar --theta-in 10 --param ggx:roughness=7", "roughness"},
    {"ggx ggx ggx ggx ggx --kind slice", "at most 4"},
    {"no-such --kind polar --theta-in 10", "unknown BRDF"},
  };
  for (const auto& [args, what] : usage) {
    const auto r = runShadelab("brdf plot --validate " + args + out);
    EXPECT_EQ(r.exitCode, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(slurp(path("old.png")), "old") << args;
  }
  auto r = runShadelab("brdf plot --validate ggx --kind polar --theta-in 10 -o " + path("x.gif"));
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find(".png, .svg or .pdf"), std::string::npos) << r.err;
  r = runShadelab("brdf plot --validate ggx --kind polar --theta-in 10 -o " + path("x.exr"));
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("only --kind slice"), std::string::npos) << r.err;
  r = runShadelab("brdf plot --validate ggx --kind polar --theta-in 10 -o " + path("missing/x.png"));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
  // A model that does not compile: nothing written, the old file kept.
  std::ofstream(path("bad.brdf"))
    << "analytic\n::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n  return nope;\n}\n::end shader\n";
  r = runShadelab("brdf plot --validate " + path("bad.brdf") + " --kind polar --theta-in 10" + out);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("bad.brdf:5"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(path("old.png")), "old");
}

}  // namespace
