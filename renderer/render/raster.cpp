#include "render/raster.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <future>
#include <tuple>

#include <glm/gtc/packing.hpp>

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
  Image msColor, msDepth;  // 4x multisampled, made when needed (RasterRenderer::multisamples)
  Buffer readback;         // made at the first render on devices that cannot import host memory
  vk::Format format{};
  uint32_t width = 0, height = 0;
};

namespace {
constexpr vk::Format kDepthFormat = vk::Format::eD32Sfloat;
// Anti-aliasing passes per submission: each submission waits within the device timeout.
constexpr size_t kPassesPerSubmit = 16;
constexpr uint64_t kCpuTrianglesPerRendering = 131072;
// The AOV pass's targets (raster/aov.frag): position and depth, normal and u, albedo and v, ids.
constexpr vk::Format kAovFormats[] = {vk::Format::eR32G32B32A32Sfloat, vk::Format::eR32G32B32A32Sfloat,
                                      vk::Format::eR32G32B32A32Sfloat, vk::Format::eR32G32Uint};
// Set 0. The instance and its parameter set are dynamic uniform buffers (one record per draw); the
// frame and the lights are uniform buffers.
struct SetBinding {
  uint32_t binding;
  vk::DescriptorType type;
};
constexpr SetBinding kBindings[] = {{SL_BINDING_FRAME, vk::DescriptorType::eUniformBuffer},
                                    {SL_BINDING_INSTANCES, vk::DescriptorType::eUniformBufferDynamic},
                                    {SL_BINDING_LIGHTS, vk::DescriptorType::eUniformBuffer},
                                    {SL_BINDING_BRDF_PARAMS, vk::DescriptorType::eUniformBufferDynamic},
                                    {SL_BINDING_BRDF_LOOPS, vk::DescriptorType::eStorageBuffer},
                                    {SL_BINDING_MEASURED, vk::DescriptorType::eStorageBuffer}};
constexpr auto kStages = vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment;

// The pipeline of `key` from its shader modules: the state every raster pipeline shares (viewport,
// scissor and cull mode are dynamic), vertex input unless the variant pulls its vertices.
vk::raii::Pipeline createPipeline(const vk::raii::Device& device, vk::PipelineLayout layout, const RasterPipelineKey& key,
                                  vk::ShaderModule vertex, vk::ShaderModule fragment)
{
  // One binding per stream (Mesh), in the locations' order; the strides are set per draw, 0 where
  // the mesh has no such stream and the draw reads GpuScene::defaults.
  const vk::Format formats[] = {vk::Format::eR32G32B32Sfloat, vk::Format::eR32G32B32Sfloat, vk::Format::eR32G32B32A32Sfloat,
                                vk::Format::eR32G32Sfloat, vk::Format::eR32G32B32A32Sfloat};
  vk::VertexInputBindingDescription bindings[std::size(formats)];
  vk::VertexInputAttributeDescription attributes[std::size(formats)];
  for (uint32_t i = 0; i < std::size(formats); ++i) {
    bindings[i] = {.binding = i, .stride = 0, .inputRate = vk::VertexInputRate::eVertex};
    attributes[i] = {.location = i, .binding = i, .format = formats[i], .offset = 0};
  }
  const bool pulled = key.variant.pullsVertices();
  const vk::PipelineVertexInputStateCreateInfo vertexInput{
    .vertexBindingDescriptionCount = pulled ? 0u : uint32_t(std::size(bindings)),
    .pVertexBindingDescriptions = bindings,
    .vertexAttributeDescriptionCount = pulled ? 0u : uint32_t(std::size(attributes)),
    .pVertexAttributeDescriptions = attributes};
  const vk::PipelineInputAssemblyStateCreateInfo inputAssembly{.topology = vk::PrimitiveTopology::eTriangleList};
  const vk::PipelineViewportStateCreateInfo viewport{.viewportCount = 1, .scissorCount = 1};
  const vk::PipelineRasterizationStateCreateInfo raster{.polygonMode = vk::PolygonMode::eFill,
                                                        .cullMode = vk::CullModeFlagBits::eBack,
                                                        .frontFace = vk::FrontFace::eCounterClockwise,
                                                        .lineWidth = 1.0f};
  const vk::PipelineMultisampleStateCreateInfo multisample{
    .rasterizationSamples = key.samples == 4 ? vk::SampleCountFlagBits::e4 : vk::SampleCountFlagBits::e1};
  const vk::PipelineDepthStencilStateCreateInfo depth{
    .depthTestEnable = VK_TRUE, .depthWriteEnable = VK_TRUE, .depthCompareOp = vk::CompareOp::eLess};
  // Accumulating passes add their weighted samples (mesh.frag's slSampleValue) to the target.
  const vk::PipelineColorBlendAttachmentState blendAttachment{
    .blendEnable = key.accumulate ? VK_TRUE : VK_FALSE,
    .srcColorBlendFactor = vk::BlendFactor::eOne,
    .dstColorBlendFactor = vk::BlendFactor::eOne,
    .colorBlendOp = vk::BlendOp::eAdd,
    .srcAlphaBlendFactor = vk::BlendFactor::eOne,
    .dstAlphaBlendFactor = vk::BlendFactor::eOne,
    .alphaBlendOp = vk::BlendOp::eAdd,
    .colorWriteMask = vk::ColorComponentFlagBits::eR | vk::ColorComponentFlagBits::eG | vk::ColorComponentFlagBits::eB |
                      vk::ColorComponentFlagBits::eA};
  // The AOV pass: three float targets blended alike, and the ids written as they are (integers).
  std::vector<vk::PipelineColorBlendAttachmentState> blends(key.aovPass ? std::size(kAovFormats) : 1, blendAttachment);
  if (key.aovPass) blends.back().blendEnable = VK_FALSE;
  const vk::PipelineColorBlendStateCreateInfo blend{.attachmentCount = uint32_t(blends.size()), .pAttachments = blends.data()};
  // A pulling variant has no vertex bindings, so no strides to set.
  const vk::DynamicState dynamicStates[] = {vk::DynamicState::eViewport, vk::DynamicState::eScissor, vk::DynamicState::eCullMode,
                                            vk::DynamicState::eFrontFace, vk::DynamicState::eVertexInputBindingStride};
  const vk::PipelineDynamicStateCreateInfo dynamic{.dynamicStateCount = uint32_t(std::size(dynamicStates)) - (pulled ? 1u : 0u),
                                                   .pDynamicStates = dynamicStates};
  const vk::PipelineRenderingCreateInfo rendering{.colorAttachmentCount = uint32_t(blends.size()),
                                                  .pColorAttachmentFormats = key.aovPass ? kAovFormats : &key.colorFormat,
                                                  .depthAttachmentFormat = kDepthFormat};
  const SpecializationConstants constants = key.constants();
  const vk::SpecializationInfo specialization = constants.info();
  const vk::PipelineShaderStageCreateInfo stages[] = {
    {.stage = vk::ShaderStageFlagBits::eVertex, .module = vertex, .pName = "main", .pSpecializationInfo = &specialization},
    {.stage = vk::ShaderStageFlagBits::eFragment, .module = fragment, .pName = "main", .pSpecializationInfo = &specialization}};
  return vk::raii::Pipeline(device, nullptr,
                            vk::GraphicsPipelineCreateInfo{.pNext = &rendering,
                                                           .stageCount = 2,
                                                           .pStages = stages,
                                                           .pVertexInputState = &vertexInput,
                                                           .pInputAssemblyState = &inputAssembly,
                                                           .pViewportState = &viewport,
                                                           .pRasterizationState = &raster,
                                                           .pMultisampleState = &multisample,
                                                           .pDepthStencilState = &depth,
                                                           .pColorBlendState = &blend,
                                                           .pDynamicState = &dynamic,
                                                           .layout = layout});
}

// Binds a mesh's streams to the pipelines' five vertex bindings and its index stream; a stream
// the mesh lacks is its default (GpuScene::defaults) at stride 0.
void bindStreams(vk::CommandBuffer cmd, const GpuScene& scene, const GpuMesh& m)
{
  const vk::Buffer defaults = *scene.defaults.buffer;
  auto pick = [&](const Buffer& b, vk::DeviceSize stride, vk::DeviceSize fallback) {
    return *b.buffer ? std::tuple{*b.buffer, vk::DeviceSize(0), stride} : std::tuple{defaults, fallback, vk::DeviceSize(0)};
  };
  const std::tuple<vk::Buffer, vk::DeviceSize, vk::DeviceSize> streams[] = {
    pick(m.positions, sizeof(glm::vec3), 0), pick(m.normals, sizeof(glm::vec3), 0),
    pick(m.tangents, sizeof(glm::vec4), GpuScene::kDefaultTangentOffset),
    pick(m.uvs, sizeof(glm::vec2), GpuScene::kDefaultUvOffset), pick(m.colors, sizeof(glm::vec4), GpuScene::kDefaultColorOffset)};
  std::array<vk::Buffer, 5> buffers;
  std::array<vk::DeviceSize, 5> offsets, strides;
  for (size_t k = 0; k < 5; ++k)
    std::tie(buffers[k], offsets[k], strides[k]) = streams[k];
  cmd.bindVertexBuffers2(0, buffers, offsets, nullptr, strides);
  cmd.bindIndexBuffer(*m.indices.buffer, 0, vk::IndexType::eUint32);
}

// Equal but for the baked viewpoint.
bool sameButViewer(RasterPipelineKey a, const RasterPipelineKey& b)
{
  a.viewer = b.viewer;
  return a == b;
}
}  // namespace

