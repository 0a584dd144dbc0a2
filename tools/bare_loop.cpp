// shadelab_bare_loop: the "bare driver" baselines shadelab's overhead is measured against
// (docs/bench.md). Raw Vulkan-Hpp, no RasterRenderer, no Context (its layout transitions are
// vk/resources.h's transitionImage, one barrier each):
//   frames blinn-phong|null|fullscreen [-W W -H H] [--frames N] [--msaa 1|4]
//     the default scene's geometry lit per pixel by a hand-written Blinn-Phong (its two lights
//     baked in), the same geometry with a trivial fragment shader, or one full-screen triangle;
//     one command buffer recorded once and replayed, median frame times printed. --msaa 4 draws
//     into 4-sample colour and depth targets resolved (average) into the single-sample image: the
//     cost MSAA would have against --spp's passes (docs/sampling.md).
//   clear-exr OUT.exr [-W W -H H]
//     creates the device, clears an RGBA16F image, reads it back and writes the half EXR the way
//     `shadelab render` does (same writer, ZIP level 1): the floor of the whole render process.
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <vulkan/vulkan_raii.hpp>

#include "image/exr.h"
#include "scene/builtin.h"
#include "shader/compiler.h"
#include "vk/resources.h"

namespace {

using shadelab::transitionImage;
using Clock = std::chrono::steady_clock;
constexpr vk::Format kColor = vk::Format::eR16G16B16A16Sfloat, kDepth = vk::Format::eD32Sfloat;

struct Device {
  vk::raii::Context context;
  vk::raii::Instance instance{nullptr};
  vk::raii::PhysicalDevice physical{nullptr};
  uint32_t family = 0;
  vk::raii::Device device{nullptr};
  vk::raii::Queue queue{nullptr};
};

Device createDevice()
{
  Device d;
  const vk::ApplicationInfo app{.pApplicationName = "shadelab_bare_loop", .apiVersion = VK_API_VERSION_1_3};
  d.instance = vk::raii::Instance(d.context, vk::InstanceCreateInfo{.pApplicationInfo = &app});
  d.physical = std::move(vk::raii::PhysicalDevices(d.instance).front());
  const auto families = d.physical.getQueueFamilyProperties();
  while (!(families[d.family].queueFlags & vk::QueueFlagBits::eGraphics))
    ++d.family;
  const float priority = 1.0f;
  const vk::DeviceQueueCreateInfo queue{.queueFamilyIndex = d.family, .queueCount = 1, .pQueuePriorities = &priority};
  vk::PhysicalDeviceVulkan13Features features13{.synchronization2 = VK_TRUE, .dynamicRendering = VK_TRUE};
  d.device = vk::raii::Device(d.physical,
                              vk::DeviceCreateInfo{.pNext = &features13, .queueCreateInfoCount = 1, .pQueueCreateInfos = &queue});
  d.queue = vk::raii::Queue(d.device, d.family, 0);
  return d;
}

uint32_t memoryType(const Device& d, uint32_t bits, vk::MemoryPropertyFlags want)
{
  const auto props = d.physical.getMemoryProperties();
  for (uint32_t i = 0; i < props.memoryTypeCount; ++i)
    if ((bits & (1u << i)) && (props.memoryTypes[i].propertyFlags & want) == want) return i;
  throw std::runtime_error("no memory type");
}

// Host-visible buffers throughout: on lavapipe all memory is host memory, so staging would only
// add copies the measurement does not want.
struct HostBuffer {
  vk::raii::Buffer buffer{nullptr};
  vk::raii::DeviceMemory memory{nullptr};
  void* mapped = nullptr;
};

HostBuffer hostBuffer(const Device& d, vk::DeviceSize size, vk::BufferUsageFlags usage, const void* data = nullptr)
{
  HostBuffer b;
  b.buffer = vk::raii::Buffer(d.device, vk::BufferCreateInfo{.size = size, .usage = usage});
  const auto req = b.buffer.getMemoryRequirements();
  b.memory = vk::raii::DeviceMemory(
    d.device, vk::MemoryAllocateInfo{
                .allocationSize = req.size,
                .memoryTypeIndex = memoryType(
                  d, req.memoryTypeBits, vk::MemoryPropertyFlagBits::eHostVisible | vk::MemoryPropertyFlagBits::eHostCoherent)});
  b.buffer.bindMemory(*b.memory, 0);
  b.mapped = b.memory.mapMemory(0, size);
  if (data) std::memcpy(b.mapped, data, size);
  return b;
}

struct Target {
  vk::raii::Image image{nullptr};
  vk::raii::DeviceMemory memory{nullptr};
  vk::raii::ImageView view{nullptr};
};

// A command pool of the queue's family and one primary command buffer from it.
struct Commands {
  vk::raii::CommandPool pool;
  vk::raii::CommandBuffer cmd;
};
Commands commands(const Device& d)
{
  vk::raii::CommandPool pool(d.device, vk::CommandPoolCreateInfo{.queueFamilyIndex = d.family});
  vk::raii::CommandBuffer cmd = std::move(vk::raii::CommandBuffers(
    d.device,
    vk::CommandBufferAllocateInfo{.commandPool = *pool, .level = vk::CommandBufferLevel::ePrimary, .commandBufferCount = 1})[0]);
  return {std::move(pool), std::move(cmd)};
}

Target target(const Device& d, uint32_t w, uint32_t h, vk::Format format, vk::ImageUsageFlags usage, vk::ImageAspectFlags aspect,
              vk::SampleCountFlagBits samples = vk::SampleCountFlagBits::e1)
{
  Target t;
  t.image = vk::raii::Image(d.device, vk::ImageCreateInfo{.imageType = vk::ImageType::e2D,
                                                          .format = format,
                                                          .extent = {w, h, 1},
                                                          .mipLevels = 1,
                                                          .arrayLayers = 1,
                                                          .samples = samples,
                                                          .tiling = vk::ImageTiling::eOptimal,
                                                          .usage = usage});
  const auto req = t.image.getMemoryRequirements();
  t.memory = vk::raii::DeviceMemory(
    d.device,
    vk::MemoryAllocateInfo{.allocationSize = req.size,
                           .memoryTypeIndex = memoryType(d, req.memoryTypeBits, vk::MemoryPropertyFlagBits::eDeviceLocal)});
  t.image.bindMemory(*t.memory, 0);
  t.view = vk::raii::ImageView(
    d.device,
    vk::ImageViewCreateInfo{
      .image = *t.image, .viewType = vk::ImageViewType::e2D, .format = format, .subresourceRange = {aspect, 0, 1, 0, 1}});
  return t;
}

vk::raii::ShaderModule module(const Device& d, const char* name, const std::string& glsl, shadelab::ShaderStage stage)
{
  const shadelab::CompileResult r = shadelab::compileGlsl({name, glsl}, stage);
  if (!r.ok()) throw std::runtime_error(r.errorText());
  return vk::raii::ShaderModule(d.device, vk::ShaderModuleCreateInfo{.codeSize = r.spirv.size() * 4, .pCode = r.spirv.data()});
}

// The instances of the default scene are translations only, so the object normal is the world one.
const char* kMeshVert = R"(#version 460
layout(push_constant) uniform Push { mat4 worldToClip; vec4 offset; vec4 color; } pc;
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 0) out vec3 vWorld;
layout(location = 1) out vec3 vNormal;
void main() {
  vWorld = inPosition + pc.offset.xyz;
  vNormal = inNormal;
  gl_Position = pc.worldToClip * vec4(vWorld, 1.0);
})";

