// A model's measured table on the device (brdf/merl.h) at SL_BINDING_MEASURED: every pipeline that
// evaluates a model binds it. An analytic model's is a 16-byte placeholder, because each binding of a
// set layout must hold a buffer when the set is bound.
#pragma once

#include <memory>

#include "vk/resources.h"

namespace shadelab {

struct BrdfModel;
struct MerlTable;

class MeasuredBuffer {
public:
  explicit MeasuredBuffer(const Context& ctx);

  // Uploads the model's table (17.5 MB of floats for a MERL file) unless it holds it already; the
  // placeholder for an analytic model. Not while a submit that reads the buffer runs.
  void set(const BrdfModel& model);
  const Buffer& buffer() const { return buffer_; }

private:
  const Context& ctx_;
  std::shared_ptr<const MerlTable> table_;  // what buffer_ holds; null: the placeholder
  Buffer buffer_;
};

}  // namespace shadelab
