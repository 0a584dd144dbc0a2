// Hostile files: each is refused with one Error naming the file and the JSON path, with no crash,
// no hang and no read outside the scene's directory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "gltf_test_util.h"
#include "scene/gltf_internal.h"
#include "testing/gltf_writer.h"

namespace shadelab {
namespace {

using nlohmann::json;
using testing::expectLoadError;
using testing::GltfStorage;
using testing::GltfWriter;

namespace fs = std::filesystem;

class GltfHostile : public ::testing::Test {
protected:
  fs::path dir = testing::freshTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());

  // A valid one-triangle scene with indices, as a starting point to break.
  static GltfWriter triangle()
  {
    GltfWriter w;
    const int pos = w.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    const int idx = w.addIndices({0, 1, 2}, 5123);
    w.setScene({w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", pos}}}, {"indices", idx}})}})});
    return w;
  }
  fs::path write(const GltfWriter& w, GltfStorage storage = GltfStorage::DataUri, const std::string& stem = "scene")
  {
    return w.write(dir, stem, storage);
  }
  // Writes the writer's doc with a buffer of the given uri (and the real byte length).
  fs::path writeWithBufferUri(const GltfWriter& w, const std::string& uri)
  {
    json d = w.doc;
    d["buffers"] = {{{"uri", uri}, {"byteLength", w.bin.size()}}};
    testing::writeText(dir / "scene.gltf", d.dump());
    return dir / "scene.gltf";
  }
};

TEST_F(GltfHostile, ValidStartingPointLoads)
{
  for (GltfStorage s : {GltfStorage::DataUri, GltfStorage::ExternalBin, GltfStorage::Glb})
    EXPECT_EQ(loadGltf(write(triangle(), s)).meshes.size(), 1u);
}

TEST_F(GltfHostile, TruncatedJson)
{
  const std::vector<uint8_t> full = triangle().bytes(GltfStorage::DataUri);
  for (size_t cut : {size_t(0), size_t(1), full.size() / 3, full.size() / 2, full.size() - 1}) {
    SCOPED_TRACE(cut);
    testing::writeBytes(dir / "cut.gltf", std::vector<uint8_t>(full.begin(), full.begin() + long(cut)));
    expectLoadError(dir / "cut.gltf", {"cut.gltf: JSON: "});
  }
  testing::writeText(dir / "deep.gltf", std::string(100000, '[') + std::string(100000, ']'));
  expectLoadError(dir / "deep.gltf", {"JSON", "64 levels"});
  // A number beyond double's range is nlohmann's out_of_range, not a parse_error (found by the fuzzer).
  testing::writeText(dir / "huge.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"x\": 1" + std::string(400, '0') + "}");
  expectLoadError(dir / "huge.gltf", {"huge.gltf: JSON: ", "number overflow"});
  testing::writeText(dir / "array.gltf", "[1, 2]");
  expectLoadError(dir / "array.gltf", {"JSON", "not an object"});
  testing::writeText(dir / "noasset.gltf", "{}");
  expectLoadError(dir / "noasset.gltf", {"asset"});
}

TEST_F(GltfHostile, BadGlbContainers)
{
  const std::vector<uint8_t> good = triangle().bytes(GltfStorage::Glb);
  auto variant = [&](const std::string& name, auto edit) {
    std::vector<uint8_t> b = good;
    edit(b);
    testing::writeBytes(dir / name, b);
    return dir / name;
  };
  auto put32 = [](std::vector<uint8_t>& b, size_t at, uint32_t v) { std::memcpy(b.data() + at, &v, 4); };
  expectLoadError(variant("magic.glb", [](auto& b) { b[3] = 'X'; }), {"GLB header", "magic"});
  expectLoadError(variant("version.glb", [&](auto& b) { put32(b, 4, 1); }), {"GLB header", "version 1"});
  expectLoadError(variant("long.glb", [&](auto& b) { put32(b, 8, uint32_t(b.size() + 100)); }), {"GLB header", "length"});
  expectLoadError(variant("short.glb", [&](auto& b) { b.resize(10); }), {"GLB header", "truncated"});
  expectLoadError(variant("chunk_past_end.glb", [&](auto& b) { put32(b, 12, 0x7ffffff0); }), {"GLB chunk 0", "past the end"});
  expectLoadError(variant("chunk_unaligned.glb", [&](auto& b) { put32(b, 12, 5); }), {"GLB chunk 0", "multiple of 4"});
  expectLoadError(variant("chunk_type.glb", [&](auto& b) { put32(b, 16, 0x004E4942); }), {"GLB chunk 0", "must be JSON"});
  expectLoadError(variant("truncated_bin.glb",
                          [&](auto& b) {
                            b.resize(b.size() - 8);
                            put32(b, 8, uint32_t(b.size()));
                          }),
                  {"GLB chunk 1", "past the end"});
  // A BIN chunk shorter than the buffer's byteLength.
  GltfWriter w = triangle();
  json d = w.doc;
  d["buffers"] = {{{"byteLength", w.bin.size() + 64}}};
  testing::writeBytes(dir / "bin_short.glb", testing::glbContainer(d.dump(), w.bin));
  expectLoadError(dir / "bin_short.glb", {"buffers[0].byteLength", "exceeds the GLB BIN chunk"});
}

TEST_F(GltfHostile, OutOfRangeIndices)
{
  {
    GltfWriter w = triangle();
    w.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 99;
    expectLoadError(write(w), {"meshes[0].primitives[0].attributes.POSITION", "99 is not a valid index"});
  }
  {
    GltfWriter w = triangle();
    w.doc["nodes"][0]["mesh"] = 3;
    expectLoadError(write(w), {"nodes[0].mesh", "the file has 1 meshes"});
  }
  {
    GltfWriter w = triangle();
    w.doc["scenes"][0]["nodes"] = {0, 7};
    expectLoadError(write(w), {"scenes[0].nodes[1]"});
  }
  {
    GltfWriter w = triangle();
    w.doc["meshes"][0]["primitives"][0]["material"] = 0;
    expectLoadError(write(w), {"meshes[0].primitives[0].material", "the file has 0 materials"});
  }
  {
    GltfWriter w = triangle();
    w.doc["bufferViews"][0]["buffer"] = -1;
    expectLoadError(write(w), {"bufferViews[0].buffer"});
  }
  {
    // An index value past the vertex count.
    GltfWriter w;
    const int pos = w.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    const int idx = w.addIndices({0, 1, 7}, 5125);
    w.setScene({w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", pos}}}, {"indices", idx}})}})});
    expectLoadError(write(w, GltfStorage::Glb), {"meshes[0].primitives[0].indices", "element 2", "is 7"});
  }
  {
    GltfWriter w = triangle();
    w.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 4}}}}}}};
    expectLoadError(write(w), {"materials[0].pbrMetallicRoughness.baseColorTexture.index"});
  }
}