CompileResult compileRasterStage(const BrdfModel& model, bool fragment, const CompileDefines& defines, ModelMath math)
{
  CompileOptions options;
  options.defines = defines;
  options.virtualFiles.emplace_back("sl_brdf_model.glsl", brdfModelGlsl(model, math));
  const bool aov = std::ranges::find(defines, std::pair<std::string, std::string>("SL_AOV_PASS", "1")) != defines.end();
  return compileEmbedded(fragment ? (aov ? "raster/aov.frag" : "raster/mesh.frag") : "raster/mesh.vert",
                         fragment ? ShaderStage::Fragment : ShaderStage::Vertex, options);
}

CompileResult compileRasterStage(const BrdfModel& model, bool fragment, const Variant& variant, const SceneFeatures& features)
{
  return compileRasterStage(model, fragment, RasterPipelineKey{.variant = variant, .features = features}.defines(),
                            variant.nativeMath ? ModelMath::Native : ModelMath::Precise);
}

RasterRenderer::RasterRenderer(const Context& ctx) : ctx_(ctx), policy_(bakePolicyFor(ctx)), loops_(ctx), measured_(ctx)
{
  std::vector<vk::DescriptorSetLayoutBinding> bindings;
  std::map<vk::DescriptorType, uint32_t> typeCounts;
  for (const SetBinding& b : kBindings) {
    bindings.push_back({.binding = b.binding, .descriptorType = b.type, .descriptorCount = 1, .stageFlags = kStages});
    ++typeCounts[b.type];
  }
  setLayout_ = vk::raii::DescriptorSetLayout(
    ctx.device(), vk::DescriptorSetLayoutCreateInfo{.bindingCount = uint32_t(bindings.size()), .pBindings = bindings.data()});
  std::vector<vk::DescriptorSetLayoutBinding> textureBindings;
  for (uint32_t b = 0; b < 4; ++b)
    textureBindings.push_back(
      {.binding = b, .descriptorType = vk::DescriptorType::eCombinedImageSampler, .descriptorCount = 1, .stageFlags = kStages});
  materialSetLayout_ = vk::raii::DescriptorSetLayout(
    ctx.device(),
    vk::DescriptorSetLayoutCreateInfo{.bindingCount = uint32_t(textureBindings.size()), .pBindings = textureBindings.data()});
  const vk::DescriptorSetLayoutBinding meshBindings[] = {{.binding = SL_BINDING_INDICES,
                                                          .descriptorType = vk::DescriptorType::eStorageBuffer,
                                                          .descriptorCount = 1,
                                                          .stageFlags = kStages},
                                                         {.binding = SL_BINDING_POSITIONS,
                                                          .descriptorType = vk::DescriptorType::eStorageBuffer,
                                                          .descriptorCount = 1,
                                                          .stageFlags = kStages}};
  meshSetLayout_ = vk::raii::DescriptorSetLayout(
    ctx.device(),
    vk::DescriptorSetLayoutCreateInfo{.bindingCount = uint32_t(std::size(meshBindings)), .pBindings = meshBindings});
  const vk::DescriptorSetLayout layouts[] = {*setLayout_, *materialSetLayout_, *meshSetLayout_};
  const vk::PushConstantRange push{.stageFlags = kStages, .offset = 0, .size = sizeof(gpu::GpuRasterPush)};
  pipelineLayout_ =
    vk::raii::PipelineLayout(ctx.device(), vk::PipelineLayoutCreateInfo{.setLayoutCount = uint32_t(std::size(layouts)),
                                                                        .pSetLayouts = layouts,
                                                                        .pushConstantRangeCount = 1,
                                                                        .pPushConstantRanges = &push});
  std::vector<vk::DescriptorPoolSize> sizes;
  for (const auto& [type, count] : typeCounts)
    sizes.push_back({type, count});
  descriptorPool_ = vk::raii::DescriptorPool(
    ctx.device(), vk::DescriptorPoolCreateInfo{.flags = vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet,
                                               .maxSets = 1,
                                               .poolSizeCount = uint32_t(sizes.size()),
                                               .pPoolSizes = sizes.data()});
  descriptorSet_ = std::move(vk::raii::DescriptorSets(
    ctx.device(),
    vk::DescriptorSetAllocateInfo{.descriptorPool = *descriptorPool_, .descriptorSetCount = 1, .pSetLayouts = &*setLayout_})[0]);
  if (ctx.timestampPeriod())
    queryPool_ =
      vk::raii::QueryPool(ctx.device(), vk::QueryPoolCreateInfo{.queryType = vk::QueryType::eTimestamp, .queryCount = 2});
  frame_ = createBuffer(ctx, sizeof(gpu::GpuFrame), vk::BufferUsageFlagBits::eUniformBuffer, MemoryUse::Upload);
  // A CPU device bins a rendering's triangles before it rasterizes them, and lavapipe's bins grow
  // to about 80 MiB for a million; a rendering of at most this many keeps them near 20 MiB, and
  // is no slower (docs/gltf.md, "Large scenes").
  if (ctx.deviceInfo().type == vk::PhysicalDeviceType::eCpu) trianglesPerRendering_ = kCpuTrianglesPerRendering;
}

