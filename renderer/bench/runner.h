// Runs the benchmark matrix on one device: per case, the pipeline build, the first draw (where
// lavapipe compiles), warm-up frames, then timed frames replaying one recorded command buffer.
#pragma once

#include <functional>

#include "bench/report.h"
#include "vk/context.h"

namespace shadelab {

struct BenchProgress {
  size_t index = 0, count = 0;  // case index (0-based) of count
  std::string name;
  double elapsedSeconds = 0.0;
};
using BenchProgressFn = std::function<void(const BenchProgress&)>;

// The cases `settings` asks for: for each interpolation its null case first (the floor the others
// are divided by), then every model x shading.
std::vector<BenchCase> benchCases(const BenchSettings& settings);

// Runs every case and fills the report (device, host, statistics, score). Throws UsageError for an
// unknown model or a size beyond the device's limits, Error when a model does not compile.
BenchReport runBench(Context& ctx, const BenchSettings& settings, const BenchProgressFn& progress = {});

}  // namespace shadelab
