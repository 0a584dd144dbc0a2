#include "render/measured_buffer.h"

#include "brdf/merl.h"
#include "brdf/model.h"

namespace shadelab {

MeasuredBuffer::MeasuredBuffer(const Context& ctx)
    : ctx_(ctx), buffer_(createBufferWith<float>(ctx, std::span<const float>(), vk::BufferUsageFlagBits::eStorageBuffer))
{
}

void MeasuredBuffer::set(const BrdfModel& model)
{
  if (model.measured == table_) return;
  // Vulkan's least maxStorageBufferRange is 2^27 bytes, which the table's 17.5 MB fits in.
  static_assert(3 * MerlTable::kSamples * sizeof(float) <= (1u << 27));
  const std::span<const float> values = model.measured ? std::span<const float>(model.measured->rgb) : std::span<const float>();
  buffer_ = createBufferWith<float>(ctx_, values, vk::BufferUsageFlagBits::eStorageBuffer);
  table_ = model.measured;
}

}  // namespace shadelab
