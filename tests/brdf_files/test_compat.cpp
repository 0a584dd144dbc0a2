// The compatibility rewrites (renderer/brdf/compat.h): desktop-GL-4.1 GLSL compiles unchanged, the
// user's definitions win where GL lets them hide a built-in, and errors keep their .brdf lines.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "brdf/compat.h"
#include "error.h"
#include "render/brdf_eval.h"
#include "render/raster.h"
#include "testing/gpu_fixture.h"

using namespace shadelab;

namespace {

BrdfModel model(const std::string& params, const std::string& code)
{
  return parseBrdf("analytic\n::begin parameters\n" + params + "::end parameters\n::begin shader\n" + code + "::end shader\n",
                   "compat.brdf", "compat");
}

glm::vec3 evalAt(const Context& ctx, const BrdfModel& m, glm::vec3 L, glm::vec3 V, const ParamValues& values)
{
  BrdfEvaluator e(ctx, m);
  const std::vector<BrdfSample> s{{.L = L, .V = V}};
  return e.evaluate(s, {values})[0];
}

void expectCompilesEverywhere(const BrdfModel& m)
{
  for (Shading s : {Shading::Flat, Shading::Gouraud, Shading::Phong})
    for (bool fragment : {false, true}) {
      const CompileResult r = compileRasterStage(m, fragment, Variant{.shading = s});
      EXPECT_TRUE(r.ok()) << toString(s) << (fragment ? " fragment" : " vertex") << ":\n" << r.errorText();
    }
}

class BrdfCompatTest : public shadelab::testing::GpuTest {};

}  // namespace

// glslang at #version 460 accepts GLSL 4.x's implicit conversions as they are; nothing is rewritten.
TEST_F(BrdfCompatTest, ImplicitIntToFloatConversionsCompileUnchanged)
{
  const BrdfModel ok = model("float n 1 100 10\nbool b 1\n",
                             "float sqr(float x) { return x*x; }\n"
                             "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
                             "  float a = 1;\n  a = a * 2 + 3;\n  a += 1;\n  int i = 2;\n  float c = i;\n"
                             "  float d = clamp(1-dot(N,L), 0, 1) + max(0, dot(N,V)) + pow(2, 2.0) + mix(1, 2, 0.5);\n"
                             "  vec3 v = vec3(1) / 2 + .5;\n  float t = d > 0 ? 1 : 0.5;\n"
                             "  float arr[2] = float[2](1, 2);\n  uint u = 3u; float f = u;\n"
                             "  return vec3(a + c + d + v.x + t + arr[1] + f + sqr(2) + (b ? 1 : 0));\n}\n");
  EXPECT_TRUE(brdfCompat(ok).renamed.empty());
  expectCompilesEverywhere(ok);
  // L = V = N: a = 6, c = 2, d = 0 + 1 + 4 + 1.5 = 6.5, v.x = 1, t = 1, arr[1] = 2, f = 3, sqr = 4, b = 1.
  const glm::vec3 f = evalAt(ctx(), ok, {0, 0, 1}, {0, 0, 1}, defaultValues(ok));
  EXPECT_FLOAT_EQ(f.x, 26.5f);
}

// phong.brdf's own reflect(I, N) = 2 (I.N) N - I is not GLSL's I - 2 (N.I) N: the user's wins (as in
// OpenGL, where a redeclaration hides the built-in), glslang for Vulkan would reject it.
TEST_F(BrdfCompatTest, UserFunctionShadowingABuiltinIsRenamedAndWins)
{
  const BrdfModel m = model("",
                            "vec3 reflect(vec3 I, vec3 N)\n{\n    return 2*dot(I,N)*N - I;\n}\n"
                            "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return reflect(L, N); }\n");
  const BrdfCompat c = brdfCompat(m);
  ASSERT_EQ(c.renamed, std::vector<std::string>{"reflect"});
  ASSERT_EQ(c.notes.size(), 1u);
  EXPECT_NE(c.notes[0].find("compat.brdf:5:"), std::string::npos) << c.notes[0];  // the line of the definition
  expectCompilesEverywhere(m);
  const glm::vec3 f = evalAt(ctx(), m, glm::vec3(0.6f, 0.0f, 0.8f), {0, 0, 1}, {});
  EXPECT_NEAR(f.x, -0.6f, 1e-6f);  // the built-in would give (0.6, 0, -0.8)
  EXPECT_NEAR(f.z, 0.8f, 1e-6f);
}

