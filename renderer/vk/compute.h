// A compute program, shaped like niagara's createProgram: one compute shader, the descriptor set of
// the buffers it reads and writes (set 0), its push constants and specialisation constants, and a
// dispatch over any number of invocations. The BRDF evaluator, the albedo integrator and the
// shader-test runner are each one; a new compute pass is one more (docs/architecture.md).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "vk/resources.h"
#include "vk/specialization.h"

namespace shadelab {

// One buffer of set 0: `layout(set = 0, binding = N) buffer` (eStorageBuffer), `uniform`
// (eUniformBuffer) or `uniform samplerBuffer` (eUniformTexelBuffer).
struct ComputeBinding {
  uint32_t binding = 0;
  vk::DescriptorType type = vk::DescriptorType::eStorageBuffer;
};

struct ComputeProgramInfo {
  std::span<const uint32_t> spirv;       // one compute shader, entry point main
  std::vector<ComputeBinding> bindings;  // set 0; every one must be bound before a dispatch
  uint32_t pushConstantSize = 0;         // bytes; 0: no push constants
  // Where in the push constants each dispatch's first global invocation index goes: a uint for a
  // 1-D grid, a uvec2 or uvec3 (x first) for 2-D and 3-D ones. dispatch() writes it there, and the
  // shader adds it to gl_GlobalInvocationID, so a grid split into several dispatches still sees
  // global indices. Without it a grid must fit in one dispatch.
  std::optional<uint32_t> basePushOffset;
  glm::uvec3 localSize{64, 1, 1};  // the shader's local_size_x/y/z
  SpecializationConstants constants;
};

// A barrier from compute shader writes to host reads.
void shaderWritesToHost(vk::CommandBuffer cmd);
// A barrier from compute shader writes to the next dispatch's reads and writes.
void shaderWritesToShader(vk::CommandBuffer cmd);

class ComputeProgram {
public:
  // The most workgroups one dispatch has along a dimension: maxComputeWorkGroupCount is at least
  // this on every Vulkan device.
  static constexpr uint32_t kMaxGroupsPerDispatch = 65535;

  // Creates the pipeline, its layouts and one descriptor set. Throws vk::SystemError when the
  // driver refuses the shader (vk::raii).
  ComputeProgram(const Context& ctx, const ComputeProgramInfo& info);
  ComputeProgram(ComputeProgram&&) = default;

  // Points `binding` at the whole of `buffer`. Not while a submit that uses the program runs.
  // Throws Error when the program has no such binding.
  void bind(uint32_t binding, const Buffer& buffer);
  // Points a texel buffer binding (eUniformTexelBuffer, eStorageTexelBuffer) at `view`.
  void bind(uint32_t binding, const vk::raii::BufferView& view);

  // Records the pipeline, its set and as many dispatches as it takes to cover `invocations`
  // (x, y, z: any number each, in dispatches of at most kMaxGroupsPerDispatch groups per dimension),
  // each with `push` and its first global invocation index at basePushOffset. No invocations, no
  // dispatch. Throws Error when `push` is not pushConstantSize bytes, or the grid needs several
  // dispatches and the program has no basePushOffset.
  template <typename Push>
  void dispatch(vk::CommandBuffer cmd, uint32_t invocations, const Push& push) const
  {
    dispatch(cmd, glm::uvec3(invocations, 1, 1), 1, &push, sizeof(Push));
  }
  template <typename Push>
  void dispatch(vk::CommandBuffer cmd, glm::uvec2 invocations, const Push& push) const
  {
    dispatch(cmd, glm::uvec3(invocations, 1), 2, &push, sizeof(Push));
  }
  template <typename Push>
  void dispatch(vk::CommandBuffer cmd, glm::uvec3 invocations, const Push& push) const
  {
    dispatch(cmd, invocations, 3, &push, sizeof(Push));
  }

  // dispatch(), then a barrier that makes the shader's writes visible to the host, in one submit
  // waited on (Context::submitAndWait, with its `timeout`: false when the device has not finished
  // by then). Read the results after invalidateForHost.
  template <typename Grid, typename Push>
  bool run(Grid invocations, const Push& push, std::optional<std::chrono::nanoseconds> timeout = std::nullopt) const
  {
    return ctx_->submitAndWait(
      [&](vk::CommandBuffer cmd) {
        dispatch(cmd, invocations, push);
        shaderWritesToHost(cmd);
      },
      timeout);
  }

  const vk::raii::Pipeline& pipeline() const { return pipeline_; }
  const vk::raii::PipelineLayout& layout() const { return layout_; }
  const vk::raii::DescriptorSet& descriptorSet() const { return set_; }

private:
  void dispatch(vk::CommandBuffer cmd, glm::uvec3 invocations, uint32_t dimensions, const void* push, size_t pushSize) const;

  const Context* ctx_;
  std::vector<ComputeBinding> bindings_;
  uint32_t pushConstantSize_ = 0;
  std::optional<uint32_t> basePushOffset_;
  glm::uvec3 localSize_{1};
  vk::raii::DescriptorSetLayout setLayout_{nullptr};
  vk::raii::PipelineLayout layout_{nullptr};
  vk::raii::Pipeline pipeline_{nullptr};
  vk::raii::DescriptorPool pool_{nullptr};
  vk::raii::DescriptorSet set_{nullptr};
};

}  // namespace shadelab
