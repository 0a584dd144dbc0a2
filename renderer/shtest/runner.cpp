#include "shtest/runner.h"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <tuple>

#include "error.h"
#include "shader/compiler.h"
#include "vk/compute.h"

namespace shadelab::shtest {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

std::string formatSeconds(double s)
{
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", s);
  return buf;
}

// The program of one file and its result buffers.
struct FilePipeline {
  ComputeProgram program;
  Buffer counters, records;
};

FilePipeline createPipeline(const Context& ctx, const std::vector<uint32_t>& spirv, size_t caseCount, uint32_t recordsPerCase)
{
  FilePipeline p{.program = ComputeProgram(ctx, {.spirv = spirv,
                                                 .bindings = {{SL_SHTEST_BINDING_COUNTERS}, {SL_SHTEST_BINDING_RECORDS}},
                                                 .pushConstantSize = sizeof(gpu::ShtestPush),
                                                 .basePushOffset = offsetof(gpu::ShtestPush, gridBase),
                                                 .localSize = {SL_SHTEST_LOCAL_SIZE, 1, 1}})};
  const vk::DeviceSize counterBytes = std::max<vk::DeviceSize>(caseCount, 1) * sizeof(uint32_t);
  const vk::DeviceSize recordBytes = std::max<vk::DeviceSize>(caseCount * recordsPerCase, 1) * sizeof(gpu::ShtestRecord);
  p.counters = createBuffer(ctx, counterBytes, vk::BufferUsageFlagBits::eStorageBuffer, MemoryUse::Readback);
  p.records = createBuffer(ctx, recordBytes, vk::BufferUsageFlagBits::eStorageBuffer, MemoryUse::Readback);
  std::memset(p.counters.mapped, 0, counterBytes);
  ctx.device().flushMappedMemoryRanges(vk::MappedMemoryRange{.memory = *p.counters.memory, .offset = 0, .size = VK_WHOLE_SIZE});
  p.program.bind(SL_SHTEST_BINDING_COUNTERS, p.counters);
  p.program.bind(SL_SHTEST_BINDING_RECORDS, p.records);
  return p;
}

// Runs case `caseIndex` over `grid` indices (0: the warm-up, one idle group) and waits; false when
// it did not finish within `timeout`.
bool runCase(const FilePipeline& p, uint32_t caseIndex, uint32_t grid, uint32_t recordsPerCase, uint32_t maxIterations,
             std::chrono::nanoseconds timeout, const std::string& what)
{
  const gpu::ShtestPush push{caseIndex, 0, grid, recordsPerCase, maxIterations, 0, 0, 0};
  try {
    return p.program.run(std::max(grid, 1u), push, timeout);
  } catch (const vk::DeviceLostError&) {
    throw Error("the device was lost while " + what + " ran (a GPU driver timeout, or an out-of-bounds access)");
  }
}

void readFailures(const Context& ctx, const FilePipeline& p, const ShtestFile& file, uint32_t caseIndex, uint32_t recordsPerCase,
                  CaseResult& r)
{
  invalidateForHost(ctx, p.counters);
  invalidateForHost(ctx, p.records);
  r.failureCount = static_cast<const uint32_t*>(p.counters.mapped)[caseIndex];
  const auto* records = static_cast<const gpu::ShtestRecord*>(p.records.mapped) + size_t(caseIndex) * recordsPerCase;
  for (uint32_t k = 0; k < std::min(r.failureCount, recordsPerCase); ++k) {
    const gpu::ShtestRecord& rec = records[k];
    if (rec.header.x >= file.expectations.size())
      throw Error(file.path + ": the shader wrote a failure record with an unknown expectation id " +
                  std::to_string(rec.header.x));
    r.failures.push_back({&file.expectations[rec.header.x], rec.header.y, rec});
  }
  // Invocations finish in any order; sort so that the report reads the same every run.
  std::sort(r.failures.begin(), r.failures.end(), [](const Failure& a, const Failure& b) {
    return std::tie(a.gridIndex, a.expectation->line, a.expectation->id) <
           std::tie(b.gridIndex, b.expectation->line, b.expectation->id);
  });
}

}  // namespace