// The default scene's lights (scene/builtin.cpp) and Blinn-Phong's defaults, normalised lobe.
const char* kBlinnPhongFrag = R"(#version 460
layout(push_constant) uniform Push { mat4 worldToClip; vec4 offset; vec4 color; } pc;
layout(location = 0) in vec3 vWorld;
layout(location = 1) in vec3 vNormal;
layout(location = 0) out vec4 outColor;
const float pi = 3.14159265;
vec3 brdf(vec3 L, vec3 V, vec3 N) {
  float NdotH = max(dot(N, normalize(L + V)), 0.0);
  return pc.color.rgb / pi + vec3(0.04) * pow(NdotH, 100.0) * (108.0 / (8.0 * pi));
}
void main() {
  vec3 N = normalize(vNormal);
  vec3 V = normalize(vec3(0.0, 0.0, 6.0) - vWorld);
  vec3 sum = pc.color.rgb * 0.05;
  vec3 d = vec3(-3.0, 4.0, 5.0) - vWorld;
  float d2 = dot(d, d);
  vec3 L = d * inversesqrt(d2);
  sum += brdf(L, V, N) * vec3(1.0, 0.97, 0.92) * (60.0 / d2) * max(dot(N, L), 0.0);
  L = -normalize(vec3(1.0, -0.5, -1.0));
  sum += brdf(L, V, N) * vec3(0.85, 0.9, 1.0) * 0.6 * max(dot(N, L), 0.0);
  outColor = vec4(sum, 1.0);
})";

