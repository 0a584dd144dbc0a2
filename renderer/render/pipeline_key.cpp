#include "render/pipeline_key.h"

#include <algorithm>
#include <bit>
#include <functional>

#include "common/material_map.h"
#include "common/shared_layout.h"
#include "render/camera.h"
#include "render/gpu_scene.h"
#include "vk/context.h"

namespace shadelab {

BakePolicy bakePolicyFor(const Context& ctx)
{
  return ctx.deviceInfo().type == vk::PhysicalDeviceType::eCpu ? BakePolicy::Baked : BakePolicy::Plain;
}

CompileDefines RasterPipelineKey::defines() const
{
  CompileDefines d = variantDefines(variant);
  auto flag = [&](const char* name, bool on) { d.emplace_back(name, on ? "1" : "0"); };
  flag("SL_MATERIAL_INPUTS", features.materialInputs);
  flag("SL_ALPHA_MASK", features.alphaMask);
  d.emplace_back("SL_BAKED_LIGHTS", std::to_string(features.bakedLights));
  flag("SL_NEEDS_TANGENT", features.tangentFrame);
  flag("SL_DOUBLE_SIDED", features.doubleSided);
  flag("SL_BAKED_VIEWER", viewer.has_value());
  if (aovPass) flag("SL_AOV_PASS", true);
  return d;
}

SpecializationConstants RasterPipelineKey::constants() const
{
  SpecializationConstants c;
  for (const auto& [id, bits] : sceneConstants)
    c.add(id, bits);
  if (viewer)
    for (uint32_t k = 0; k < 4; ++k)
      c.add(SL_SPEC_VIEWER + k, (*viewer)[int(k)]);
  if (factors) c.add(SL_SPEC_SHARED_FACTORS, true).add(SL_SPEC_METALLIC, factors->x).add(SL_SPEC_ROUGHNESS, factors->y);
  return c;
}

size_t RasterPipelineKeyHash::operator()(const RasterPipelineKey& key) const
{
  size_t h = 0;
  auto mix = [&h](uint64_t v) { h ^= std::hash<uint64_t>{}(v) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2); };
  const Variant& v = key.variant;
  mix(uint64_t(v.shading) | uint64_t(v.interpolation) << 8 | uint64_t(v.output) << 16 | uint64_t(v.nativeMath) << 24);
  mix(uint64_t(key.colorFormat) | uint64_t(key.accumulate) << 40 | uint64_t(key.aovPass) << 41 | uint64_t(key.samples) << 42);
  const SceneFeatures& f = key.features;
  mix(uint64_t(f.materialInputs) | uint64_t(f.alphaMask) << 1 | uint64_t(f.tangentFrame) << 2 | uint64_t(f.doubleSided) << 3 |
      uint64_t(f.bakedLights) << 8);
  for (const auto& [id, bits] : key.sceneConstants)
    mix(uint64_t(id) << 32 | bits);
  if (key.factors) mix(uint64_t(std::bit_cast<uint32_t>(key.factors->x)) << 32 | std::bit_cast<uint32_t>(key.factors->y));
  if (key.viewer)
    for (int k = 0; k < 4; ++k)
      mix(std::bit_cast<uint32_t>((*key.viewer)[k]) | uint64_t(k + 1) << 32);
  return h;
}

SceneFeatures sceneFeatures(const Scene& scene, const BrdfModel& model, uint32_t bakedLights)
{
  SceneFeatures f;
  f.tangentFrame = model.readsTangentFrame;
  f.doubleSided = false;
  f.bakedLights = bakedLights;
  for (const Material& m : scene.materials) {
    f.doubleSided |= m.doubleSided;
    f.tangentFrame |= m.normalTexture.texture >= 0;
    f.alphaMask |= m.alphaMode == Material::AlphaMode::Mask;
    f.materialInputs |= m.baseColorTexture.texture >= 0 || m.metallicRoughnessTexture.texture >= 0 ||
                        m.normalTexture.texture >= 0 || m.emissiveTexture.texture >= 0 ||
                        m.alphaMode == Material::AlphaMode::Mask;
  }
  for (const Mesh& mesh : scene.meshes)
    f.materialInputs |=
      std::any_of(mesh.colors.begin(), mesh.colors.end(), [](const glm::vec4& c) { return c != kDefaultColor; });
  return f;
}

