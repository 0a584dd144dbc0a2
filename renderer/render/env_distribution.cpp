#include "render/env_distribution.h"

#include <cstring>

#include "common/env_layout.h"
#include "error.h"
#include "shader/compiler.h"

namespace shadelab {

namespace {

ComputeProgram envProgram(const Context& ctx, const char* path, std::vector<ComputeBinding> bindings)
{
  const CompileResult r = compileEmbedded(path, ShaderStage::Compute);
  if (!r.ok()) throw Error(std::string(path) + " does not compile:\n" + r.errorText());
  return ComputeProgram(ctx, {.spirv = r.spirv,
                              .bindings = std::move(bindings),
                              .pushConstantSize = sizeof(gpu::GpuEnvPush),
                              .basePushOffset = offsetof(gpu::GpuEnvPush, first),
                              .localSize = {SL_ENV_LOCAL_SIZE, 1, 1}});
}

// A buffer's floats, copied to the host after the device's writes.
std::vector<float> readFloats(const Context& ctx, const Buffer& b, size_t count)
{
  Buffer readback = createBuffer(ctx, count * sizeof(float), vk::BufferUsageFlagBits::eTransferDst, MemoryUse::Readback);
  ctx.submitAndWait([&](vk::CommandBuffer cmd) {
    const vk::MemoryBarrier fromShader{.srcAccessMask = vk::AccessFlagBits::eShaderWrite,
                                       .dstAccessMask = vk::AccessFlagBits::eTransferRead};
    cmd.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, vk::PipelineStageFlagBits::eTransfer, {}, fromShader, {}, {});
    cmd.copyBuffer(*b.buffer, *readback.buffer, vk::BufferCopy{0, 0, count * sizeof(float)});
    const vk::MemoryBarrier toHost{.srcAccessMask = vk::AccessFlagBits::eTransferWrite,
                                   .dstAccessMask = vk::AccessFlagBits::eHostRead};
    cmd.pipelineBarrier(vk::PipelineStageFlagBits::eTransfer, vk::PipelineStageFlagBits::eHost, {}, toHost, {}, {});
  });
  invalidateForHost(ctx, readback);
  std::vector<float> out(count);
  std::memcpy(out.data(), readback.mapped, count * sizeof(float));
  return out;
}

}  // namespace

EnvDistribution::EnvDistribution(const Context& ctx, std::span<const glm::vec4> radiance, uint32_t width, uint32_t height)
    : ctx_(ctx), width_(width), height_(height)
{
  if (width == 0 || height == 0 || radiance.size() != size_t(width) * height)
    throw UsageError("an environment of " + std::to_string(width) + " x " + std::to_string(height) + " texels needs " +
                     std::to_string(size_t(width) * height) + " of them, not " + std::to_string(radiance.size()));
  using U = vk::BufferUsageFlagBits;
  const Buffer texels = createBufferWith<glm::vec4>(ctx, radiance, U::eStorageBuffer);
  conditional_ = createBuffer(ctx, vk::DeviceSize(height) * (width + 1) * sizeof(float), U::eStorageBuffer | U::eTransferSrc,
                              MemoryUse::Device);
  marginal_ =
    createBuffer(ctx, vk::DeviceSize(2 * height + 2) * sizeof(float), U::eStorageBuffer | U::eTransferSrc, MemoryUse::Device);
  ComputeProgram build = envProgram(ctx, "compute/env_distribution.comp",
                                    {{SL_BINDING_ENV_RADIANCE}, {SL_BINDING_ENV_CONDITIONAL}, {SL_BINDING_ENV_MARGINAL}});
  build.bind(SL_BINDING_ENV_RADIANCE, texels);
  build.bind(SL_BINDING_ENV_CONDITIONAL, conditional_);
  build.bind(SL_BINDING_ENV_MARGINAL, marginal_);
  ctx.submitAndWait([&](vk::CommandBuffer cmd) {
    build.dispatch(cmd, height, gpu::GpuEnvPush{.width = width, .height = height, .pass = 0});
    shaderWritesToShader(cmd);
    build.dispatch(cmd, 1u, gpu::GpuEnvPush{.width = width, .height = height, .pass = 1});
    shaderWritesToShader(cmd);
  });
}

std::vector<float> EnvDistribution::conditional() const { return readFloats(ctx_, conditional_, size_t(height_) * (width_ + 1)); }

std::vector<float> EnvDistribution::marginal() const { return readFloats(ctx_, marginal_, 2 * size_t(height_) + 2); }

std::vector<EnvSample> EnvDistribution::sample(std::span<const glm::vec2> u)
{
  if (u.empty()) return {};
  if (!sampler_)
    sampler_.emplace(envProgram(ctx_, "compute/env_sample.comp",
                                {{SL_BINDING_ENV_CONDITIONAL}, {SL_BINDING_ENV_MARGINAL}, {SL_BINDING_ENV_QUERIES}}));
  Buffer queries =
    createBuffer(ctx_, u.size() * sizeof(gpu::GpuEnvQuery), vk::BufferUsageFlagBits::eStorageBuffer, MemoryUse::Readback);
  auto* q = static_cast<gpu::GpuEnvQuery*>(queries.mapped);
  for (size_t i = 0; i < u.size(); ++i)
    q[i] = {glm::vec4(u[i], 0.0f, 0.0f), glm::vec4(0.0f)};
  sampler_->bind(SL_BINDING_ENV_CONDITIONAL, conditional_);
  sampler_->bind(SL_BINDING_ENV_MARGINAL, marginal_);
  sampler_->bind(SL_BINDING_ENV_QUERIES, queries);
  sampler_->run(uint32_t(u.size()), gpu::GpuEnvPush{.width = width_, .height = height_, .pass = uint32_t(u.size())});
  invalidateForHost(ctx_, queries);
  std::vector<EnvSample> out(u.size());
  for (size_t i = 0; i < u.size(); ++i)
    out[i] = {glm::vec2(q[i].result), q[i].result.z, q[i].result.w};
  return out;
}

}  // namespace shadelab