const char* kNullFrag = R"(#version 460
layout(location = 1) in vec3 vNormal;
layout(location = 0) out vec4 outColor;
void main() { outColor = vec4(vNormal * 0.5 + 0.5, 1.0); })";

const char* kFullscreenVert = R"(#version 460
void main() { gl_Position = vec4(vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2) * 2.0 - 1.0, 0.5, 1.0); })";

const char* kConstantFrag = R"(#version 460
layout(location = 0) out vec4 outColor;
void main() { outColor = vec4(0.18, 0.18, 0.18, 1.0); })";

struct Push {
  glm::mat4 worldToClip;
  glm::vec4 offset, color;
};

double median(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

int runFrames(const std::string& mode, uint32_t w, uint32_t h, uint32_t frames, uint32_t msaa)
{
  if (msaa != 1 && msaa != 4) throw std::runtime_error("--msaa " + std::to_string(msaa) + ": expected 1 or 4");
  const auto samples = msaa == 4 ? vk::SampleCountFlagBits::e4 : vk::SampleCountFlagBits::e1;
  const bool fullscreen = mode == "fullscreen";
  if (!fullscreen && mode != "blinn-phong" && mode != "null")
    throw std::runtime_error("mode " + mode + ": expected blinn-phong, null or fullscreen");
  Device d = createDevice();
  const shadelab::Scene scene = shadelab::makeDefaultScene();
  std::vector<glm::vec3> interleaved;  // position, normal
  std::vector<uint32_t> indices;
  std::vector<std::pair<uint32_t, uint32_t>> ranges;  // first index, base vertex
  for (const shadelab::Mesh& m : scene.meshes) {
    ranges.emplace_back(uint32_t(indices.size()), uint32_t(interleaved.size() / 2));
    for (size_t i = 0; i < m.vertexCount(); ++i) {
      interleaved.push_back(m.positions[i]);
      interleaved.push_back(m.normals[i]);
    }
    indices.insert(indices.end(), m.indices.begin(), m.indices.end());
  }
  HostBuffer vb =
    hostBuffer(d, interleaved.size() * sizeof(glm::vec3), vk::BufferUsageFlagBits::eVertexBuffer, interleaved.data());
  HostBuffer ib = hostBuffer(d, indices.size() * 4, vk::BufferUsageFlagBits::eIndexBuffer, indices.data());

  Target color = target(d, w, h, kColor, vk::ImageUsageFlagBits::eColorAttachment, vk::ImageAspectFlagBits::eColor);
  Target depth =
    target(d, w, h, kDepth, vk::ImageUsageFlagBits::eDepthStencilAttachment, vk::ImageAspectFlagBits::eDepth, samples);
  std::optional<Target> multisampled;  // --msaa 4: drawn here, resolved into `color`
  if (msaa > 1)
    multisampled = target(d, w, h, kColor, vk::ImageUsageFlagBits::eColorAttachment, vk::ImageAspectFlagBits::eColor, samples);

  const vk::PushConstantRange pushRange{
    .stageFlags = vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment, .offset = 0, .size = sizeof(Push)};
  vk::raii::PipelineLayout layout(d.device,
                                  vk::PipelineLayoutCreateInfo{.pushConstantRangeCount = 1, .pPushConstantRanges = &pushRange});
  using SS = shadelab::ShaderStage;
  vk::raii::ShaderModule vert = module(d, "vert", fullscreen ? kFullscreenVert : kMeshVert, SS::Vertex);
  vk::raii::ShaderModule frag = module(d, "frag",
                                       fullscreen       ? kConstantFrag
                                       : mode == "null" ? kNullFrag
                                                        : kBlinnPhongFrag,
                                       SS::Fragment);
  const vk::PipelineShaderStageCreateInfo stages[] = {
    {.stage = vk::ShaderStageFlagBits::eVertex, .module = *vert, .pName = "main"},
    {.stage = vk::ShaderStageFlagBits::eFragment, .module = *frag, .pName = "main"}};
  const vk::VertexInputBindingDescription binding{.binding = 0, .stride = 2 * sizeof(glm::vec3)};
  const vk::VertexInputAttributeDescription attributes[] = {{0, 0, vk::Format::eR32G32B32Sfloat, 0},
                                                            {1, 0, vk::Format::eR32G32B32Sfloat, sizeof(glm::vec3)}};
  const vk::PipelineVertexInputStateCreateInfo vertexInput{.vertexBindingDescriptionCount = fullscreen ? 0u : 1u,
                                                           .pVertexBindingDescriptions = &binding,
                                                           .vertexAttributeDescriptionCount = fullscreen ? 0u : 2u,
                                                           .pVertexAttributeDescriptions = attributes};
  const vk::PipelineInputAssemblyStateCreateInfo inputAssembly{.topology = vk::PrimitiveTopology::eTriangleList};
  const vk::Viewport viewport{0.0f, 0.0f, float(w), float(h), 0.0f, 1.0f};
  const vk::Rect2D scissor{{0, 0}, {w, h}};
  const vk::PipelineViewportStateCreateInfo viewportState{
    .viewportCount = 1, .pViewports = &viewport, .scissorCount = 1, .pScissors = &scissor};
  const vk::PipelineRasterizationStateCreateInfo raster{
    .polygonMode = vk::PolygonMode::eFill,
    .cullMode = fullscreen ? vk::CullModeFlagBits::eNone : vk::CullModeFlagBits::eBack,
    .frontFace = vk::FrontFace::eCounterClockwise,
    .lineWidth = 1.0f};
  const vk::PipelineMultisampleStateCreateInfo multisample{.rasterizationSamples = samples};
  const vk::PipelineDepthStencilStateCreateInfo depthState{
    .depthTestEnable = VK_TRUE, .depthWriteEnable = VK_TRUE, .depthCompareOp = vk::CompareOp::eLess};
  const vk::PipelineColorBlendAttachmentState blendAttachment{.colorWriteMask =
                                                                vk::ColorComponentFlagBits::eR | vk::ColorComponentFlagBits::eG |
                                                                vk::ColorComponentFlagBits::eB | vk::ColorComponentFlagBits::eA};
  const vk::PipelineColorBlendStateCreateInfo blend{.attachmentCount = 1, .pAttachments = &blendAttachment};
  const vk::PipelineRenderingCreateInfo rendering{
    .colorAttachmentCount = 1, .pColorAttachmentFormats = &kColor, .depthAttachmentFormat = kDepth};
  vk::raii::Pipeline pipeline(d.device, nullptr,
                              vk::GraphicsPipelineCreateInfo{.pNext = &rendering,
                                                             .stageCount = 2,
                                                             .pStages = stages,
                                                             .pVertexInputState = &vertexInput,
                                                             .pInputAssemblyState = &inputAssembly,
                                                             .pViewportState = &viewportState,
                                                             .pRasterizationState = &raster,
                                                             .pMultisampleState = &multisample,
                                                             .pDepthStencilState = &depthState,
                                                             .pColorBlendState = &blend,
                                                             .layout = *layout});
  vk::raii::QueryPool queries(d.device, vk::QueryPoolCreateInfo{.queryType = vk::QueryType::eTimestamp, .queryCount = 2});

  // The camera of the default scene, Vulkan clip space (y down, depth 0..1).
  glm::mat4 projection = glm::perspectiveRH_ZO(glm::radians(45.0f), float(w) / float(h), 0.1f, 100.0f);
  projection[1][1] *= -1.0f;
  const glm::mat4 worldToClip = projection * glm::lookAt(glm::vec3(0, 0, 6), glm::vec3(0), glm::vec3(0, 1, 0));

  auto [pool, cmd] = commands(d);
  using P = vk::PipelineStageFlagBits2;
  using A = vk::AccessFlagBits2;
  cmd.begin(vk::CommandBufferBeginInfo{});
  transitionImage(*cmd, *color.image, vk::ImageLayout::eUndefined, vk::ImageLayout::eColorAttachmentOptimal, P::eNone, A::eNone,
                  P::eColorAttachmentOutput, A::eColorAttachmentWrite);
  if (multisampled)
    transitionImage(*cmd, *multisampled->image, vk::ImageLayout::eUndefined, vk::ImageLayout::eColorAttachmentOptimal, P::eNone,
                    A::eNone, P::eColorAttachmentOutput, A::eColorAttachmentWrite);
  transitionImage(*cmd, *depth.image, vk::ImageLayout::eUndefined, vk::ImageLayout::eDepthAttachmentOptimal, P::eNone, A::eNone,
                  P::eEarlyFragmentTests | P::eLateFragmentTests, A::eDepthStencilAttachmentWrite,
                  vk::ImageAspectFlagBits::eDepth);
  cmd.resetQueryPool(*queries, 0, 2);
  cmd.writeTimestamp2(P::eTopOfPipe, *queries, 0);
  const vk::RenderingAttachmentInfo colorAttachment{
    .imageView = multisampled ? *multisampled->view : *color.view,
    .imageLayout = vk::ImageLayout::eColorAttachmentOptimal,
    .resolveMode = multisampled ? vk::ResolveModeFlagBits::eAverage : vk::ResolveModeFlagBits::eNone,
    .resolveImageView = multisampled ? *color.view : nullptr,
    .resolveImageLayout = vk::ImageLayout::eColorAttachmentOptimal,
    .loadOp = vk::AttachmentLoadOp::eClear,
    .storeOp = multisampled ? vk::AttachmentStoreOp::eDontCare : vk::AttachmentStoreOp::eStore,
    .clearValue = vk::ClearValue{.color = vk::ClearColorValue{std::array<float, 4>{0, 0, 0, 0}}}};
  const vk::RenderingAttachmentInfo depthAttachment{
    .imageView = *depth.view,
    .imageLayout = vk::ImageLayout::eDepthAttachmentOptimal,
    .loadOp = vk::AttachmentLoadOp::eClear,
    .storeOp = vk::AttachmentStoreOp::eDontCare,
    .clearValue = vk::ClearValue{.depthStencil = vk::ClearDepthStencilValue{1.0f, 0}}};
  cmd.beginRendering(vk::RenderingInfo{.renderArea = scissor,
                                       .layerCount = 1,
                                       .colorAttachmentCount = 1,
                                       .pColorAttachments = &colorAttachment,
                                       .pDepthAttachment = &depthAttachment});
  cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *pipeline);
  uint64_t triangles = 0;
  if (fullscreen) {
    cmd.draw(3, 1, 0, 0);
    triangles = 1;
  } else {
    cmd.bindVertexBuffers(0, *vb.buffer, vk::DeviceSize(0));
    cmd.bindIndexBuffer(*ib.buffer, 0, vk::IndexType::eUint32);
    for (const shadelab::Instance& inst : scene.instances) {
      const Push push{worldToClip, inst.transform[3], scene.materials[size_t(std::max(inst.material, 0))].baseColor};
      cmd.pushConstants<Push>(*layout, pushRange.stageFlags, 0, push);
      const uint32_t count = uint32_t(scene.meshes[inst.mesh].indices.size());
      cmd.drawIndexed(count, 1, ranges[inst.mesh].first, int32_t(ranges[inst.mesh].second), 0);
      triangles += count / 3;
    }
  }
  cmd.endRendering();
  cmd.writeTimestamp2(P::eColorAttachmentOutput, *queries, 1);
  cmd.end();

  vk::raii::Fence fence(d.device, vk::FenceCreateInfo{});
  const double period = d.physical.getProperties().limits.timestampPeriod;
  std::vector<double> cpu, gpu;
  const uint32_t warmup = 4;  // the first draw compiles (lavapipe), then three more as shadelab bench does
  for (uint32_t i = 0; i < warmup + frames; ++i) {
    const auto start = Clock::now();
    const vk::CommandBufferSubmitInfo info{.commandBuffer = *cmd};
    d.queue.submit2(vk::SubmitInfo2{.commandBufferInfoCount = 1, .pCommandBufferInfos = &info}, *fence);
    (void)d.device.waitForFences(*fence, VK_TRUE, UINT64_MAX);
    d.device.resetFences(*fence);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    const auto [result, stamps] =
      queries.getResults<uint64_t>(0, 2, 16, 8, vk::QueryResultFlagBits::e64 | vk::QueryResultFlagBits::eWait);
    if (i < warmup) continue;
    cpu.push_back(ms);
    gpu.push_back(double(stamps[1] - stamps[0]) * period * 1e-6);
  }
  std::printf("bare %s %ux%u msaa %u: %llu triangles, %u frames, median cpu %.3f ms, median gpu %.3f ms\n", mode.c_str(), w, h,
              msaa, (unsigned long long)triangles, frames, median(cpu), median(gpu));
  return 0;
}

