#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "brdf/model_glsl.h"
#include "render/raster.h"
#include "shader/compiler.h"
#include "shader/embedded.h"
#include "testing/full_disk.h"

using namespace shadelab;
namespace fs = std::filesystem;

namespace {

const CompileMessage* firstError(const CompileResult& r)
{
  for (const CompileMessage& m : r.messages)
    if (m.error) return &m;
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
  // The AOV pass's fragment shader (raster/aov.frag) with every model.
  for (const BrdfModel& model : builtinModels()) {
    const RasterPipelineKey key{.variant = Variant{}, .aovPass = true};
    const CompileResult r = compileRasterStage(model, true, key.defines(), ModelMath::Precise);
    ASSERT_TRUE(r.ok()) << model.name << " aov:\n" << r.errorText();
    EXPECT_EQ(validateSpirv(r.spirv), "") << model.name << " aov";
    ++stages;
  }
  // Stand-alone shaders (compute, tests) compile on their own.
  for (const EmbeddedFile& f : embeddedFiles()) {
    const fs::path p(f.path);
    if (p.extension() != ".comp" || p.parent_path() == "raster") continue;
    // The evaluation shaders include the model, as the renderer's do.
    CompileOptions options;
    options.virtualFiles.emplace_back("sl_brdf_model.glsl", brdfModelGlsl(builtinModels().front()));
    const CompileResult r = compileEmbedded(f.path, ShaderStage::Compute, options);
    EXPECT_TRUE(r.ok()) << f.path << ":\n" << r.errorText();
    if (r.ok()) EXPECT_EQ(validateSpirv(r.spirv), "") << f.path;
    ++stages;
  }
  EXPECT_GE(stages, int(builtinModels().size()) * 12) << "every model at 3 shadings x 2 interpolations x 2 stages";
}

TEST(Compiler, SyntaxErrorReportsTheFileAndLine)
{
  const CompileResult r = compileGlsl(
    {"broken.comp", "#version 460\nlayout(local_size_x = 1) in;\nvoid main()\n{\n  int x = ;\n}\n"}, ShaderStage::Compute);
  ASSERT_FALSE(r.ok());
  const CompileMessage* e = firstError(r);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->file, "broken.comp");
  EXPECT_EQ(e->line, 5);
}

TEST(Compiler, MissingIncludeReportsTheIncludingFileAndLine)
{
  const CompileResult r =
    compileGlsl({"main.comp", "#version 460\nlayout(local_size_x = 1) in;\n#include \"no/such/file.glsl\"\nvoid main() {}\n"},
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
  const CompileResult r =
    compileGlsl({"user.comp", "#version 460\nlayout(local_size_x = 1) in;\n#include \"helper.glsl\"\nvoid main() {}\n"},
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
                                       "layout(std430, binding = 0) buffer B { float v; };\nvoid main() { v = SL_PI; }\n"},
                                      ShaderStage::Compute);
  EXPECT_TRUE(r.ok()) << r.errorText();
}

TEST(Compiler, DefinesChangeTheResult)
{
  const ShaderSource src{"defines.comp",
                         "#version 460\nlayout(local_size_x = 1) in;\nlayout(std430, binding = 0) buffer B { float v; };\n"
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
  const std::string text =
    "analytic\n"                                           // 1
    "::begin parameters\n"                                 // 2
    "float n 1 100 10\n"                                   // 3
    "::end parameters\n"                                   // 4
    "::begin shader\n"                                     // 5
    "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n"  // 6
    "{\n"                                                  // 7
    "  return vec3(n) * nonsense;\n"                       // 8
    "}\n"                                                  // 9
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
  const ShaderSource src{"cached.comp",
                         "#version 460\nlayout(local_size_x = 1) in;\nlayout(std430, binding = 0) buffer B { float v; };\n"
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

namespace {

// The cache's file format (compiler.cpp): 32 bytes of header (magic, key, content hash, word
// count), then the SPIR-V; the content hash is 64-bit FNV-1a over the SPIR-V bytes and a 0xff.
constexpr size_t kCacheHeader = 32;

uint64_t fnv(const std::string& bytes)
{
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes)
    h = (h ^ c) * 1099511628211ull;
  return (h ^ 0xff) * 1099511628211ull;
}

std::string readBytes(const fs::path& p)
{
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

const ShaderSource kCachedShader{"cached.comp",
                                 "#version 460\nlayout(local_size_x = 1) in;\n"
                                 "layout(std430, binding = 0) buffer B { float v; };\n"
                                 "void main() { v = 3.0; }\n"};

}  // namespace

// A damaged entry (bytes flipped, cut short, or SPIR-V the validator refuses under a valid hash) is
// compiled again with a one-line note and repaired on disk; it never reaches the driver.
TEST(Compiler, DamagedCacheEntriesAreRebuilt)
{
  const fs::path dir = tempDir("cache-damage");
  ::setenv("SHADELAB_SHADER_CACHE", dir.c_str(), 1);
  const std::vector<uint32_t> good = compileWithGlslang(kCachedShader, ShaderStage::Compute).spirv;
  ASSERT_TRUE(compileGlsl(kCachedShader, ShaderStage::Compute).ok());
  ASSERT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  const fs::path entry = fs::directory_iterator(dir)->path();
  const std::string intact = readBytes(entry);
  ASSERT_EQ(intact.size(), kCacheHeader + good.size() * 4);

  std::string flipped = intact;
  flipped[kCacheHeader + 40] ^= 0x5a;
  std::string forged = intact;  // the first instruction an unknown opcode, under a matching hash
  const uint32_t unknownOpcode = 0x0001ffffu;
  std::memcpy(forged.data() + kCacheHeader + 20, &unknownOpcode, 4);
  const uint64_t h = fnv(forged.substr(kCacheHeader));
  std::memcpy(forged.data() + 16, &h, 8);
  const std::pair<const char*, std::string> damages[] = {
    {"content hash", flipped},
    {"size", intact.substr(0, intact.size() - 8)},
    {"validator", forged},
    {"not a shadelab cache entry", std::string(intact.begin() + kCacheHeader, intact.end())}};
  for (const auto& [why, bytes] : damages) {
    writeBytes(entry, bytes);
    ::testing::internal::CaptureStderr();
    const CompileResult r = compileGlsl(kCachedShader, ShaderStage::Compute);
    const std::string note = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(r.spirv, good) << why;
    EXPECT_NE(note.find("is damaged"), std::string::npos) << why << ": " << note;
    EXPECT_NE(note.find(why), std::string::npos) << why << ": " << note;
    EXPECT_EQ(std::count(note.begin(), note.end(), '\n'), 1) << note;
    EXPECT_EQ(readBytes(entry), intact) << why << ": the entry is repaired";
  }
  ::unsetenv("SHADELAB_SHADER_CACHE");
  fs::remove_all(dir);
}

// A cache on a full disk costs only the compile: no error, no partial entry, no temporary file.
TEST(Compiler, AFullCacheDiskLeavesNothingBehind)
{
  const fs::path dir = tempDir("cache-full");
  shadelab::testing::FullDisk disk(dir / "mnt");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  fs::create_directories(disk.dir() / "spirv");
  disk.fill();
  ::setenv("SHADELAB_SHADER_CACHE", (disk.dir() / "spirv").c_str(), 1);
  const CompileResult r = compileGlsl(kCachedShader, ShaderStage::Compute);
  ::unsetenv("SHADELAB_SHADER_CACHE");
  EXPECT_TRUE(r.ok()) << r.errorText();
  EXPECT_TRUE(fs::is_empty(disk.dir() / "spirv"));
}