TEST_F(GltfHostile, AccessorRangesAndCounts)
{
  {
    GltfWriter w = triangle();
    w.doc["accessors"][0]["count"] = 100;  // positions: 36 bytes in the view
    expectLoadError(write(w), {"accessors[0].count: 100 elements of 12 bytes exceed bufferView 0 (36 bytes)"});
  }
  {
    GltfWriter w = triangle();
    w.doc["accessors"][0]["count"] = 4294967295u;
    expectLoadError(write(w, GltfStorage::Glb), {"accessors[0].count: 4294967295 elements of 12 bytes exceed bufferView 0"});
  }
  {
    GltfWriter w = triangle();
    w.doc["accessors"][0]["byteOffset"] = 30;
    expectLoadError(write(w), {"accessors[0].count", "from byteOffset 30"});
  }
  {
    GltfWriter w = triangle();
    w.doc["bufferViews"][0]["byteLength"] = 1 << 20;
    expectLoadError(write(w, GltfStorage::ExternalBin), {"bufferViews[0].byteLength", "exceed buffers[0]"});
  }
  {
    // Huge counts with no bufferView would allocate gigabytes of zeros.
    GltfWriter w = triangle();
    w.doc["accessors"].push_back({{"componentType", 5126}, {"count", 1ull << 40}, {"type", "MAT4"}});
    expectLoadError(write(w), {"accessors[2].count", "exceed the limit"});
    w.doc["accessors"][2]["count"] = (1u << 24) + 1;
    expectLoadError(write(w), {"accessors[2].count", "without a bufferView"});
  }
  {
    GltfWriter w = triangle();
    w.doc["accessors"][0]["count"] = -3;
    expectLoadError(write(w), {"accessors[0].count", "must not be negative"});
    w.doc["accessors"][0]["count"] = 2.5;
    expectLoadError(write(w), {"accessors[0].count", "must be an integer"});
  }
  {
    // Too many vertices for the scene limit (the limit made small to keep the test fast).
    GltfOptions options;
    options.limits.maxSceneBytes = 64;  // the triangle needs 3 x 24 + 12 bytes
    expectLoadError(write(triangle()), {"meshes[0].primitives[0]", "over the limit"}, options);
  }
  {
    GltfWriter w = triangle();
    w.doc["accessors"][0]["type"] = "VEC2";
    expectLoadError(write(w), {"meshes[0].primitives[0].attributes.POSITION", "must be VEC3 of FLOAT"});
    w.doc["accessors"][0]["type"] = "VEC3";
    w.doc["accessors"][1]["normalized"] = true;
    expectLoadError(write(w), {"meshes[0].primitives[0].indices", "normalized UNSIGNED_SHORT; indices must be SCALAR"});
  }
  {
    GltfWriter w = triangle();
    w.doc["bufferViews"][0]["byteStride"] = 8;
    expectLoadError(write(w), {"accessors[0]", "do not fit", "byteStride 8"});
  }
  {
    GltfWriter w = triangle();
    w.doc["accessors"][0]["sparse"] = {
      {"count", 5}, {"indices", {{"bufferView", 1}, {"componentType", 5123}}}, {"values", {{"bufferView", 0}}}};
    expectLoadError(write(w), {"accessors[0].sparse.count", "exceeds the accessor's count"});
  }
}

