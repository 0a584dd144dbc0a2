#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "brdf/model.h"
#include "render/raster.h"
#include "shader/compiler.h"
#include "shader/embedded.h"

using namespace shadelab;
namespace fs = std::filesystem;

namespace {

const CompileMessage* firstError(const CompileResult& r)
{
  for (const CompileMessage& m : r.messages)
    if (m.error)
      return &m;
  return nullptr;
}

fs::path tempDir(const std::string& name)
{
  fs::path d = fs::temp_directory_path() / ("shadelab-test-" + name + "-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

}  // namespace

// Every raster stage of every built-in model, at every shading frequency and interpolation,
// compiles and passes the SPIRV-Tools validator.
TEST(Compiler, EveryShippedShaderCompilesAndValidates)
{
  int stages = 0;
  for (const BrdfModel& model : builtinModels()) {
    for (Shading s : {Shading::Flat, Shading::Gouraud, Shading::Phong}) {
      for (Interpolation i : {Interpolation::Perspective, Interpolation::Affine}) {
        for (bool fragment : {false, true}) {
          const CompileResult r = compileRasterStage(model, fragment, Variant{s, i});
          ASSERT_TRUE(r.ok()) << model.name << " " << toString(s) << ":\n" << r.errorText();
          EXPECT_EQ(validateSpirv(r.spirv), "") << model.name << " " << toString(s);
          ++stages;
        }
      }
    }
  }
  // Stand-alone shaders (compute, tests) compile on their own.
  for (const EmbeddedFile& f : embeddedFiles()) {
    const fs::path p(f.path);
    if (p.extension() != ".comp" || p.parent_path() == "raster")
      continue;
    // The evaluation shaders include the model, as the renderer's do.
    CompileOptions options;
    options.virtualFiles.emplace_back("sl_brdf_model.glsl", brdfModelGlsl(builtinModels().front()));
    const CompileResult r = compileEmbedded(f.path, ShaderStage::Compute, options);
    EXPECT_TRUE(r.ok()) << f.path << ":\n" << r.errorText();
    if (r.ok())
      EXPECT_EQ(validateSpirv(r.spirv), "") << f.path;
    ++stages;
  }
  EXPECT_GE(stages, int(builtinModels().size()) * 12) << "every model at 3 shadings x 2 interpolations x 2 stages";
}

TEST(Compiler, SyntaxErrorReportsTheFileAndLine)
{
  const CompileResult r = compileGlsl({"broken.comp", "#version 460\nlayout(local_size_x = 1) in;\nvoid main()\n{\n  int x = ;\n}\n"},
                                      ShaderStage::Compute);
  ASSERT_FALSE(r.ok());
  const CompileMessage* e = firstError(r);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->file, "broken.comp");
  EXPECT_EQ(e->line, 5);
}

TEST(Compiler, MissingIncludeReportsTheIncludingFileAndLine)
{
  const CompileResult r = compileGlsl({"main.comp", "#version 460\nlayout(local_size_x = 1) in;\n#include \"no/such/file.glsl\"\nvoid main() {}\n"},
                                      ShaderStage::Compute);
  ASSERT_FALSE(r.ok());
  const CompileMessage* e = firstError(r);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->file, "main.comp");
  EXPECT_EQ(e->line, 3);
  EXPECT_NE(e->text.find("no/such/file.glsl"), std::string::npos) << e->text;
}

TEST(Compiler, ErrorInAnIncludedUserFileNamesThatFile)
{
  const fs::path dir = tempDir("include");
  std::ofstream(dir / "helper.glsl") << "// helper\nfloat helper()\n{\n  return undefinedThing;\n}\n";
  CompileOptions options;
  options.includeDirs = {dir};
  const CompileResult r = compileGlsl({"user.comp", "#version 460\nlayout(local_size_x = 1) in;\n#include \"helper.glsl\"\nvoid main() {}\n"},
                                      ShaderStage::Compute, options);
  ASSERT_FALSE(r.ok());
  const CompileMessage* e = firstError(r);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(fs::path(e->file).filename(), "helper.glsl") << e->toString();
  EXPECT_EQ(e->line, 4);
  fs::remove_all(dir);
}

TEST(Compiler, IncludesResolveAgainstTheEmbeddedShaders)
{
  const CompileResult r = compileGlsl({"uses-embedded.comp",
                                       "#version 460\nlayout(local_size_x = 1) in;\n#include \"common/math.glsl\"\n"
                                       "layout(std430, binding = 0) buffer B { float v; };\nvoid main() { v = PI; }\n"},
                                      ShaderStage::Compute);
  EXPECT_TRUE(r.ok()) << r.errorText();
}

TEST(Compiler, DefinesChangeTheResult)
{
  const ShaderSource src{"defines.comp", "#version 460\nlayout(local_size_x = 1) in;\nlayout(std430, binding = 0) buffer B { float v; };\n"
                                         "void main() { v = VALUE; }\n"};
  CompileOptions one, two;
  one.defines = {{"VALUE", "1.0"}};
  two.defines = {{"VALUE", "2.0"}};
  const CompileResult a = compileGlsl(src, ShaderStage::Compute, one), b = compileGlsl(src, ShaderStage::Compute, two);
  ASSERT_TRUE(a.ok() && b.ok()) << a.errorText() << b.errorText();
  EXPECT_NE(a.spirv, b.spirv);
  EXPECT_FALSE(compileGlsl(src, ShaderStage::Compute).ok());  // VALUE undefined
}

// A GLSL error in a model's shader section points at the line of the .brdf file.
TEST(Compiler, ModelErrorPointsAtTheBrdfFileLine)
{
  const std::string text = "analytic\n"                          // 1
                           "::begin parameters\n"                // 2
                           "float n 1 100 10\n"                  // 3
                           "::end parameters\n"                  // 4
                           "::begin shader\n"                    // 5
                           "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n"  // 6
                           "{\n"                                 // 7
                           "  return vec3(n) * nonsense;\n"      // 8
                           "}\n"                                 // 9
                           "::end shader\n";
  const BrdfModel model = parseBrdf(text, "bad.brdf", "bad");
  const CompileResult r = compileRasterStage(model, true, Variant{});
  ASSERT_FALSE(r.ok());
  const CompileMessage* e = firstError(r);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->file, "bad.brdf") << e->toString();
  EXPECT_EQ(e->line, 8) << e->toString();
}

// Successful compiles are cached on disk and come back identical; failures are never cached.
TEST(Compiler, CachesSpirvOnDisk)
{
  const fs::path dir = tempDir("cache");
  ::setenv("SHADELAB_SHADER_CACHE", dir.c_str(), 1);
  const ShaderSource src{"cached.comp", "#version 460\nlayout(local_size_x = 1) in;\nlayout(std430, binding = 0) buffer B { float v; };\n"
                                        "void main() { v = 3.0; }\n"};
  const CompileResult first = compileGlsl(src, ShaderStage::Compute);
  ASSERT_TRUE(first.ok()) << first.errorText();
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  const CompileResult second = compileGlsl(src, ShaderStage::Compute);
  EXPECT_EQ(second.spirv, first.spirv);
  EXPECT_EQ(second.spirv, compileWithGlslang(src, ShaderStage::Compute).spirv);
  const CompileResult bad = compileGlsl({"bad.comp", "#version 460\nvoid main() { nope; }\n"}, ShaderStage::Compute);
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  ::unsetenv("SHADELAB_SHADER_CACHE");
  fs::remove_all(dir);
}
