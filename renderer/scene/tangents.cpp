#include "scene/tangents.h"

#include <cmath>

namespace shadelab {
namespace {

glm::vec3 anyPerpendicular(const glm::vec3& n)
{
  const glm::vec3 axis = std::fabs(n.x) < 0.9f ? glm::vec3(1.0f, 0.0f, 0.0f) : glm::vec3(0.0f, 1.0f, 0.0f);
  const glm::vec3 t = glm::cross(axis, n);
  const float len = glm::length(t);
  return len > 0.0f ? t / len : glm::vec3(1.0f, 0.0f, 0.0f);
}

}  // namespace

void generateTangents(Mesh& mesh)
{
  const size_t count = mesh.vertexCount();
  std::vector<glm::vec3> tan(count, glm::vec3(0.0f));
  std::vector<glm::vec3> bitan(count, glm::vec3(0.0f));
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
    const glm::vec3 e1 = mesh.positions[i1] - mesh.positions[i0], e2 = mesh.positions[i2] - mesh.positions[i0];
    const glm::vec2 d1 = mesh.uv(i1) - mesh.uv(i0), d2 = mesh.uv(i2) - mesh.uv(i0);
    const float det = d1.x * d2.y - d2.x * d1.y;
    if (!(std::fabs(det) > 1e-20f)) continue;
    // Unnormalised: the sum weights each triangle by its area in UV-to-world terms.
    const float sign = det > 0.0f ? 1.0f : -1.0f;
    const glm::vec3 sdir = (e1 * d2.y - e2 * d1.y) * sign;
    const glm::vec3 tdir = (e2 * d1.x - e1 * d2.x) * sign;
    if (!std::isfinite(sdir.x + sdir.y + sdir.z + tdir.x + tdir.y + tdir.z)) continue;
    for (uint32_t i : {i0, i1, i2}) {
      tan[i] += sdir;
      bitan[i] += tdir;
    }
  }
  mesh.tangents.resize(count);
  for (size_t i = 0; i < count; ++i) {
    const glm::vec3 n = mesh.normals[i];
    glm::vec3 t = tan[i] - n * glm::dot(n, tan[i]);
    const float len = glm::length(t);
    t = len > 1e-12f && std::isfinite(len) ? t / len : anyPerpendicular(n);
    const float w = glm::dot(glm::cross(n, t), bitan[i]) < 0.0f ? -1.0f : 1.0f;
    mesh.tangents[i] = glm::vec4(t, w);
  }
  mesh.hasTangents = false;
}

}  // namespace shadelab
