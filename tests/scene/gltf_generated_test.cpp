// Loader tests on glTF files the tests write: every primitive mode, every component type, sparse,
// byteStride, generated normals and tangents, the node hierarchy, cameras, lights, materials, in
// each storage (data: URI, external .bin, .glb).
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "gltf_test_util.h"
#include "scene/builtin.h"
#include "scene/gltf_internal.h"
#include "testing/gltf_writer.h"

namespace shadelab {
namespace {

using nlohmann::json;
using testing::GltfStorage;
using testing::GltfWriter;

constexpr int kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kUInt = 5125, kFloat = 5126;

const std::vector<glm::vec3> kRow = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 2, 0}};

class GltfStorageTest : public ::testing::TestWithParam<GltfStorage> {
protected:
  std::filesystem::path dir = testing::freshTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  Scene load(const GltfWriter& w, const GltfOptions& options = {})
  {
    return loadGltf(w.write(dir, "scene", GetParam()), options);
  }
};

INSTANTIATE_TEST_SUITE_P(Storage, GltfStorageTest,
                         ::testing::Values(GltfStorage::DataUri, GltfStorage::ExternalBin, GltfStorage::Glb),
                         [](const auto& param) {
                           return std::string(param.param == GltfStorage::DataUri       ? "DataUri"
                                              : param.param == GltfStorage::ExternalBin ? "ExternalBin"
                                                                                        : "Glb");
                         });

// One mesh per mode over the same 5 vertices (indexed for modes >= 4 via indices 0..4).
TEST_P(GltfStorageTest, PrimitiveModesBecomeTriangleLists)
{
  GltfWriter w;
  const int pos = w.addPositions(kRow);
  const int idx = w.addIndices({0, 1, 2, 3, 4}, kUShort);
  std::vector<int> nodes;
  for (int mode = 0; mode <= 6; ++mode)
    nodes.push_back(w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", pos}}}, {"indices", idx}, {"mode", mode}})}}));
  w.setScene(nodes);
  const Scene s = load(w);
  ASSERT_EQ(s.meshes.size(), 3u);
  int skipped = 0;
  for (const std::string& warning : s.warnings)
    skipped += warning.find("not rendered; skipped") != std::string::npos;
  EXPECT_EQ(skipped, 4);
  // Flat normals de-index: every triangle has its own vertices in order, so positions tell the corners.
  auto corners = [&](const Mesh& m) {
    std::vector<glm::vec3> out;
    for (uint32_t i : m.indices)
      out.push_back(m.positions[i]);
    return out;
  };
  const std::vector<glm::vec3> list = corners(s.meshes[0]);  // TRIANGLES: 5 / 3 = 1 triangle
  EXPECT_EQ(list, (std::vector<glm::vec3>{kRow[0], kRow[1], kRow[2]}));
  const std::vector<glm::vec3> strip = corners(s.meshes[1]);  // (0,1,2) (1,3,2) (2,3,4)
  EXPECT_EQ(strip, (std::vector<glm::vec3>{kRow[0], kRow[1], kRow[2], kRow[1], kRow[3], kRow[2], kRow[2], kRow[3], kRow[4]}));
  const std::vector<glm::vec3> fan = corners(s.meshes[2]);  // (1,2,0) (2,3,0) (3,4,0)
  EXPECT_EQ(fan, (std::vector<glm::vec3>{kRow[1], kRow[2], kRow[0], kRow[2], kRow[3], kRow[0], kRow[3], kRow[4], kRow[0]}));
  // Strip winding is consistent: every generated normal faces +z or is degenerate.
  ASSERT_EQ(s.meshes[1].normals.size(), s.meshes[1].vertexCount());
  for (const glm::vec3& n : s.meshes[1].normals)
    EXPECT_GE(n.z, 0.0f);
  EXPECT_EQ(s.instances.size(), 3u);
}

TEST_P(GltfStorageTest, NonIndexedAndEveryIndexType)
{
  for (int ct : {kUByte, kUShort, kUInt, 0}) {
    SCOPED_TRACE(ct);
    GltfWriter w;
    const int pos = w.addPositions(kRow);
    json prim = {
      {"attributes",
       {{"POSITION", pos}, {"NORMAL", w.addAccessor(w.addView(std::vector<glm::vec3>(5, {0, 0, 1})), kFloat, 5, "VEC3")}}}};
    if (ct) prim["indices"] = w.addIndices({4, 3, 2, 2, 1, 0}, ct);
    w.setScene({w.addNode({{"mesh", w.addMesh(prim)}})});
    const Scene s = load(w);
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.meshes[0].vertexCount(), 5u);  // NORMAL given: not de-indexed
    EXPECT_EQ(s.meshes[0].indices, ct ? (Stream<uint32_t>{4, 3, 2, 2, 1, 0}) : (Stream<uint32_t>{0, 1, 2}));
  }
}

