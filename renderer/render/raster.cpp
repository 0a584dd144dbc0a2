#include "render/raster.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <future>
#include <numeric>

#include <glm/gtc/packing.hpp>

#include "common/material_map.h"
#include "common/shared_layout.h"
#include "error.h"
#include "shader/compiler.h"

namespace shadelab {

struct RasterRenderer::FrameLoop {
  vk::raii::CommandPool pool{nullptr};
  vk::raii::CommandBuffer commands{nullptr};
  vk::raii::Fence fence{nullptr};
};

struct RasterRenderer::Targets {
  Image color;  // made when needed: a CPU device's render() draws into the returned pixels instead
  Image depth;
  Buffer readback;  // made at the first render on devices that cannot import host memory
  vk::Format format{};
  uint32_t width = 0, height = 0;
};

namespace {
constexpr vk::Format kDepthFormat = vk::Format::eD32Sfloat;
// Set 0. The instance and its parameter set are dynamic uniform buffers (one record per draw); the
// frame and the lights are uniform buffers; flat shading pulls its vertices from storage buffers.
struct SetBinding {
  uint32_t binding;
  vk::DescriptorType type;
};
constexpr SetBinding kBindings[] = {
  {BINDING_FRAME, vk::DescriptorType::eUniformBuffer}, {BINDING_INSTANCES, vk::DescriptorType::eUniformBufferDynamic},
  {BINDING_LIGHTS, vk::DescriptorType::eUniformBuffer}, {BINDING_BRDF_PARAMS, vk::DescriptorType::eUniformBufferDynamic},
  {BINDING_INDICES, vk::DescriptorType::eStorageBuffer}, {BINDING_VERTICES, vk::DescriptorType::eStorageBuffer}};
struct PushConstants {
  uint32_t firstIndex;
  int32_t vertexOffset;
};
}  // namespace

CompileResult compileRasterStage(const BrdfModel& model, bool fragment, const Variant& variant, const SceneFeatures& features)
{
  CompileOptions options;
  options.defines = variantDefines(variant);
  options.defines.emplace_back("SL_MATERIAL_INPUTS", features.materialInputs ? "1" : "0");
  options.defines.emplace_back("SL_ALPHA_MASK", features.alphaMask ? "1" : "0");
  options.defines.emplace_back("SL_BAKED_LIGHTS", std::to_string(features.bakedLights));
  options.defines.emplace_back("SL_NEEDS_TANGENT", features.tangentFrame ? "1" : "0");
  options.defines.emplace_back("SL_DOUBLE_SIDED", features.doubleSided ? "1" : "0");
  options.virtualFiles.emplace_back("sl_brdf_model.glsl", brdfModelGlsl(model));
  return compileEmbedded(fragment ? "raster/mesh.frag" : "raster/mesh.vert",
                         fragment ? ShaderStage::Fragment : ShaderStage::Vertex, options);
}

RasterRenderer::RasterRenderer(const Context& ctx) : ctx_(ctx)
{
  using S = vk::ShaderStageFlagBits;
  std::vector<vk::DescriptorSetLayoutBinding> bindings;
  std::map<vk::DescriptorType, uint32_t> typeCounts;
  for (const SetBinding& b : kBindings) {
    bindings.push_back({.binding = b.binding, .descriptorType = b.type, .descriptorCount = 1, .stageFlags = S::eVertex | S::eFragment});
    ++typeCounts[b.type];
  }
  setLayout_ = vk::raii::DescriptorSetLayout(ctx.device(), vk::DescriptorSetLayoutCreateInfo{
    .bindingCount = uint32_t(bindings.size()), .pBindings = bindings.data()});
  std::vector<vk::DescriptorSetLayoutBinding> textureBindings;
  for (uint32_t b = 0; b < 4; ++b)
    textureBindings.push_back({.binding = b, .descriptorType = vk::DescriptorType::eCombinedImageSampler,
                               .descriptorCount = 1, .stageFlags = S::eVertex | S::eFragment});
  materialSetLayout_ = vk::raii::DescriptorSetLayout(ctx.device(), vk::DescriptorSetLayoutCreateInfo{
    .bindingCount = uint32_t(textureBindings.size()), .pBindings = textureBindings.data()});
  const vk::DescriptorSetLayout layouts[] = {*setLayout_, *materialSetLayout_};
  const vk::PushConstantRange push{.stageFlags = S::eVertex | S::eFragment, .offset = 0, .size = sizeof(PushConstants)};
  pipelineLayout_ = vk::raii::PipelineLayout(ctx.device(), vk::PipelineLayoutCreateInfo{
    .setLayoutCount = 2, .pSetLayouts = layouts, .pushConstantRangeCount = 1, .pPushConstantRanges = &push});
  std::vector<vk::DescriptorPoolSize> sizes;
  for (const auto& [type, count] : typeCounts)
    sizes.push_back({type, count});
  descriptorPool_ = vk::raii::DescriptorPool(ctx.device(), vk::DescriptorPoolCreateInfo{
    .flags = vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet, .maxSets = 1, .poolSizeCount = uint32_t(sizes.size()),
    .pPoolSizes = sizes.data()});
  descriptorSet_ = std::move(vk::raii::DescriptorSets(ctx.device(), vk::DescriptorSetAllocateInfo{
    .descriptorPool = *descriptorPool_, .descriptorSetCount = 1, .pSetLayouts = &*setLayout_})[0]);
  if (ctx.timestampPeriod())
    queryPool_ = vk::raii::QueryPool(ctx.device(), vk::QueryPoolCreateInfo{.queryType = vk::QueryType::eTimestamp, .queryCount = 2});
  frame_ = createBuffer(ctx, sizeof(gpu::GpuFrame), vk::BufferUsageFlagBits::eUniformBuffer, MemoryUse::Upload);
}

RasterRenderer::~RasterRenderer() = default;

void RasterRenderer::setScene(const Scene& scene, const BrdfModel& model, const std::vector<ParamValues>& perInstance)
{
  loop_.reset();  // recorded against the old buffers
  scene_.reset();
  scene_ = uploadScene(ctx_, scene, perInstance);
  // Pipelines specialise on what the scene and the model use: textures or vertex colours, alpha
  // cut-outs, the number of lights baked in, a tangent frame, double-sided surfaces.
  SceneFeatures features;
  features.tangentFrame = model.readsTangentFrame;
  features.doubleSided = false;
  for (const Material& m : scene.materials) {
    features.doubleSided |= m.doubleSided;
    features.tangentFrame |= m.normalTexture.texture >= 0;
    features.alphaMask |= m.alphaMode == Material::AlphaMode::Mask;
    features.materialInputs |= m.baseColorTexture.texture >= 0 || m.metallicRoughnessTexture.texture >= 0 ||
                               m.normalTexture.texture >= 0 || m.emissiveTexture.texture >= 0 || m.alphaMode == Material::AlphaMode::Mask;
  }
  for (const Mesh& mesh : scene.meshes)
    for (const Vertex& v : mesh.vertices)
      if (v.color != glm::vec4(1.0f)) {
        features.materialInputs = true;
        break;
      }
  features.bakedLights = uint32_t(scene_->bakedLights.size());
  // ... and, through specialisation constants, on what every draw shares: the lights, the
  // metallic and roughness factors when all instances have the same, and per parameter its {map}
  // tag when all instances share it, or its value when all share a fixed one.
  std::vector<std::pair<uint32_t, uint32_t>> specialization = {{SL_SPEC_LIGHT_COUNT, scene_->lightCount}};
  static_assert(sizeof(gpu::GpuLight) == 16 * sizeof(float), "SL_SPEC_LIGHTS takes 16 floats per light");
  for (size_t i = 0; i < scene_->bakedLights.size(); ++i) {
    const auto* floats = reinterpret_cast<const float*>(&scene_->bakedLights[i]);
    for (uint32_t k = 0; k < 16; ++k)
      specialization.emplace_back(SL_SPEC_LIGHTS + 16 * uint32_t(i) + k, std::bit_cast<uint32_t>(floats[k]));
  }
  for (size_t slot = 0; slot < model.params.size(); ++slot) {
    auto value = [slot](const ParamValues& v) { return slot < v.size() ? v[slot] : glm::vec4(0.0f); };
    const glm::vec4 first = perInstance.empty() ? glm::vec4(0.0f) : value(perInstance.front());
    auto all = [&](auto same) { return std::all_of(perInstance.begin(), perInstance.end(), same); };
    const uint32_t id = SL_SPEC_PARAM_TAGS + uint32_t(slot);
    if (!all([&](const ParamValues& v) { return value(v).w == first.w; }))
      specialization.emplace_back(id, MAP_PER_INSTANCE);
    else if (uint32_t(first.w) == MAP_NONE && !perInstance.empty() && all([&](const ParamValues& v) { return value(v) == first; })) {
      specialization.emplace_back(id, MAP_BAKED);
      for (uint32_t k = 0; k < 3; ++k)
        specialization.emplace_back(SL_SPEC_PARAM_VALUES + 3 * uint32_t(slot) + k, std::bit_cast<uint32_t>(first[int(k)]));
    } else
      specialization.emplace_back(id, uint32_t(first.w));
  }
  // Draw groups: the instances of each distinct (metallic, roughness) pair, in the order of their
  // first instance, each drawn by its own pipelines with the pair as constants (the parameters
  // mapped from them then fold: 3 ms of the default scene's 1080p Blinn-Phong frame on lavapipe).
  // Beyond maxFactorGroups_ pairs, one group reads them per draw.
  std::vector<std::vector<uint32_t>> groupInstances;
  std::vector<std::optional<glm::vec2>> groupFactors;
  for (uint32_t i = 0; i < scene_->instanceFactors.size(); ++i) {
    const glm::vec2 f = scene_->instanceFactors[i];
    auto it = std::find(groupFactors.begin(), groupFactors.end(), std::optional(f));
    if (it == groupFactors.end()) {
      groupFactors.emplace_back(f);
      groupInstances.emplace_back();
      it = groupFactors.end() - 1;
    }
    groupInstances[size_t(it - groupFactors.begin())].push_back(i);
  }
  if (groupFactors.empty() || groupFactors.size() > std::max(maxFactorGroups_, 1u)) {  // (no instances: nothing to draw)
    groupFactors = {std::nullopt};
    groupInstances = {std::vector<uint32_t>(scene_->instanceFactors.size())};
    std::iota(groupInstances[0].begin(), groupInstances[0].end(), 0u);
  }
  if (!model_ || model_->file != model.file || model_->shader != model.shader || !(features == features_) ||
      specialization != specialization_ || groupFactors != groupFactors_)
    pipelines_.clear();
  specialization_ = std::move(specialization);
  groupFactors_ = std::move(groupFactors);
  groupInstances_ = std::move(groupInstances);
  model_ = model;
  features_ = features;

  auto info = [](const Buffer& b, vk::DeviceSize range = VK_WHOLE_SIZE) {
    return vk::DescriptorBufferInfo{.buffer = *b.buffer, .offset = 0, .range = range};
  };
  // In kBindings' order; a dynamic buffer's range is one record.
  const vk::DescriptorBufferInfo infos[] = {info(frame_), info(scene_->instances, sizeof(gpu::GpuInstance)),
                                            info(scene_->lights), info(scene_->brdfParams, scene_->paramBytes),
                                            info(scene_->indices), info(scene_->vertices)};
  static_assert(std::size(infos) == std::size(kBindings));
  std::vector<vk::WriteDescriptorSet> writes;
  for (size_t i = 0; i < std::size(infos); ++i)
    writes.push_back({.dstSet = *descriptorSet_, .dstBinding = kBindings[i].binding, .descriptorCount = 1,
                      .descriptorType = kBindings[i].type, .pBufferInfo = &infos[i]});
  ctx_.device().updateDescriptorSets(writes, {});

  // One texture set per distinct combination of textures.
  materialSets_.clear();
  instanceMaterialSet_.clear();
  materialPool_ = vk::raii::DescriptorPool(nullptr);
  std::map<std::array<uint32_t, 4>, uint32_t> unique;
  for (const auto& t : scene_->instanceTextures)
    instanceMaterialSet_.push_back(unique.emplace(t, uint32_t(unique.size())).first->second);
  const vk::DescriptorPoolSize size{vk::DescriptorType::eCombinedImageSampler, uint32_t(4 * std::max<size_t>(unique.size(), 1))};
  materialPool_ = vk::raii::DescriptorPool(ctx_.device(), vk::DescriptorPoolCreateInfo{
    .flags = vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet, .maxSets = uint32_t(std::max<size_t>(unique.size(), 1)),
    .poolSizeCount = 1, .pPoolSizes = &size});
  std::vector<vk::DescriptorSetLayout> setLayouts(unique.size(), *materialSetLayout_);
  if (!unique.empty())
    materialSets_ = vk::raii::DescriptorSets(ctx_.device(), vk::DescriptorSetAllocateInfo{
      .descriptorPool = *materialPool_, .descriptorSetCount = uint32_t(setLayouts.size()), .pSetLayouts = setLayouts.data()});
  for (const auto& [textures, index] : unique) {
    std::array<vk::DescriptorImageInfo, 4> images;
    for (uint32_t k = 0; k < 4; ++k) {
      const GpuTexture& t = scene_->textures[textures[k]];
      const bool colour = k == BINDING_BASE_COLOR_TEXTURE || k == BINDING_EMISSIVE_TEXTURE;
      images[k] = {*t.sampler, colour ? *t.srgb : *t.linear, vk::ImageLayout::eShaderReadOnlyOptimal};
    }
    std::vector<vk::WriteDescriptorSet> textureWrites;
    for (uint32_t k = 0; k < 4; ++k)
      textureWrites.push_back({.dstSet = *materialSets_[index], .dstBinding = k, .descriptorCount = 1,
                               .descriptorType = vk::DescriptorType::eCombinedImageSampler, .pImageInfo = &images[k]});
    ctx_.device().updateDescriptorSets(textureWrites, {});
  }
}

double RasterRenderer::preparePipeline(const Camera& camera, const Variant& variant, vk::Format colorFormat)
{
  const auto start = std::chrono::steady_clock::now();
  pipelines(variant, colorFormat, camera);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

const std::vector<vk::raii::Pipeline>& RasterRenderer::pipelines(const Variant& variant, vk::Format colorFormat, const Camera& camera)
{
  if (!model_)
    throw Error("RasterRenderer: no scene set");
  const CameraMatrices cam = cameraMatrices(camera, 1.0f);
  const glm::vec4 viewer = cam.perspective ? glm::vec4(cam.position, 1.0f) : glm::vec4(-cam.forward, 0.0f);
  VariantPipelines& v = pipelines_[Key{variant, colorFormat}];
  if (!v.groups.empty() && v.viewer == viewer)
    return v.groups;
  v.groups.clear();
  v.viewer = viewer;
  if (!*v.vertex) {
    vk::raii::ShaderModule modules[2] = {nullptr, nullptr};
    for (int stage = 0; stage < 2; ++stage) {
      const CompileResult r = compileRasterStage(*model_, stage == 1, variant, features_);
      if (!r.ok()) {
        pipelines_.erase(Key{variant, colorFormat});
        throw Error("model '" + model_->name + "' does not compile (" + std::string(toString(variant.shading)) + " shading):\n" + r.errorText());
      }
      modules[stage] = vk::raii::ShaderModule(ctx_.device(), vk::ShaderModuleCreateInfo{
        .codeSize = r.spirv.size() * sizeof(uint32_t), .pCode = r.spirv.data()});
    }
    v.vertex = std::move(modules[0]);
    v.fragment = std::move(modules[1]);
  }

  const vk::VertexInputBindingDescription binding{.binding = 0, .stride = sizeof(Vertex), .inputRate = vk::VertexInputRate::eVertex};
  const vk::VertexInputAttributeDescription attributes[] = {
    {.location = 0, .binding = 0, .format = vk::Format::eR32G32B32Sfloat, .offset = offsetof(Vertex, position)},
    {.location = 1, .binding = 0, .format = vk::Format::eR32G32B32Sfloat, .offset = offsetof(Vertex, normal)},
    {.location = 2, .binding = 0, .format = vk::Format::eR32G32B32A32Sfloat, .offset = offsetof(Vertex, tangent)},
    {.location = 3, .binding = 0, .format = vk::Format::eR32G32Sfloat, .offset = offsetof(Vertex, uv)},
    {.location = 4, .binding = 0, .format = vk::Format::eR32G32B32A32Sfloat, .offset = offsetof(Vertex, color)}};
  // Flat shading pulls its vertices from storage buffers (one invocation per face corner).
  const bool pulled = variant.shading == Shading::Flat;
  const vk::PipelineVertexInputStateCreateInfo vertexInput{
    .vertexBindingDescriptionCount = pulled ? 0u : 1u, .pVertexBindingDescriptions = &binding,
    .vertexAttributeDescriptionCount = pulled ? 0u : uint32_t(std::size(attributes)), .pVertexAttributeDescriptions = attributes};
  const vk::PipelineInputAssemblyStateCreateInfo inputAssembly{.topology = vk::PrimitiveTopology::eTriangleList};
  const vk::PipelineViewportStateCreateInfo viewport{.viewportCount = 1, .scissorCount = 1};
  const vk::PipelineRasterizationStateCreateInfo raster{
    .polygonMode = vk::PolygonMode::eFill, .cullMode = vk::CullModeFlagBits::eBack,
    .frontFace = vk::FrontFace::eCounterClockwise, .lineWidth = 1.0f};
  const vk::PipelineMultisampleStateCreateInfo multisample{.rasterizationSamples = vk::SampleCountFlagBits::e1};
  const vk::PipelineDepthStencilStateCreateInfo depth{.depthTestEnable = VK_TRUE, .depthWriteEnable = VK_TRUE,
                                                      .depthCompareOp = vk::CompareOp::eLess};
  const vk::PipelineColorBlendAttachmentState blendAttachment{
    .blendEnable = VK_FALSE, .colorWriteMask = vk::ColorComponentFlagBits::eR | vk::ColorComponentFlagBits::eG |
                                               vk::ColorComponentFlagBits::eB | vk::ColorComponentFlagBits::eA};
  const vk::PipelineColorBlendStateCreateInfo blend{.attachmentCount = 1, .pAttachments = &blendAttachment};
  const vk::DynamicState dynamicStates[] = {vk::DynamicState::eViewport, vk::DynamicState::eScissor, vk::DynamicState::eCullMode};
  const vk::PipelineDynamicStateCreateInfo dynamic{.dynamicStateCount = uint32_t(std::size(dynamicStates)), .pDynamicStates = dynamicStates};
  const vk::PipelineRenderingCreateInfo rendering{.colorAttachmentCount = 1, .pColorAttachmentFormats = &colorFormat,
                                                  .depthAttachmentFormat = kDepthFormat};
  // One pipeline per group, created on threads of their own: lavapipe spends about 30 ms turning
  // each into NIR (even with its disk cache warm), and the groups differ only in constants.
  auto create = [&](const std::optional<glm::vec2>& factors) {
    std::vector<std::pair<uint32_t, uint32_t>> constants = specialization_;
    for (uint32_t k = 0; k < 4; ++k)
      constants.emplace_back(SL_SPEC_VIEWER + k, std::bit_cast<uint32_t>(viewer[int(k)]));
    if (factors) {
      constants.emplace_back(SL_SPEC_SHARED_FACTORS, VK_TRUE);
      constants.emplace_back(SL_SPEC_METALLIC, std::bit_cast<uint32_t>(factors->x));
      constants.emplace_back(SL_SPEC_ROUGHNESS, std::bit_cast<uint32_t>(factors->y));
    }
    std::vector<vk::SpecializationMapEntry> entries;
    std::vector<uint32_t> data;
    for (const auto& [id, bits] : constants) {
      entries.push_back({.constantID = id, .offset = uint32_t(data.size() * sizeof(uint32_t)), .size = sizeof(uint32_t)});
      data.push_back(bits);
    }
    const vk::SpecializationInfo specialization{.mapEntryCount = uint32_t(entries.size()), .pMapEntries = entries.data(),
                                                .dataSize = data.size() * sizeof(uint32_t), .pData = data.data()};
    const vk::PipelineShaderStageCreateInfo stages[] = {
      {.stage = vk::ShaderStageFlagBits::eVertex, .module = *v.vertex, .pName = "main", .pSpecializationInfo = &specialization},
      {.stage = vk::ShaderStageFlagBits::eFragment, .module = *v.fragment, .pName = "main", .pSpecializationInfo = &specialization}};
    return vk::raii::Pipeline(ctx_.device(), nullptr, vk::GraphicsPipelineCreateInfo{
      .pNext = &rendering, .stageCount = 2, .pStages = stages, .pVertexInputState = &vertexInput,
      .pInputAssemblyState = &inputAssembly, .pViewportState = &viewport, .pRasterizationState = &raster,
      .pMultisampleState = &multisample, .pDepthStencilState = &depth, .pColorBlendState = &blend,
      .pDynamicState = &dynamic, .layout = *pipelineLayout_});
  };
  // A throwing get() leaves the other futures to their destructors, which wait for their threads
  // before the locals `create` reads go; v.groups stays empty, so the next call builds again.
  std::vector<std::future<vk::raii::Pipeline>> futures;
  for (const std::optional<glm::vec2>& factors : groupFactors_)
    futures.push_back(std::async(std::launch::async, create, std::cref(factors)));
  std::vector<vk::raii::Pipeline> built;
  for (auto& f : futures)
    built.push_back(f.get());
  v.groups = std::move(built);
  pipelinesBuilt_ += uint32_t(v.groups.size());
  return v.groups;
}

void RasterRenderer::ensureTargets(uint32_t width, uint32_t height, vk::Format colorFormat, bool color)
{
  using U = vk::ImageUsageFlagBits;
  if (!targets_ || targets_->width != width || targets_->height != height || targets_->format != colorFormat) {
    loop_.reset();  // recorded against the old targets
    targets_.reset();
    auto t = std::make_unique<Targets>();
    t->depth = createImage(ctx_, {width, height}, kDepthFormat, U::eDepthStencilAttachment, vk::ImageAspectFlagBits::eDepth);
    t->format = colorFormat;
    t->width = width;
    t->height = height;
    targets_ = std::move(t);
  }
  if (color && !*targets_->color.image)
    targets_->color = createImage(ctx_, {width, height}, colorFormat, U::eColorAttachment | U::eTransferSrc);
}

void RasterRenderer::writeFrameConstants(const Camera& camera, const RenderOptions& options)
{
  const CameraMatrices cam = cameraMatrices(camera, float(options.width) / float(options.height));
  gpu::GpuFrame frame{};
  frame.worldToClip = cam.worldToClip;
  frame.worldToCamera = cam.worldToCamera;
  std::memcpy(frame_.mapped, &frame, sizeof(frame));
}

void RasterRenderer::recordPass(vk::CommandBuffer cmd, const std::vector<vk::raii::Pipeline>& pipes, const RenderOptions& options,
                                const Image& color, PassEnd end, vk::Buffer readbackTo)
{
  Targets& t = *targets_;
  using P = vk::PipelineStageFlagBits2;
  using A = vk::AccessFlagBits2;
  transitionImage(cmd, *color.image, vk::ImageLayout::eUndefined, vk::ImageLayout::eColorAttachmentOptimal,
                  P::eNone, A::eNone, P::eColorAttachmentOutput, A::eColorAttachmentWrite);
  transitionImage(cmd, *t.depth.image, vk::ImageLayout::eUndefined, vk::ImageLayout::eDepthAttachmentOptimal,
                  P::eNone, A::eNone, P::eEarlyFragmentTests | P::eLateFragmentTests, A::eDepthStencilAttachmentWrite,
                  vk::ImageAspectFlagBits::eDepth);
  if (*queryPool_) {
    cmd.resetQueryPool(*queryPool_, 0, 2);
    cmd.writeTimestamp2(P::eTopOfPipe, *queryPool_, 0);
  }
  const vk::RenderingAttachmentInfo colorAttachment{
    .imageView = *color.view, .imageLayout = vk::ImageLayout::eColorAttachmentOptimal,
    .loadOp = vk::AttachmentLoadOp::eClear, .storeOp = vk::AttachmentStoreOp::eStore,
    .clearValue = vk::ClearValue{.color = vk::ClearColorValue{std::array<float, 4>{0.0f, 0.0f, 0.0f, 0.0f}}}};
  const vk::RenderingAttachmentInfo depthAttachment{
    .imageView = *t.depth.view, .imageLayout = vk::ImageLayout::eDepthAttachmentOptimal,
    .loadOp = vk::AttachmentLoadOp::eClear, .storeOp = vk::AttachmentStoreOp::eDontCare,
    .clearValue = vk::ClearValue{.depthStencil = vk::ClearDepthStencilValue{1.0f, 0}}};
  cmd.beginRendering(vk::RenderingInfo{.renderArea = {{0, 0}, {t.width, t.height}}, .layerCount = 1,
                                       .colorAttachmentCount = 1, .pColorAttachments = &colorAttachment,
                                       .pDepthAttachment = &depthAttachment});
  cmd.setViewport(0, vk::Viewport{0.0f, 0.0f, float(t.width), float(t.height), 0.0f, 1.0f});
  cmd.setScissor(0, vk::Rect2D{{0, 0}, {t.width, t.height}});
  const bool pulled = options.shading == Shading::Flat;
  if (!pulled) {
    cmd.bindVertexBuffers(0, *scene_->vertices.buffer, vk::DeviceSize(0));
    cmd.bindIndexBuffer(*scene_->indices.buffer, 0, vk::IndexType::eUint32);
  }
  std::optional<vk::CullModeFlags> cull;
  std::optional<uint32_t> boundSet;
  for (size_t g = 0; g < pipes.size(); ++g) {
    // Each group's pipeline; the bound sets and the cull mode stay (one pipeline layout).
    cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *pipes[g]);
    for (uint32_t i : groupInstances_[g]) {
      const GpuMeshRange& m = scene_->meshes[scene_->instanceMesh[i]];
      if (m.indexCount == 0)
        continue;
      if (boundSet != instanceMaterialSet_[i])
        cmd.bindDescriptorSets(vk::PipelineBindPoint::eGraphics, *pipelineLayout_, 1, *materialSets_[instanceMaterialSet_[i]], {});
      boundSet = instanceMaterialSet_[i];
      const vk::CullModeFlags want = scene_->instanceDoubleSided[i] ? vk::CullModeFlagBits::eNone : vk::CullModeFlagBits::eBack;
      if (cull != want)
        cmd.setCullMode(want);
      cull = want;
      // Dynamic offsets in binding order: the instance, then its parameter set.
      const uint32_t offsets[] = {uint32_t(i * scene_->instanceStride), uint32_t(i * scene_->paramStride)};
      cmd.bindDescriptorSets(vk::PipelineBindPoint::eGraphics, *pipelineLayout_, 0, *descriptorSet_, offsets);
      const PushConstants push{m.firstIndex, m.vertexOffset};
      cmd.pushConstants<PushConstants>(*pipelineLayout_, vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment, 0, push);
      if (pulled)
        cmd.draw(m.indexCount, 1, 0, 0);
      else
        cmd.drawIndexed(m.indexCount, 1, m.firstIndex, m.vertexOffset, 0);
    }
  }
  cmd.endRendering();
  if (*queryPool_)
    cmd.writeTimestamp2(P::eColorAttachmentOutput, *queryPool_, 1);
  using L = vk::ImageLayout;
  if (end == PassEnd::Copy) {
    transitionImage(cmd, *color.image, L::eColorAttachmentOptimal, L::eTransferSrcOptimal,
                    P::eColorAttachmentOutput, A::eColorAttachmentWrite, P::eCopy, A::eTransferRead);
    cmd.copyImageToBuffer(*color.image, L::eTransferSrcOptimal, readbackTo,
                          vk::BufferImageCopy{.bufferOffset = 0, .bufferRowLength = 0, .bufferImageHeight = 0,
                                              .imageSubresource = {vk::ImageAspectFlagBits::eColor, 0, 0, 1},
                                              .imageOffset = {0, 0, 0}, .imageExtent = {t.width, t.height, 1}});
    const vk::MemoryBarrier2 toHost{.srcStageMask = P::eCopy, .srcAccessMask = A::eTransferWrite,
                                    .dstStageMask = P::eHost, .dstAccessMask = A::eHostRead};
    cmd.pipelineBarrier2(vk::DependencyInfo{.memoryBarrierCount = 1, .pMemoryBarriers = &toHost});
  } else if (end == PassEnd::HostRead) {
    // The host reads a linear image in the General layout.
    transitionImage(cmd, *color.image, L::eColorAttachmentOptimal, L::eGeneral,
                    P::eColorAttachmentOutput, A::eColorAttachmentWrite, P::eHost, A::eHostRead);
  }
}

std::optional<double> RasterRenderer::readTimestamps() const
{
  if (!*queryPool_)
    return std::nullopt;
  const auto [result, stamps] = queryPool_.getResults<uint64_t>(0, 2, 2 * sizeof(uint64_t), sizeof(uint64_t),
                                                                 vk::QueryResultFlagBits::e64 | vk::QueryResultFlagBits::eWait);
  if (result != vk::Result::eSuccess)
    return std::nullopt;
  return double(stamps[1] - stamps[0]) * *ctx_.timestampPeriod() * 1e-6;
}

RenderedImage RasterRenderer::render(const Camera& camera, const RenderOptions& options)
{
  if (!scene_)
    throw Error("RasterRenderer: no scene set");
  const auto& pipes = pipelines(options.variant(), options.colorFormat, camera);
  ensureTargets(options.width, options.height, options.colorFormat, false);
  Targets& t = *targets_;
  writeFrameConstants(camera, options);
  ctx_.setActivity("rendering with model " + model_->file);

  RenderedImage out;
  out.width = t.width;
  out.height = t.height;
  const size_t count = size_t(t.width) * t.height * 4;
  const bool half = t.format != vk::Format::eR32G32B32A32Sfloat;
  half ? out.rgbaHalf.resize(count) : out.rgba.resize(count);  // HostVector: not zeroed
  void* pixels = half ? static_cast<void*>(out.rgbaHalf.data()) : static_cast<void*>(out.rgba.data());
  const size_t bytes = count * (half ? sizeof(uint16_t) : sizeof(float));
  // Into the returned vectors themselves where the device can import host memory: a CPU device
  // draws into them (a linear image over them), others copy the image into them. Elsewhere the
  // image is copied into a readback buffer, and that into the vectors.
  const vk::Extent2D extent{t.width, t.height};
  if (const auto drawn = importHostImage(ctx_, pixels, extent, t.format, vk::ImageUsageFlagBits::eColorAttachment)) {
    ctx_.submitAndWait([&](vk::CommandBuffer cmd) { recordPass(cmd, pipes, options, *drawn, PassEnd::HostRead); });
  } else {
    ensureTargets(options.width, options.height, options.colorFormat, true);
    const std::optional<Buffer> imported = importHostMemory(ctx_, pixels, bytes, vk::BufferUsageFlagBits::eTransferDst);
    if (!imported && !*t.readback.buffer)
      t.readback = createBuffer(ctx_, bytes, vk::BufferUsageFlagBits::eTransferDst, MemoryUse::Readback);
    ctx_.submitAndWait([&](vk::CommandBuffer cmd) {
      recordPass(cmd, pipes, options, t.color, PassEnd::Copy, imported ? *imported->buffer : *t.readback.buffer);
    });
    if (!imported) {
      invalidateForHost(ctx_, t.readback);
      std::memcpy(pixels, t.readback.mapped, bytes);
    }
  }

  // Pixels whose lighting had a non-finite value replaced carry alpha SL_ALPHA_NONFINITE: count
  // them and give them the alpha of any covered pixel.
  if (!half) {
    for (size_t i = 3; i < count; i += 4)
      if (out.rgba[i] == float(SL_ALPHA_NONFINITE)) {
        out.rgba[i] = 1.0f;
        ++out.nonFiniteCount;
      }
  } else {
    // Radiance above half's range became Inf in the target: clamp it to the largest finite half.
    // A pixel is four halves in a uint64; most have no all-ones exponent and no flag, which one
    // test per pixel finds (a 16-bit lane of (p & E) ^ E is zero where the exponent is all ones).
    const uint16_t flagged = glm::packHalf1x16(float(SL_ALPHA_NONFINITE)), one = glm::packHalf1x16(1.0f);
    constexpr uint64_t E = 0x7c007c007c007c00ull, kLow = 0x0001000100010001ull, kHigh = 0x8000800080008000ull;
    uint16_t* h = out.rgbaHalf.data();
    for (size_t p = 0; p < count; p += 4) {
      uint64_t v;
      std::memcpy(&v, h + p, sizeof(v));
      const uint64_t x = (v & E) ^ E;
      if (!((x - kLow) & ~x & kHigh) && h[p + 3] != flagged)
        continue;
      for (size_t c = p; c < p + 4; ++c)
        if ((h[c] & 0x7c00u) == 0x7c00u)
          h[c] = (h[c] & 0x03ffu) ? 0 : uint16_t((h[c] & 0x8000u) | 0x7bffu);
      if (h[p + 3] == flagged) {
        h[p + 3] = one;
        ++out.nonFiniteCount;
      }
    }
  }
  out.gpuMilliseconds = readTimestamps();
  return out;
}

void RasterRenderer::prepareFrameLoop(const Camera& camera, const RenderOptions& options)
{
  if (!scene_)
    throw Error("RasterRenderer: no scene set");
  const auto& pipes = pipelines(options.variant(), options.colorFormat, camera);
  ensureTargets(options.width, options.height, options.colorFormat, true);
  writeFrameConstants(camera, options);
  loop_.reset();
  auto loop = std::make_unique<FrameLoop>();
  loop->pool = vk::raii::CommandPool(ctx_.device(), vk::CommandPoolCreateInfo{.queueFamilyIndex = ctx_.queueFamily()});
  loop->commands = std::move(vk::raii::CommandBuffers(ctx_.device(), vk::CommandBufferAllocateInfo{
    .commandPool = *loop->pool, .level = vk::CommandBufferLevel::ePrimary, .commandBufferCount = 1})[0]);
  loop->fence = vk::raii::Fence(ctx_.device(), vk::FenceCreateInfo{});
  loop->commands.begin(vk::CommandBufferBeginInfo{});
  recordPass(*loop->commands, pipes, options, targets_->color, PassEnd::None);
  loop->commands.end();
  loop_ = std::move(loop);
}

FrameTiming RasterRenderer::submitFrame()
{
  if (!loop_)
    throw Error("RasterRenderer::submitFrame before prepareFrameLoop");
  const auto start = std::chrono::steady_clock::now();
  const vk::CommandBufferSubmitInfo cmdInfo{.commandBuffer = *loop_->commands};
  ctx_.queue().submit2(vk::SubmitInfo2{.commandBufferInfoCount = 1, .pCommandBufferInfos = &cmdInfo}, *loop_->fence);
  ctx_.waitFor(loop_->fence);
  ctx_.device().resetFences(*loop_->fence);
  FrameTiming timing;
  timing.cpuMilliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  timing.gpuMilliseconds = readTimestamps();
  return timing;
}

glm::vec4 RenderedImage::at(uint32_t x, uint32_t y) const
{
  const size_t i = (size_t(y) * width + x) * 4;
  if (!rgba.empty())
    return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
  return {glm::unpackHalf1x16(rgbaHalf[i]), glm::unpackHalf1x16(rgbaHalf[i + 1]), glm::unpackHalf1x16(rgbaHalf[i + 2]),
          glm::unpackHalf1x16(rgbaHalf[i + 3])};
}

}  // namespace shadelab
