// The loader against the shared corpus: every Khronos sample loads (with known numbers for Box,
// Cameras and Triangle), and glTF-Validator's test files are accepted or rejected as their reports
// say, for the errors that matter for rendering (docs/gltf.md lists them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "error.h"
#include "scene/gltf.h"
#include "testing/corpus.h"

namespace shadelab {
namespace {

namespace fs = std::filesystem;

std::optional<fs::path> gltfCorpus(const char* sub)
{
  const auto corpus = testing::corpusDir();
  if (!corpus || !fs::is_directory(*corpus / "gltf" / sub)) return std::nullopt;
  return *corpus / "gltf" / sub;
}

size_t triangles(const Scene& s)
{
  size_t n = 0;
  for (const Mesh& m : s.meshes)
    n += m.indices.size() / 3;
  return n;
}

TEST(GltfSamples, EveryKhronosSampleLoads)
{
  const auto dir = gltfCorpus("samples");
  if (!dir) GTEST_SKIP() << "no corpus: set SHADELAB_CORPUS to the folder holding gltf/samples";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(*dir))
    if (e.path().extension() == ".gltf" || e.path().extension() == ".glb") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.filename().string());
    // Some samples come without their .bin or images in the corpus: report, do not fail.
    std::string missing;
    std::ifstream in(f);
    const nlohmann::json doc = nlohmann::json::parse(in);
    for (const char* key : {"buffers", "images"})
      for (const auto& r : doc.value(key, nlohmann::json::array()))
        if (r.contains("uri") && !r["uri"].get<std::string>().starts_with("data:") &&
            !fs::exists(f.parent_path() / r["uri"].get<std::string>()))
          missing = r["uri"].get<std::string>();
    if (!missing.empty()) {
      std::printf("  %-28s not in the corpus: %s (the loader refuses it: %s)\n", f.filename().c_str(), missing.c_str(), [&] {
        try {
          loadGltf(f);
        } catch (const Error& e) {
          return std::string(e.what()).find("not found") != std::string::npos ? "file not found" : e.what();
        }
        return "it loaded?";
      }());
      EXPECT_THROW(loadGltf(f), Error);
      continue;
    }
    Scene s;
    ASSERT_NO_THROW(s = loadGltf(f)) << f;
    EXPECT_FALSE(s.meshes.empty());
    EXPECT_FALSE(s.instances.empty());
    const Bounds b = s.worldBounds();
    EXPECT_FALSE(b.empty());
    std::printf("  %-28s %3zu meshes %6zu triangles %2zu materials %2zu textures %zu cameras %zu lights %zu warnings\n",
                f.filename().c_str(), s.meshes.size(), triangles(s), s.materials.size(), s.textures.size(), s.cameras.size(),
                s.lights.size(), s.warnings.size());
    for (const std::string& w : s.warnings)
      std::printf("      warning: %s\n", w.c_str());
  }
}

TEST(GltfSamples, BoxNumbers)
{
  const auto dir = gltfCorpus("samples");
  if (!dir) GTEST_SKIP() << "no corpus";
  const Scene s = loadGltf(*dir / "Box.gltf");
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].indices.size(), 36u);  // 12 triangles
  EXPECT_EQ(s.meshes[0].vertexCount(), 24u);
  ASSERT_EQ(s.instances.size(), 1u);
  const Bounds b = s.worldBounds();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(b.min[i], -0.5f, 1e-6f);
    EXPECT_NEAR(b.max[i], 0.5f, 1e-6f);
  }
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_NEAR(s.materials[0].baseColor.r, 0.8f, 1e-6f);
  EXPECT_EQ(s.materials[0].baseColor.g, 0.0f);
  EXPECT_EQ(s.materials[0].metallic, 1.0f);  // glTF default factors
  EXPECT_EQ(s.materials[0].ambient, glm::vec3(0.0f));
  EXPECT_TRUE(s.cameras.empty());
  EXPECT_TRUE(s.lights.empty());
  EXPECT_FALSE(s.meshes[0].hasTangents);
}

