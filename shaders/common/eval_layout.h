// The device evaluation path's sample layout (render/brdf_eval.h, compute/brdf_eval.comp and
// compute/brdf_albedo.comp), shared by C++ and GLSL: vec4 members only, so std430 and C++ agree.
#ifndef SHADELAB_EVAL_LAYOUT_H
#define SHADELAB_EVAL_LAYOUT_H

#ifdef __cplusplus
#include <glm/glm.hpp>
namespace shadelab::gpu {
using vec4 = glm::vec4;
using uvec4 = glm::uvec4;
#endif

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
