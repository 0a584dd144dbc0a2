#include "render/gpu_scene.h"

#include <cmath>
#include <cstddef>
#include <cstring>

#include "common/shared_layout.h"

#include "error.h"

namespace shadelab {

namespace {

// Every mesh's streams on the device, each written once. Where the device imports host memory
// and that memory is its own (a CPU or integrated device), a buffer is imported over the stream's
// pages and nothing is copied: for 4M triangles a copy was 179 MB, and first-touched pages cost
// more than the draw. Elsewhere the streams go through one staging buffer, copied in one submission.
class StreamUpload {
public:
  StreamUpload(const Context& ctx, GpuScene& g) : ctx_(ctx), g_(g), inPlace_(unifiedMemory(ctx)) {}

  template <class T>
  Buffer stream(const Stream<T>& s, vk::BufferUsageFlags usage)
  {
    if (s.empty()) return {};
    const vk::DeviceSize bytes = s.size() * sizeof(T);
    if (inPlace_) {
      const size_t whole = stream_pages::retain(s.data());
      StreamPagesHold hold(s.data());
      if (std::optional<Buffer> b = importHostMemory(ctx_, const_cast<T*>(s.data()), whole, usage, kStreamPage)) {
        g_.pages.push_back(std::move(hold));
        return std::move(*b);
      }
    }
    Buffer b = createBuffer(ctx_, bytes, usage | vk::BufferUsageFlagBits::eTransferDst, MemoryUse::Device);
    if (b.mapped) {
      std::memcpy(b.mapped, s.data(), bytes);
    } else {
      copies_.push_back({s.data(), bytes, *b.buffer});
      staged_ += bytes;
    }
    return b;
  }