TEST_P(GltfStorageTest, EveryComponentTypeWithQuantization)
{
  GltfWriter w;
  w.doc["extensionsUsed"] = {"KHR_mesh_quantization"};
  w.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
  struct Case {
    int ct;
    bool normalized;
    std::vector<uint8_t> bytes;  // 3 vertices x 3 components, each padded to 4 bytes per element
    float expect;                // the decoded x of vertex 1
  };
  // Three VEC3 elements (v, 0, 0), each padded to a multiple of 4 bytes as vertex data must be.
  auto pack = [](auto v0, auto v1, auto v2) {
    using T = decltype(v0);
    const size_t elem = (3 * sizeof(T) + 3) & ~size_t(3);
    std::vector<uint8_t> out;
    for (T v : {v0, v1, v2}) {
      const T comps[3] = {v, T(0), T(0)};
      std::vector<uint8_t> el(elem, 0);
      std::memcpy(el.data(), comps, 3 * sizeof(T));
      out.insert(out.end(), el.begin(), el.end());
    }
    return out;
  };
  const std::vector<Case> cases = {
    {kByte, true, pack(int8_t(0), int8_t(-127), int8_t(64)), -1.0f},
    {kByte, false, pack(int8_t(0), int8_t(-3), int8_t(5)), -3.0f},
    {kUByte, true, pack(uint8_t(0), uint8_t(255), uint8_t(51)), 1.0f},
    {kUByte, false, pack(uint8_t(0), uint8_t(7), uint8_t(9)), 7.0f},
    {kShort, true, pack(int16_t(0), int16_t(-32768), int16_t(100)), -1.0f},  // clamped to -1
    {kShort, false, pack(int16_t(0), int16_t(-300), int16_t(9)), -300.0f},
    {kUShort, true, pack(uint16_t(0), uint16_t(65535), uint16_t(9)), 1.0f},
    {kUShort, false, pack(uint16_t(0), uint16_t(1000), uint16_t(9)), 1000.0f},
    {kFloat, false, pack(0.0f, 2.5f, 1.0f), 2.5f},
  };
  std::vector<int> nodes;
  for (const Case& c : cases) {
    const size_t elem = c.bytes.size() / 3;
    const bool padded = elem != 3 * (c.ct == kFloat ? 4 : c.ct == kShort || c.ct == kUShort ? 2 : 1);
    const int view = w.addView(c.bytes.data(), c.bytes.size(), padded ? std::optional<int>(int(elem)) : std::nullopt);
    const int a = w.addAccessor(view, c.ct, 3, "VEC3", c.normalized);
    w.doc["accessors"][size_t(a)]["min"] = {-1e9, -1e9, -1e9};
    w.doc["accessors"][size_t(a)]["max"] = {1e9, 1e9, 1e9};
    nodes.push_back(w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", a}}}})}}));
  }
  w.setScene(nodes);
  const Scene s = load(w);
  ASSERT_EQ(s.meshes.size(), cases.size());
  for (size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(i);
    // Flat normals: de-indexed in order, vertex 1 of the only triangle.
    EXPECT_NEAR(s.meshes[i].positions[1].x, cases[i].expect, 1e-6f);
  }
  EXPECT_NEAR(s.meshes[2].positions[2].x, 51.0f / 255.0f, 1e-6f);
  EXPECT_NEAR(s.meshes[0].positions[2].x, 64.0f / 127.0f, 1e-6f);
}

TEST_P(GltfStorageTest, TexcoordsColorsAndNormalizedIntegers)
{
  GltfWriter w;
  const int pos = w.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  const std::vector<uint16_t> uv = {0, 0, 65535, 0, 0, 32768};
  const std::vector<uint8_t> color = {255, 0, 0, 255, 0, 255, 0, 128, 0, 0, 51, 0};
  const std::vector<float> normal = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  const int uvA = w.addAccessor(w.addView(uv), kUShort, 3, "VEC2", true);
  const int colorA = w.addAccessor(w.addView(color), kUByte, 3, "VEC4", true);
  const int normalA = w.addAccessor(w.addView(normal), kFloat, 3, "VEC3");
  w.setScene({w.addNode(
    {{"mesh",
      w.addMesh({{"attributes", {{"POSITION", pos}, {"NORMAL", normalA}, {"TEXCOORD_0", uvA}, {"COLOR_0", colorA}}}})}})});
  const Scene s = load(w);
  const Mesh& m = s.meshes.at(0);
  ASSERT_EQ(m.uvs.size(), 3u);
  ASSERT_EQ(m.colors.size(), 3u);
  EXPECT_EQ(m.uvs[1], glm::vec2(1.0f, 0.0f));
  EXPECT_NEAR(m.uvs[2].y, 32768.0f / 65535.0f, 1e-6f);
  EXPECT_EQ(m.colors[0], glm::vec4(1, 0, 0, 1));
  EXPECT_NEAR(m.colors[1].a, 128.0f / 255.0f, 1e-6f);
  EXPECT_NEAR(m.colors[2].b, 0.2f, 1e-6f);
  // Tangents generated from the UVs: +x along u.
  EXPECT_FALSE(m.hasTangents);
  ASSERT_EQ(m.tangents.size(), 3u);
  EXPECT_NEAR(m.tangents[0].x, 1.0f, 1e-5f);
  EXPECT_EQ(m.tangents[0].w, 1.0f);
}

TEST_P(GltfStorageTest, SparseAccessors)
{
  GltfWriter w;
  const int base = w.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}});
  const int iv = w.addView(std::vector<uint16_t>{1, 3});
  const int vv = w.addView(std::vector<glm::vec3>{{2, 0, 0}, {0, 0, 7}});
  w.doc["accessors"][size_t(base)]["sparse"] = {
    {"count", 2}, {"indices", {{"bufferView", iv}, {"componentType", kUShort}}}, {"values", {{"bufferView", vv}}}};
  // A sparse accessor with no bufferView: zeros, then the sparse values.
  const int zeros = w.addAccessor(-1, kFloat, 4, "VEC3");
  w.doc["accessors"][size_t(zeros)]["sparse"] = {
    {"count", 2}, {"indices", {{"bufferView", iv}, {"componentType", kUShort}}}, {"values", {{"bufferView", vv}}}};
  w.doc["accessors"][size_t(zeros)]["min"] = {0, 0, 0};
  w.doc["accessors"][size_t(zeros)]["max"] = {2, 0, 7};
  const std::vector<float> n(12, 0.0f);
  const int normals = w.addAccessor(w.addView(n), kFloat, 4, "VEC3");
  const int idx = w.addIndices({0, 1, 2, 1, 3, 2});
  w.setScene({w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", base}, {"NORMAL", normals}}}, {"indices", idx}})}}),
              w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", zeros}, {"NORMAL", normals}}}, {"indices", idx}})}})});
  const Scene s = load(w);
  ASSERT_EQ(s.meshes.size(), 2u);
  EXPECT_EQ(s.meshes[0].positions[0], glm::vec3(0, 0, 0));
  EXPECT_EQ(s.meshes[0].positions[1], glm::vec3(2, 0, 0));
  EXPECT_EQ(s.meshes[0].positions[2], glm::vec3(0, 1, 0));
  EXPECT_EQ(s.meshes[0].positions[3], glm::vec3(0, 0, 7));
  EXPECT_EQ(s.meshes[1].positions[2], glm::vec3(0, 0, 0));
  EXPECT_EQ(s.meshes[1].positions[3], glm::vec3(0, 0, 7));
}

TEST_P(GltfStorageTest, InterleavedByteStride)
{
  // position, normal and 8 bytes of padding per vertex: stride 32.
  std::vector<float> data;
  const std::vector<glm::vec3> p = {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}};
  for (const glm::vec3& v : p)
    data.insert(data.end(), {v.x, v.y, v.z, 0.0f, 0.0f, 1.0f, -1.0f, -1.0f});
  GltfWriter w;
  const int view = w.addView(data, 32, 34962);
  const int pos = w.addAccessor(view, kFloat, 3, "VEC3");
  w.doc["accessors"][size_t(pos)]["min"] = {0, 0, 0};
  w.doc["accessors"][size_t(pos)]["max"] = {2, 3, 0};
  const int nrm = w.addAccessor(view, kFloat, 3, "VEC3", false, 12);
  w.setScene({w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}})}})});
  const Scene s = load(w);
  const Mesh& m = s.meshes.at(0);
  ASSERT_EQ(m.vertexCount(), 3u);
  ASSERT_EQ(m.normals.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(m.positions[i], p[i]);
    EXPECT_EQ(m.normals[i], glm::vec3(0, 0, 1));
  }
}