RasterRenderer::~RasterRenderer() = default;

void RasterRenderer::setScene(const Scene& scene, const BrdfModel& model, const std::vector<ParamValues>& perInstance)
{
  loop_.reset();  // recorded against the old buffers
  scene_.reset();
  scene_ = uploadScene(ctx_, scene, perInstance);
  const bool baked = policy_ == BakePolicy::Baked;
  RasterPipelineKey sceneKey;
  sceneKey.features =
    sceneFeatures(scene, model, baked ? uint32_t(std::min<size_t>(scene_->lightList.size(), SL_MAX_BAKED_LIGHTS)) : 0);
  sceneKey.sceneConstants = sceneConstants(*scene_, model, perInstance, policy_);
  groups_ = groupDraws(scene_->instanceFactors, baked ? std::max(maxFactorGroups_, 1u) : 0);
  if (!model_ || model_->file != model.file || model_->shader != model.shader || model_->measured != model.measured ||
      !(sceneKey == sceneKey_)) {
    pipelines_.clear();
    modules_.clear();
  }
  model_ = model;
  sceneKey_ = std::move(sceneKey);
  measured_.set(model);
  writeSceneSet();
  writeMaterialSets();
  writeMeshSets();
}

void RasterRenderer::writeSceneSet()
{
  auto info = [](const Buffer& b, vk::DeviceSize range = VK_WHOLE_SIZE) {
    return vk::DescriptorBufferInfo{.buffer = *b.buffer, .offset = 0, .range = range};
  };
  // In kBindings' order; a dynamic buffer's range is one record.
  const vk::DescriptorBufferInfo infos[] = {info(frame_),          info(scene_->instances, sizeof(gpu::GpuInstance)),
                                            info(scene_->lights),  info(scene_->brdfParams, scene_->paramBytes),
                                            info(loops_.buffer()), info(measured_.buffer())};
  static_assert(std::size(infos) == std::size(kBindings));
  std::vector<vk::WriteDescriptorSet> writes;
  for (size_t i = 0; i < std::size(infos); ++i)
    writes.push_back({.dstSet = *descriptorSet_,
                      .dstBinding = kBindings[i].binding,
                      .descriptorCount = 1,
                      .descriptorType = kBindings[i].type,
                      .pBufferInfo = &infos[i]});
  ctx_.device().updateDescriptorSets(writes, {});
}

// One texture set per distinct combination of textures.
void RasterRenderer::writeMaterialSets()
{
  materialSets_.clear();
  instanceMaterialSet_.clear();
  materialPool_ = vk::raii::DescriptorPool(nullptr);
  std::map<std::array<uint32_t, 4>, uint32_t> unique;
  for (const auto& t : scene_->instanceTextures)
    instanceMaterialSet_.push_back(unique.emplace(t, uint32_t(unique.size())).first->second);
  const vk::DescriptorPoolSize size{vk::DescriptorType::eCombinedImageSampler, uint32_t(4 * std::max<size_t>(unique.size(), 1))};
  materialPool_ = vk::raii::DescriptorPool(
    ctx_.device(), vk::DescriptorPoolCreateInfo{.flags = vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet,
                                                .maxSets = uint32_t(std::max<size_t>(unique.size(), 1)),
                                                .poolSizeCount = 1,
                                                .pPoolSizes = &size});
  std::vector<vk::DescriptorSetLayout> setLayouts(unique.size(), *materialSetLayout_);
  if (!unique.empty())
    materialSets_ =
      vk::raii::DescriptorSets(ctx_.device(), vk::DescriptorSetAllocateInfo{.descriptorPool = *materialPool_,
                                                                            .descriptorSetCount = uint32_t(setLayouts.size()),
                                                                            .pSetLayouts = setLayouts.data()});
  for (const auto& [textures, index] : unique) {
    std::array<vk::DescriptorImageInfo, 4> images;
    for (uint32_t k = 0; k < 4; ++k) {
      const GpuTexture& t = scene_->textures[textures[k]];
      const bool colour = k == SL_BINDING_BASE_COLOR_TEXTURE || k == SL_BINDING_EMISSIVE_TEXTURE;
      images[k] = {*t.sampler, colour ? *t.srgb : *t.linear, vk::ImageLayout::eShaderReadOnlyOptimal};
    }
    std::vector<vk::WriteDescriptorSet> textureWrites;
    for (uint32_t k = 0; k < 4; ++k)
      textureWrites.push_back({.dstSet = *materialSets_[index],
                               .dstBinding = k,
                               .descriptorCount = 1,
                               .descriptorType = vk::DescriptorType::eCombinedImageSampler,
                               .pImageInfo = &images[k]});
    ctx_.device().updateDescriptorSets(textureWrites, {});
  }
}

