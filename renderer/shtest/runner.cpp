#include "shtest/runner.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "error.h"
#include "shader/compiler.h"
#include "vk/resources.h"

namespace shadelab::shtest {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0)
{
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The Vulkan objects of one file, in creation order so that they are destroyed in reverse.
struct FilePipeline {
  vk::raii::ShaderModule module{nullptr};
  vk::raii::DescriptorSetLayout setLayout{nullptr};
  vk::raii::PipelineLayout layout{nullptr};
  vk::raii::Pipeline pipeline{nullptr};
  vk::raii::DescriptorPool pool{nullptr};
  vk::raii::DescriptorSet set{nullptr};
  Buffer counters, records;
  vk::raii::CommandPool commandPool{nullptr};
  vk::raii::CommandBuffer cmd{nullptr};
  vk::raii::Fence fence{nullptr};
};

FilePipeline createPipeline(const Context& ctx, const std::vector<uint32_t>& spirv, size_t caseCount, uint32_t recordsPerCase)
{
  FilePipeline p;
  const auto& device = ctx.device();
  p.module = vk::raii::ShaderModule(device, vk::ShaderModuleCreateInfo{.codeSize = spirv.size() * 4, .pCode = spirv.data()});
  const vk::DescriptorSetLayoutBinding bindings[] = {
    {.binding = SHTEST_BINDING_COUNTERS, .descriptorType = vk::DescriptorType::eStorageBuffer, .descriptorCount = 1,
     .stageFlags = vk::ShaderStageFlagBits::eCompute},
    {.binding = SHTEST_BINDING_RECORDS, .descriptorType = vk::DescriptorType::eStorageBuffer, .descriptorCount = 1,
     .stageFlags = vk::ShaderStageFlagBits::eCompute}};
  p.setLayout = vk::raii::DescriptorSetLayout(device, vk::DescriptorSetLayoutCreateInfo{.bindingCount = 2, .pBindings = bindings});
  const vk::PushConstantRange push{.stageFlags = vk::ShaderStageFlagBits::eCompute, .offset = 0, .size = sizeof(gpu::ShtestPush)};
  p.layout = vk::raii::PipelineLayout(device, vk::PipelineLayoutCreateInfo{
    .setLayoutCount = 1, .pSetLayouts = &*p.setLayout, .pushConstantRangeCount = 1, .pPushConstantRanges = &push});
  p.pipeline = vk::raii::Pipeline(device, nullptr, vk::ComputePipelineCreateInfo{
    .stage = {.stage = vk::ShaderStageFlagBits::eCompute, .module = *p.module, .pName = "main"}, .layout = *p.layout});

  const vk::DescriptorPoolSize size{vk::DescriptorType::eStorageBuffer, 2};
  p.pool = vk::raii::DescriptorPool(device, vk::DescriptorPoolCreateInfo{
    .flags = vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet, .maxSets = 1, .poolSizeCount = 1, .pPoolSizes = &size});
  p.set = std::move(vk::raii::DescriptorSets(device, vk::DescriptorSetAllocateInfo{
    .descriptorPool = *p.pool, .descriptorSetCount = 1, .pSetLayouts = &*p.setLayout})[0]);

  const vk::DeviceSize counterBytes = std::max<vk::DeviceSize>(caseCount, 1) * sizeof(uint32_t);
  const vk::DeviceSize recordBytes = std::max<vk::DeviceSize>(caseCount * recordsPerCase, 1) * sizeof(gpu::ShtestRecord);
  p.counters = createBuffer(ctx, counterBytes, vk::BufferUsageFlagBits::eStorageBuffer, MemoryUse::Readback);
  p.records = createBuffer(ctx, recordBytes, vk::BufferUsageFlagBits::eStorageBuffer, MemoryUse::Readback);
  std::memset(p.counters.mapped, 0, counterBytes);
  device.flushMappedMemoryRanges(vk::MappedMemoryRange{.memory = *p.counters.memory, .offset = 0, .size = VK_WHOLE_SIZE});
  const vk::DescriptorBufferInfo infos[] = {{.buffer = *p.counters.buffer, .offset = 0, .range = VK_WHOLE_SIZE},
                                            {.buffer = *p.records.buffer, .offset = 0, .range = VK_WHOLE_SIZE}};
  const vk::WriteDescriptorSet writes[] = {
    {.dstSet = *p.set, .dstBinding = SHTEST_BINDING_COUNTERS, .descriptorCount = 1,
     .descriptorType = vk::DescriptorType::eStorageBuffer, .pBufferInfo = &infos[0]},
    {.dstSet = *p.set, .dstBinding = SHTEST_BINDING_RECORDS, .descriptorCount = 1,
     .descriptorType = vk::DescriptorType::eStorageBuffer, .pBufferInfo = &infos[1]}};
  device.updateDescriptorSets(writes, {});

  p.commandPool = vk::raii::CommandPool(device, vk::CommandPoolCreateInfo{
    .flags = vk::CommandPoolCreateFlagBits::eResetCommandBuffer, .queueFamilyIndex = ctx.queueFamily()});
  p.cmd = std::move(vk::raii::CommandBuffers(device, vk::CommandBufferAllocateInfo{
    .commandPool = *p.commandPool, .level = vk::CommandBufferLevel::ePrimary, .commandBufferCount = 1})[0]);
  p.fence = vk::raii::Fence(device, vk::FenceCreateInfo{});
  return p;
}

void recordCase(const Context& ctx, FilePipeline& p, uint32_t caseIndex, uint32_t grid, uint32_t recordsPerCase,
                uint32_t maxIterations)
{
  const vk::CommandBuffer cmd = *p.cmd;
  cmd.reset();
  cmd.begin(vk::CommandBufferBeginInfo{.flags = vk::CommandBufferUsageFlagBits::eOneTimeSubmit});
  cmd.bindPipeline(vk::PipelineBindPoint::eCompute, *p.pipeline);
  cmd.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *p.layout, 0, *p.set, {});
  // Grids larger than one dispatch's workgroup limit go in several dispatches with a base index.
  const uint64_t perDispatch = uint64_t(ctx.limits().maxComputeWorkGroupCount[0]) * SHTEST_LOCAL_SIZE;
  for (uint64_t base = 0; base == 0 || base < grid; base += perDispatch) {  // grid 0: the warm-up, one idle group
    const gpu::ShtestPush push{caseIndex, uint32_t(base), grid, recordsPerCase, maxIterations, 0, 0, 0};
    cmd.pushConstants(*p.layout, vk::ShaderStageFlagBits::eCompute, 0, sizeof(push), &push);
    const uint64_t count = std::min<uint64_t>(grid - base, perDispatch);
    cmd.dispatch(std::max<uint32_t>(uint32_t((count + SHTEST_LOCAL_SIZE - 1) / SHTEST_LOCAL_SIZE), 1), 1, 1);
  }
  const vk::MemoryBarrier2 toHost{.srcStageMask = vk::PipelineStageFlagBits2::eComputeShader,
                                  .srcAccessMask = vk::AccessFlagBits2::eShaderStorageWrite,
                                  .dstStageMask = vk::PipelineStageFlagBits2::eHost,
                                  .dstAccessMask = vk::AccessFlagBits2::eHostRead};
  cmd.pipelineBarrier2(vk::DependencyInfo{.memoryBarrierCount = 1, .pMemoryBarriers = &toHost});
  cmd.end();
}

