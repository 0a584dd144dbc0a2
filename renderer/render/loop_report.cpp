#include "render/loop_report.h"

#include <cstring>
#include <string>

#include "brdf/compat.h"
#include "brdf/model.h"
#include "common/shared_layout.h"
#include "error.h"

namespace shadelab {

LoopReport::LoopReport(const Context& ctx)
    : ctx_(ctx),
      buffer_(createBuffer(ctx, sizeof(gpu::GpuLoopReport), vk::BufferUsageFlagBits::eStorageBuffer, MemoryUse::Readback))
{
  clear();
}

void LoopReport::clear()
{
  const gpu::GpuLoopReport cleared{0, ~0u, 0, 0};
  std::memcpy(buffer_.mapped, &cleared, sizeof(cleared));
  ctx_.device().flushMappedMemoryRanges(vk::MappedMemoryRange{.memory = *buffer_.memory, .offset = 0, .size = VK_WHOLE_SIZE});
}

void LoopReport::check(const BrdfModel& model, Invocation invocation) const
{
  invalidateForHost(ctx_, buffer_);
  gpu::GpuLoopReport r;
  std::memcpy(&r, buffer_.mapped, sizeof(r));
  if (r.stops == 0) return;
  const std::vector<int> lines = brdfCompat(model).loopLines;
  const std::string line = r.firstLoop < lines.size() ? std::to_string(lines[r.firstLoop]) : "?";
  throw Error(model.file + ":" + line + ": the loop at line " + line + " of model '" + model.name + "' ran past " +
              std::to_string(r.limit) + " iterations in one shader invocation (the model's loops together), in " +
              std::to_string(r.stops) + " " + std::string(r.stops == 1 ? invocation.one : invocation.many) +
              "; it was stopped there and nothing is written (lavapipe ends loops at 65535 iterations without a word; "
              "docs/brdf-files.md, \"Loops\")");
}

}  // namespace shadelab