void RasterRenderer::writeMeshSets()
{
  meshSets_ = vk::raii::DescriptorSets(nullptr);
  meshPool_ = vk::raii::DescriptorPool(nullptr);
  pulledStreamsProblem_.clear();
  // Only meshes with triangles are drawn; each of those has both streams.
  std::vector<vk::DescriptorSetLayout> setLayouts;
  for (const GpuMesh& m : scene_->meshes)
    if (m.indexCount > 0) setLayouts.push_back(*meshSetLayout_);
  if (setLayouts.empty()) return;
  const vk::DescriptorPoolSize size{vk::DescriptorType::eStorageBuffer, uint32_t(2 * setLayouts.size())};
  meshPool_ = vk::raii::DescriptorPool(ctx_.device(),
                                       vk::DescriptorPoolCreateInfo{.flags = vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet,
                                                                    .maxSets = uint32_t(setLayouts.size()),
                                                                    .poolSizeCount = 1,
                                                                    .pPoolSizes = &size});
  meshSets_ =
    vk::raii::DescriptorSets(ctx_.device(), vk::DescriptorSetAllocateInfo{.descriptorPool = *meshPool_,
                                                                          .descriptorSetCount = uint32_t(setLayouts.size()),
                                                                          .pSetLayouts = setLayouts.data()});
  meshSet_.assign(scene_->meshes.size(), 0);
  uint32_t next = 0;
  for (size_t i = 0; i < scene_->meshes.size(); ++i) {
    const GpuMesh& m = scene_->meshes[i];
    if (m.indexCount == 0) continue;
    meshSet_[i] = next;
    // The streams' own bytes (an imported buffer is whole pages), at most what one descriptor
    // reaches; flat shading refuses to draw a mesh past that (pulledStreamsProblem_).
    const uint64_t limit = ctx_.limits().maxStorageBufferRange;
    const uint64_t indices = uint64_t(m.indexCount) * sizeof(uint32_t), positions = uint64_t(m.vertexCount) * sizeof(glm::vec3);
    if ((indices > limit || positions > limit) && pulledStreamsProblem_.empty())
      pulledStreamsProblem_ = "mesh '" + m.name + "' has " + std::to_string(indices >> 20) + " MiB of indices and " +
                              std::to_string(positions >> 20) +
                              " MiB of positions; flat shading reads each through one storage buffer, which " +
                              ctx_.deviceInfo().name + " allows " + std::to_string(limit >> 20) +
                              " MiB (maxStorageBufferRange): render it with --shading gouraud or phong, or split the mesh";
    const vk::DescriptorBufferInfo infos[] = {{*m.indices.buffer, 0, std::min(indices, limit)},
                                              {*m.positions.buffer, 0, std::min(positions, limit)}};
    const vk::WriteDescriptorSet writes[] = {{.dstSet = *meshSets_[next],
                                              .dstBinding = SL_BINDING_INDICES,
                                              .descriptorCount = 1,
                                              .descriptorType = vk::DescriptorType::eStorageBuffer,
                                              .pBufferInfo = &infos[0]},
                                             {.dstSet = *meshSets_[next],
                                              .dstBinding = SL_BINDING_POSITIONS,
                                              .descriptorCount = 1,
                                              .descriptorType = vk::DescriptorType::eStorageBuffer,
                                              .pBufferInfo = &infos[1]}};
    ctx_.device().updateDescriptorSets(writes, {});
    ++next;
  }
}

double RasterRenderer::preparePipeline(const Camera& camera, const RenderOptions& options)
{
  const auto start = std::chrono::steady_clock::now();
  imagePipelines(options, imagePasses(options), camera);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

const RasterRenderer::Modules& RasterRenderer::modules(const RasterPipelineKey& key)
{
  const ModelMath math = key.variant.nativeMath ? ModelMath::Native : ModelMath::Precise;
  std::pair<CompileDefines, ModelMath> id{key.defines(), math};
  if (!ctx_.graphicsStores()) id.first.emplace_back("SL_BRDF_LOOP_REPORT", "0");
  if (const auto it = modules_.find(id); it != modules_.end()) return it->second;
  Modules m;
  for (vk::raii::ShaderModule* stage : {&m.vertex, &m.fragment}) {
    const CompileResult r = compileRasterStage(*model_, stage == &m.fragment, id.first, math);
    if (!r.ok())
      throw Error("model '" + model_->name + "' does not compile (" + std::string(toString(key.variant.shading)) +
                  " shading):\n" + r.errorText());
    *stage = vk::raii::ShaderModule(
      ctx_.device(), vk::ShaderModuleCreateInfo{.codeSize = r.spirv.size() * sizeof(uint32_t), .pCode = r.spirv.data()});
  }
  return modules_.emplace(std::move(id), std::move(m)).first->second;
}

std::vector<vk::Pipeline> RasterRenderer::pipelines(const Variant& variant, vk::Format colorFormat, bool accumulate,
                                                    const Camera& camera, bool aovPass, uint32_t samples)
{
  if (!model_) throw Error("RasterRenderer: no scene set");
  if (variant.pullsVertices() && !pulledStreamsProblem_.empty()) throw Error(pulledStreamsProblem_);
  RasterPipelineKey pass = sceneKey_;
  pass.variant = variant;
  pass.colorFormat = colorFormat;
  pass.accumulate = accumulate;
  pass.aovPass = aovPass;
  pass.samples = samples;
  if (policy_ == BakePolicy::Baked) pass.viewer = viewerOf(camera);
  std::vector<RasterPipelineKey> keys(groups_.size(), pass);
  for (size_t g = 0; g < groups_.size(); ++g)
    keys[g].factors = groups_[g].factors;
  const Modules& m = modules(pass);
  // The missing ones on threads of their own: lavapipe's pipeline creation is slow even with its
  // disk cache warm, and the groups differ only in constants. A throwing get() leaves the other
  // futures to their destructors, which wait for their threads before `keys` and `m` go.
  std::vector<std::pair<const RasterPipelineKey*, std::future<vk::raii::Pipeline>>> building;
  for (const RasterPipelineKey& key : keys)
    if (!pipelines_.contains(key))
      building.emplace_back(&key, std::async(std::launch::async, [&, k = &key] {
        return createPipeline(ctx_.device(), *pipelineLayout_, *k, *m.vertex, *m.fragment);
      }));
  for (auto& [key, pipeline] : building) {
    // Another viewpoint replaces the last one's pipelines rather than piling them up.
    if (std::erase_if(pipelines_, [&](const auto& cached) { return sameButViewer(cached.first, *key); }))
      loop_.reset();  // it drew with them
    pipelines_.emplace(*key, pipeline.get());
    ++pipelinesBuilt_;
  }
  std::vector<vk::Pipeline> pipes;
  for (const RasterPipelineKey& key : keys)
    pipes.push_back(*pipelines_.at(key));
  return pipes;
}

bool RasterRenderer::multisamples(const RenderOptions& options) const
{
  // Measured on lavapipe at 1080p: one 4x pass costs 2.7x one sample, four passes 3.6x
  // (docs/sampling.md). Other filters and counts need the passes.
  const vk::PhysicalDeviceLimits& l = ctx_.limits();
  return options.allowMsaa && options.samplesPerPixel == 4 && options.filter == PixelFilter::Box &&
         (l.framebufferColorSampleCounts & l.framebufferDepthSampleCounts & vk::SampleCountFlagBits::e4);
}

RasterRenderer::ImagePasses RasterRenderer::imagePasses(const RenderOptions& options) const
{
  ImagePasses p;
  p.multisampled = multisamples(options);
  p.accumulate = options.samplesPerPixel > 1 && !p.multisampled;
  p.format = p.accumulate ? vk::Format::eR32G32B32A32Sfloat : options.colorFormat;
  p.samples = passSamples(p.multisampled ? 1 : options.samplesPerPixel, options.filter, options.seed);
  return p;
}

std::vector<vk::Pipeline> RasterRenderer::imagePipelines(const RenderOptions& options, const ImagePasses& passes,
                                                         const Camera& camera)
{
  return pipelines(options.variant(), passes.format, passes.accumulate, camera, false, passes.multisampled ? 4 : 1);
}

void RasterRenderer::submitPasses(const std::vector<vk::Pipeline>& pipes, const RenderOptions& options,
                                  std::span<const Image* const> colors, std::span<const PassSample> samples, PassEnd end,
                                  std::span<const vk::Buffer> readbackTo, bool multisampled)
{
  for (size_t first = 0; first < samples.size(); first += kPassesPerSubmit) {
    const size_t count = std::min(kPassesPerSubmit, samples.size() - first);
    const bool last = first + count == samples.size();
    ctx_.submitAndWait([&](vk::CommandBuffer cmd) {
      recordPasses(cmd, pipes, options, colors, samples.subspan(first, count), first == 0, last ? end : PassEnd::More, readbackTo,
                   multisampled);
    });
  }
}

void RasterRenderer::ensureTargets(uint32_t width, uint32_t height, vk::Format colorFormat, bool color, bool multisampled)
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
  if (multisampled && !*targets_->msColor.image) {
    targets_->msColor = createImage(ctx_, {width, height}, colorFormat, U::eColorAttachment, vk::ImageAspectFlagBits::eColor, 1,
                                    vk::SampleCountFlagBits::e4);
    targets_->msDepth = createImage(ctx_, {width, height}, kDepthFormat, U::eDepthStencilAttachment,
                                    vk::ImageAspectFlagBits::eDepth, 1, vk::SampleCountFlagBits::e4);
  }
}