// A new overload of a built-in name is legal in both and keeps the built-in visible: not renamed.
TEST_F(BrdfCompatTest, NewOverloadOfABuiltinNameIsKept)
{
  const BrdfModel m =
    model("",
          "float max(float a, float b, float c) { return max(max(a, b), c); }\n"
          "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(max(0.1, 0.3, 0.2), max(0.5, 0.25), 0); }\n");
  EXPECT_TRUE(brdfCompat(m).renamed.empty());
  expectCompilesEverywhere(m);
  const glm::vec3 f = evalAt(ctx(), m, {0, 0, 1}, {0, 0, 1}, {});
  EXPECT_FLOAT_EQ(f.x, 0.3f);
  EXPECT_FLOAT_EQ(f.y, 0.5f);
}

// Names that are keywords only in GLSL 4.60 / Vulkan GLSL, and parameters or globals named like a
// built-in function (they would hide it from shadelab's own code after the model's).
TEST_F(BrdfCompatTest, VulkanKeywordsAndBuiltinNamedGlobalsAreRenamed)
{
  const BrdfModel m = model("float step 0 1 0.25\ncolor sampler 0.5 0.5 0.5\n",
                            "float buffer = 2.0;\nfloat texture2D(float x) { return x * buffer; }\nfloat length = 3.0;\n"
                            "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { float readonly = step; return sampler * "
                            "texture2D(readonly) + length; }\n");
  const BrdfCompat c = brdfCompat(m);
  EXPECT_EQ(c.renamed, (std::vector<std::string>{"buffer", "length", "readonly", "sampler", "step", "texture2D"}));
  expectCompilesEverywhere(m);
  ParamValues v = defaultValues(m);
  applyParamAssignment(m, v, "step=0.5");
  const glm::vec3 f = evalAt(ctx(), m, {0, 0, 1}, {0, 0, 1}, v);
  EXPECT_FLOAT_EQ(f.x, 0.5f * 0.5f * 2.0f + 3.0f);
}

