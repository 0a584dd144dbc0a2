// A scene uploaded for drawing: one vertex and one index buffer for all meshes, the instance table
// with each instance's BRDF parameters, and the lights.
#pragma once

#include <array>
#include <optional>

#include "brdf/model_glsl.h"
#include "common/shared_layout.h"
#include "scene/scene.h"
#include "vk/resources.h"

namespace shadelab {

struct GpuMeshRange {
  uint32_t firstIndex = 0, indexCount = 0;
  int32_t vertexOffset = 0;
};

// A scene texture on the device: one image with mipmaps, viewed as sRGB (colour slots) and as
// UNORM (data slots), and the file's sampler.
struct GpuTexture {
  vk::raii::Image image{nullptr};
  vk::raii::DeviceMemory memory{nullptr};
  vk::raii::ImageView srgb{nullptr}, linear{nullptr};
  vk::raii::Sampler sampler{nullptr};
};

struct GpuScene {
  Buffer vertices, indices, instances, lights, brdfParams;
  std::vector<GpuTexture> textures;  // Scene::textures[i], then a white texel for absent textures
  // Per instance: texture indices (into `textures`) of base colour, metallic-roughness, normal, emissive.
  std::vector<std::array<uint32_t, 4>> instanceTextures;
  std::vector<GpuMeshRange> meshes;
  std::vector<uint32_t> instanceMesh;     // mesh of each instance
  std::vector<bool> instanceDoubleSided;  // cull mode of each instance
  // Bytes between consecutive instances in `instances` and parameter sets in `brdfParams`, both
  // multiples of minUniformBufferOffsetAlignment (a draw binds its own with dynamic offsets), and
  // the bytes of one parameter set.
  vk::DeviceSize instanceStride = 0, paramStride = 0, paramBytes = 0;
  uint32_t lightCount = 0;
  std::vector<gpu::GpuLight> bakedLights;  // the first SL_MAX_BAKED_LIGHTS lights (specialisation constants)
  std::vector<glm::vec2> instanceFactors;  // metallic and roughness factors of each instance
  uint64_t triangleCount = 0;              // summed over instances
};

// An instance's record in the shaders' instance table, and the scene's lights as the shaders read
// them (gpuLights throws Error beyond SL_MAX_LIGHTS); the raster path and the ray tracer share both.
gpu::GpuInstance gpuInstance(const Scene& scene, uint32_t instance);
// The textures (indices into Scene::textures) of an instance's base colour, metallic-roughness,
// normal and emissive slots; scene.textures.size() (a white texel after them) where a slot has none.
std::array<uint32_t, 4> textureSlots(const Scene& scene, const Instance& instance);
std::vector<gpu::GpuLight> gpuLights(const Scene& scene);

// Uploads `scene`; perInstance holds one ParamValues per instance (instanceParams, brdf/model_glsl.h), all of the
// model's size. Throws Error when the scene has more than SL_MAX_LIGHTS lights.
GpuScene uploadScene(const Context& ctx, const Scene& scene, const std::vector<ParamValues>& perInstance);

}  // namespace shadelab