void RasterRenderer::writeFrameConstants(const Camera& camera, const RenderOptions& options)
{
  const CameraMatrices cam = cameraMatrices(camera, float(options.width) / float(options.height));
  gpu::GpuFrame frame{};
  frame.worldToClip = cam.worldToClip;
  frame.worldToCamera = cam.worldToCamera;
  frame.viewer = viewerOf(camera);
  std::memcpy(frame_.mapped, &frame, sizeof(frame));
}

void RasterRenderer::recordDraws(vk::CommandBuffer cmd, const std::vector<vk::Pipeline>& pipes, bool pulled,
                                 const PassSample& sample, vk::Rect2D area, const std::function<void()>& resume)
{
  uint64_t sinceResume = 0;
  const Targets& t = *targets_;
  // The viewport is always the whole image's: a region is cut out by the scissor alone, so its
  // pixels are drawn exactly as in the whole image.
  cmd.setViewport(0, vk::Viewport{0.0f, 0.0f, float(t.width), float(t.height), 0.0f, 1.0f});
  cmd.setScissor(0, area);
  // The sample at offset o from the pixels' centres is where the centres see the image moved by -o.
  const float jitterX = -2.0f * sample.offset.x / float(t.width), jitterY = -2.0f * sample.offset.y / float(t.height);
  std::optional<vk::CullModeFlags> cull;
  std::optional<vk::FrontFace> front;
  std::optional<uint32_t> boundSet, boundMesh;
  for (size_t g = 0; g < pipes.size(); ++g) {
    // Each group's pipeline; the bound sets and the cull mode stay (one pipeline layout).
    cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, pipes[g]);
    for (uint32_t i : groups_[g].instances) {
      const uint32_t mesh = scene_->instanceMesh[i];
      const GpuMesh& m = scene_->meshes[mesh];
      if (m.indexCount == 0) continue;
      if (boundMesh != mesh) {
        if (pulled)
          cmd.bindDescriptorSets(vk::PipelineBindPoint::eGraphics, *pipelineLayout_, 2, *meshSets_[meshSet_[mesh]], {});
        else
          bindStreams(cmd, *scene_, m);
      }
      boundMesh = mesh;
      if (boundSet != instanceMaterialSet_[i])
        cmd.bindDescriptorSets(vk::PipelineBindPoint::eGraphics, *pipelineLayout_, 1, *materialSets_[instanceMaterialSet_[i]],
                               {});
      boundSet = instanceMaterialSet_[i];
      const vk::CullModeFlags want = scene_->instanceDoubleSided[i] ? vk::CullModeFlagBits::eNone : vk::CullModeFlagBits::eBack;
      if (cull != want) cmd.setCullMode(want);
      cull = want;
      // A mirroring transform turns the winding (glTF: the determinant's sign picks the front faces).
      const vk::FrontFace face = scene_->instanceMirrored[i] ? vk::FrontFace::eClockwise : vk::FrontFace::eCounterClockwise;
      if (front != face) cmd.setFrontFace(face);
      front = face;
      // Dynamic offsets in binding order: the instance, then its parameter set.
      const uint32_t offsets[] = {uint32_t(i * scene_->instanceStride), uint32_t(i * scene_->paramStride)};
      cmd.bindDescriptorSets(vk::PipelineBindPoint::eGraphics, *pipelineLayout_, 0, *descriptorSet_, offsets);
      const gpu::GpuRasterPush push{jitterX, jitterY, sample.weight};
      cmd.pushConstants<gpu::GpuRasterPush>(*pipelineLayout_, kStages, 0, push);
      if (resume && sinceResume >= trianglesPerRendering()) {
        resume();
        sinceResume = 0;
      }
      if (pulled)
        cmd.draw(m.indexCount, 1, 0, 0);
      else
        cmd.drawIndexed(m.indexCount, 1, 0, 0, 0);
      sinceResume += m.indexCount / 3;
    }
  }
}

