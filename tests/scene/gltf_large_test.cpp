// A generated scene of more than a million triangles loads quickly; prints load time and peak RSS.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <chrono>
#include <cstdio>

#include "gltf_writer.h"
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
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::vec2> uvs;
  positions.reserve(v * v);
  for (uint32_t y = 0; y < v; ++y)
    for (uint32_t x = 0; x < v; ++x) {
      const float fx = float(x) / n, fy = float(y) / n;
      positions.push_back({fx * 10.0f - 5.0f, fy * 10.0f - 5.0f, 0.1f * std::sin(fx * 20.0f) * std::cos(fy * 20.0f)});
      normals.push_back({0.0f, 0.0f, 1.0f});
      uvs.push_back({fx, fy});
    }
  std::vector<uint32_t> indices;
  indices.reserve(size_t(n) * n * 6);
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x) {
      const uint32_t i = y * v + x;
      indices.insert(indices.end(), {i, i + 1, i + v, i + 1, i + v + 1, i + v});
    }
  testing::GltfWriter w;
  const int pos = w.addPositions(positions);
  const int nrm = w.addAccessor(w.addView(normals), 5126, normals.size(), "VEC3");
  const int uv = w.addAccessor(w.addView(uvs), 5126, uvs.size(), "VEC2");
  const int idx = w.addIndices(indices);
  w.setScene({w.addNode({{"mesh", w.addMesh({{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}}}, {"indices", idx}})}})});
  const std::filesystem::path file = w.write(testing::freshTempDir("large"), "grid", testing::GltfStorage::Glb);
  const size_t fileBytes = std::filesystem::file_size(file);
  positions = {};
  normals = {};
  uvs = {};
  indices = {};
  w.bin = {};

  const long rssBefore = peakRssKiB();
  const auto start = std::chrono::steady_clock::now();
  const Scene s = loadGltf(file);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const long rssAfter = peakRssKiB();
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].indices.size() / 3, size_t(n) * n * 2);
  EXPECT_EQ(s.meshes[0].vertices.size(), size_t(v) * v);
  const Bounds b = s.worldBounds();
  EXPECT_NEAR(b.min.x, -5.0f, 1e-5f);
  EXPECT_NEAR(b.max.y, 5.0f, 1e-5f);
  std::printf("  1M-triangle GLB: %zu triangles, %zu vertices, %.1f MiB file; load %.3f s (tangents generated); "
              "peak RSS %.1f MiB (%.1f MiB before loading)\n",
              s.meshes[0].indices.size() / 3, s.meshes[0].vertices.size(), double(fileBytes) / 1048576.0, seconds,
              double(rssAfter) / 1024.0, double(rssBefore) / 1024.0);
  EXPECT_LT(seconds, 30.0);
  std::filesystem::remove_all(file.parent_path());  // 27 MiB; do not leave it in the temp dir
}

}  // namespace
}  // namespace shadelab
