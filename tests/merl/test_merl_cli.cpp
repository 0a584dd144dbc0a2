// `--brdf FILE.binary` as a user meets it: a constant MERL table renders as the built-in lambert at
// the same albedo on both renderers and every shading frequency, and bad files are refused with one
// line naming the file, exit 1 and no output.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include <gtest/gtest.h>

#include "brdf/merl.h"
#include "image/exr.h"
#include "merl/merl_writer.h"
#include "testing/run.h"
#include "testing/temp_dir.h"

using namespace shadelab;
using namespace shadelab::testing;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

class MerlCli : public TempDirTest {
protected:
  MerlCli() : TempDirTest("merl-cli") {}

  // A constant table: f_r = (0.8, 0.5, 0.2) / pi, the built-in lambert with kd=0.8,0.5,0.2.
  std::string writeLambert()
  {
    const std::string file = path("lambert.binary");
    writeMerlFile(file, merlEntries([](double, double, double) { return glm::dvec3(0.8, 0.5, 0.2) / kPi; }));
    return file;
  }
};

// The largest difference of two renders' radiance, relative to the brightest pixel of `b`.
double largestDifference(const ExrImage& a, const ExrImage& b)
{
  const std::vector<float>&pa = a.layers.at(""), &pb = b.layers.at("");
  EXPECT_EQ(pa.size(), pb.size());
  double diff = 0.0, peak = 0.0;
  for (size_t i = 0; i < pa.size() && i < pb.size(); ++i) {
    if (i % 4 == 3) continue;  // alpha
    diff = std::max(diff, double(std::abs(pa[i] - pb[i])));
    peak = std::max(peak, double(std::abs(pb[i])));
  }
  EXPECT_GT(peak, 0.0);
  return diff / peak;
}

}  // namespace

TEST_F(MerlCli, AConstantTableRendersAsLambertOnEveryPath)
{
  const std::string merl = writeLambert();
  const std::string size = " -W 64 -H 36 --exr-type float";
  const std::pair<const char*, const char*> modes[] = {
    {"flat", "--shading flat"}, {"gouraud", "--shading gouraud"}, {"phong", "--shading phong"}, {"ray", "--renderer ray"}};
  for (const auto& [name, mode] : modes) {
    const std::string measured = path(std::string(name) + "-merl.exr"), analytic = path(std::string(name) + "-lambert.exr");
    auto r = runShadelab("render --validate --brdf " + merl + " " + mode + size + " -o " + measured);
    ASSERT_EQ(r.exitCode, 0) << name << ": " << r.err;
    EXPECT_EQ(r.err, "") << name;
    r = runShadelab("render --validate --brdf lambert --param kd=0.8,0.5,0.2 " + std::string(mode) + size + " -o " + analytic);
    ASSERT_EQ(r.exitCode, 0) << name << ": " << r.err;
    // The same f_r to float rounding (the table's floats against kd / pi).
    EXPECT_LT(largestDifference(readExr(measured), readExr(analytic)), 1e-5) << name;
  }
}

TEST_F(MerlCli, BrdfEvalReadsAMerlFile)
{
  const std::string merl = writeLambert();
  const auto r = runShadelab("brdf eval --validate " + merl + " --theta-in 0:60:30 --theta-out 45 --phi-out 180");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find(",0.254647"), std::string::npos) << r.out;   // 0.8 / pi
  EXPECT_NE(r.out.find(",0.0636619"), std::string::npos) << r.out;  // 0.2 / pi
}