TEST(GltfSamples, TriangleNumbers)
{
  const auto dir = gltfCorpus("samples");
  if (!dir) GTEST_SKIP() << "no corpus";
  for (const char* name : {"Triangle.gltf", "TriangleWithoutIndices.gltf"}) {
    SCOPED_TRACE(name);
    const Scene s = loadGltf(*dir / name);
    ASSERT_EQ(s.meshes.size(), 1u);
    ASSERT_EQ(s.meshes[0].indices.size(), 3u);
    const Bounds b = s.worldBounds();
    EXPECT_EQ(b.min, glm::vec3(0.0f));
    EXPECT_EQ(b.max, glm::vec3(1.0f, 1.0f, 0.0f));
    // No NORMAL: flat normals, the triangle faces +z.
    ASSERT_EQ(s.meshes[0].normals.size(), s.meshes[0].vertexCount());
    for (const glm::vec3& n : s.meshes[0].normals)
      EXPECT_EQ(n, glm::vec3(0.0f, 0.0f, 1.0f));
    ASSERT_EQ(s.materials.size(), 1u);  // the spec's default material
    EXPECT_EQ(s.materials[0].baseColor, glm::vec4(1.0f));
  }
}

TEST(GltfSamples, CamerasNumbers)
{
  const auto dir = gltfCorpus("samples");
  if (!dir) GTEST_SKIP() << "no corpus";
  const Scene s = loadGltf(*dir / "Cameras.gltf");
  ASSERT_EQ(s.cameras.size(), 2u);
  const Camera& p = s.cameras[0];
  EXPECT_EQ(p.type, Camera::Type::Perspective);
  EXPECT_FLOAT_EQ(p.yfov, 0.7f);
  ASSERT_TRUE(p.aspect.has_value());
  EXPECT_FLOAT_EQ(*p.aspect, 1.0f);
  EXPECT_FLOAT_EQ(p.znear, 0.01f);
  ASSERT_TRUE(p.zfar.has_value());
  EXPECT_FLOAT_EQ(*p.zfar, 100.0f);
  EXPECT_EQ(glm::vec3(p.cameraToWorld[3]), glm::vec3(0.5f, 0.5f, 3.0f));
  const Camera& o = s.cameras[1];
  EXPECT_EQ(o.type, Camera::Type::Orthographic);
  EXPECT_FLOAT_EQ(o.xmag, 1.0f);
  EXPECT_FLOAT_EQ(o.ymag, 1.0f);
  EXPECT_FLOAT_EQ(o.znear, 0.01f);
  EXPECT_FLOAT_EQ(*o.zfar, 100.0f);
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].indices.size(), 6u);
  // The quad is rotated about x by -45 degrees: its top edge leans back to z = -sin(45°).
  const Bounds b = s.worldBounds();
  EXPECT_NEAR(b.min.z, -0.7071f, 2e-3f);
  EXPECT_NEAR(b.max.y, 0.7071f, 2e-3f);
}

TEST(GltfSamples, LightsAndPrimitiveModes)
{
  const auto dir = gltfCorpus("samples");
  if (!dir) GTEST_SKIP() << "no corpus";
  if (fs::exists(*dir / "DirectionalLight.bin")) {
    const Scene light = loadGltf(*dir / "DirectionalLight.gltf");
    ASSERT_EQ(light.lights.size(), 1u);
    EXPECT_EQ(light.lights[0].type, Light::Type::Directional);
    EXPECT_EQ(light.lights[0].name, "Sun");
    EXPECT_NEAR(light.lights[0].color.g, 0.8f, 1e-6f);
    EXPECT_EQ(light.lights[0].direction, glm::vec3(0.0f, 0.0f, -1.0f));
  }

  const Scene modes = loadGltf(*dir / "MeshPrimitiveModes.gltf");
  EXPECT_EQ(modes.meshes.size(), 3u);  // TRIANGLES, STRIP, FAN; points and lines skipped
  EXPECT_EQ(std::count_if(modes.warnings.begin(), modes.warnings.end(),
                          [](const std::string& w) { return w.find("not rendered") != std::string::npos; }),
            4);
}

// ---- glTF-Validator ----