TEST_F(GltfHostile, NonFinitePositions)
{
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    GltfWriter w;
    const int pos = w.addPositions({{0, 0, 0}, {1, bad, 0}, {0, 1, 0}});
    w.doc["accessors"][size_t(pos)]["min"] = {0, 0, 0};
    w.doc["accessors"][size_t(pos)]["max"] = {1, 1, 0};
    w.setScene({w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", pos}}}})}})});
    expectLoadError(write(w, GltfStorage::Glb),
                    {"meshes[0].primitives[0].attributes.POSITION", "element 1", std::isnan(bad) ? "NaN" : "infinite"});
  }
}

// Primitives are converted in parallel, yet the error is always the first in file order (40 meshes,
// every fourth with a NaN position from the 13th on), and the warnings come in file order.
TEST_F(GltfHostile, ParallelConversionReportsInFileOrder)
{
  GltfWriter w;
  std::vector<int> nodes;
  for (int k = 0; k < 40; ++k) {
    const bool bad = k >= 13 && k % 4 == 1;
    const int pos = w.addPositions({{0, 0, 0}, {1, bad ? std::numeric_limits<float>::quiet_NaN() : 0.0f, 0}, {0, 1, 0}});
    w.doc["accessors"][size_t(pos)]["min"] = {0, 0, 0};
    w.doc["accessors"][size_t(pos)]["max"] = {1, 1, 0};
    json primitive = {{"attributes", {{"POSITION", pos}}}};
    if (k < 3) primitive["mode"] = 0;  // POINTS: a warning each
    nodes.push_back(w.addNode({{"mesh", w.addMesh(primitive)}}));
  }
  w.setScene(nodes);
  for (int run = 0; run < 5; ++run)
    expectLoadError(write(w, GltfStorage::Glb), {"meshes[13].primitives[0].attributes.POSITION", "element 1", "NaN"});
  GltfWriter good;
  std::vector<int> goodNodes;
  for (int k = 0; k < 40; ++k) {
    json primitive = {{"attributes", {{"POSITION", good.addPositions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}})}}}};
    if (k == 2 || k == 7 || k == 30) primitive["mode"] = 0;
    goodNodes.push_back(good.addNode({{"mesh", good.addMesh(primitive)}}));
  }
  good.setScene(goodNodes);
  const Scene s = loadGltf(write(good, GltfStorage::Glb, "good"));
  EXPECT_EQ(s.meshes.size(), 37u);
  std::vector<std::string> points;
  for (const std::string& warning : s.warnings)
    if (warning.find("POINTS primitives are not rendered") != std::string::npos) points.push_back(warning);
  ASSERT_EQ(points.size(), 3u);
  EXPECT_NE(points[0].find("meshes[2]."), std::string::npos) << points[0];
  EXPECT_NE(points[1].find("meshes[7]."), std::string::npos) << points[1];
  EXPECT_NE(points[2].find("meshes[30]."), std::string::npos) << points[2];
}

