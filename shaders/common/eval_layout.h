// The device evaluation path's layouts (render/brdf_eval.cpp, compute/brdf_eval.comp and
// compute/brdf_albedo.comp), shared by C++ and GLSL: vec4 and uint members only, so std430 and C++
// agree.
#ifndef SHADELAB_EVAL_LAYOUT_H
#define SHADELAB_EVAL_LAYOUT_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace shadelab::gpu {
using uint = uint32_t;
using vec4 = glm::vec4;
using uvec4 = glm::uvec4;
#endif

// Invocations per workgroup of both evaluation shaders.
#define SL_EVAL_LOCAL_SIZE 64

// Their descriptor bindings (set 0), beside the parameter sets at SL_BINDING_BRDF_PARAMS
// (shared_layout.h): the samples (or albedo queries) in, the values (or row sums) out.
#define SL_BINDING_EVAL_INPUT 6
#define SL_BINDING_EVAL_OUTPUT 7

// The push constants of both: one invocation per sample (brdf_eval.comp) or per lattice row of a
// (query, replica) (brdf_albedo.comp).
struct GpuEvalPush {
  uint first;         // global index of this dispatch's first invocation (ComputeProgram::dispatch)
  uint count;         // invocations in all
  uint paramsPerSet;  // parameter slots per set: a sample's slots start at set.x * paramsPerSet
  uint resolution;    // albedo: the lattice is resolution x resolution
  uint cosineOnly;    // albedo: 1 for the cosine-weighted strategy alone
};

// One evaluation: directions in xyz, w unused; set.x the parameter set (slot base = set.x * count).
// brdf_albedo.comp reads L.xy as the replica's shift of the quadrature lattice.
struct GpuEvalSample {
  vec4 L;
  vec4 V;
  vec4 N;
  vec4 X;
  vec4 Y;
  uvec4 set;
};

#ifdef __cplusplus
}  // namespace shadelab::gpu
#endif
#endif