TEST_P(GltfStorageTest, MissingNormalsAreFlat)
{
  // A folded quad: two triangles sharing an edge at different slopes, sharing vertices 1 and 2.
  GltfWriter w;
  const int pos = w.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 1}});
  const int idx = w.addIndices({0, 1, 2, 2, 1, 3}, kUByte);
  w.setScene({w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", pos}}}, {"indices", idx}})}})});
  const Scene s = load(w);
  const Mesh& m = s.meshes.at(0);
  ASSERT_EQ(m.vertexCount(), 6u);  // de-indexed
  ASSERT_EQ(m.normals.size(), 6u);
  EXPECT_EQ(m.indices, (Stream<uint32_t>{0, 1, 2, 3, 4, 5}));
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(m.normals[size_t(i)], glm::vec3(0, 0, 1));
  const glm::vec3 second =
    glm::normalize(glm::cross(glm::vec3(1, 0, 0) - glm::vec3(0, 1, 0), glm::vec3(1, 1, 1) - glm::vec3(0, 1, 0)));
  for (int i = 3; i < 6; ++i) {
    EXPECT_NEAR(glm::distance(m.normals[size_t(i)], second), 0.0f, 1e-6f);
  }
  EXPECT_NEAR(second.z, 1.0f / std::sqrt(3.0f), 1e-6f);
}

TEST_P(GltfStorageTest, HierarchyAndInstancing)
{
  GltfWriter w;
  const int mesh = w.addMesh({{"attributes", {{"POSITION", w.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}})}}}});
  // root: translate (1,0,0), rotate 90° about y; child: translate (0,0,-2), scale 2; grandchild by matrix.
  const float h = std::sqrt(0.5f);
  const int grandchild =
    w.addNode({{"mesh", mesh}, {"name", "grandchild"}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 3, 0, 1}}});
  const int child =
    w.addNode({{"mesh", mesh}, {"name", "child"}, {"translation", {0, 0, -2}}, {"scale", {2, 2, 2}}, {"children", {grandchild}}});
  const int root = w.addNode({{"name", "root"}, {"translation", {1, 0, 0}}, {"rotation", {0, h, 0, h}}, {"children", {child}}});
  const int other = w.addNode({{"mesh", mesh}, {"name", "other"}, {"translation", {0, 0, 10}}});
  w.setScene({root, other});
  const Scene s = load(w);
  ASSERT_EQ(s.meshes.size(), 1u);
  ASSERT_EQ(s.instances.size(), 3u);  // three nodes share the mesh
  auto origin = [&](const std::string& node) {
    for (const Instance& i : s.instances)
      if (i.node == node) return glm::vec3(i.transform * glm::vec4(0, 0, 0, 1));
    ADD_FAILURE() << "no instance " << node;
    return glm::vec3(0.0f);
  };
  // R_y(90°) maps (0,0,-2) to (-2,0,0); plus (1,0,0).
  EXPECT_NEAR(glm::distance(origin("child"), glm::vec3(-1, 0, 0)), 0.0f, 1e-6f);
  // (0,3,0) scaled by 2 is (0,6,0); rotation about y leaves it.
  EXPECT_NEAR(glm::distance(origin("grandchild"), glm::vec3(-1, 6, 0)), 0.0f, 1e-5f);
  EXPECT_NEAR(glm::distance(origin("other"), glm::vec3(0, 0, 10)), 0.0f, 1e-6f);
  // The child's +x axis: scaled by 2, rotated to -z.
  for (const Instance& i : s.instances)
    if (i.node == "child")
      EXPECT_NEAR(glm::distance(glm::vec3(i.transform * glm::vec4(1, 0, 0, 0)), glm::vec3(0, 0, -2)), 0.0f, 1e-6f);
}

