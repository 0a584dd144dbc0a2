// Which machine ran the benchmark: CPU model and OS, for the report (Linux: /proc and uname).
#pragma once

#include "bench/report.h"

namespace shadelab {

// Never fails: unknown fields read "unknown".
BenchHost hostInfo();

}  // namespace shadelab
