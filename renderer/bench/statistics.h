// Summary statistics of a benchmark's frame times: the median is the headline (robust to the odd
// preempted frame), min the best the device can do, p95 the tail, CV the noise a comparison allows.
#pragma once

#include <cstddef>
#include <vector>

namespace shadelab {

struct SampleStats {
  size_t count = 0;
  double median = 0.0, min = 0.0, max = 0.0, mean = 0.0;
  double p95 = 0.0;  // 95th percentile, linear interpolation between order statistics
  double cv = 0.0;   // coefficient of variation: sample standard deviation / mean (0 for < 2 samples)
};

// Percentile q in [0, 1] of `sorted` (ascending), interpolating linearly between the closest ranks
// (the "R-7" definition of Hyndman and Fan, what NumPy and spreadsheets use). 0 when empty.
double percentileOfSorted(const std::vector<double>& sorted, double q);

// Statistics of `samples` in any order; all zero when empty.
SampleStats summarize(std::vector<double> samples);

}  // namespace shadelab
