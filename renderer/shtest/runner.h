// Runs a parsed .shtest file: glslang compiles its chosen cases into compute programs of at most
// kCasesPerProgram cases each, then each case is one submit (a TEST_GRID one invocation per index)
// waited on with a watchdog, and its failure records are read back from a storage buffer region
// that belongs to that case alone.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "shtest/layout.h"
#include "shtest/parse.h"
#include "vk/context.h"

namespace shadelab::shtest {

struct RunOptions {
  std::vector<std::filesystem::path> includeDirs;            // for #include, after the file's folder
  std::vector<std::pair<std::string, std::string>> defines;  // #define NAME VALUE before the file
  uint32_t recordsPerCase = 16;          // failures kept per case; the rest are counted and reported as dropped
  double watchdogSeconds = 10.0;         // a case still running after this is reported and the process exits
  double compileTimeoutSeconds = 300.0;  // the same for the driver's compile of one program
  // Loop iterations one invocation may run, all loops of the .shtest file together (not those of the
  // code it includes). Below lavapipe's own silent limit of 65535 per loop nest.
  uint32_t maxIterations = 65000;
};

// Cases per program: the driver's compile grows faster than the program (on lavapipe 3.5 ms a
// case at 1000 cases, 9.5 ms at 5000), and so does glslang's, so a large file is cut into programs
// that each compile in about a second.
inline constexpr size_t kCasesPerProgram = 256;

struct CompiledProgram {
  std::vector<size_t> cases;  // indices into ShtestFile::cases; push value k runs cases[k]
  std::vector<uint32_t> spirv;
};

struct CompiledFile {
  std::vector<CompiledProgram> programs;  // the chosen cases in order; empty when it did not compile
  std::vector<SourceError> errors;        // at the .shtest line (or the included file's), each once
  std::vector<SourceError> warnings;
  double compileMs = 0;  // glslang, from source to SPIR-V
  bool ok() const { return !programs.empty(); }
};

// Compiles the cases `cases` (indices into file.cases, run in this order). Never throws on bad
// GLSL: errors come back located in the file.
CompiledFile compileShtest(const ShtestFile& file, const std::vector<size_t>& cases, const RunOptions& options);

struct Failure {
  const Expectation* expectation = nullptr;
  uint32_t gridIndex = 0;
  gpu::ShtestRecord record{};  // raw values as the shader wrote them
};

enum class CaseStatus { Passed, Failed, TimedOut, NotRun };

struct CaseResult {
  const TestCase* testCase = nullptr;
  CaseStatus status = CaseStatus::NotRun;
  double ms = 0;                                // recorded, submitted and waited for, on the host clock
  uint32_t failureCount = 0;                    // every failed check, recorded or not
  std::vector<Failure> failures;                // the recorded ones, by grid index then line
  std::vector<std::string> validationMessages;  // reported by the layer while this case ran
  std::string error;                            // why it did not run, or what the watchdog saw
  uint32_t dropped() const { return failureCount - uint32_t(failures.size()); }
};

struct RunCallbacks {
  std::function<void(const TestCase&)> caseStarted;
  std::function<void(const CaseResult&)> caseFinished;
  // A case outran the watchdog, or a program the compile timeout: `what` says which ("Suite.name ran
  // past the 10 s watchdog (--timeout)"). A running shader cannot be stopped (lavapipe cannot preempt
  // it) and no Vulkan object it uses may be destroyed, so when this returns the process ends at once
  // with std::_Exit(1): print the summary and write reports here.
  std::function<void(const std::string& what)> watchdogFired;
};

struct FileRun {
  std::vector<CaseResult> cases;  // in the order of `selected`
  double pipelineMs = 0;          // the driver's compile of the programs (creation and first dispatch)
  double runMs = 0;               // every case, submits and waits included
};

// Runs the compiled cases one after the other, one program at a time. Throws Error when the device
// fails (device lost); failed expectations are results, not exceptions.
FileRun runShtest(Context& ctx, const ShtestFile& file, const CompiledFile& compiled, const RunOptions& options,
                  const RunCallbacks& callbacks = {});

}  // namespace shadelab::shtest
