#include "render/brdf_eval.h"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <random>

#include "brdf/model_glsl.h"
#include "common/shared_layout.h"
#include "error.h"
#include "shader/compiler.h"

namespace shadelab {

static_assert(SL_BINDING_EVAL_INPUT != SL_BINDING_BRDF_PARAMS && SL_BINDING_EVAL_OUTPUT != SL_BINDING_BRDF_PARAMS &&
                SL_BINDING_EVAL_INPUT != SL_BINDING_EVAL_OUTPUT,
              "the evaluation bindings (eval_layout.h) sit beside SL_BINDING_BRDF_PARAMS (shared_layout.h) in set 0");

namespace {

gpu::GpuEvalSample toGpu(glm::vec3 L, glm::vec3 V, glm::vec3 N, glm::vec3 X, glm::vec3 Y, uint32_t set)
{
  return {glm::vec4(L, 0.0f), glm::vec4(V, 0.0f), glm::vec4(N, 0.0f),
          glm::vec4(X, 0.0f), glm::vec4(Y, 0.0f), glm::uvec4(set, 0u, 0u, 0u)};
}

ComputeProgram buildProgram(const Context& ctx, const BrdfModel& model, const char* path)
{
  CompileOptions options;
  options.virtualFiles.emplace_back("sl_brdf_model.glsl", brdfModelGlsl(model));
  const CompileResult r = compileEmbedded(path, ShaderStage::Compute, options);
  if (!r.ok()) throw Error("model '" + model.name + "' does not compile (" + path + "):\n" + r.errorText());
  return ComputeProgram(ctx, {.spirv = r.spirv,
                              .bindings = {{SL_BINDING_BRDF_PARAMS},
                                           {SL_BINDING_BRDF_LOOPS},
                                           {SL_BINDING_MEASURED},
                                           {SL_BINDING_EVAL_INPUT},
                                           {SL_BINDING_EVAL_OUTPUT}},
                              .pushConstantSize = sizeof(gpu::GpuEvalPush),
                              .basePushOffset = offsetof(gpu::GpuEvalPush, first),
                              .localSize = {SL_EVAL_LOCAL_SIZE, 1, 1}});
}

}  // namespace

BrdfEvaluator::BrdfEvaluator(const Context& ctx, const BrdfModel& model)
    : ctx_(ctx),
      model_(model),
      eval_(buildProgram(ctx, model, "compute/brdf_eval.comp")),
      albedo_(buildProgram(ctx, model, "compute/brdf_albedo.comp")),
      loops_(ctx),
      measured_(ctx)
{
  measured_.set(model);
}

BrdfEvaluator::~BrdfEvaluator() = default;

std::vector<glm::vec4> BrdfEvaluator::run(ComputeProgram& program, std::span<const gpu::GpuEvalSample> input,
                                          uint32_t invocations, uint32_t resolution, bool cosineOnly,
                                          const std::vector<ParamValues>& sets)
{
  const size_t perSet = model_.params.size();
  std::vector<glm::vec4> params;
  for (size_t s = 0; s < sets.size(); ++s) {
    if (sets[s].size() != perSet)
      throw Error("parameter set " + std::to_string(s) + " has " + std::to_string(sets[s].size()) + " values; model '" +
                  model_.name + "' has " + std::to_string(perSet) + " parameters");
    params.insert(params.end(), sets[s].begin(), sets[s].end());
  }
  for (const gpu::GpuEvalSample& s : input)
    if (perSet > 0 && s.set.x >= sets.size())
      throw Error("a sample names parameter set " + std::to_string(s.set.x) + " of " + std::to_string(sets.size()));
  if (invocations == 0) return {};

  using U = vk::BufferUsageFlagBits;
  const Buffer paramBuffer = createBufferWith<glm::vec4>(ctx_, params, U::eStorageBuffer);
  Buffer inputBuffer = createBuffer(ctx_, std::max<vk::DeviceSize>(input.size_bytes(), 16), U::eStorageBuffer, MemoryUse::Upload);
  std::memcpy(inputBuffer.mapped, input.data(), input.size_bytes());
  const vk::DeviceSize outBytes = vk::DeviceSize(invocations) * sizeof(glm::vec4);
  Buffer outputBuffer = createBuffer(ctx_, outBytes, U::eStorageBuffer, MemoryUse::Readback);
  program.bind(SL_BINDING_BRDF_PARAMS, paramBuffer);
  program.bind(SL_BINDING_EVAL_INPUT, inputBuffer);
  program.bind(SL_BINDING_EVAL_OUTPUT, outputBuffer);
  program.bind(SL_BINDING_BRDF_LOOPS, loops_.buffer());
  program.bind(SL_BINDING_MEASURED, measured_.buffer());
  loops_.clear();
  program.run(invocations, gpu::GpuEvalPush{.first = 0,
                                            .count = invocations,
                                            .paramsPerSet = uint32_t(perSet),
                                            .resolution = resolution,
                                            .cosineOnly = cosineOnly ? 1u : 0u});
  // An albedo invocation sums a lattice row (compute/brdf_albedo.comp).
  loops_.check(model_, &program == &albedo_
                         ? LoopReport::Invocation{"row of the albedo quadrature", "rows of the albedo quadrature"}
                         : LoopReport::Invocation{"sample", "samples"});
  invalidateForHost(ctx_, outputBuffer);
  std::vector<glm::vec4> out(invocations);
  std::memcpy(out.data(), outputBuffer.mapped, outBytes);
  return out;
}

std::vector<glm::vec3> BrdfEvaluator::evaluate(std::span<const BrdfSample> samples, const std::vector<ParamValues>& sets)
{
  std::vector<gpu::GpuEvalSample> input;
  input.reserve(samples.size());
  for (const BrdfSample& s : samples)
    input.push_back(toGpu(s.L, s.V, s.N, s.X, s.Y, s.set));
  const std::vector<glm::vec4> out = run(eval_, input, uint32_t(input.size()), 0, false, sets);
  std::vector<glm::vec3> values(out.size());
  for (size_t i = 0; i < out.size(); ++i)
    values[i] = glm::vec3(out[i]);
  return values;
}

std::vector<AlbedoResult> BrdfEvaluator::albedo(std::span<const AlbedoQuery> queries, const std::vector<ParamValues>& sets,
                                                const AlbedoOptions& options)
{
  if (options.resolution == 0 || options.replicas < 2)
    throw Error("albedo: the quadrature needs a resolution of at least 1 and at least 2 replicas");
  // One input entry per (query, replica): the replica's lattice shift travels in L.xy.
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<glm::vec2> shifts(options.replicas);
  for (glm::vec2& s : shifts)
    s = {std::min(unit(rng), 0.99999994f), std::min(unit(rng), 0.99999994f)};
  std::vector<gpu::GpuEvalSample> input;
  for (const AlbedoQuery& q : queries)
    for (const glm::vec2& s : shifts)
      input.push_back(toGpu(glm::vec3(s, 0.0f), q.V, q.N, q.X, q.Y, q.set));
  const uint64_t invocations = uint64_t(input.size()) * options.resolution;
  if (invocations > UINT32_MAX) throw Error("albedo: too many queries for one call");
  const std::vector<glm::vec4> rows = run(albedo_, input, uint32_t(invocations), options.resolution, options.cosineOnly, sets);

  const double cells = double(options.resolution) * options.resolution;
  std::vector<AlbedoResult> results(queries.size());
  for (size_t q = 0; q < queries.size(); ++q) {
    std::vector<glm::dvec3> replica(options.replicas, glm::dvec3(0.0));
    for (uint32_t r = 0; r < options.replicas; ++r) {
      const size_t base = (q * options.replicas + r) * options.resolution;
      for (uint32_t row = 0; row < options.resolution; ++row)
        replica[r] += glm::dvec3(rows[base + row]);
      replica[r] /= cells;
    }
    glm::dvec3 mean(0.0), var(0.0);
    for (const glm::dvec3& v : replica)
      mean += v;
    mean /= double(options.replicas);
    for (const glm::dvec3& v : replica)
      var += (v - mean) * (v - mean);
    var /= double(options.replicas - 1);
    results[q] = {mean, glm::sqrt(var / double(options.replicas))};
  }
  return results;
}

}  // namespace shadelab