  // The staged streams' copies, in one submission.
  void finish()
  {
    if (copies_.empty()) return;
    Buffer staging = createBuffer(ctx_, staged_, vk::BufferUsageFlagBits::eTransferSrc, MemoryUse::Upload);
    vk::DeviceSize at = 0;
    for (Copy& c : copies_) {
      std::memcpy(static_cast<std::byte*>(staging.mapped) + at, c.data, c.bytes);
      c.at = at;
      at += c.bytes;
    }
    ctx_.submitAndWait([&](vk::CommandBuffer cmd) {
      for (const Copy& c : copies_)
        cmd.copyBuffer(*staging.buffer, c.to, vk::BufferCopy{.srcOffset = c.at, .dstOffset = 0, .size = c.bytes});
    });
    copies_.clear();
  }

private:
  struct Copy {
    const void* data;
    vk::DeviceSize bytes;
    vk::Buffer to;
    vk::DeviceSize at = 0;
  };
  const Context& ctx_;
  GpuScene& g_;
  bool inPlace_;  // where the import fails (no extension, another alignment) the stream is copied
  std::vector<Copy> copies_;
  vk::DeviceSize staged_ = 0;
};

vk::SamplerAddressMode addressMode(Texture::Wrap w)
{
  switch (w) {
    case Texture::Wrap::Repeat: return vk::SamplerAddressMode::eRepeat;
    case Texture::Wrap::MirroredRepeat: return vk::SamplerAddressMode::eMirroredRepeat;
    case Texture::Wrap::ClampToEdge: return vk::SamplerAddressMode::eClampToEdge;
  }
  return vk::SamplerAddressMode::eRepeat;
}

// Records the upload of tex's RGBA8 texels into cmd and the mip chain's linear blits; the staging
// buffer joins `staging`, which must outlive the submission. A texture whose texels do not match
// its size is one white texel.
GpuTexture uploadTexture(const Context& ctx, const Texture& tex, vk::CommandBuffer cmd, std::vector<Buffer>& staging)
{
  GpuTexture g;
  static const std::vector<uint8_t> white(4, 255);
  const bool whole = tex.width > 0 && tex.height > 0 && tex.rgba8.size() == size_t(tex.width) * tex.height * 4;
  const std::vector<uint8_t>& texels = whole ? tex.rgba8 : white;
  const uint32_t w = whole ? tex.width : 1, h = whole ? tex.height : 1;
  const uint32_t levels = tex.mipmaps ? uint32_t(std::floor(std::log2(float(std::max(w, h))))) + 1 : 1;
  const vk::Format formats[] = {vk::Format::eR8G8B8A8Unorm, vk::Format::eR8G8B8A8Srgb};
  const vk::ImageFormatListCreateInfo formatList{.viewFormatCount = 2, .pViewFormats = formats};
  using U = vk::ImageUsageFlagBits;
  g.image = vk::raii::Image(ctx.device(), vk::ImageCreateInfo{.pNext = &formatList,
                                                              .flags = vk::ImageCreateFlagBits::eMutableFormat,
                                                              .imageType = vk::ImageType::e2D,
                                                              .format = vk::Format::eR8G8B8A8Unorm,
                                                              .extent = {w, h, 1},
                                                              .mipLevels = levels,
                                                              .arrayLayers = 1,
                                                              .samples = vk::SampleCountFlagBits::e1,
                                                              .tiling = vk::ImageTiling::eOptimal,
                                                              .usage = U::eSampled | U::eTransferDst | U::eTransferSrc,
                                                              .sharingMode = vk::SharingMode::eExclusive,
                                                              .initialLayout = vk::ImageLayout::eUndefined});
  g.memory = bindDeviceLocalMemory(ctx, g.image);

  Buffer& source =
    staging.emplace_back(createBuffer(ctx, texels.size(), vk::BufferUsageFlagBits::eTransferSrc, MemoryUse::Upload));
  std::memcpy(source.mapped, texels.data(), texels.size());
  {
    using P = vk::PipelineStageFlagBits2;
    using A = vk::AccessFlagBits2;
    auto barrier = [&](uint32_t level, vk::ImageLayout from, vk::ImageLayout to, vk::PipelineStageFlags2 srcStage,
                       vk::AccessFlags2 srcAccess, vk::PipelineStageFlags2 dstStage, vk::AccessFlags2 dstAccess) {
      transitionImage(cmd, *g.image, from, to, srcStage, srcAccess, dstStage, dstAccess, vk::ImageAspectFlagBits::eColor, level,
                      1);
    };
    for (uint32_t l = 0; l < levels; ++l)
      barrier(l, vk::ImageLayout::eUndefined, vk::ImageLayout::eTransferDstOptimal, P::eNone, A::eNone, P::eAllTransfer,
              A::eTransferWrite);
    cmd.copyBufferToImage(
      *source.buffer, *g.image, vk::ImageLayout::eTransferDstOptimal,
      vk::BufferImageCopy{.imageSubresource = {vk::ImageAspectFlagBits::eColor, 0, 0, 1}, .imageExtent = {w, h, 1}});
    int32_t mw = int32_t(w), mh = int32_t(h);
    for (uint32_t l = 1; l < levels; ++l) {
      barrier(l - 1, vk::ImageLayout::eTransferDstOptimal, vk::ImageLayout::eTransferSrcOptimal, P::eAllTransfer,
              A::eTransferWrite, P::eAllTransfer, A::eTransferRead);
      const int32_t nw = std::max(mw / 2, 1), nh = std::max(mh / 2, 1);
      const vk::ImageBlit blit{.srcSubresource = {vk::ImageAspectFlagBits::eColor, l - 1, 0, 1},
                               .srcOffsets = std::array<vk::Offset3D, 2>{vk::Offset3D{0, 0, 0}, vk::Offset3D{mw, mh, 1}},
                               .dstSubresource = {vk::ImageAspectFlagBits::eColor, l, 0, 1},
                               .dstOffsets = std::array<vk::Offset3D, 2>{vk::Offset3D{0, 0, 0}, vk::Offset3D{nw, nh, 1}}};
      cmd.blitImage(*g.image, vk::ImageLayout::eTransferSrcOptimal, *g.image, vk::ImageLayout::eTransferDstOptimal, blit,
                    vk::Filter::eLinear);
      barrier(l - 1, vk::ImageLayout::eTransferSrcOptimal, vk::ImageLayout::eShaderReadOnlyOptimal, P::eAllTransfer,
              A::eTransferRead, P::eVertexShader | P::eFragmentShader, A::eShaderSampledRead);
      mw = nw;
      mh = nh;
    }
    barrier(levels - 1, vk::ImageLayout::eTransferDstOptimal, vk::ImageLayout::eShaderReadOnlyOptimal, P::eAllTransfer,
            A::eTransferWrite, P::eVertexShader | P::eFragmentShader, A::eShaderSampledRead);
  }
  for (auto [view, format] : {std::pair{&g.linear, formats[0]}, std::pair{&g.srgb, formats[1]}})
    *view = vk::raii::ImageView(ctx.device(),
                                vk::ImageViewCreateInfo{.image = *g.image,
                                                        .viewType = vk::ImageViewType::e2D,
                                                        .format = format,
                                                        .subresourceRange = {vk::ImageAspectFlagBits::eColor, 0, levels, 0, 1}});
  const bool linearMin = tex.minFilter == Texture::Filter::Linear;
  g.sampler = vk::raii::Sampler(
    ctx.device(),
    vk::SamplerCreateInfo{.magFilter = tex.magFilter == Texture::Filter::Linear ? vk::Filter::eLinear : vk::Filter::eNearest,
                          .minFilter = linearMin ? vk::Filter::eLinear : vk::Filter::eNearest,
                          .mipmapMode = linearMin ? vk::SamplerMipmapMode::eLinear : vk::SamplerMipmapMode::eNearest,
                          .addressModeU = addressMode(tex.wrapS),
                          .addressModeV = addressMode(tex.wrapT),
                          .addressModeW = vk::SamplerAddressMode::eRepeat,
                          .maxLod = float(levels)});
  return g;
}

}  // namespace

gpu::GpuInstance gpuInstance(const Scene& scene, uint32_t index)
{
  const Instance& inst = scene.instances[index];
  const Material* mat = scene.materialOf(inst);
  gpu::GpuInstance gi{};
  gi.objectToWorld = inst.transform;
  gi.normalToWorld = glm::mat4(glm::transpose(glm::inverse(glm::mat3(inst.transform))));
  gi.normalToWorld[3][3] = inst.mirrored() ? -1.0f : 1.0f;
  gi.baseColor = mat ? mat->baseColor : glm::vec4(1.0f);
  gi.emissive = glm::vec4(mat ? mat->emissive : glm::vec3(0.0f), 0.0f);
  gi.ambient = glm::vec4(mat ? mat->ambient * scene.ambientLight : glm::vec3(0.0f), 0.0f);
  gi.unlit = gi.ambient + gi.emissive;
  gi.indices = glm::uvec4(index + 1u, mat ? uint32_t(mat - scene.materials.data()) + 1u : 0u,
                          mat && mat->alphaMode == Material::AlphaMode::Mask ? SL_ALPHA_MODE_MASK : SL_ALPHA_MODE_OPAQUE, 0);
  if (mat) {
    gi.material = glm::vec4(mat->metallic, mat->roughness, mat->alphaCutoff, mat->normalTexture.scale);
    gi.optics = glm::vec4(mat->transmission, mat->ior, 0.0f, 0.0f);
    const std::array<uint32_t, 4> slots = textureSlots(scene, inst);
    for (int k = 0; k < 4; ++k)
      gi.textures[k] = slots[size_t(k)] < scene.textures.size() ? 1u : 0u;
  } else {
    gi.material = glm::vec4(0.0f, 0.5f, 0.5f, 1.0f);
    gi.optics = glm::vec4(0.0f, 1.5f, 0.0f, 0.0f);
  }
  return gi;
}

std::array<uint32_t, 4> textureSlots(const Scene& scene, const Instance& instance)
{
  const uint32_t white = uint32_t(scene.textures.size());
  std::array<uint32_t, 4> slots{white, white, white, white};
  if (const Material* m = scene.materialOf(instance)) {
    const TextureRef* refs[4] = {&m->baseColorTexture, &m->metallicRoughnessTexture, &m->normalTexture, &m->emissiveTexture};
    for (size_t k = 0; k < 4; ++k)
      if (refs[k]->texture >= 0 && size_t(refs[k]->texture) < scene.textures.size()) slots[k] = uint32_t(refs[k]->texture);
  }
  return slots;
}

std::vector<gpu::GpuLight> gpuLights(const Scene& scene)
{
  if (scene.lights.size() > SL_MAX_LIGHTS)
    throw Error("the scene has " + std::to_string(scene.lights.size()) + " punctual lights; shadelab draws at most " +
                std::to_string(SL_MAX_LIGHTS));
  std::vector<gpu::GpuLight> lights;
  for (const Light& l : scene.lights) {
    gpu::GpuLight gl{};
    const int type = l.type == Light::Type::Directional ? SL_LIGHT_DIRECTIONAL
                     : l.type == Light::Type::Point     ? SL_LIGHT_POINT
                                                        : SL_LIGHT_SPOT;
    gl.positionType = glm::vec4(l.position, float(type));
    gl.directionRange = glm::vec4(glm::normalize(l.direction), l.range.value_or(0.0f));
    gl.radiance = glm::vec4(l.color * l.intensity, 0.0f);
    const float cosOuter = std::cos(l.outerConeAngle), cosInner = std::cos(l.innerConeAngle);
    gl.cone = glm::vec4(cosOuter, 1.0f / std::max(cosInner - cosOuter, 1e-4f), 0.0f, 0.0f);
    lights.push_back(gl);
  }
  return lights;
}

GpuScene uploadScene(const Context& ctx, const Scene& scene, const std::vector<ParamValues>& perInstance)
{
  if (perInstance.size() != scene.instances.size())
    throw Error("uploadScene: " + std::to_string(perInstance.size()) + " parameter sets for " +
                std::to_string(scene.instances.size()) + " instances");
  std::vector<gpu::GpuLight> lights = gpuLights(scene);
  GpuScene g;
  const vk::DeviceSize align = std::max<vk::DeviceSize>(ctx.limits().minUniformBufferOffsetAlignment, 16);
  auto roundUp = [align](vk::DeviceSize n) { return (n + align - 1) / align * align; };
  const size_t paramCount = std::max<size_t>(perInstance.empty() ? 1 : perInstance.front().size(), 1);
  g.paramBytes = paramCount * sizeof(glm::vec4);
  g.paramStride = roundUp(g.paramBytes);
  g.instanceStride = roundUp(sizeof(gpu::GpuInstance));
  // Byte images of the two dynamic uniform buffers, one aligned record per instance.
  // At least one record, so that a descriptor's range fits even in an empty scene.
  const size_t records = std::max<size_t>(scene.instances.size(), 1);
  std::vector<std::byte> instances(records * g.instanceStride), params(records * g.paramStride);
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    const Mesh& mesh = scene.meshes[inst.mesh];
    const Material* mat = scene.materialOf(inst);
    const gpu::GpuInstance gi = gpuInstance(scene, uint32_t(i));
    g.instanceTextures.push_back(textureSlots(scene, inst));
    if (perInstance[i].size() * sizeof(glm::vec4) > g.paramBytes)
      throw Error("uploadScene: instance " + std::to_string(i) + " has " + std::to_string(perInstance[i].size()) +
                  " parameters, the first " + std::to_string(paramCount));
    std::memcpy(params.data() + i * g.paramStride, perInstance[i].data(), perInstance[i].size() * sizeof(glm::vec4));
    g.instanceFactors.emplace_back(gi.material);
    std::memcpy(instances.data() + i * g.instanceStride, &gi, sizeof(gi));
    g.instanceMesh.push_back(inst.mesh);
    g.instanceDoubleSided.push_back(mat ? mat->doubleSided : false);
    g.instanceMirrored.push_back(inst.mirrored());
    g.triangleCount += mesh.indices.size() / 3;
  }

