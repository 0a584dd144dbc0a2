#version 460
// Directional albedo a(V) = integral of f_r(L, V) (N.L) dL over the hemisphere, by multiple
// importance sampling on a randomly shifted lattice (Cranley-Patterson rotation): every lattice
// point u = ((i, j) + shift) / n is mapped through each of four strategies, a cosine-weighted
// hemisphere and GGX half-vector lobes of alpha 0.01, 0.06 and 0.35 reflected about V (so sharp and
// wide lobes alike are sampled where they are), and weighted by the balance heuristic:
//   a = (1/n^2) sum_points sum_k f(L_k) (N.L_k) / sum_j p_j(L_k).
// With `cosineOnly` the cosine strategy alone is used (exact for a constant f_r: the white furnace).
// Each replica is an unbiased estimate. One invocation sums one lattice row for one
// (query, replica); the host adds rows in double precision and takes the spread of the replicas
// as the error.
#include "common/shared_layout.h"
#include "common/eval_layout.h"
layout(local_size_x = SL_EVAL_LOCAL_SIZE) in;
// A row's own loops count towards lavapipe's 65535 too (16 iterations a point): the model's get
// about half.
#define SL_BRDF_LOOP_LIMIT 32000u
#include "sl_brdf_model.glsl"
#include "common/math.glsl"

layout(std430, set = 0, binding = SL_BINDING_EVAL_INPUT) readonly buffer SlEvalInput { GpuEvalSample slQueries[]; };
layout(std430, set = 0, binding = SL_BINDING_EVAL_OUTPUT) writeonly buffer SlEvalOutput { vec4 slRowSums[]; };
layout(push_constant) uniform SlEvalPushBlock { GpuEvalPush slPush; };

const float SL_LOBE_ALPHA[3] = float[3](0.01, 0.06, 0.35);

// GGX half-vector density D(h) (N.h) turned into a density of L = reflect(-V, h): / (4 V.h).
float slLobePdf(float alpha, float NdotH, float sin2, float VdotH)
{
  float a2 = alpha * alpha;
  float t = a2 * NdotH * NdotH + sin2;
  float D = a2 / (SL_PI * t * t);
  return D * NdotH / (4.0 * max(VdotH, 1e-12));
}

// The mixture density (equal weights) of the four strategies at L, in the local frame (z = N).
float slMixturePdf(vec3 L, vec3 V)
{
  if (L.z <= 0.0)
    return 0.0;
  if (slPush.cosineOnly != 0u)
    return L.z / SL_PI;
  vec3 H = L + V;
  float len2 = dot(H, H);
  float pdf = L.z / SL_PI;
  if (len2 > 1e-20) {
    H *= inversesqrt(len2);
    float NdotH = H.z, VdotH = 0.5 * sqrt(len2);
    float sin2 = H.x * H.x + H.y * H.y;
    if (NdotH > 0.0)
      for (int k = 0; k < 3; ++k)
        pdf += slLobePdf(SL_LOBE_ALPHA[k], NdotH, sin2, VdotH);
  }
  return 0.25 * pdf;
}

void main()
{
  uint index = slPush.first + gl_GlobalInvocationID.x;
  if (index >= slPush.count)
    return;
  uint n = slPush.resolution;
  uint row = index % n;
  GpuEvalSample q = slQueries[index / n];
  slLoadBrdfParams(q.set.x * slPush.paramsPerSet);
  vec3 N = q.N.xyz, X = q.X.xyz, Y = q.Y.xyz;
  vec3 Vw = q.V.xyz;
  vec3 V = vec3(dot(Vw, X), dot(Vw, Y), dot(Vw, N));  // local frame
  float u1 = (float(row) + q.L.x) / float(n);
  vec3 sum = vec3(0.0);
  for (uint j = 0u; j < n; ++j) {
    float u2 = (float(j) + q.L.y) / float(n);
    float phi = 2.0 * SL_PI * u2;
    int strategies = slPush.cosineOnly != 0u ? 1 : 4;
    for (int k = 0; k < strategies; ++k) {
      vec3 L;
      if (k == 0) {
        float s = sqrt(u1);
        L = vec3(s * cos(phi), s * sin(phi), sqrt(max(1.0 - u1, 0.0)));
      } else {
        float a = SL_LOBE_ALPHA[k - 1];
        float tan2 = a * a * u1 / max(1.0 - u1, 1e-12);
        float c = inversesqrt(1.0 + tan2);
        float s = sqrt(max(1.0 - c * c, 0.0));
        vec3 H = vec3(s * cos(phi), s * sin(phi), c);
        L = 2.0 * dot(V, H) * H - V;
      }
      float pdf = slMixturePdf(L, V);
      if (pdf <= 0.0)
        continue;
      vec3 Lw = X * L.x + Y * L.y + N * L.z;
      sum += BRDF(Lw, Vw, N, X, Y) * (L.z / (pdf * float(strategies)));  // one sample per strategy
    }
  }
  slRowSums[index] = vec4(sum, 0.0);
}