// Submits and waits; false when the fence did not signal within `timeout`.
bool submitAndWait(const Context& ctx, const FilePipeline& p, std::chrono::nanoseconds timeout, const std::string& what)
{
  const vk::CommandBufferSubmitInfo cmdInfo{.commandBuffer = *p.cmd};
  ctx.queue().submit2(vk::SubmitInfo2{.commandBufferInfoCount = 1, .pCommandBufferInfos = &cmdInfo}, *p.fence);
  vk::Result waited;
  try {
    waited = ctx.device().waitForFences(*p.fence, VK_TRUE, uint64_t(timeout.count()));
  } catch (const vk::DeviceLostError&) {
    throw Error("the device was lost while " + what + " ran (a GPU driver timeout, or an out-of-bounds access)");
  }
  if (waited == vk::Result::eTimeout)
    return false;
  ctx.device().resetFences(*p.fence);
  return true;
}

void readFailures(const Context& ctx, const FilePipeline& p, const ShtestFile& file, uint32_t caseIndex,
                  uint32_t recordsPerCase, CaseResult& r)
{
  invalidateForHost(ctx, p.counters);
  invalidateForHost(ctx, p.records);
  r.failureCount = static_cast<const uint32_t*>(p.counters.mapped)[caseIndex];
  const auto* records = static_cast<const gpu::ShtestRecord*>(p.records.mapped) + size_t(caseIndex) * recordsPerCase;
  for (uint32_t k = 0; k < std::min(r.failureCount, recordsPerCase); ++k) {
    const gpu::ShtestRecord& rec = records[k];
    if (rec.header.x >= file.expectations.size())
      throw Error(file.path + ": the shader wrote a failure record with an unknown expectation id " + std::to_string(rec.header.x));
    r.failures.push_back({&file.expectations[rec.header.x], rec.header.y, rec});
  }
  // Invocations finish in any order; sort so that the report reads the same every run.
  std::sort(r.failures.begin(), r.failures.end(), [](const Failure& a, const Failure& b) {
    return std::tie(a.gridIndex, a.expectation->line, a.expectation->id) < std::tie(b.gridIndex, b.expectation->line, b.expectation->id);
  });
}

}  // namespace