void RasterRenderer::recordPasses(vk::CommandBuffer cmd, const std::vector<vk::Pipeline>& pipes, const RenderOptions& options,
                                  std::span<const Image* const> colors, std::span<const PassSample> passes, bool first,
                                  PassEnd end, std::span<const vk::Buffer> readbackTo, bool multisampled)
{
  Targets& t = *targets_;
  const Image& depth = multisampled ? t.msDepth : t.depth;
  using P = vk::PipelineStageFlagBits2;
  using A = vk::AccessFlagBits2;
  using L = vk::ImageLayout;
  constexpr auto kDepthStages = P::eEarlyFragmentTests | P::eLateFragmentTests;
  // The AOV pass (several targets) is not the pass the timestamps measure.
  const bool timed = colors.size() == 1 && *queryPool_;
  if (first) {
    for (const Image* color : colors)
      transitionImage(cmd, *color->image, L::eUndefined, L::eColorAttachmentOptimal, P::eNone, A::eNone,
                      P::eColorAttachmentOutput, A::eColorAttachmentWrite);
    if (multisampled)
      transitionImage(cmd, *t.msColor.image, L::eUndefined, L::eColorAttachmentOptimal, P::eNone, A::eNone,
                      P::eColorAttachmentOutput, A::eColorAttachmentWrite);
    if (timed) {
      cmd.resetQueryPool(*queryPool_, 0, 2);
      cmd.writeTimestamp2(P::eTopOfPipe, *queryPool_, 0);
    }
  }
  const bool pulled = options.variant().pullsVertices();
  const vk::Rect2D area = options.region ? vk::Rect2D{{int32_t(options.region->x0), int32_t(options.region->y0)},
                                                      {options.region->width(), options.region->height()}}
                                         : vk::Rect2D{{0, 0}, {t.width, t.height}};
  for (size_t pass = 0; pass < passes.size(); ++pass) {
    const bool clears = first && pass == 0;
    if (!clears) {
      // The next pass blends onto the last one's samples.
      const vk::MemoryBarrier2 blend{.srcStageMask = P::eColorAttachmentOutput,
                                     .srcAccessMask = A::eColorAttachmentWrite,
                                     .dstStageMask = P::eColorAttachmentOutput,
                                     .dstAccessMask = A::eColorAttachmentRead | A::eColorAttachmentWrite};
      cmd.pipelineBarrier2(vk::DependencyInfo{.memoryBarrierCount = 1, .pMemoryBarriers = &blend});
    }
    // Each pass clears the depth: its contents from the last pass are not needed.
    transitionImage(cmd, *depth.image, L::eUndefined, L::eDepthAttachmentOptimal, clears ? P::eNone : P::eLateFragmentTests,
                    clears ? A::eNone : A::eDepthStencilAttachmentWrite, kDepthStages,
                    A::eDepthStencilAttachmentRead | A::eDepthStencilAttachmentWrite, vk::ImageAspectFlagBits::eDepth);
    std::vector<vk::RenderingAttachmentInfo> attachments;
    for (const Image* color : colors)
      attachments.push_back(vk::RenderingAttachmentInfo{
        .imageView = multisampled ? *t.msColor.view : *color->view,
        .imageLayout = L::eColorAttachmentOptimal,
        // A 4x pass resolves its samples' mean into the image.
        .resolveMode = multisampled ? vk::ResolveModeFlagBits::eAverage : vk::ResolveModeFlagBits::eNone,
        .resolveImageView = multisampled ? *color->view : nullptr,
        .resolveImageLayout = L::eColorAttachmentOptimal,
        .loadOp = clears ? vk::AttachmentLoadOp::eClear : vk::AttachmentLoadOp::eLoad,
        .storeOp = multisampled ? vk::AttachmentStoreOp::eDontCare : vk::AttachmentStoreOp::eStore,
        .clearValue = vk::ClearValue{.color = vk::ClearColorValue{.uint32 = std::array<uint32_t, 4>{0u, 0u, 0u, 0u}}}});
    // A pass of more triangles than a CPU device bins at once is drawn in several renderings, each
    // going on from the last one's colour and depth.
    const bool resumes = scene_->triangleCount > trianglesPerRendering();
    vk::RenderingAttachmentInfo depthAttachment{
      .imageView = *depth.view,
      .imageLayout = L::eDepthAttachmentOptimal,
      .loadOp = vk::AttachmentLoadOp::eClear,
      .storeOp = resumes ? vk::AttachmentStoreOp::eStore : vk::AttachmentStoreOp::eDontCare,
      .clearValue = vk::ClearValue{.depthStencil = vk::ClearDepthStencilValue{1.0f, 0}}};
    if (resumes)
      for (vk::RenderingAttachmentInfo& a : attachments)
        a.storeOp = vk::AttachmentStoreOp::eStore;
    const vk::RenderingInfo rendering{.renderArea = area,
                                      .layerCount = 1,
                                      .colorAttachmentCount = uint32_t(attachments.size()),
                                      .pColorAttachments = attachments.data(),
                                      .pDepthAttachment = &depthAttachment};
    cmd.beginRendering(rendering);
    const auto resume = [&] {
      cmd.endRendering();
      const vk::MemoryBarrier2 onward{.srcStageMask = P::eColorAttachmentOutput | kDepthStages,
                                      .srcAccessMask = A::eColorAttachmentWrite | A::eDepthStencilAttachmentWrite,
                                      .dstStageMask = P::eColorAttachmentOutput | kDepthStages,
                                      .dstAccessMask = A::eColorAttachmentRead | A::eColorAttachmentWrite |
                                                       A::eDepthStencilAttachmentRead | A::eDepthStencilAttachmentWrite};
      cmd.pipelineBarrier2(vk::DependencyInfo{.memoryBarrierCount = 1, .pMemoryBarriers = &onward});
      for (vk::RenderingAttachmentInfo& a : attachments)
        a.loadOp = vk::AttachmentLoadOp::eLoad;
      depthAttachment.loadOp = vk::AttachmentLoadOp::eLoad;
      cmd.beginRendering(rendering);
    };
    recordDraws(cmd, pipes, pulled, passes[pass], area, resumes ? std::function<void()>(resume) : std::function<void()>());
    cmd.endRendering();
  }
  if (end == PassEnd::More) return;
  if (timed) cmd.writeTimestamp2(P::eColorAttachmentOutput, *queryPool_, 1);
  for (size_t k = 0; k < colors.size(); ++k) {
    const Image& color = *colors[k];
    if (end == PassEnd::Copy) {
      transitionImage(cmd, *color.image, L::eColorAttachmentOptimal, L::eTransferSrcOptimal, P::eColorAttachmentOutput,
                      A::eColorAttachmentWrite, P::eCopy, A::eTransferRead);
      cmd.copyImageToBuffer(*color.image, L::eTransferSrcOptimal, readbackTo[k],
                            vk::BufferImageCopy{.bufferOffset = 0,
                                                .bufferRowLength = 0,
                                                .bufferImageHeight = 0,
                                                .imageSubresource = {vk::ImageAspectFlagBits::eColor, 0, 0, 1},
                                                .imageOffset = {0, 0, 0},
                                                .imageExtent = {t.width, t.height, 1}});
    } else if (end == PassEnd::HostRead) {
      // The host reads a linear image in the General layout.
      transitionImage(cmd, *color.image, L::eColorAttachmentOptimal, L::eGeneral, P::eColorAttachmentOutput,
                      A::eColorAttachmentWrite, P::eHost, A::eHostRead);
    }
  }
  if (end == PassEnd::Copy) {
    const vk::MemoryBarrier2 toHost{
      .srcStageMask = P::eCopy, .srcAccessMask = A::eTransferWrite, .dstStageMask = P::eHost, .dstAccessMask = A::eHostRead};
    cmd.pipelineBarrier2(vk::DependencyInfo{.memoryBarrierCount = 1, .pMemoryBarriers = &toHost});
  }
}

