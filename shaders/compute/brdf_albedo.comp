#version 460
// Directional albedo a(V) = integral of f_r(L, V) (N.L) dL over the hemisphere, by a randomly
// shifted lattice (Cranley-Patterson rotation) in the cosine-weighted square: cell (i, j) of an
// n x n grid maps u = ((i, j) + shift) / n to sin(theta) = sqrt(u1), phi = 2 pi u2, where
// f (N.L) / pdf = pi f. One invocation sums one row of the lattice for one (query, replica); the
// host adds the rows in double precision and estimates the error from the spread of the replicas.
layout(local_size_x = 64) in;
#include "common/shared_layout.h"
#include "common/eval_layout.h"
#include "sl_brdf_model.glsl"

layout(std430, set = 0, binding = BINDING_EVAL_INPUT) readonly buffer SlEvalInput { GpuEvalSample slQueries[]; };
layout(std430, set = 0, binding = BINDING_EVAL_OUTPUT) writeonly buffer SlEvalOutput { vec4 slRowSums[]; };
layout(push_constant) uniform SlAlbedoPush { uint first; uint count; uint paramsPerSet; uint resolution; } slPush;

void main()
{
  uint index = slPush.first + gl_GlobalInvocationID.x;
  if (index >= slPush.count)
    return;
  uint n = slPush.resolution;
  uint row = index % n;
  GpuEvalSample q = slQueries[index / n];
  slLoadBrdfParams(q.set.x * slPush.paramsPerSet);
  float u1 = (float(row) + q.L.x) / float(n);
  float sinTheta = sqrt(u1);
  float cosTheta = sqrt(max(1.0 - u1, 0.0));
  vec3 sum = vec3(0.0);
  for (uint j = 0u; j < n; ++j) {
    float phi = 6.28318530717958647692 * (float(j) + q.L.y) / float(n);
    vec3 L = q.X.xyz * (sinTheta * cos(phi)) + q.Y.xyz * (sinTheta * sin(phi)) + q.N.xyz * cosTheta;
    sum += BRDF(L, q.V.xyz, q.N.xyz, q.X.xyz, q.Y.xyz);
  }
  slRowSums[index] = vec4(sum * 3.14159265358979323846, 0.0);
}
