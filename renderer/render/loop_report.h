// What the loop guard of a user model's code reports (shaders/common/loop_guard.glsl): a small
// buffer that every pass evaluating a model binds at SL_BINDING_BRDF_LOOPS, cleared before the
// pass and read after it.
#pragma once

#include <cstdint>
#include <string_view>

#include "vk/resources.h"

namespace shadelab {

struct BrdfModel;

class LoopReport {
public:
  explicit LoopReport(const Context& ctx);

  const Buffer& buffer() const { return buffer_; }
  void clear();
  // What one invocation of the pass is, in the message: "fragment" / "fragments", ...
  struct Invocation {
    std::string_view one, many;
  };
  // Throws Error when the guard stopped a loop since clear(): at the model's file and the loop's
  // line, with how many invocations it stopped and the shader's bound.
  void check(const BrdfModel& model, Invocation invocation) const;

private:
  const Context& ctx_;
  Buffer buffer_;
};

}  // namespace shadelab
