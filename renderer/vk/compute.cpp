#include "vk/compute.h"

#include <algorithm>
#include <cstring>
#include <map>

#include "error.h"

namespace shadelab {

ComputeProgram::ComputeProgram(const Context& ctx, const ComputeProgramInfo& info)
    : ctx_(&ctx),
      bindings_(info.bindings),
      pushConstantSize_(info.pushConstantSize),
      basePushOffset_(info.basePushOffset),
      localSize_(glm::max(info.localSize, glm::uvec3(1)))
{
  const auto& device = ctx.device();
  std::vector<vk::DescriptorSetLayoutBinding> layoutBindings;
  std::map<vk::DescriptorType, uint32_t> perType;
  for (const ComputeBinding& b : bindings_) {
    layoutBindings.push_back(
      {.binding = b.binding, .descriptorType = b.type, .descriptorCount = 1, .stageFlags = vk::ShaderStageFlagBits::eCompute});
    ++perType[b.type];
  }
  setLayout_ = vk::raii::DescriptorSetLayout(
    device,
    vk::DescriptorSetLayoutCreateInfo{.bindingCount = uint32_t(layoutBindings.size()), .pBindings = layoutBindings.data()});
  const vk::PushConstantRange push{.stageFlags = vk::ShaderStageFlagBits::eCompute, .offset = 0, .size = pushConstantSize_};
  layout_ =
    vk::raii::PipelineLayout(device, vk::PipelineLayoutCreateInfo{.setLayoutCount = 1,
                                                                  .pSetLayouts = &*setLayout_,
                                                                  .pushConstantRangeCount = pushConstantSize_ > 0 ? 1u : 0u,
                                                                  .pPushConstantRanges = &push});

  const vk::raii::ShaderModule module(
    device, vk::ShaderModuleCreateInfo{.codeSize = info.spirv.size_bytes(), .pCode = info.spirv.data()});
  const vk::SpecializationInfo constants = info.constants.info();
  pipeline_ = vk::raii::Pipeline(
    device, nullptr,
    vk::ComputePipelineCreateInfo{.stage = {.stage = vk::ShaderStageFlagBits::eCompute,
                                            .module = *module,
                                            .pName = "main",
                                            .pSpecializationInfo = info.constants.empty() ? nullptr : &constants},
                                  .layout = *layout_});

  if (!bindings_.empty()) {
    std::vector<vk::DescriptorPoolSize> sizes;
    for (const auto& [type, count] : perType)
      sizes.push_back({type, count});
    // The set is a vk::raii object, which frees itself: the pool must allow that.
    pool_ =
      vk::raii::DescriptorPool(device, vk::DescriptorPoolCreateInfo{.flags = vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet,
                                                                    .maxSets = 1,
                                                                    .poolSizeCount = uint32_t(sizes.size()),
                                                                    .pPoolSizes = sizes.data()});
    set_ = std::move(vk::raii::DescriptorSets(
      device, vk::DescriptorSetAllocateInfo{.descriptorPool = *pool_, .descriptorSetCount = 1, .pSetLayouts = &*setLayout_})[0]);
  }
}

void ComputeProgram::bind(uint32_t binding, const Buffer& buffer)
{
  const auto b = std::find_if(bindings_.begin(), bindings_.end(), [&](const ComputeBinding& c) { return c.binding == binding; });
  if (b == bindings_.end()) throw Error("ComputeProgram::bind: the program has no binding " + std::to_string(binding));
  const vk::DescriptorBufferInfo info{.buffer = *buffer.buffer, .offset = 0, .range = VK_WHOLE_SIZE};
  ctx_->device().updateDescriptorSets(
    vk::WriteDescriptorSet{
      .dstSet = *set_, .dstBinding = binding, .descriptorCount = 1, .descriptorType = b->type, .pBufferInfo = &info},
    {});
}

void ComputeProgram::bind(uint32_t binding, const vk::raii::BufferView& view)
{
  const auto b = std::find_if(bindings_.begin(), bindings_.end(), [&](const ComputeBinding& c) { return c.binding == binding; });
  if (b == bindings_.end()) throw Error("ComputeProgram::bind: the program has no binding " + std::to_string(binding));
  const vk::BufferView v = *view;
  ctx_->device().updateDescriptorSets(
    vk::WriteDescriptorSet{
      .dstSet = *set_, .dstBinding = binding, .descriptorCount = 1, .descriptorType = b->type, .pTexelBufferView = &v},
    {});
}

void ComputeProgram::dispatch(vk::CommandBuffer cmd, glm::uvec3 invocations, uint32_t dimensions, const void* push,
                              size_t pushSize) const
{
  if (pushSize != pushConstantSize_)
    throw Error("ComputeProgram::dispatch: " + std::to_string(pushSize) + " bytes of push constants; the program has " +
                std::to_string(pushConstantSize_));
  if (basePushOffset_ && *basePushOffset_ + dimensions * sizeof(uint32_t) > pushSize)
    throw Error("ComputeProgram::dispatch: a " + std::to_string(dimensions) + "-D base index at byte " +
                std::to_string(*basePushOffset_) + " lies outside the " + std::to_string(pushSize) + " bytes of push constants");
  if (invocations.x == 0 || invocations.y == 0 || invocations.z == 0) return;
  const glm::u64vec3 groups = (glm::u64vec3(invocations) + glm::u64vec3(localSize_) - glm::u64vec3(1)) / glm::u64vec3(localSize_);
  const bool split = glm::any(glm::greaterThan(groups, glm::u64vec3(kMaxGroupsPerDispatch)));
  if (split && !basePushOffset_)
    throw Error("ComputeProgram::dispatch: " + std::to_string(groups.x * groups.y * groups.z) +
                " workgroups need several dispatches, and the program has no base index in its push constants");

  cmd.bindPipeline(vk::PipelineBindPoint::eCompute, *pipeline_);
  if (*set_) cmd.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *layout_, 0, *set_, {});
  std::vector<std::byte> bytes(pushSize);
  if (pushSize > 0) std::memcpy(bytes.data(), push, pushSize);
  glm::u64vec3 first{0};
  for (first.z = 0; first.z < groups.z; first.z += kMaxGroupsPerDispatch)
    for (first.y = 0; first.y < groups.y; first.y += kMaxGroupsPerDispatch)
      for (first.x = 0; first.x < groups.x; first.x += kMaxGroupsPerDispatch) {
        const glm::uvec3 count(glm::min(groups - first, glm::u64vec3(kMaxGroupsPerDispatch)));
        if (basePushOffset_) {
          const glm::uvec3 base(first * glm::u64vec3(localSize_));
          std::memcpy(bytes.data() + *basePushOffset_, &base, dimensions * sizeof(uint32_t));
        }
        if (pushSize > 0) cmd.pushConstants(*layout_, vk::ShaderStageFlagBits::eCompute, 0, uint32_t(pushSize), bytes.data());
        cmd.dispatch(count.x, count.y, count.z);
      }
}