// None of the rewrites moves a line: a GLSL error below a renamed function is reported at its own
// line of the .brdf file; a #version line is blanked.
TEST_F(BrdfCompatTest, ErrorsKeepTheirBrdfLine)
{
  const BrdfModel m = model("float n 1 2 1\n",
                            "#version 410\nvec3 reflect(vec3 I, vec3 N) { return I; }\n"
                            "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
                            "  for (int k = 0; k < 2; ++k) L *= 0.5;\n  return reflect(L, N) * undefinedThing;\n}\n");
  // Lines: 1 analytic, 2 ::begin parameters, 3 float n, 4 ::end, 5 ::begin shader, 6 #version, 7 reflect,
  // 10 the (guarded) loop, 11 return.
  const CompileResult r = compileRasterStage(m, true, Variant{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.errorText().find("compat.brdf:11:"), std::string::npos) << r.errorText();
  EXPECT_NE(r.errorText().find("undefinedThing"), std::string::npos) << r.errorText();
  const BrdfCompat c = brdfCompat(m);
  ASSERT_EQ(c.notes.size(), 2u);
  EXPECT_NE(c.notes[1].find("compat.brdf:6:"), std::string::npos) << c.notes[1];
}

// Built-in models take the same road and need no rewrite; their pow() and log() calls get the
// precise versions like a user's.
TEST(BrdfCompat, BuiltinModelsNeedNoRewrite)
{
  for (const BrdfModel& m : builtinModels()) {
    const BrdfCompat c = brdfCompat(m);
    EXPECT_TRUE(c.renamed.empty()) << m.name;
    EXPECT_EQ(c.notes.size(), c.precise.size()) << m.name;  // only the precision notes
    EXPECT_EQ(c.shader, m.shader) << m.name;
  }
}

// acos, asin, atan, log, log2 and pow in a model's code are shadelab's precise versions
// (shaders/common/math.glsl): within a few ulp of the double-precision functions on the device,
// where llvmpipe's own are off by up to 1.6e-4 rad (acos), 3.9e-4 rad (asin) and thousands of ulp
// (log2 near 1, which pow multiplies by its exponent). docs/brdf-files.md, "Precision".
TEST_F(BrdfCompatTest, InverseTrigLogAndPowArePrecise)
{
  const BrdfModel m = model("float f 0 1 0\n",
                            "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
                            "  if (f == 0.0) return vec3(acos(L.x), asin(L.x), atan(L.y, L.z));\n"
                            "  if (f == 1.0) return vec3(atan(L.y), log(L.z), log2(L.z));\n"
                            "  return vec3(pow(L.x, L.y), pow(vec2(L.x), vec2(V.x)).y, acos(vec3(L.x)).z);\n}\n");
  const BrdfCompat c = brdfCompat(m);
  EXPECT_EQ(c.precise, (std::vector<std::string>{"acos", "asin", "atan", "log", "log2", "pow"}));
  EXPECT_TRUE(c.renamed.empty());
  ASSERT_EQ(c.notes.size(), 6u);
  EXPECT_NE(c.notes[0].find("compat.brdf:8: acos() compiled as slPreciseAcos()"), std::string::npos) << c.notes[0];
  expectCompilesEverywhere(m);

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<BrdfSample> samples;
  for (uint32_t set = 0; set < 3; ++set)
    for (int i = 0; i < 4000; ++i) {
      const double t = u(rng);
      // x: cosines over [-1, 1], denser near +-1; y, z: angles' sides over many magnitudes; the
      // pow exponents in [-8, 300] with integers among them.
      const float x = float(i % 2 ? 1.0 - std::pow(t, 4.0) * 2.0 : std::cos(3.14159265 * t));
      const float y = float((i % 3 ? 1.0 : -1.0) * std::pow(10.0, -6.0 + 7.0 * u(rng)));
      const float z = float((i % 5 ? 1.0 : -1.0) * std::pow(10.0, -6.0 + 7.0 * u(rng)));
      const float px = float(i % 2 ? 0.9 + 0.2 * u(rng) : std::pow(10.0, -3.0 + 4.0 * u(rng)));
      const float py = float(i % 7 == 0 ? std::floor(1.0 + 5.0 * u(rng)) : (i % 3 ? 300.0 * u(rng) : -8.0 * u(rng)));
      const float lz = float(i % 2 ? 0.5 + u(rng) : std::pow(10.0, -20.0 + 30.0 * u(rng)));
      if (set == 0)
        samples.push_back({.L = {x, y, z}, .set = set});
      else if (set == 1)
        samples.push_back({.L = {0.0f, y, lz}, .set = set});
      else
        samples.push_back({.L = {px, py, 0.0f}, .V = {py, 0.0f, 0.0f}, .set = set});
    }
  std::vector<ParamValues> sets;
  for (const char* f : {"f=0", "f=1", "f=0.5"}) {  // the acos/asin/atan2, atan/log/log2 and pow branches
    ParamValues v = defaultValues(m);
    applyParamAssignment(m, v, f);
    sets.push_back(v);
  }
  BrdfEvaluator e(ctx(), m);
  const std::vector<glm::vec3> got = e.evaluate(samples, sets);
  auto ulps = [](double got, double want) {  // |got - want| in ulp of want as a float
    if (got == want) return 0.0;
    int ex;
    std::frexp(want, &ex);
    return std::abs(got - want) / std::ldexp(1.0, std::max(ex, -125) - 24);
  };
  // Per output: set 0 acos, asin, atan2; set 1 atan, log, log2; set 2 pow, pow(vec2), acos(vec3).
  const char* names[3][3] = {{"acos", "asin", "atan2"}, {"atan", "log", "log2"}, {"pow", "pow vec2", "acos vec3"}};
  double worst[3][3] = {};
  for (size_t i = 0; i < samples.size(); ++i) {
    const glm::dvec3 L(samples[i].L);
    const uint32_t set = samples[i].set;
    const double p = std::pow(L.x, L.y);
    double want[3][3] = {{std::acos(L.x), std::asin(L.x), std::atan2(L.y, L.z)},
                         {std::atan(L.y), std::log(L.z), std::log2(L.z)},
                         {p, p, std::acos(L.x)}};
    if (set == 2 && !(p > 1e-30 && p < 1e30)) continue;  // outside float's normal range
    for (int c = 0; c < 3; ++c) {
      if (set == 2 && c == 2 && !(std::abs(L.x) <= 1.0)) continue;  // acos outside [-1, 1]: NaN on both
      // pow's error grows with |y log2 x| (math.glsl): measured in units of 3 + 0.7 |y log2 x| ulp
      const double scale = set == 2 && c < 2 ? 3.0 + 0.7 * std::abs(L.y * std::log2(L.x)) : 1.0;
      const double err = ulps(double(got[i][c]), want[set][c]) / scale;
      worst[set][c] = std::max(worst[set][c], std::isnan(err) ? INFINITY : err);
    }
  }
  for (int set = 0; set < 3; ++set)
    for (int c = 0; c < 3; ++c) {
      std::printf("[ precise ] %-10s max %.2f %s\n", names[set][c], worst[set][c],
                  set == 2 && c < 2 ? "x (3 + 0.7 |y log2 x|) ulp" : "ulp");
      EXPECT_LE(worst[set][c], 4.0) << names[set][c];
    }
}

// A model's own definition of such a name is the model's: renamed, not substituted.
TEST_F(BrdfCompatTest, UserDefinitionOfAPreciseNameWins)
{
  const BrdfModel m =
    model("",
          "float acos(float x) { return 2.0 * x; }\n#define pow(a, b) (a + b)\n"
          "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(acos(0.25), asin(1.0), pow(1.0, 2.0)); }\n");
  const BrdfCompat c = brdfCompat(m);
  EXPECT_EQ(c.renamed, std::vector<std::string>{"acos"});
  EXPECT_EQ(c.precise, std::vector<std::string>{"asin"});
  expectCompilesEverywhere(m);
  const glm::vec3 f = evalAt(ctx(), m, {0, 0, 1}, {0, 0, 1}, {});
  EXPECT_FLOAT_EQ(f.x, 0.5f);
  EXPECT_NEAR(f.y, 1.5707963f, 2e-7f);
  EXPECT_FLOAT_EQ(f.z, 3.0f);
}

// Every loop of the model's code gets the guard first in its condition, on its own line; loops in
// a #define are left alone. A loop that ends gives what it gave without the guard; one that does
// not is stopped at the bound and reported as an error at its line (shaders/common/loop_guard.glsl).
TEST_F(BrdfCompatTest, LoopsAreGuardedAndAnEndlessOneIsReportedAtItsLine)
{
  const BrdfModel m = model("float n 1 64 16\n",
                            "#define TWICE(x) for (int t = 0; t < 2; ++t) x\n"
                            "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
                            "    float s = 0.0;\n"
                            "    for (int k = 0; k < int(n); ++k) s += 0.5;\n"
                            "    int j = 0;\n    do { j++; } while (j < 3);\n"
                            "    for (;;) { if (j++ > 6) break; }\n"
                            "    TWICE(s += 1.0);\n"
                            "    while (L.z > 2.0) s = -1.0;\n"
                            "    return vec3(s, float(j), 0.0);\n}\n");
  const BrdfCompat c = brdfCompat(m);
  EXPECT_EQ(c.loopLines, (std::vector<int>{10, 12, 13, 15}));  // the .brdf lines (the shader starts at line 6)
  EXPECT_NE(c.shader.find("for (int k = 0; slBrdfLoopGuard(0u) && ( k < int(n)); ++k)"), std::string::npos) << c.shader;
  EXPECT_NE(c.shader.find("while ( slBrdfLoopGuard(1u) && (j < 3));"), std::string::npos) << c.shader;
  EXPECT_NE(c.shader.find("for (; slBrdfLoopGuard(2u) ;)"), std::string::npos) << c.shader;
  EXPECT_NE(c.shader.find("#define TWICE(x) for (int t = 0; t < 2; ++t) x"), std::string::npos) << c.shader;
  EXPECT_EQ(std::count(c.shader.begin(), c.shader.end(), '\n'), std::count(m.shader.begin(), m.shader.end(), '\n'));
  expectCompilesEverywhere(m);
  const glm::vec3 f = evalAt(ctx(), m, {0, 0, 1}, {0, 0, 1}, {glm::vec4(10.0f, 0, 0, 0)});
  EXPECT_FLOAT_EQ(f.x, 7.0f);  // 10 halves, then TWICE's 2
  EXPECT_FLOAT_EQ(f.y, 8.0f);

  const BrdfModel endless = model("",
                                  "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n"
                                  "    float s = 0.0;\n    for (int k = 0; k < 3; ++k) s += 1.0;\n"
                                  "    while (s > -1.0) s += 1.0;\n    return vec3(s);\n}\n");
  try {
    evalAt(ctx(), endless, {0, 0, 1}, {0, 0, 1}, {});
    ADD_FAILURE() << "the endless loop was not reported";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("compat.brdf:9: the loop at line 9 of model 'compat' ran past 65000 iterations"),
              std::string::npos)
      << e.what();
  }
}