TEST_F(GltfHostile, NodeCycles)
{
  {
    GltfWriter w = triangle();
    w.doc["nodes"] = {{{"children", {1}}}, {{"children", {2}}}, {{"children", {0}}, {"mesh", 0}}};
    w.doc["scenes"][0]["nodes"] = json::array();
    expectLoadError(write(w), {"nodes[", "cycle"});
  }
  {
    GltfWriter w = triangle();
    w.doc["nodes"][0]["children"] = {0};
    expectLoadError(write(w), {"nodes[0].children[0]", "cycle"});
  }
  {
    GltfWriter w = triangle();
    w.doc["nodes"] = {{{"children", {2}}}, {{"children", {2}}}, {{"mesh", 0}}};
    w.doc["scenes"][0]["nodes"] = {0, 1};
    expectLoadError(write(w), {"nodes[1].children[0]", "already a child of nodes[0]"});
  }
}

TEST_F(GltfHostile, MissingAndEscapingFiles)
{
  const GltfWriter w = triangle();
  expectLoadError(writeWithBufferUri(w, "missing.bin"), {"buffers[0].uri", "not found"});
  testing::writeBytes(dir.parent_path() / "outside.bin", w.bin);
  expectLoadError(writeWithBufferUri(w, "../outside.bin"), {"buffers[0].uri", "escapes the scene's directory"});
  expectLoadError(writeWithBufferUri(w, "sub/../../outside.bin"), {"buffers[0].uri", "escapes"});
  expectLoadError(writeWithBufferUri(w, "%2e%2e/outside.bin"), {"buffers[0].uri", "escapes"});
  expectLoadError(writeWithBufferUri(w, (dir.parent_path() / "outside.bin").string()), {"buffers[0].uri", "absolute path"});
  expectLoadError(writeWithBufferUri(w, "%2Fetc/passwd"), {"buffers[0].uri", "absolute path"});
  expectLoadError(writeWithBufferUri(w, "file:///etc/passwd"), {"buffers[0].uri", "scheme 'file:'"});
  expectLoadError(writeWithBufferUri(w, "https://example.com/a.bin"), {"buffers[0].uri", "scheme 'https:'"});
  expectLoadError(writeWithBufferUri(w, "C:/a.bin"), {"buffers[0].uri", "scheme"});
  expectLoadError(writeWithBufferUri(w, "bad%zzname.bin"), {"buffers[0].uri", "percent-encoding"});
  expectLoadError(writeWithBufferUri(w, "."), {"buffers[0].uri"});
  // A symbolic link inside the directory that points outside it.
  fs::create_symlink(dir.parent_path() / "outside.bin", dir / "link.bin");
  expectLoadError(writeWithBufferUri(w, "link.bin"), {"buffers[0].uri", "symbolic link"});
  // A shorter file than byteLength.
  testing::writeBytes(dir / "short.bin", std::vector<uint8_t>(w.bin.begin(), w.bin.begin() + 8));
  expectLoadError(writeWithBufferUri(w, "short.bin"), {"buffers[0].byteLength", "has only 8 bytes"});
  // Images follow the same rule.
  GltfWriter img = triangle();
  img.doc["images"] = {{{"uri", "/etc/hostname"}}};
  expectLoadError(write(img), {"images[0].uri", "absolute path"});
  img.doc["images"] = {{{"uri", "../outside.bin"}}};
  expectLoadError(write(img), {"images[0].uri", "escapes"});
}

