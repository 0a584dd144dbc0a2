#include "scene/meshes.h"

#include <glm/gtc/constants.hpp>

namespace shadelab {

MeshSize sphereSize(uint32_t rings)
{
  const uint64_t r = std::max(rings, 2u);
  return {.vertices = (r + 1) * (2 * r + 1), .indices = 3 * (2 * r) * (2 * r - 2)};
}

Mesh makeSphere(float radius, uint32_t rings, uint32_t material)
{
  rings = std::max(rings, 2u);
  const uint32_t segments = 2 * rings;
  Mesh mesh;
  mesh.name = "sphere";
  mesh.material = material;
  mesh.hasTangents = true;
  mesh.sphereRadius = radius;
  const MeshSize size = sphereSize(rings);
  mesh.positions.reserve(size.vertices);
  mesh.normals.reserve(size.vertices);
  mesh.tangents.reserve(size.vertices);
  mesh.uvs.reserve(size.vertices);
  mesh.indices.reserve(size.indices);
  // Each ring row has segments + 1 vertices so the seam carries both u = 0 and u = 1.
  for (uint32_t r = 0; r <= rings; ++r) {
    const float theta = glm::pi<float>() * float(r) / float(rings);
    for (uint32_t s = 0; s <= segments; ++s) {
      const float phi = glm::two_pi<float>() * float(s) / float(segments);
      const glm::vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi));
      mesh.positions.push_back(radius * n);
      mesh.normals.push_back(n);
      mesh.tangents.emplace_back(-std::sin(phi), 0.0f, -std::cos(phi), 1.0f);
      mesh.uvs.emplace_back(float(s) / float(segments), float(r) / float(rings));
    }
  }
  const uint32_t row = segments + 1;
  for (uint32_t r = 0; r < rings; ++r) {
    for (uint32_t s = 0; s < segments; ++s) {
      const uint32_t a = r * row + s, b = a + row, c = b + 1, d = a + 1;
      if (r != 0) mesh.indices.insert(mesh.indices.end(), {a, b, d});
      if (r != rings - 1) mesh.indices.insert(mesh.indices.end(), {d, b, c});
    }
  }
  return mesh;
}

Mesh makePlane(float width, float height, uint32_t divisions, uint32_t material)
{
  divisions = std::max(divisions, 1u);
  Mesh mesh;
  mesh.name = "plane";
  mesh.material = material;
  mesh.hasTangents = true;
  for (uint32_t j = 0; j <= divisions; ++j) {
    for (uint32_t i = 0; i <= divisions; ++i) {
      const glm::vec2 t(float(i) / float(divisions), float(j) / float(divisions));
      mesh.positions.emplace_back((t.x - 0.5f) * width, (t.y - 0.5f) * height, 0.0f);
      mesh.normals.emplace_back(0.0f, 0.0f, 1.0f);
      mesh.tangents.emplace_back(1.0f, 0.0f, 0.0f, 1.0f);
      mesh.uvs.emplace_back(t.x, 1.0f - t.y);
    }
  }
  const uint32_t row = divisions + 1;
  for (uint32_t j = 0; j < divisions; ++j) {
    for (uint32_t i = 0; i < divisions; ++i) {
      const uint32_t a = j * row + i, b = a + 1, c = a + row + 1, d = a + row;
      mesh.indices.insert(mesh.indices.end(), {a, b, c, a, c, d});
    }
  }
  return mesh;
}

}  // namespace shadelab