AovImage RasterRenderer::renderAovs(const Camera& camera, const RenderOptions& options, std::vector<PassSample> samples)
{
  // The ids' target does not blend, the others do.
  if (!ctx_.independentBlend())
    throw Error("--aov on the raster path needs the device's independentBlend feature, which " + ctx_.deviceInfo().name +
                " does not have; use --renderer ray");
  // The Phong variant's vertex stage passes the surface on unlit, at the render's interpolation.
  const Variant variant{Shading::Phong, options.interpolation, Output::Radiance, options.nativeMath};
  const std::vector<vk::Pipeline> pipes = pipelines(variant, kAovFormats[0], true, camera, true);
  // The ids are the last pass's: the sample nearest the pixels' centres goes last.
  std::stable_sort(samples.begin(), samples.end(),
                   [](const PassSample& a, const PassSample& b) { return glm::length(a.offset) > glm::length(b.offset); });
  const uint32_t w = targets_->width, h = targets_->height;
  std::vector<Image> images;
  std::vector<Buffer> buffers;
  for (vk::Format f : kAovFormats) {
    images.push_back(
      createImage(ctx_, {w, h}, f, vk::ImageUsageFlagBits::eColorAttachment | vk::ImageUsageFlagBits::eTransferSrc));
    buffers.push_back(
      createBuffer(ctx_, vk::DeviceSize(w) * h * texelSize(f), vk::BufferUsageFlagBits::eTransferDst, MemoryUse::Readback));
  }
  std::vector<const Image*> colors;
  std::vector<vk::Buffer> readback;
  for (size_t k = 0; k < images.size(); ++k) {
    colors.push_back(&images[k]);
    readback.push_back(*buffers[k].buffer);
  }
  submitPasses(pipes, options, colors, samples, PassEnd::Copy, readback, false);
  AovImage out;
  out.width = w;
  out.height = h;
  const size_t n = size_t(w) * h;
  for (auto [k, target] : {std::pair{0, &out.positionDepth}, std::pair{1, &out.normalU}, std::pair{2, &out.albedoV}}) {
    invalidateForHost(ctx_, buffers[size_t(k)]);
    const auto* v = static_cast<const glm::vec4*>(buffers[size_t(k)].mapped);
    target->assign(v, v + n);
  }
  invalidateForHost(ctx_, buffers[3]);
  const auto* ids = static_cast<const glm::uvec2*>(buffers[3].mapped);
  out.ids.assign(ids, ids + n);
  return out;
}

std::optional<double> RasterRenderer::readTimestamps() const
{
  if (!*queryPool_) return std::nullopt;
  const auto [result, stamps] = queryPool_.getResults<uint64_t>(0, 2, 2 * sizeof(uint64_t), sizeof(uint64_t),
                                                                vk::QueryResultFlagBits::e64 | vk::QueryResultFlagBits::eWait);
  if (result != vk::Result::eSuccess) return std::nullopt;
  return double(stamps[1] - stamps[0]) * *ctx_.timestampPeriod() * 1e-6;
}

namespace {

// The rows of `region` of a width-wide image of `v`'s elements, `per` to a pixel.
template <typename Vector>
void cropRows(Vector& v, uint32_t width, const PixelRegion& region, size_t per)
{
  if (v.empty()) return;
  Vector cut(size_t(region.width()) * region.height() * per);
  for (uint32_t y = 0; y < region.height(); ++y)
    std::copy_n(v.begin() + ptrdiff_t((size_t(region.y0 + y) * width + region.x0) * per), size_t(region.width()) * per,
                cut.begin() + ptrdiff_t(size_t(y) * region.width() * per));
  v = std::move(cut);
}

void cropTo(RenderedImage& image, const PixelRegion& region)
{
  cropRows(image.rgba, image.width, region, 4);
  cropRows(image.rgbaHalf, image.width, region, 4);
  AovImage& a = image.aovs;
  for (auto* layer : {&a.positionDepth, &a.normalU, &a.albedoV})
    cropRows(*layer, a.width, region, 1);
  cropRows(a.ids, a.width, region, 1);
  if (a.width) a.width = region.width(), a.height = region.height();
  image.width = region.width();
  image.height = region.height();
}

}  // namespace

