// The sampling distribution of an equirectangular environment map, built on the device: a
// piecewise-constant 2D distribution of luminance times sin(theta), as pbrt-v4's
// PiecewiseConstant2D (docs/lighting.md, "The environment's distribution").
#pragma once

#include <optional>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "vk/compute.h"

namespace shadelab {

struct EnvSample {
  glm::vec2 point;   // in the unit square: x to the right, y down the rows
  float pdf = 0.0f;  // over the unit square
  float pdfSolidAngle = 0.0f;
};

class EnvDistribution {
public:
  // Builds the distribution of `radiance` (width x height texels, rows from the top). Throws
  // UsageError on an empty or mis-sized image.
  EnvDistribution(const Context& ctx, std::span<const glm::vec4> radiance, uint32_t width, uint32_t height);

  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  // The row CDFs (width + 1 floats a row) and the marginal buffer (env_layout.h), read back.
  std::vector<float> conditional() const;
  std::vector<float> marginal() const;
  // Samples the distribution at each u, on the device (compute/env_sample.comp).
  std::vector<EnvSample> sample(std::span<const glm::vec2> u);

  const Buffer& conditionalBuffer() const { return conditional_; }
  const Buffer& marginalBuffer() const { return marginal_; }

private:
  const Context& ctx_;
  uint32_t width_, height_;
  Buffer conditional_, marginal_;
  std::optional<ComputeProgram> sampler_;
};

}  // namespace shadelab