int runClearExr(const std::string& path, uint32_t w, uint32_t h)
{
  const auto start = Clock::now();
  Device d = createDevice();
  const auto deviceDone = Clock::now();
  Target image = target(d, w, h, kColor, vk::ImageUsageFlagBits::eTransferDst | vk::ImageUsageFlagBits::eTransferSrc,
                        vk::ImageAspectFlagBits::eColor);
  HostBuffer readback = hostBuffer(d, vk::DeviceSize(w) * h * 8, vk::BufferUsageFlagBits::eTransferDst);
  auto [pool, cmd] = commands(d);
  using P = vk::PipelineStageFlagBits2;
  using A = vk::AccessFlagBits2;
  cmd.begin(vk::CommandBufferBeginInfo{.flags = vk::CommandBufferUsageFlagBits::eOneTimeSubmit});
  transitionImage(*cmd, *image.image, vk::ImageLayout::eUndefined, vk::ImageLayout::eTransferDstOptimal, P::eNone, A::eNone,
                  P::eClear, A::eTransferWrite);
  cmd.clearColorImage(*image.image, vk::ImageLayout::eTransferDstOptimal,
                      vk::ClearColorValue{std::array<float, 4>{0.18f, 0.18f, 0.18f, 1.0f}},
                      vk::ImageSubresourceRange{vk::ImageAspectFlagBits::eColor, 0, 1, 0, 1});
  transitionImage(*cmd, *image.image, vk::ImageLayout::eTransferDstOptimal, vk::ImageLayout::eTransferSrcOptimal, P::eClear,
                  A::eTransferWrite, P::eCopy, A::eTransferRead);
  cmd.copyImageToBuffer(
    *image.image, vk::ImageLayout::eTransferSrcOptimal, *readback.buffer,
    vk::BufferImageCopy{.imageSubresource = {vk::ImageAspectFlagBits::eColor, 0, 0, 1}, .imageExtent = {w, h, 1}});
  const vk::MemoryBarrier2 toHost{
    .srcStageMask = P::eCopy, .srcAccessMask = A::eTransferWrite, .dstStageMask = P::eHost, .dstAccessMask = A::eHostRead};
  cmd.pipelineBarrier2(vk::DependencyInfo{.memoryBarrierCount = 1, .pMemoryBarriers = &toHost});
  cmd.end();
  vk::raii::Fence fence(d.device, vk::FenceCreateInfo{});
  const vk::CommandBufferSubmitInfo info{.commandBuffer = *cmd};
  d.queue.submit2(vk::SubmitInfo2{.commandBufferInfoCount = 1, .pCommandBufferInfos = &info}, *fence);
  (void)d.device.waitForFences(*fence, VK_TRUE, UINT64_MAX);
  std::vector<uint16_t> half(size_t(w) * h * 4);
  std::memcpy(half.data(), readback.mapped, half.size() * 2);
  const auto readbackDone = Clock::now();
  shadelab::writeExr(path, {shadelab::ExrLayer{"", w, h, nullptr, half.data()}}, shadelab::ExrPixelType::Half, {});
  auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  std::printf("bare clear-exr %ux%u: wrote %s in %.3f s (device %.3f s, clear+readback %.3f s, exr %.3f s)\n", w, h, path.c_str(),
              seconds(start, Clock::now()), seconds(start, deviceDone), seconds(deviceDone, readbackDone),
              seconds(readbackDone, Clock::now()));
  return 0;
}

}  // namespace