namespace {

// The kinds of light among `lights`, as SL_SPEC_LIGHT_KINDS takes them (SL_LIGHTS_*).
uint32_t lightKinds(std::span<const gpu::GpuLight> lights)
{
  uint32_t kinds = 0;
  for (const gpu::GpuLight& l : lights) {
    if (int(l.positionType.w) == SL_LIGHT_SPOT) kinds |= SL_LIGHTS_SPOT;
    if (l.directionRange.w > 0.0f) kinds |= SL_LIGHTS_RANGED;
  }
  return kinds;
}

}  // namespace

ConstantList sceneConstants(const GpuScene& scene, const BrdfModel& model, const std::vector<ParamValues>& perInstance,
                            BakePolicy policy)
{
  return sceneConstants(scene.lightList, policy == BakePolicy::Baked ? SL_MAX_BAKED_LIGHTS : 0, model, perInstance);
}

ConstantList sceneConstants(std::span<const gpu::GpuLight> lights, size_t bakedCount, const BrdfModel& model,
                            const std::vector<ParamValues>& perInstance)
{
  ConstantList c = {{SL_SPEC_LIGHT_COUNT, uint32_t(lights.size())}, {SL_SPEC_LIGHT_KINDS, lightKinds(lights)}};
  const std::span<const gpu::GpuLight> baked = lights.first(std::min(bakedCount, lights.size()));
  static_assert(sizeof(gpu::GpuLight) == 16 * sizeof(float), "SL_SPEC_LIGHTS takes 16 floats per light");
  for (size_t i = 0; i < baked.size(); ++i) {
    const auto* floats = reinterpret_cast<const float*>(&baked[i]);
    for (uint32_t k = 0; k < 16; ++k)
      c.emplace_back(SL_SPEC_LIGHTS + 16 * uint32_t(i) + k, std::bit_cast<uint32_t>(floats[k]));
  }
  // Per parameter: SL_MAP_PER_INSTANCE where instances disagree on its tag, SL_MAP_BAKED and the value
  // where every instance has the same fixed one, else the shared tag.
  for (size_t slot = 0; slot < model.params.size(); ++slot) {
    auto value = [slot](const ParamValues& v) { return slot < v.size() ? v[slot] : glm::vec4(0.0f); };
    const glm::vec4 first = perInstance.empty() ? glm::vec4(0.0f) : value(perInstance.front());
    auto all = [&](auto same) { return std::all_of(perInstance.begin(), perInstance.end(), same); };
    const uint32_t id = SL_SPEC_PARAM_TAGS + uint32_t(slot);
    if (!all([&](const ParamValues& v) { return value(v).w == first.w; }))
      c.emplace_back(id, SL_MAP_PER_INSTANCE);
    else if (uint32_t(first.w) == SL_MAP_NONE && !perInstance.empty() &&
             all([&](const ParamValues& v) { return value(v) == first; })) {
      c.emplace_back(id, SL_MAP_BAKED);
      for (uint32_t k = 0; k < 3; ++k)
        c.emplace_back(SL_SPEC_PARAM_VALUES + 3 * uint32_t(slot) + k, std::bit_cast<uint32_t>(first[int(k)]));
    } else
      c.emplace_back(id, uint32_t(first.w));
  }
  return c;
}

glm::vec4 viewerOf(const Camera& camera)
{
  const CameraMatrices cam = cameraMatrices(camera, 1.0f);
  return cam.perspective ? glm::vec4(cam.position, 1.0f) : glm::vec4(-cam.forward, 0.0f);
}

}  // namespace shadelab