RenderedImage RasterRenderer::render(const Camera& camera, const RenderOptions& options)
{
  if (!scene_) throw Error("RasterRenderer: no scene set");
  checkSampling(options.samplesPerPixel, options.filter);
  if (const auto& r = options.region; r && (r->x1 > options.width || r->y1 > options.height || r->x0 >= r->x1 || r->y0 >= r->y1))
    throw Error("RasterRenderer::render: the region is empty or outside the image");
  const ImagePasses passes = imagePasses(options);
  const std::vector<vk::Pipeline> pipes = imagePipelines(options, passes, camera);
  ensureTargets(options.width, options.height, passes.format, false, passes.multisampled);
  Targets& t = *targets_;
  writeFrameConstants(camera, options);
  ctx_.setActivity("rendering with model " + model_->file);
  loops_.clear();
  auto submit = [&](const Image& color, PassEnd end, vk::Buffer readbackTo) {
    const Image* colors[] = {&color};
    submitPasses(pipes, options, colors, passes.samples, end, std::span(&readbackTo, 1), passes.multisampled);
    loops_.check(*model_, options.shading == Shading::Phong ? LoopReport::Invocation{"fragment", "fragments"}
                                                            : LoopReport::Invocation{"vertex", "vertices"});
  };

  RenderedImage out;
  out.width = t.width;
  out.height = t.height;
  size_t count = size_t(t.width) * t.height * 4;
  const bool half = t.format != vk::Format::eR32G32B32A32Sfloat;
  half ? out.rgbaHalf.resize(count) : out.rgba.resize(count);  // HostVector: not zeroed
  void* pixels = half ? static_cast<void*>(out.rgbaHalf.data()) : static_cast<void*>(out.rgba.data());
  const size_t bytes = count * (half ? sizeof(uint16_t) : sizeof(float));
  // Into the returned vectors themselves where the device can import host memory: a CPU device
  // draws into them (a linear image over them), others copy the image into them. Elsewhere the
  // image is copied into a readback buffer, and that into the vectors.
  const vk::Extent2D extent{t.width, t.height};
  using F = vk::FormatFeatureFlagBits;
  if (const auto drawn = importHostImage(ctx_, pixels, extent, t.format, vk::ImageUsageFlagBits::eColorAttachment,
                                         passes.accumulate ? F::eColorAttachmentBlend : F::eColorAttachment)) {
    submit(*drawn, PassEnd::HostRead, nullptr);
  } else {
    ensureTargets(options.width, options.height, passes.format, true, passes.multisampled);
    const std::optional<Buffer> imported = importHostMemory(ctx_, pixels, bytes, vk::BufferUsageFlagBits::eTransferDst);
    if (!imported && !*t.readback.buffer)
      t.readback = createBuffer(ctx_, bytes, vk::BufferUsageFlagBits::eTransferDst, MemoryUse::Readback);
    submit(t.color, PassEnd::Copy, imported ? *imported->buffer : *t.readback.buffer);
    if (!imported) {
      invalidateForHost(ctx_, t.readback);
      std::memcpy(pixels, t.readback.mapped, bytes);
    }
  }

  // The AOVs take the supersampling passes' samples (a multisampled image too).
  if (options.aovs) out.aovs = renderAovs(camera, options, passSamples(options.samplesPerPixel, options.filter, options.seed));
  if (options.region) {
    cropTo(out, *options.region);
    count = size_t(out.width) * out.height * 4;
  }
  std::vector<float>* nonFiniteLayer = has(options.aovs, Aov::NonFinite) ? &out.aovs.nonFinite : nullptr;
  if (nonFiniteLayer) nonFiniteLayer->assign(size_t(out.width) * out.height, 0.0f);

  // Pixels whose lighting had a non-finite value replaced carry SL_ALPHA_NONFINITE in their alpha:
  // count them and keep their coverage. Anti-aliased pixels' sums may be slightly negative
  // (Mitchell's lobes), or beyond float's range: clamped to [0, max], coverage to [0, 1], as the ray
  // tracer does.
  // One pass (one sample, or a 4x pass whose resolve averaged its samples' 1 + flag): alpha above 1
  // is flagged, and coverage the share of 1 + SL_ALPHA_NONFINITE.
  constexpr float kFlagged = 1.0f + float(SL_ALPHA_NONFINITE);
  if (!half) {
    const bool accumulated = passes.accumulate;
    for (size_t i = 0; i < count; i += 4) {
      float* px = &out.rgba[i];
      const bool flagged = accumulated ? px[3] >= float(SL_ALPHA_NONFINITE) - 4.0f : px[3] > 1.0f;
      if (flagged) {
        px[3] = accumulated ? px[3] - float(SL_ALPHA_NONFINITE) * std::floor((px[3] + 4.0f) / float(SL_ALPHA_NONFINITE))
                            : std::min(1.0f, px[3] / kFlagged);
        ++out.nonFiniteCount;
        if (nonFiniteLayer) (*nonFiniteLayer)[i / 4] = 1.0f;
      }
      if (!accumulated) continue;
      for (int k = 0; k < 3; ++k)
        px[k] = std::isfinite(px[k]) ? std::max(px[k], 0.0f) : 0.0f;
      px[3] = std::clamp(px[3], 0.0f, 1.0f);
    }
  } else {
    // Radiance above half's range became Inf in the target: clamp it to the largest finite half.
    // A pixel is four halves in a uint64; most have no all-ones exponent and no flag, which one
    // test per pixel finds (a 16-bit lane of (p & E) ^ E is zero where the exponent is all ones).
    // Half targets never accumulate. Positive halves order as their bits.
    const uint16_t one = glm::packHalf1x16(1.0f);
    constexpr uint64_t E = 0x7c007c007c007c00ull, kLow = 0x0001000100010001ull, kHigh = 0x8000800080008000ull;
    uint16_t* h = out.rgbaHalf.data();
    for (size_t p = 0; p < count; p += 4) {
      uint64_t v;
      std::memcpy(&v, h + p, sizeof(v));
      const uint64_t x = (v & E) ^ E;
      if (!((x - kLow) & ~x & kHigh) && h[p + 3] <= one) continue;
      for (size_t c = p; c < p + 4; ++c)
        if ((h[c] & 0x7c00u) == 0x7c00u) h[c] = (h[c] & 0x03ffu) ? 0 : uint16_t((h[c] & 0x8000u) | 0x7bffu);
      if (h[p + 3] > one && h[p + 3] < 0x7c00u) {
        h[p + 3] = glm::packHalf1x16(std::min(1.0f, glm::unpackHalf1x16(h[p + 3]) / kFlagged));
        ++out.nonFiniteCount;
        if (nonFiniteLayer) (*nonFiniteLayer)[p / 4] = 1.0f;
      }
    }
  }
  out.gpuMilliseconds = readTimestamps();
  return out;
}

void RasterRenderer::prepareFrameLoop(const Camera& camera, const RenderOptions& options)
{
  if (!scene_) throw Error("RasterRenderer: no scene set");
  const ImagePasses passes = imagePasses(options);
  const std::vector<vk::Pipeline> pipes = imagePipelines(options, passes, camera);
  ensureTargets(options.width, options.height, passes.format, true, passes.multisampled);
  writeFrameConstants(camera, options);
  loops_.clear();
  loop_.reset();
  auto loop = std::make_unique<FrameLoop>();
  loop->pool = vk::raii::CommandPool(ctx_.device(), vk::CommandPoolCreateInfo{.queueFamilyIndex = ctx_.queueFamily()});
  loop->commands = std::move(vk::raii::CommandBuffers(
    ctx_.device(), vk::CommandBufferAllocateInfo{
                     .commandPool = *loop->pool, .level = vk::CommandBufferLevel::ePrimary, .commandBufferCount = 1})[0]);
  loop->fence = vk::raii::Fence(ctx_.device(), vk::FenceCreateInfo{});
  loop->commands.begin(vk::CommandBufferBeginInfo{});
  const Image* colors[] = {&targets_->color};
  recordPasses(*loop->commands, pipes, options, colors, passes.samples, true, PassEnd::None, {}, passes.multisampled);
  loop->commands.end();
  loop_ = std::move(loop);
}

FrameTiming RasterRenderer::submitFrame()
{
  if (!loop_) throw Error("RasterRenderer::submitFrame before prepareFrameLoop");
  const auto start = std::chrono::steady_clock::now();
  const vk::CommandBufferSubmitInfo cmdInfo{.commandBuffer = *loop_->commands};
  ctx_.queue().submit2(vk::SubmitInfo2{.commandBufferInfoCount = 1, .pCommandBufferInfos = &cmdInfo}, *loop_->fence);
  ctx_.waitFor(loop_->fence);
  ctx_.device().resetFences(*loop_->fence);
  FrameTiming timing;
  timing.cpuMilliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  timing.gpuMilliseconds = readTimestamps();
  loops_.check(*model_, {"fragment or vertex", "fragments or vertices"});
  return timing;
}

glm::vec4 RenderedImage::at(uint32_t x, uint32_t y) const
{
  const size_t i = (size_t(y) * width + x) * 4;
  if (!rgba.empty()) return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
  return {glm::unpackHalf1x16(rgbaHalf[i]), glm::unpackHalf1x16(rgbaHalf[i + 1]), glm::unpackHalf1x16(rgbaHalf[i + 2]),
          glm::unpackHalf1x16(rgbaHalf[i + 3])};
}

}  // namespace shadelab
