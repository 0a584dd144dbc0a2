// Writes the large scene of the loading benchmark (docs/gltf.md, "Large scenes"): a .glb of
// a square grid of UV spheres, each its own mesh with positions, normals and 32-bit indices, one
// material, about the number of triangles asked for. Usage:
//   shadelab_make_large_scene TRIANGLES OUT.glb [SPHERES]      (SPHERES default 400)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "testing/gltf_writer.h"

int main(int argc, char** argv)
{
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: %s TRIANGLES OUT.glb [SPHERES]\n", argv[0]);
    return 2;
  }
  const double triangles = std::atof(argv[1]);
  const int spheres = argc == 4 ? std::atoi(argv[3]) : 400;
  if (!(triangles >= 100.0) || spheres < 1) {
    std::fprintf(stderr, "%s: TRIANGLES must be at least 100 and SPHERES at least 1\n", argv[0]);
    return 2;
  }
  // A UV sphere of s slices and s/2 stacks has 2 s (s/2 - 1) triangles.
  const auto slices = uint32_t(std::max(4.0, std::round(std::sqrt(triangles / spheres))));
  const uint32_t stacks = std::max(slices / 2, 2u);
  try {
    using namespace shadelab::testing;
    GltfWriter w;
    w.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.5, 0.3, 1.0}}, {"roughnessFactor", 0.4}}}}};
    std::vector<int> nodes;
    const int side = int(std::ceil(std::sqrt(double(spheres))));
    size_t total = 0;
    for (int k = 0; k < spheres; ++k) {
      std::vector<glm::vec3> positions, normals;
      for (uint32_t i = 0; i <= stacks; ++i) {
        const float theta = float(M_PI) * float(i) / float(stacks);
        for (uint32_t j = 0; j <= slices; ++j) {
          const float phi = 2.0f * float(M_PI) * float(j) / float(slices);
          const glm::vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
          positions.push_back(0.45f * n);
          normals.push_back(n);
        }
      }
      std::vector<uint32_t> indices;
      for (uint32_t i = 0; i < stacks; ++i)
        for (uint32_t j = 0; j < slices; ++j) {
          const uint32_t a = i * (slices + 1) + j, b = a + slices + 1;
          if (i > 0) indices.insert(indices.end(), {a, a + 1, b});
          if (i + 1 < stacks) indices.insert(indices.end(), {a + 1, b + 1, b});
        }
      total += indices.size() / 3;
      const int pos = w.addPositions(positions);
      const int nrm = w.addAccessor(w.addView(normals), 5126, normals.size(), "VEC3");
      const int mesh =
        w.addMesh({{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}, {"indices", w.addIndices(indices)}, {"material", 0}});
      const double x = double(k % side) - 0.5 * (side - 1), z = double(k / side) - 0.5 * (side - 1);
      nodes.push_back(w.addNode({{"mesh", mesh}, {"translation", {x, 0.0, z}}}));
    }
    w.setScene(nodes);
    const std::filesystem::path out = argv[2];
    writeBytes(out, w.bytes(GltfStorage::Glb));
    std::printf("%s: %d spheres, %zu triangles, %ju bytes\n", out.c_str(), spheres, total,
                std::uintmax_t(std::filesystem::file_size(out)));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
  return 0;
}
