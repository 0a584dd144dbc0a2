#include "scene/scene.h"

#include <limits>

namespace shadelab {

Bounds Scene::worldBounds() const
{
  Bounds b{glm::vec3(std::numeric_limits<float>::max()), glm::vec3(-std::numeric_limits<float>::max())};
  for (const Instance& inst : instances) {
    for (const glm::vec3& v : meshes[inst.mesh].positions) {
      const glm::vec3 p = glm::vec3(inst.transform * glm::vec4(v, 1.0f));
      b.min = glm::min(b.min, p);
      b.max = glm::max(b.max, p);
    }
  }
  return b;
}

const Material* Scene::materialOf(const Instance& instance) const
{
  const int64_t m = instance.material >= 0 ? instance.material : int64_t(meshes[instance.mesh].material);
  return m < int64_t(materials.size()) ? &materials[size_t(m)] : nullptr;
}

}  // namespace shadelab
