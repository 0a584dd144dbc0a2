#include "bench/bench_scene.h"

#include <glm/gtc/constants.hpp>

namespace shadelab {

void ringLights(Scene& scene, uint32_t count)
{
  const Bounds b = scene.worldBounds();
  const glm::vec3 center = b.empty() ? glm::vec3(0.0f) : (b.min + b.max) * 0.5f;
  const glm::vec3 extent = b.empty() ? glm::vec3(1.0f) : (b.max - b.min);
  const float radius = 0.5f * std::max(extent.x, extent.y);
  const float depth = std::max(extent.z, 1.0f) + 2.0f;  // in front of the scene, towards the camera
  scene.lights.clear();
  for (uint32_t i = 0; i < count; ++i) {
    const float angle = glm::two_pi<float>() * float(i) / float(count);
    Light l;
    l.name = "ring_" + std::to_string(i);
    l.type = Light::Type::Point;
    l.position = center + glm::vec3(radius * std::cos(angle), radius * std::sin(angle), depth);
    l.intensity = 60.0f / float(count);
    scene.lights.push_back(l);
  }
}

const BrdfModel& nullModel()
{
  static const BrdfModel model = parseBrdf(
    "analytic\n"
    "# null: returns 0 (the benchmark's floor)\n"
    "::begin shader\n"
    "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(0.0); }\n"
    "::end shader\n",
    "<bench null model>", "null");
  return model;
}

}  // namespace shadelab