int main(int argc, char** argv)
{
  // The same malloc settings as shadelab (tools/main.cpp), so that both pay the same for memory.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  std::vector<std::string> args(argv + 1, argv + argc);
  uint32_t w = 1920, h = 1080, frames = 30, msaa = 1;
  std::vector<std::string> positional;
  for (size_t i = 0; i < args.size(); ++i) {
    if ((args[i] == "-W" || args[i] == "-H" || args[i] == "--frames" || args[i] == "--msaa") && i + 1 < args.size()) {
      // Named before the value is read: the right side of `=` is evaluated first (C++17).
      uint32_t& target = args[i] == "-W" ? w : args[i] == "-H" ? h : args[i] == "--frames" ? frames : msaa;
      target = uint32_t(std::stoul(args[++i]));
    } else
      positional.push_back(args[i]);
  }
  try {
    if (positional.size() == 2 && positional[0] == "frames") return runFrames(positional[1], w, h, std::max(frames, 1u), msaa);
    if (positional.size() == 2 && positional[0] == "clear-exr") return runClearExr(positional[1], w, h);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shadelab_bare_loop: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr,
               "usage: shadelab_bare_loop frames blinn-phong|null|fullscreen [-W W -H H] [--frames N] [--msaa 1|4]\n"
               "       shadelab_bare_loop clear-exr OUT.exr [-W W -H H]\n");
  return 2;
}