TEST_F(GltfHostile, DataUris)
{
  const GltfWriter w = triangle();
  const std::string good = gltf::base64DataUri(w.bin, "application/octet-stream");
  expectLoadError(writeWithBufferUri(w, good.substr(0, good.size() - 4) + "!!!!"), {"buffers[0].uri", "bad base64"});
  expectLoadError(writeWithBufferUri(w, good + "AAAA"), {"buffers[0].byteLength", "the data URI holds"});
  expectLoadError(writeWithBufferUri(w, good.substr(0, good.size() - 1)), {"buffers[0]"});
  expectLoadError(writeWithBufferUri(w, "data:application/octet-stream;;base64,AA=="), {"buffers[0].uri", "malformed data URI"});
  expectLoadError(writeWithBufferUri(w, "data:"), {"buffers[0].uri", "no ','"});
  expectLoadError(writeWithBufferUri(w, "data:,%4"), {"buffers[0].uri", "percent-encoding"});
  // Other MIME types and percent-encoded (not base64) payloads are valid RFC 2397 and load.
  EXPECT_NO_THROW(loadGltf(writeWithBufferUri(w, gltf::base64DataUri(w.bin, "application/x-foo"))));
  std::string percent = "data:application/octet-stream,";
  for (uint8_t byte : w.bin)
    percent += "%" + std::string(1, "0123456789ABCDEF"[byte >> 4]) + "0123456789ABCDEF"[byte & 15];
  EXPECT_NO_THROW(loadGltf(writeWithBufferUri(w, percent)));
}

TEST_F(GltfHostile, UnsupportedRequiredExtension)
{
  GltfWriter w = triangle();
  w.doc["extensionsRequired"] = {"KHR_lights_punctual", "KHR_draco_mesh_compression"};
  expectLoadError(write(w), {"extensionsRequired[1]", "KHR_draco_mesh_compression"});
  w.doc["extensionsRequired"] = {"KHR_lights_punctual"};
  w.doc["extensionsUsed"] = {"EXT_unknown"};  // used but not required: fine
  EXPECT_NO_THROW(loadGltf(write(w)));
}

TEST_F(GltfHostile, BadCamerasAndLights)
{
  GltfWriter w = triangle();
  w.doc["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", -1}, {"znear", 0.1}}}}};
  expectLoadError(write(w), {"cameras[0].perspective.yfov"});
  w.doc["cameras"] = {{{"type", "fisheye"}}};
  expectLoadError(write(w), {"cameras[0].type"});
  w.doc.erase("cameras");
  w.doc["extensions"]["KHR_lights_punctual"]["lights"] = {
    {{"type", "spot"}, {"spot", {{"innerConeAngle", 1.0}, {"outerConeAngle", 0.5}}}}};
  expectLoadError(write(w), {"extensions.KHR_lights_punctual.lights[0].spot.innerConeAngle"});
  w.doc["extensions"]["KHR_lights_punctual"]["lights"] = {{{"type", "point"}}};
  w.doc["nodes"][0]["extensions"]["KHR_lights_punctual"]["light"] = 3;
  expectLoadError(write(w), {"nodes[0].extensions.KHR_lights_punctual.light"});
}

TEST_F(GltfHostile, BadTransmissionAndIor)
{
  GltfWriter w = triangle();
  w.doc["extensionsUsed"] = {"KHR_materials_transmission", "KHR_materials_ior"};
  w.doc["extensionsRequired"] = {"KHR_materials_transmission", "KHR_materials_ior"};
  w.doc["meshes"][0]["primitives"][0]["material"] = 0;
  auto material = [&](const json& extensions) { w.doc["materials"] = {{{"extensions", extensions}}}; };
  material({{"KHR_materials_transmission", {{"transmissionFactor", 1.5}}}});
  expectLoadError(write(w), {"materials[0].extensions.KHR_materials_transmission.transmissionFactor", "[0, 1]"});
  material({{"KHR_materials_transmission", {{"transmissionTexture", {{"index", 4}}}}}});
  expectLoadError(write(w), {"materials[0].extensions.KHR_materials_transmission.transmissionTexture"});
  material({{"KHR_materials_ior", {{"ior", 0.5}}}});
  expectLoadError(write(w), {"materials[0].extensions.KHR_materials_ior.ior", ">= 1"});
  material({{"KHR_materials_ior", {{"ior", "glass"}}}});
  expectLoadError(write(w), {"materials[0].extensions.KHR_materials_ior.ior"});
  // Valid values reach the material; ior 0 is the extension's infinite index.
  material({{"KHR_materials_transmission", {{"transmissionFactor", 0.75}}}, {"KHR_materials_ior", {{"ior", 1.33}}}});
  const Scene s = loadGltf(write(w));
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_FLOAT_EQ(s.materials[0].transmission, 0.75f);
  EXPECT_FLOAT_EQ(s.materials[0].ior, 1.33f);
  material({{"KHR_materials_ior", {{"ior", 0}}}});
  EXPECT_FLOAT_EQ(loadGltf(write(w)).materials[0].ior, 0.0f);
}

