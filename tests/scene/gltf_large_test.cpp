// A generated scene of more than a million triangles loads quickly; prints load time and peak RSS.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "testing/gltf_writer.h"
#include "scene/gltf.h"

namespace shadelab {
namespace {

long peakRssKiB()
{
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;  // KiB on Linux
}

TEST(GltfLarge, MillionTriangleGridLoads)
{
  // 708 x 708 quads = 1,002,528 triangles over 709^2 vertices, with normals, UVs and 32-bit indices.
  constexpr uint32_t n = 708, v = n + 1;
  testing::GltfWriter w;
  w.setScene({w.addNode({{"mesh", w.addRippleGrid(n)}})});
  const std::filesystem::path file = w.write(testing::freshTempDir("large"), "grid", testing::GltfStorage::Glb);
  const size_t fileBytes = std::filesystem::file_size(file);
  w.bin = {};

  const long rssBefore = peakRssKiB();
  const auto start = std::chrono::steady_clock::now();
  const Scene s = loadGltf(file);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const long rssAfter = peakRssKiB();
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].indices.size() / 3, size_t(n) * n * 2);
  EXPECT_EQ(s.meshes[0].vertexCount(), size_t(v) * v);
  ASSERT_EQ(s.meshes[0].normals.size(), size_t(v) * v);
  ASSERT_EQ(s.meshes[0].uvs.size(), size_t(v) * v);
  // Sampled vertices equal the grid as built in memory (GltfWriter::addRippleGrid).
  const Mesh& m = s.meshes[0];
  for (const uint32_t i : {0u, 1u, v + 3, v * 357 + 100, v * v - 1}) {
    const float fx = float(i % v) / float(n), fy = float(i / v) / float(n);
    EXPECT_EQ(m.positions[i], glm::vec3(fx * 10.0f - 5.0f, fy * 10.0f - 5.0f, 0.1f * std::sin(fx * 20.0f) * std::cos(fy * 20.0f)))
      << i;
    EXPECT_EQ(m.normals[i], glm::vec3(0.0f, 0.0f, 1.0f)) << i;
    EXPECT_EQ(m.uvs[i], glm::vec2(fx, fy)) << i;
  }
  EXPECT_EQ(std::vector<uint32_t>(s.meshes[0].indices.end() - 6, s.meshes[0].indices.end()),
            (std::vector<uint32_t>{v * v - v - 2, v * v - v - 1, v * v - 2, v * v - v - 1, v * v - 1, v * v - 2}));
  const Bounds b = s.worldBounds();
  EXPECT_NEAR(b.min.x, -5.0f, 1e-5f);
  EXPECT_NEAR(b.max.y, 5.0f, 1e-5f);
  std::printf(
    "  1M-triangle GLB: %zu triangles, %zu vertices, %.1f MiB file; load %.3f s (tangents generated); "
    "peak RSS %.1f MiB (%.1f MiB before loading)\n",
    s.meshes[0].indices.size() / 3, s.meshes[0].vertexCount(), double(fileBytes) / 1048576.0, seconds, double(rssAfter) / 1024.0,
    double(rssBefore) / 1024.0);
  EXPECT_LT(seconds, 30.0);
  std::filesystem::remove_all(file.parent_path());  // 27 MiB; do not leave it in the temp dir
}

// The geometry is read where it lies, in every storage: a GLB's BIN chunk and a .gltf's external
// .bin are mapped (Scene::mappedBytes counts them), a data URI is decoded; all three give the same
// streams.
TEST(GltfLarge, BuffersAreReadWhereTheyLieInEveryStorage)
{
  testing::GltfWriter w;
  w.setScene({w.addNode({{"mesh", w.addRippleGrid(40)}})});
  const std::filesystem::path dir = testing::freshTempDir("in-place");
  const std::filesystem::path glb = w.write(dir, "glb", testing::GltfStorage::Glb);
  const std::filesystem::path gltf = w.write(dir, "external", testing::GltfStorage::ExternalBin);
  const std::filesystem::path data = w.write(dir, "data", testing::GltfStorage::DataUri);
  const Scene a = loadGltf(glb), b = loadGltf(gltf), c = loadGltf(data);
  EXPECT_EQ(a.mappedBytes, std::filesystem::file_size(glb));
  EXPECT_EQ(b.mappedBytes, std::filesystem::file_size(gltf) + std::filesystem::file_size(dir / "external.bin"));
  EXPECT_EQ(c.mappedBytes, std::filesystem::file_size(data));  // the .gltf alone: its buffer is in the JSON
  for (const Scene* s : {&b, &c}) {
    ASSERT_EQ(s->meshes.size(), 1u);
    EXPECT_EQ(s->meshes[0].positions, a.meshes[0].positions);
    EXPECT_EQ(s->meshes[0].normals, a.meshes[0].normals);
    EXPECT_EQ(s->meshes[0].uvs, a.meshes[0].uvs);
    EXPECT_EQ(s->meshes[0].indices, a.meshes[0].indices);
  }
  EXPECT_EQ(a.meshes[0].indices.size(), size_t(40) * 40 * 6);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shadelab