  g.lightList = lights;
  lights.resize(SL_MAX_LIGHTS);  // the shaders declare the whole array

  // Every texture in one submission (one wait, not one per texture).
  std::vector<Buffer> staging;
  ctx.submitAndWait([&](vk::CommandBuffer cmd) {
    for (const Texture& t : scene.textures)
      g.textures.push_back(uploadTexture(ctx, t, cmd, staging));
    g.textures.push_back(uploadTexture(
      ctx, Texture{.name = "white", .width = 1, .height = 1, .rgba8 = {255, 255, 255, 255}, .mipmaps = false}, cmd, staging));
  });

  using U = vk::BufferUsageFlagBits;
  StreamUpload upload(ctx, g);
  for (const Mesh& mesh : scene.meshes) {
    GpuMesh& m = g.meshes.emplace_back();
    // Positions and indices are also storage buffers: flat shading pulls its corners from them.
    m.positions = upload.stream(mesh.positions, U::eVertexBuffer | U::eStorageBuffer);
    m.normals = upload.stream(mesh.normals, U::eVertexBuffer);
    m.tangents = upload.stream(mesh.tangents, U::eVertexBuffer);
    m.uvs = upload.stream(mesh.uvs, U::eVertexBuffer);
    m.colors = upload.stream(mesh.colors, U::eVertexBuffer);
    m.indices = upload.stream(mesh.indices, U::eIndexBuffer | U::eStorageBuffer);
    m.indexCount = uint32_t(mesh.indices.size());
    m.vertexCount = uint32_t(mesh.vertexCount());
    m.name = mesh.name;
  }
  upload.finish();
  std::array<float, 12> defaults{};
  std::memcpy(defaults.data() + GpuScene::kDefaultTangentOffset / 4, &kDefaultTangent, sizeof(kDefaultTangent));
  std::memcpy(defaults.data() + GpuScene::kDefaultColorOffset / 4, &kDefaultColor, sizeof(kDefaultColor));
  std::memcpy(defaults.data() + GpuScene::kDefaultUvOffset / 4, &kDefaultUv, sizeof(kDefaultUv));
  g.defaults = createBufferWith<float>(ctx, defaults, U::eVertexBuffer);
  g.instances = createBufferWith<std::byte>(ctx, instances, U::eUniformBuffer);
  g.lights = createBufferWith<gpu::GpuLight>(ctx, lights, U::eUniformBuffer);
  g.brdfParams = createBufferWith<std::byte>(ctx, params, U::eUniformBuffer);
  return g;
}

}  // namespace shadelab