// stb_image 2.27 overflows its Huffman size table on a DHT with more than 256 codes; the loader
// refuses such JPEGs (a warning, the image dropped) however stb would find them: after 0xFF fill
// bytes before SOI (found by the sanitize-loader fuzz run), and in a DHT cut off by the file's end.
TEST_F(GltfHostile, JpegHuffmanTablesStbWouldOverflow)
{
  std::vector<uint8_t> dht = {0xFF, 0xC4, 0x00, 0x13, 0x00};  // DHT, length 19, DC table 0
  for (int k = 0; k < 16; ++k)
    dht.push_back(k < 2 ? 0xFF : 0);  // 510 codes
  auto jpeg = [&](size_t fillBytes) {
    std::vector<uint8_t> j(fillBytes + 1, 0xFF);
    j.push_back(0xD8);  // SOI
    j.insert(j.end(), dht.begin(), dht.end());
    return j;
  };
  std::vector<std::vector<uint8_t>> jpegs = {jpeg(0), jpeg(4), jpeg(0)};
  jpegs[2][5] = 0x40;  // the DHT's length reaches past the end
  for (size_t i = 0; i < jpegs.size(); ++i) {
    SCOPED_TRACE(i);
    GltfWriter w = triangle();
    w.doc["images"] = json::array({{{"uri", gltf::base64DataUri(jpegs[i], "image/jpeg")}}});
    const Scene s = loadGltf(write(w));
    EXPECT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(std::count_if(s.warnings.begin(), s.warnings.end(),
                            [](const std::string& m) { return m.find("images[0]: invalid JPEG") != std::string::npos; }),
              1);
  }
}

// stb_image 2.27 copies a zero-length IDAT chunk before the image data through a null pointer
// (UBSan, found by the CI fuzz run): the loader decodes such a PNG without its empty chunks, to
// the same pixels.
TEST_F(GltfHostile, PngWithEmptyIdatChunksDecodes)
{
  auto chunk = [](std::vector<uint8_t>& png, const char* type, std::vector<uint8_t> data) {
    const uint32_t n = uint32_t(data.size());
    png.insert(png.end(), {uint8_t(n >> 24), uint8_t(n >> 16), uint8_t(n >> 8), uint8_t(n)});
    png.insert(png.end(), type, type + 4);
    png.insert(png.end(), data.begin(), data.end());
    png.insert(png.end(), 4, 0);  // CRC: stb does not check it
  };
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  chunk(png, "IHDR", {0, 0, 0, 1, 0, 0, 0, 1, 8, 6, 0, 0, 0});  // 1 x 1 RGBA8
  chunk(png, "IDAT", {});
  // zlib: one stored block holding the scanline (filter 0, then RGBA), and its Adler-32.
  chunk(png, "IDAT", {0x78, 0x01, 0x01, 0x05, 0x00, 0xFA, 0xFF, 0, 10, 20, 30, 255, 0x01, 0xA4, 0x01, 0x3C});
  chunk(png, "IDAT", {});
  chunk(png, "IEND", {});
  GltfWriter w = triangle();
  w.doc["images"] = json::array({{{"uri", gltf::base64DataUri(png, "image/png")}}});
  w.doc["textures"] = json::array({{{"source", 0}}});
  w.doc["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  w.doc["meshes"][0]["primitives"][0]["material"] = 0;
  const Scene s = loadGltf(write(w));
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].rgba8, (std::vector<uint8_t>{10, 20, 30, 255}));
}

TEST_F(GltfHostile, MissingSceneFile)
{
  expectLoadError(dir / "nothing.gltf", {"no such file"});
  fs::create_directories(dir / "folder.gltf");
  expectLoadError(dir / "folder.gltf", {"not a regular file"});
}

}  // namespace
}  // namespace shadelab