TEST_P(GltfStorageTest, CamerasAndSceneSelection)
{
  GltfWriter w;
  const int mesh = w.addMesh({{"attributes", {{"POSITION", w.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}})}}}});
  w.doc["cameras"] = {
    {{"type", "perspective"}, {"name", "wide"}, {"perspective", {{"yfov", 1.2}, {"znear", 0.1}}}},
    {{"type", "orthographic"}, {"name", "plan"}, {"orthographic", {{"xmag", 4}, {"ymag", 3}, {"znear", 0}, {"zfar", 50}}}}};
  const int c0 = w.addNode({{"camera", 0}, {"translation", {0, 1, 5}}});
  const int c1 = w.addNode(
    {{"camera", 1}, {"translation", {0, 10, 0}}, {"rotation", {-std::sqrt(0.5), 0, 0, std::sqrt(0.5)}}, {"scale", {3, 3, 3}}});
  const int m0 = w.addNode({{"mesh", mesh}});
  w.doc["scenes"] = {{{"name", "first"}, {"nodes", {m0, c0}}}, {{"name", "second"}, {"nodes", {c1}}}};
  w.doc["scene"] = 0;
  const Scene first = load(w);
  ASSERT_EQ(first.cameras.size(), 1u);
  EXPECT_EQ(first.cameras[0].name, "wide");
  EXPECT_FLOAT_EQ(first.cameras[0].yfov, 1.2f);
  EXPECT_FALSE(first.cameras[0].aspect.has_value());
  EXPECT_FALSE(first.cameras[0].zfar.has_value());  // infinite
  EXPECT_EQ(glm::vec3(first.cameras[0].cameraToWorld[3]), glm::vec3(0, 1, 5));

  GltfOptions options;
  options.scene = 1;
  const Scene second = load(w, options);
  ASSERT_EQ(second.cameras.size(), 1u);
  const Camera& plan = second.cameras[0];
  EXPECT_EQ(plan.type, Camera::Type::Orthographic);
  EXPECT_EQ(plan.name, "plan");
  EXPECT_FLOAT_EQ(plan.xmag, 4.0f);
  EXPECT_FLOAT_EQ(plan.ymag, 3.0f);
  // Looking straight down (-z rotated by -90° about x is -y), scale removed.
  const glm::vec3 forward = -glm::vec3(plan.cameraToWorld[2]);
  EXPECT_NEAR(glm::distance(forward, glm::vec3(0, -1, 0)), 0.0f, 1e-5f);
  EXPECT_NEAR(glm::length(glm::vec3(plan.cameraToWorld[0])), 1.0f, 1e-5f);
  EXPECT_TRUE(second.instances.empty());

  options.scene = 2;
  EXPECT_THROW(load(w, options), UsageError);
}

