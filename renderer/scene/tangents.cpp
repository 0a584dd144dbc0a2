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
  std::vector<glm::vec3> tan(mesh.vertices.size(), glm::vec3(0.0f));
  std::vector<glm::vec3> bitan(mesh.vertices.size(), glm::vec3(0.0f));
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
    const Vertex &v0 = mesh.vertices[i0], &v1 = mesh.vertices[i1], &v2 = mesh.vertices[i2];
    const glm::vec3 e1 = v1.position - v0.position, e2 = v2.position - v0.position;
    const glm::vec2 d1 = v1.uv - v0.uv, d2 = v2.uv - v0.uv;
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
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    Vertex& v = mesh.vertices[i];
    const glm::vec3 n = v.normal;
    glm::vec3 t = tan[i] - n * glm::dot(n, tan[i]);
    const float len = glm::length(t);
    t = len > 1e-12f && std::isfinite(len) ? t / len : anyPerpendicular(n);
    const float w = glm::dot(glm::cross(n, t), bitan[i]) < 0.0f ? -1.0f : 1.0f;
    v.tangent = glm::vec4(t, w);
  }
  mesh.hasTangents = false;
}

}  // namespace shadelab