void shaderWritesToHost(vk::CommandBuffer cmd)
{
  const vk::MemoryBarrier2 toHost{.srcStageMask = vk::PipelineStageFlagBits2::eComputeShader,
                                  .srcAccessMask = vk::AccessFlagBits2::eShaderStorageWrite,
                                  .dstStageMask = vk::PipelineStageFlagBits2::eHost,
                                  .dstAccessMask = vk::AccessFlagBits2::eHostRead};
  cmd.pipelineBarrier2(vk::DependencyInfo{.memoryBarrierCount = 1, .pMemoryBarriers = &toHost});
}

void shaderWritesToShader(vk::CommandBuffer cmd)
{
  const vk::MemoryBarrier2 next{
    .srcStageMask = vk::PipelineStageFlagBits2::eComputeShader,
    .srcAccessMask = vk::AccessFlagBits2::eShaderStorageWrite,
    .dstStageMask = vk::PipelineStageFlagBits2::eComputeShader,
    .dstAccessMask = vk::AccessFlagBits2::eShaderStorageRead | vk::AccessFlagBits2::eShaderStorageWrite};
  cmd.pipelineBarrier2(vk::DependencyInfo{.memoryBarrierCount = 1, .pMemoryBarriers = &next});
}

}  // namespace shadelab