TEST_P(GltfStorageTest, PunctualLights)
{
  GltfWriter w;
  w.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  w.doc["extensions"]["KHR_lights_punctual"]["lights"] = {
    {{"type", "directional"}, {"name", "sun"}, {"intensity", 3.5}, {"color", {1, 0.5, 0.25}}},
    {{"type", "point"}, {"name", "bulb"}, {"intensity", 40}, {"range", 12.5}},
    {{"type", "spot"}, {"name", "torch"}, {"intensity", 100}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.6}}}}};
  const float h = std::sqrt(0.5f);
  const int sun = w.addNode({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}, {"rotation", {-h, 0, 0, h}}});
  const int bulb = w.addNode({{"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}, {"translation", {1, 2, 3}}});
  const int torch = w.addNode({{"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}, {"translation", {0, 0, 4}}});
  const int parent = w.addNode({{"translation", {10, 0, 0}}, {"children", {torch}}});
  w.setScene({sun, bulb, parent});
  const Scene s = load(w);
  ASSERT_EQ(s.lights.size(), 3u);
  const Light& d = s.lights[0];
  EXPECT_EQ(d.type, Light::Type::Directional);
  EXPECT_FLOAT_EQ(d.intensity, 3.5f);  // lux, as in the file
  EXPECT_EQ(d.color, glm::vec3(1, 0.5f, 0.25f));
  EXPECT_NEAR(glm::distance(d.direction, glm::vec3(0, -1, 0)), 0.0f, 1e-5f);  // shines down
  EXPECT_FALSE(d.range.has_value());
  const Light& p = s.lights[1];
  EXPECT_EQ(p.type, Light::Type::Point);
  EXPECT_FLOAT_EQ(p.intensity, 40.0f);  // candela
  EXPECT_EQ(p.position, glm::vec3(1, 2, 3));
  ASSERT_TRUE(p.range.has_value());
  EXPECT_FLOAT_EQ(*p.range, 12.5f);
  const Light& spot = s.lights[2];
  EXPECT_EQ(spot.type, Light::Type::Spot);
  EXPECT_EQ(spot.position, glm::vec3(10, 0, 4));
  EXPECT_EQ(spot.direction, glm::vec3(0, 0, -1));
  EXPECT_FLOAT_EQ(spot.innerConeAngle, 0.2f);
  EXPECT_FLOAT_EQ(spot.outerConeAngle, 0.6f);
  EXPECT_EQ(spot.color, glm::vec3(1.0f));
}

// A 2x2 24-bit BMP (stb reads it; glTF-the-format asks for PNG/JPEG but the loader does not care).
std::vector<uint8_t> tinyBmp()
{
  std::vector<uint8_t> b = {'B', 'M', 70, 0, 0, 0, 0, 0,  0, 0, 54, 0,    0,    0, 40, 0,    0,    0, 2, 0, 0, 0, 2, 0, 0, 0, 1,
                            0,   24,  0,  0, 0, 0, 0, 16, 0, 0, 0,  0x13, 0x0b, 0, 0,  0x13, 0x0b, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  // Bottom row first, BGR, rows padded to 4 bytes: bottom = blue, white; top = red, green.
  const uint8_t rows[] = {255, 0, 0, 255, 255, 255, 0, 0, 0, 0, 255, 0, 255, 0, 0, 0};
  b.insert(b.end(), std::begin(rows), std::end(rows));
  return b;
}

TEST_P(GltfStorageTest, MaterialsAndTextures)
{
  GltfWriter w;
  w.doc["extensionsUsed"] = {"KHR_materials_emissive_strength"};
  w.doc["images"] = {{{"uri", gltf::base64DataUri(tinyBmp(), "image/bmp")}}};
  w.doc["samplers"] = {{{"magFilter", 9728}, {"minFilter", 9729}, {"wrapS", 33071}, {"wrapT", 33648}}};
  w.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
  w.doc["materials"] = {{{"name", "lamp"},
                         {"pbrMetallicRoughness",
                          {{"baseColorFactor", {0.5, 0.25, 1, 1}},
                           {"metallicFactor", 0.0},
                           {"roughnessFactor", 0.3},
                           {"baseColorTexture", {{"index", 0}}}}},
                         {"emissiveFactor", {1, 0.5, 0}},
                         {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}}},
                         {"normalTexture", {{"index", 0}, {"scale", 0.5}}},
                         {"doubleSided", true},
                         {"alphaMode", "MASK"},
                         {"alphaCutoff", 0.25}},
                        {{"name", "glass"}, {"alphaMode", "BLEND"}}};
  const int pos = w.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  w.setScene({w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", pos}}}, {"material", 0}})}}),
              w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", pos}}}, {"material", 1}})}})});
  const Scene s = load(w);
  ASSERT_EQ(s.materials.size(), 2u);
  const Material& m = s.materials[0];
  EXPECT_EQ(m.name, "lamp");
  EXPECT_EQ(m.baseColor, glm::vec4(0.5f, 0.25f, 1, 1));
  EXPECT_EQ(m.metallic, 0.0f);
  EXPECT_FLOAT_EQ(m.roughness, 0.3f);
  EXPECT_EQ(m.emissive, glm::vec3(4, 2, 0));
  EXPECT_EQ(m.ambient, glm::vec3(0.0f));
  EXPECT_TRUE(m.doubleSided);
  EXPECT_EQ(m.alphaMode, Material::AlphaMode::Mask);
  EXPECT_FLOAT_EQ(m.alphaCutoff, 0.25f);
  EXPECT_EQ(m.baseColorTexture.texture, 0);
  EXPECT_EQ(m.normalTexture.texture, 0);
  EXPECT_FLOAT_EQ(m.normalTexture.scale, 0.5f);
  EXPECT_EQ(m.metallicRoughnessTexture.texture, -1);
  EXPECT_EQ(s.materials[1].alphaMode, Material::AlphaMode::Blend);
  bool blendWarning = false;
  for (const std::string& warning : s.warnings)
    blendWarning |= warning.find("materials[1].alphaMode: BLEND is rendered opaque") != std::string::npos;
  EXPECT_TRUE(blendWarning);
  ASSERT_EQ(s.textures.size(), 1u);
  const Texture& t = s.textures[0];
  ASSERT_EQ(t.width, 2u);
  ASSERT_EQ(t.height, 2u);
  ASSERT_EQ(t.rgba8.size(), 16u);
  // Top-left texel first: red, then green; bottom row blue, white.
  EXPECT_EQ(std::vector<uint8_t>(t.rgba8.begin(), t.rgba8.begin() + 8), (std::vector<uint8_t>{255, 0, 0, 255, 0, 255, 0, 255}));
  EXPECT_EQ(std::vector<uint8_t>(t.rgba8.begin() + 8, t.rgba8.end()), (std::vector<uint8_t>{0, 0, 255, 255, 255, 255, 255, 255}));
  EXPECT_EQ(t.magFilter, Texture::Filter::Nearest);
  EXPECT_EQ(t.minFilter, Texture::Filter::Linear);
  EXPECT_FALSE(t.mipmaps);
  EXPECT_EQ(t.wrapS, Texture::Wrap::ClampToEdge);
  EXPECT_EQ(t.wrapT, Texture::Wrap::MirroredRepeat);
}

TEST(GltfFiles, ExternalImagesAndPercentEncodedUris)
{
  const auto dir = testing::freshTempDir("external");
  std::filesystem::create_directories(dir / "tex dir");
  testing::writeBytes(dir / "tex dir" / "a+b.bmp", tinyBmp());
  GltfWriter w;
  w.doc["images"] = {{{"uri", "tex%20dir/a%2Bb.bmp"}}};
  w.doc["textures"] = {{{"source", 0}}};
  w.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
  w.setScene({w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", w.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}})}}},
                                             {"material", 0}})}})});
  std::filesystem::create_directories(dir / "bins");
  testing::writeBytes(dir / "bins" / "data 1.bin", w.bin);
  json d = w.doc;
  d["buffers"] = {{{"uri", "bins/./data%201.bin"}, {"byteLength", w.bin.size()}}};
  testing::writeText(dir / "scene.gltf", d.dump());
  const Scene s = loadGltf(dir / "scene.gltf");
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].width, 2u);
  EXPECT_EQ(s.materials[0].baseColorTexture.texture, 0);
}

