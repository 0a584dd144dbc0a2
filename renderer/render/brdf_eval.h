// Evaluating a lighting model on the device: f_r at arrays of directions, and its directional
// albedo by quadrature. The same generated model code as the raster pass (brdfModelGlsl), in two
// compute pipelines of their own.
#pragma once

#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "brdf/model.h"
#include "common/eval_layout.h"
#include "render/loop_report.h"
#include "render/measured_buffer.h"
#include "vk/compute.h"

namespace shadelab {

// One evaluation of BRDF(L, V, N, X, Y) with parameter set `set` (an index into the sets passed).
struct BrdfSample {
  glm::vec3 L{0.0f, 0.0f, 1.0f}, V{0.0f, 0.0f, 1.0f};
  glm::vec3 N{0.0f, 0.0f, 1.0f}, X{1.0f, 0.0f, 0.0f}, Y{0.0f, 1.0f, 0.0f};
  uint32_t set = 0;
};

// A directional albedo a(V) = integral of f_r(L, V) (N.L) dL over the hemisphere of N.
struct AlbedoQuery {
  glm::vec3 V{0.0f, 0.0f, 1.0f};
  glm::vec3 N{0.0f, 0.0f, 1.0f}, X{1.0f, 0.0f, 0.0f}, Y{0.0f, 1.0f, 0.0f};
  uint32_t set = 0;
};

// Quadrature (compute/brdf_albedo.comp): `replicas` independent random shifts of a resolution x
// resolution lattice, each point mapped through a cosine-weighted and three GGX-lobe strategies
// combined by the balance heuristic (4 resolution^2 evaluations per replica). Each replica is an
// unbiased estimate; their mean is the result and stdev/sqrt(replicas) its standard error.
struct AlbedoOptions {
  uint32_t resolution = 256;
  uint32_t replicas = 8;
  uint32_t seed = 1;
  bool cosineOnly = false;  // the cosine strategy alone: exact for constant f_r (white furnace)
};

struct AlbedoResult {
  glm::dvec3 mean{0.0};
  glm::dvec3 standardError{0.0};  // of the mean, from the spread of the replicas
};

class BrdfEvaluator {
public:
  // Compiles the model into the evaluation pipelines. Throws Error with the compiler's messages
  // (file:line of the model) when the model does not compile.
  BrdfEvaluator(const Context& ctx, const BrdfModel& model);
  ~BrdfEvaluator();
  BrdfEvaluator(const BrdfEvaluator&) = delete;
  BrdfEvaluator& operator=(const BrdfEvaluator&) = delete;

  // f_r at every sample, as the device computes it (NaN and Inf are passed through). Throws Error
  // when a sample names a set that does not exist or a set has the wrong number of values, or when
  // the model's loops ran past their bound (LoopReport).
  std::vector<glm::vec3> evaluate(std::span<const BrdfSample> samples, const std::vector<ParamValues>& sets);

  // The directional albedo of every query (throws like evaluate).
  std::vector<AlbedoResult> albedo(std::span<const AlbedoQuery> queries, const std::vector<ParamValues>& sets,
                                   const AlbedoOptions& options = {});

  const BrdfModel& model() const { return model_; }

private:
  // Runs `program` over `invocations` invocations reading `input`; returns one vec4 per invocation.
  std::vector<glm::vec4> run(ComputeProgram& program, std::span<const gpu::GpuEvalSample> input, uint32_t invocations,
                             uint32_t resolution, bool cosineOnly, const std::vector<ParamValues>& sets);

  const Context& ctx_;
  BrdfModel model_;
  ComputeProgram eval_, albedo_;
  LoopReport loops_;
  MeasuredBuffer measured_;  // a measured model's table (SL_BINDING_MEASURED)
};

}  // namespace shadelab
