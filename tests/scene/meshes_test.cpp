// The built-in procedural meshes: sphereSize says what makeSphere builds (the --tessellation checks
// size the spheres' buffers with it before building them).
#include <gtest/gtest.h>

#include "scene/meshes.h"

namespace shadelab {
namespace {

TEST(Meshes, SphereSizeIsWhatMakeSphereBuilds)
{
  for (uint32_t rings : {0u, 1u, 2u, 3u, 4u, 7u, 32u, 100u, 257u}) {
    const Mesh mesh = makeSphere(1.5f, rings);
    const MeshSize size = sphereSize(rings);
    EXPECT_EQ(size.vertices, mesh.vertexCount()) << rings << " rings";
    EXPECT_EQ(size.indices, mesh.indices.size()) << rings << " rings";
    // Every stream the sphere holds: positions, normals, tangents and uvs, no colors.
    const size_t streamBytes = mesh.positions.size() * sizeof(glm::vec3) + mesh.normals.size() * sizeof(glm::vec3) +
                               mesh.tangents.size() * sizeof(glm::vec4) + mesh.uvs.size() * sizeof(glm::vec2) +
                               mesh.colors.size() * sizeof(glm::vec4);
    EXPECT_EQ(size.vertexBytes(), streamBytes) << rings << " rings";
    EXPECT_EQ(size.indexBytes(), mesh.indices.size() * sizeof(uint32_t)) << rings << " rings";
  }
}

TEST(Meshes, SphereSizeOfTheLargestTessellation)
{
  // --tessellation 4096: 4097 x 8193 vertices, 8192 x 8190 triangles, in 64-bit arithmetic.
  const MeshSize size = sphereSize(4096);
  EXPECT_EQ(size.vertices, 4097ull * 8193ull);
  EXPECT_EQ(size.indices, 3ull * 8192ull * 8190ull);
  // 48 bytes a vertex: position and normal (12 each), tangent (16), uv (8).
  EXPECT_EQ(size.vertexBytes(), 4097ull * 8193ull * 48ull);
}

}  // namespace
}  // namespace shadelab