TEST_F(MerlCli, BrdfPlotDrawsAMerlFileBesideAnAnalyticModel)
{
  const std::string merl = writeLambert();
  auto r =
    runShadelab("brdf plot --validate " + merl + " lambert --param 2:kd=0.8,0.5,0.2 --kind polar --theta-in 30 --channel b -o " +
                path("p.png") + " --csv " + path("p.csv") + "");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  // The file is named lambert too: position 2 scopes the parameter. Both series: (0.2 / pi) cos
  // theta_out in blue, the measured one to float rounding.
  std::ifstream in(path("p.csv"));
  std::string line;
  std::getline(in, line);
  size_t rows = 0;
  while (std::getline(in, line)) {
    double v[10];
    const size_t comma = line[0] == '"' ? line.find("\",") + 1 : line.find(',');  // a label with commas is quoted
    ASSERT_EQ(std::sscanf(line.c_str() + comma + 1, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4],
                          &v[5], &v[6], &v[7], &v[8], &v[9]),
              10);
    EXPECT_NEAR(v[9], 0.2 / kPi * std::cos(v[2] * kPi / 180.0), 1e-6) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 2u * 721u);
  r = runShadelab("brdf plot --validate " + merl + " --kind slice -o " + path("s.png") + " -o " + path("s.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(path("s.exr")));
}

TEST_F(MerlCli, BadFilesAreRefusedWithOneLineNamingTheFile)
{
  std::vector<double> good = merlEntries([](double, double, double) { return glm::dvec3(0.1); });
  struct Case {
    const char* name;
    std::function<void(const std::string&)> write;
    const char* message;
  };
  const Case cases[] = {
    {"truncated", [&](const std::string& f) { writeMerlFile(f, std::vector<double>(good.begin(), good.end() - 1000)); },
     "truncated: 34984012 bytes, 8000 short"},
    {"header-only", [&](const std::string& f) { writeMerlFile(f, {}); }, "truncated: 12 bytes"},
    {"empty", [&](const std::string& f) { std::ofstream(f, std::ios::binary); }, "truncated: 0 bytes, no header"},
    {"oversized",
     [&](const std::string& f) {
       std::vector<double> more = good;
       more.push_back(0.0);
       writeMerlFile(f, more);
     },
     "8 trailing bytes"},
    {"dims",
     [&](const std::string& f) {
       writeMerlFile(f, good, {90, 90, 360});
     },
     "dimensions 90 x 90 x 360"},
    {"negative",
     [&](const std::string& f) {
       std::vector<double> bad = good;
       bad[MerlTable::kSamples + MerlTable::index(2, 3, 4)] = -1.0;
       writeMerlFile(f, bad);
     },
     "the green entry 32944 (theta_h index 2, theta_d index 3, phi_d index 4; theta_h 0.04444 deg, theta_d 3 deg, phi_d "
     "4 deg) is negative (-1)"},
    {"nan",
     [&](const std::string& f) {
       std::vector<double> bad = good;
       bad[2 * MerlTable::kSamples + MerlTable::index(89, 0, 179)] = std::numeric_limits<double>::quiet_NaN();
       writeMerlFile(f, bad);
     },
     "the blue entry 1441979 (theta_h index 89, theta_d index 0, phi_d index 179; theta_h 88.01 deg, theta_d 0 deg, phi_d "
     "179 deg) is NaN"},
    {"infinite",
     [&](const std::string& f) {
       std::vector<double> bad = good;
       bad[0] = std::numeric_limits<double>::infinity();
       writeMerlFile(f, bad);
     },
     "the red entry 0 (theta_h index 0, theta_d index 0, phi_d index 0; theta_h 0 deg, theta_d 0 deg, phi_d 0 deg) is "
     "infinite"},
  };
  for (const Case& c : cases) {
    const std::string file = path(std::string(c.name) + ".binary"), out = path(std::string(c.name) + ".exr");
    c.write(file);
    for (const std::string& command : {"render --validate --brdf " + file + " -W 16 -H 9 -o " + out,
                                       "render --validate --renderer ray --brdf " + file + " -W 16 -H 9 -o " + out,
                                       "brdf eval --validate " + file + " --theta-in 0 --theta-out 0 --phi-out 0"}) {
      const auto r = runShadelab(command);
      EXPECT_EQ(r.exitCode, 1) << c.name << ": " << command;
      EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << c.name << ": one line, got: " << r.err;
      EXPECT_EQ(r.err.rfind("shadelab: " + file + ": ", 0), 0u) << c.name << ": " << r.err;
      EXPECT_NE(r.err.find(c.message), std::string::npos) << c.name << ": " << r.err;
      EXPECT_FALSE(fs::exists(out)) << c.name;
      EXPECT_EQ(r.out, "") << c.name;
    }
  }
}

TEST_F(MerlCli, AMissingMerlFileIsNamed)
{
  const auto r = runShadelab("render --validate --brdf " + path("none.binary") + " -o " + path("x.exr"));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find(path("none.binary") + ": no such MERL file"), std::string::npos) << r.err;
}