TEST(GltfDefaults, CameraFramesTheBounds)
{
  const Bounds b{glm::vec3(-1, -1, -1), glm::vec3(1, 1, 1)};
  const Camera c = defaultCameraFor(b, 2.0f);
  EXPECT_EQ(c.type, Camera::Type::Perspective);
  EXPECT_FLOAT_EQ(c.yfov, glm::radians(45.0f));
  const glm::vec3 eye(c.cameraToWorld[3]);
  EXPECT_EQ(eye.x, 0.0f);
  EXPECT_EQ(eye.y, 0.0f);
  // The bounding sphere (radius sqrt 3) fits the vertical half-angle of 22.5 degrees.
  EXPECT_NEAR(eye.z, std::sqrt(3.0f) / std::sin(glm::radians(22.5f)), 1e-4f);
  EXPECT_EQ(-glm::vec3(c.cameraToWorld[2]), glm::vec3(0, 0, -1));
  EXPECT_LT(c.znear, eye.z - std::sqrt(3.0f));
  EXPECT_GT(*c.zfar, eye.z + std::sqrt(3.0f));
  // A tall output: the horizontal field of view is the narrower one and decides the distance.
  const Camera tall = defaultCameraFor(b, 0.5f);
  EXPECT_GT(tall.cameraToWorld[3].z, eye.z);
  const Camera empty = defaultCameraFor(Bounds{glm::vec3(1), glm::vec3(-1)}, 1.0f);
  EXPECT_TRUE(std::isfinite(empty.cameraToWorld[3].z));
}