// Error codes that matter for rendering: a file whose report has one of them must be rejected.
const std::set<std::string> kRenderingErrors = {
  // indices and references
  "UNRESOLVED_REFERENCE", "ACCESSOR_INDEX_OOB", "ACCESSOR_SPARSE_INDEX_OOB", "NODE_LOOP", "NODE_PARENT_OVERRIDE",
  "SCENE_NON_ROOT_NODE", "MESH_PRIMITIVE_INDICES_ACCESSOR_INVALID_FORMAT", "MESH_PRIMITIVE_INDICES_ACCESSOR_WITH_BYTESTRIDE",
  // accessors
  "ACCESSOR_TOO_LONG", "ACCESSOR_SMALL_BYTESTRIDE", "ACCESSOR_SPARSE_COUNT_OUT_OF_RANGE",
  "MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT", "MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT",
  // buffers and buffer views
  "BUFFER_BYTE_LENGTH_MISMATCH", "BUFFER_MISSING_GLB_DATA", "BUFFER_VIEW_TOO_LONG", "BUFFER_VIEW_INVALID_BYTE_STRIDE",
  "BUFFER_VIEW_TOO_BIG_BYTE_STRIDE",
  // URIs and I/O
  "INVALID_URI", "IO_ERROR",
  // JSON and the GLB container (every GLB_* error code too)
  "INVALID_JSON"};

bool mattersForRendering(const std::string& code) { return kRenderingErrors.contains(code) || code.starts_with("GLB_"); }

// Files the loader deliberately treats differently from the validator, with the reason.
const std::map<std::string, std::string> kDeliberate = {
  {"buffer/non_relative_uri.gltf", "an http: URI is refused by shadelab's URI rule (the validator only warns)"},
};

TEST(GltfValidatorCorpus, RejectsWhatMattersAndLoadsValidFiles)
{
  const auto dir = gltfCorpus("validator");
  if (!dir) GTEST_SKIP() << "no corpus: set SHADELAB_CORPUS to the folder holding gltf/validator";
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(*dir))
    if ((e.path().extension() == ".gltf" || e.path().extension() == ".glb") && fs::exists(e.path().string() + ".report.json"))
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());

  int counts[3][2] = {};  // expected reject/load/either x actual rejected/loaded
  int mismatches = 0;
  std::printf("\n  %-48s %-7s %-9s %-9s %s\n", "file", "errors", "expected", "actual", "codes / loader message");
  for (const fs::path& f : files) {
    const std::string name = fs::relative(f, *dir).string();
    std::ifstream in(f.string() + ".report.json");
    const nlohmann::json report = nlohmann::json::parse(in);
    const int numErrors = report["issues"]["numErrors"].get<int>();
    std::set<std::string> codes, rendering;
    for (const auto& m : report["issues"]["messages"])
      if (m["severity"].get<int>() == 0) {
        codes.insert(m["code"].get<std::string>());
        if (mattersForRendering(m["code"].get<std::string>())) rendering.insert(m["code"].get<std::string>());
      }
    const int expected = !rendering.empty() ? 0 : numErrors == 0 ? 1 : 2;
    bool loaded = true;
    std::string message;
    try {
      const Scene s = loadGltf(f);
      message = std::to_string(s.meshes.size()) + " meshes";
    } catch (const Error& e) {
      loaded = false;
      message = e.what();
      EXPECT_NE(message.find(f.filename().string()), std::string::npos) << "the message must name the file: " << message;
    }
    counts[expected][loaded ? 1 : 0]++;
    const bool deliberate = kDeliberate.contains(name);
    const bool ok = expected == 2 || (expected == 1) == loaded || deliberate;
    if (!ok) ++mismatches;
    std::string codeList;
    for (const std::string& c : codes)
      codeList += (codeList.empty() ? "" : ",") + c;
    if (message.size() > 110) message = message.substr(0, 107) + "...";
    std::printf("  %-48s %-7d %-9s %-9s %s%s\n      %s\n", name.c_str(), numErrors,
                expected == 0   ? "reject"
                : expected == 1 ? "load"
                                : "either",
                loaded ? "loaded" : "rejected", ok ? "" : "MISMATCH ", codeList.c_str(), message.c_str());
    if (deliberate) std::printf("      deliberate: %s\n", kDeliberate.at(name).c_str());
    EXPECT_TRUE(ok) << name << ": expected " << (expected == 0 ? "rejection" : "load") << ", got " << message;
  }
  std::printf("\n  summary: %zu files\n", files.size());
  std::printf("    must reject (rendering error): %d rejected, %d loaded\n", counts[0][0], counts[0][1]);
  std::printf("    must load (no error):          %d loaded, %d rejected\n", counts[1][1], counts[1][0]);
  std::printf("    other errors only (either):    %d rejected, %d loaded\n", counts[2][0], counts[2][1]);
  std::printf("    mismatches: %d, deliberate differences: %zu\n", mismatches, kDeliberate.size());
}

}  // namespace
}  // namespace shadelab