CompiledFile compileShtest(const ShtestFile& file, const RunOptions& options)
{
  CompiledFile out;
  const auto t0 = Clock::now();
  CompileOptions co;
  co.defines = options.defines;
  co.includeDirs = options.includeDirs;
  const CompileResult r = compileGlsl(ShaderSource{file.path, generateShader(file)}, ShaderStage::Compute, co);
  out.compileMs = msSince(t0);
  for (const CompileMessage& m : r.messages)
    (m.error ? out.errors : out.warnings).push_back({m.file, m.line, withMacroNames(m.text)});
  if (r.ok())
    out.spirv = r.spirv;
  else if (out.errors.empty())
    out.errors.push_back({file.path, 0, "glslang failed without a message"});
  return out;
}

FileRun runShtest(Context& ctx, const ShtestFile& file, const CompiledFile& compiled, const std::vector<size_t>& selected,
                  const RunOptions& options, const RunCallbacks& callbacks)
{
  FileRun run;
  if (!compiled.ok())
    throw Error(file.path + ": runShtest called on a file that did not compile");
  const uint32_t recordsPerCase = std::max<uint32_t>(options.recordsPerCase, 1);
  auto t0 = Clock::now();
  FilePipeline p = createPipeline(ctx, compiled.spirv, file.cases.size(), recordsPerCase);
  // An empty dispatch first: drivers (lavapipe among them) finish compiling on first use, and that
  // belongs to the pipeline's time, not to the first case's.
  const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(options.watchdogSeconds));
  recordCase(ctx, p, ~0u, 0, recordsPerCase, options.maxIterations);
  if (!submitAndWait(ctx, p, timeout, file.path + " (warm-up)")) {
    std::fflush(nullptr);
    std::fprintf(stderr, "shadelab: %s: an empty dispatch did not finish within the watchdog\n", file.path.c_str());
    std::_Exit(1);
  }
  run.pipelineMs = msSince(t0);

  ValidationLog& log = ctx.validationLog();
  const auto runStart = Clock::now();
  for (size_t index : selected) {
    const TestCase& tc = file.cases.at(index);
    CaseResult r;
    r.testCase = &tc;
    if (callbacks.caseStarted)
      callbacks.caseStarted(tc);
    size_t messagesBefore;
    {
      std::lock_guard lock(log.mutex);
      messagesBefore = log.messages.size();
    }
    recordCase(ctx, p, uint32_t(index), tc.grid, recordsPerCase, options.maxIterations);
    t0 = Clock::now();
    const bool finished = submitAndWait(ctx, p, timeout, file.path + ":" + std::to_string(tc.line) + ": " + tc.fullName());
    r.ms = msSince(t0);
    if (!finished) {
      r.status = CaseStatus::TimedOut;
      r.error = "did not finish within the " + std::to_string(options.watchdogSeconds).substr(0, 5) +
                " s watchdog (--timeout); it may loop forever";
      run.cases.push_back(std::move(r));
      run.runMs = msSince(runStart);
      if (callbacks.caseFinished)
        callbacks.caseFinished(run.cases.back());
      if (callbacks.watchdogFired)
        callbacks.watchdogFired();
      std::fflush(nullptr);
      std::_Exit(1);  // see RunCallbacks::watchdogFired: nothing may wait on, or destroy, the running shader
    }
    readFailures(ctx, p, file, uint32_t(index), recordsPerCase, r);
    {
      std::lock_guard lock(log.mutex);
      r.validationMessages.assign(log.messages.begin() + long(messagesBefore), log.messages.end());
    }
    r.status = r.failureCount == 0 && r.validationMessages.empty() ? CaseStatus::Passed : CaseStatus::Failed;
    run.cases.push_back(std::move(r));
    if (callbacks.caseFinished)
      callbacks.caseFinished(run.cases.back());
  }
  run.runMs = msSince(runStart);
  return run;
}

}  // namespace shadelab::shtest