TEST(GltfDefaults, LightRig)
{
  const Bounds b{glm::vec3(-2, 0, -2), glm::vec3(2, 4, 2)};
  const std::vector<Light> rig = defaultLightRig(b);
  ASSERT_EQ(rig.size(), 3u);
  EXPECT_EQ(rig[0].type, Light::Type::Point);
  const glm::vec3 center(0, 2, 0);
  const float d = glm::distance(rig[0].position, center);
  EXPECT_NEAR(rig[0].intensity / (d * d), 3.0f, 1e-4f);  // 3 lux at the centre
  EXPECT_GT(rig[0].position.y, center.y);
  EXPECT_EQ(rig[1].type, Light::Type::Directional);
  EXPECT_EQ(rig[2].type, Light::Type::Directional);
  EXPECT_GT(rig[2].direction.z, 0.0f);  // from behind, towards the camera side
}

}  // namespace
}  // namespace shadelab

namespace shadelab {
namespace {

// JSON has one kind of number: 3.0 where the schema asks for an integer is 3 (glTF-Validator
// accepts it). The file with integral floats everywhere loads as the one with integers.
TEST_P(GltfStorageTest, IntegralFloatsAreIntegers)
{
  GltfWriter w;
  const int pos = w.addPositions(kRow);
  w.setScene(
    {w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", pos}}}, {"indices", w.addIndices({0, 1, 2, 2, 1, 3})}})}})});
  const Scene plain = load(w);
  for (json& a : w.doc["accessors"])
    for (const char* key : {"count", "componentType", "bufferView"})
      a[key] = double(a[key].get<int64_t>());
  w.doc["meshes"][0]["primitives"][0]["indices"] = 1.0;
  w.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 0.0;
  w.doc["nodes"][0]["mesh"] = 0.0;
  w.doc["scene"] = 0.0;
  ASSERT_NE(w.doc.dump().find("\"count\":5.0"), std::string::npos) << w.doc.dump();
  const Scene floats = load(w);
  ASSERT_EQ(floats.meshes.size(), 1u);
  EXPECT_EQ(floats.meshes[0].indices, plain.meshes[0].indices);
  ASSERT_EQ(floats.meshes[0].vertexCount(), plain.meshes[0].vertexCount());
  for (size_t i = 0; i < plain.meshes[0].vertexCount(); ++i)
    EXPECT_EQ(floats.meshes[0].positions[i], plain.meshes[0].positions[i]);
  w.doc["accessors"][0]["count"] = 5.5;
  testing::expectLoadError(w.write(dir, "half", GetParam()), {"accessors[0].count", "must be an integer, not"});
}

// A matrix accessor's last element ends with its last column, without that column's padding:
// a MAT2 of bytes, count 2, needs 8 + 6 = 14 bytes (glTF 2.0, 3.6.2.4); MAT3 of shorts 24 + 22.
TEST_P(GltfStorageTest, LastMatrixColumnNeedsNoPadding)
{
  for (const auto& [type, component, count, bytes] :
       {std::tuple{"MAT2", kByte, 2, 14}, std::tuple{"MAT3", kUByte, 2, 23}, std::tuple{"MAT3", kShort, 2, 46}}) {
    SCOPED_TRACE(std::string(type) + " " + std::to_string(component));
    GltfWriter w;
    const int pos = w.addPositions(kRow);
    w.setScene({w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", pos}}}})}})});
    const std::vector<uint8_t> data(size_t(bytes), 1);
    w.addAccessor(w.addView(data.data(), data.size()), component, size_t(count), type);
    w.doc["bufferViews"].back()["byteLength"] = bytes;
    EXPECT_EQ(load(w).meshes.size(), 1u);
    w.doc["bufferViews"].back()["byteLength"] = bytes - 1;
    testing::expectLoadError(w.write(dir, "short", GetParam()), {"accessors[1].count", "exceed bufferView"});
  }
}

}  // namespace
}  // namespace shadelab
