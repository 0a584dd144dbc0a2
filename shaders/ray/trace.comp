#version 460
#if SL_RAY_PACKETS
#extension GL_KHR_shader_subgroup_vote : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#endif
// The trace entry point: the closest (or any) hit of each given ray, for tests and tools.
#include "common/ray_layout.h"
layout(local_size_x = SL_RAY_QUERY_LOCAL_SIZE) in;
#include "ray/intersect.glsl"

layout(std430, set = 0, binding = SL_BINDING_RAY_QUERIES) buffer SlQueryBlock { GpuRayQuery slQueries[]; };
layout(push_constant) uniform SlQueryPushBlock { GpuRayQueryPush slPush; };

void main()
{
  uint i = slPush.base + gl_GlobalInvocationID.x;
  if (i >= slPush.count)
    return;
  GpuRayQuery q = slQueries[i];
  SlHit h;
  bool found = slTrace(q.origin.xyz, q.direction.xyz, q.origin.w, q.direction.w, slPush.anyHit != 0u, h);
  slQueries[i].hit = vec4(found ? h.t : -1.0, h.barycentrics, 0.0);
#if SL_RAY_INSTANCED
  uint instance = h.instance;
#else
  uint instance = slPrimitive(h.primitive).ids.x;
#endif
  slQueries[i].ids = uvec4(h.primitive, found ? instance : 0u, 0u, 0u);
}
