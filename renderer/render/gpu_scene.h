// A scene uploaded for drawing: each mesh's streams, the instance table with each instance's BRDF
// parameters, and the lights.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>

#include "brdf/model_glsl.h"
#include "common/shared_layout.h"
#include "scene/scene.h"
#include "vk/resources.h"

namespace shadelab {

// One buffer per stream of a Mesh, none for an empty stream (draws read GpuScene::defaults). On a
// device that imports host memory and shares it (CPU, integrated), a buffer is the stream's own
// pages (scene/stream.h): the scene's geometry exists once.
struct GpuMesh {
  std::string name;  // Mesh::name, for messages
  Buffer positions, normals, tangents, uvs, colors, indices;
  uint32_t indexCount = 0, vertexCount = 0;
};

// Holds a stream's pages for a buffer imported over them (stream_pages::retain).
class StreamPagesHold {
public:
  explicit StreamPagesHold(const void* data) : data_(data) {}
  StreamPagesHold(StreamPagesHold&& o) noexcept : data_(std::exchange(o.data_, nullptr)) {}
  StreamPagesHold& operator=(StreamPagesHold&&) = delete;
  ~StreamPagesHold()
  {
    if (data_) stream_pages::release(data_);
  }

private:
  const void* data_;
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
  // Before the buffers, so that the pages outlive the memory imported over them.
  std::vector<StreamPagesHold> pages;
  std::vector<GpuMesh> meshes;
  // What a mesh without a tangent, uv or colour stream reads at every vertex (stride 0):
  // kDefaultTangent, kDefaultColor and kDefaultUv at these offsets.
  Buffer defaults;
  static constexpr vk::DeviceSize kDefaultTangentOffset = 0, kDefaultColorOffset = 16, kDefaultUvOffset = 32;
  Buffer instances, lights, brdfParams;
  std::vector<GpuTexture> textures;  // Scene::textures[i], then a white texel for absent textures
  // Per instance: texture indices (into `textures`) of base colour, metallic-roughness, normal, emissive.
  std::vector<std::array<uint32_t, 4>> instanceTextures;
  std::vector<uint32_t> instanceMesh;     // mesh of each instance
  std::vector<bool> instanceDoubleSided;  // cull mode of each instance
  // Whether an instance's transform mirrors (a negative determinant): glTF's front faces are then
  // the clockwise ones.
  std::vector<bool> instanceMirrored;
  // Bytes between consecutive instances in `instances` and parameter sets in `brdfParams`, both
  // multiples of minUniformBufferOffsetAlignment (a draw binds its own with dynamic offsets), and
  // the bytes of one parameter set.
  vk::DeviceSize instanceStride = 0, paramStride = 0, paramBytes = 0;
  std::vector<gpu::GpuLight> lightList;    // the light buffer's first entries; the first SL_MAX_BAKED_LIGHTS may be baked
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