CompiledFile compileShtest(const ShtestFile& file, const std::vector<size_t>& cases, const RunOptions& options)
{
  CompiledFile out;
  const auto t0 = Clock::now();
  CompileOptions co;
  co.defines = options.defines;
  co.includeDirs = options.includeDirs;
  // Code outside the cases is in every program: its messages are kept once.
  std::set<std::tuple<std::string, int, std::string>> seen;
  auto keep = [&](std::vector<SourceError>& list, SourceError e) {
    if (seen.emplace(e.file, e.line, e.text).second) list.push_back(std::move(e));
  };
  std::vector<CompiledProgram> programs;
  for (size_t first = 0; first < cases.size(); first += kCasesPerProgram) {
    CompiledProgram program;
    program.cases.assign(cases.begin() + long(first), cases.begin() + long(std::min(cases.size(), first + kCasesPerProgram)));
    const CompileResult r = compileGlsl(ShaderSource{file.path, generateShader(file, program.cases)}, ShaderStage::Compute, co);
    for (const CompileMessage& m : r.messages)
      keep(m.error ? out.errors : out.warnings, {m.file, m.line, withMacroNames(m.text)});
    if (!r.ok() && out.errors.empty()) out.errors.push_back({file.path, 0, "glslang failed without a message"});
    program.spirv = r.spirv;
    programs.push_back(std::move(program));
  }
  if (out.errors.empty()) out.programs = std::move(programs);
  out.compileMs = msSince(t0);
  return out;
}

FileRun runShtest(Context& ctx, const ShtestFile& file, const CompiledFile& compiled, const RunOptions& options,
                  const RunCallbacks& callbacks)
{
  FileRun run;
  if (!compiled.ok()) throw Error(file.path + ": runShtest called on a file that did not compile");
  const uint32_t recordsPerCase = std::max<uint32_t>(options.recordsPerCase, 1);
  auto seconds = [](double s) { return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s)); };
  auto fired = [&](const std::string& what) {
    if (callbacks.watchdogFired) callbacks.watchdogFired(what);
    std::fflush(nullptr);
    std::_Exit(1);  // see RunCallbacks::watchdogFired: nothing may wait on, or destroy, the running shader
  };
  ValidationLog& log = ctx.validationLog();
  for (const CompiledProgram& program : compiled.programs) {
    auto t0 = Clock::now();
    FilePipeline p = createPipeline(ctx, program.spirv, program.cases.size(), recordsPerCase);
    // An empty dispatch first: drivers (lavapipe among them) finish compiling on first use, and that
    // belongs to the pipeline's time, not to the first case's.
    const TestCase& first = file.cases.at(program.cases.front());
    const std::string cases = program.cases.size() == 1
                                ? "the case at line " + std::to_string(first.line)
                                : std::to_string(program.cases.size()) + " cases from line " + std::to_string(first.line);
    if (!runCase(p, ~0u, 0, recordsPerCase, options.maxIterations, seconds(options.compileTimeoutSeconds),
                 file.path + " (warm-up)"))
      fired("the driver's compile of " + cases + " did not finish within " + formatSeconds(options.compileTimeoutSeconds) +
            " s (--compile-timeout)");
    run.pipelineMs += msSince(t0);

    const auto runStart = Clock::now();
    for (size_t k = 0; k < program.cases.size(); ++k) {
      const TestCase& tc = file.cases.at(program.cases[k]);
      CaseResult r;
      r.testCase = &tc;
      if (callbacks.caseStarted) callbacks.caseStarted(tc);
      size_t messagesBefore;
      {
        std::lock_guard lock(log.mutex);
        messagesBefore = log.messages.size();
      }
      t0 = Clock::now();
      const bool finished =
        runCase(p, uint32_t(k), tc.grid, recordsPerCase, options.maxIterations, seconds(options.watchdogSeconds),
                file.path + ":" + std::to_string(tc.line) + ": " + tc.fullName());
      r.ms = msSince(t0);
      if (!finished) {
        r.status = CaseStatus::TimedOut;
        r.error =
          "did not finish within the " + formatSeconds(options.watchdogSeconds) + " s watchdog (--timeout); it may loop forever";
        run.cases.push_back(std::move(r));
        run.runMs += msSince(runStart);
        if (callbacks.caseFinished) callbacks.caseFinished(run.cases.back());
        fired(tc.fullName() + " ran past the " + formatSeconds(options.watchdogSeconds) + " s watchdog (--timeout)");
      }
      readFailures(ctx, p, file, uint32_t(k), recordsPerCase, r);
      {
        std::lock_guard lock(log.mutex);
        r.validationMessages.assign(log.messages.begin() + long(messagesBefore), log.messages.end());
      }
      r.status = r.failureCount == 0 && r.validationMessages.empty() ? CaseStatus::Passed : CaseStatus::Failed;
      run.cases.push_back(std::move(r));
      if (callbacks.caseFinished) callbacks.caseFinished(run.cases.back());
    }
    run.runMs += msSince(runStart);
  }
  return run;
}

}  // namespace shadelab::shtest
