// Closest-hit and any-hit ray queries against the scene's BVH of triangles and analytic spheres
// (render/bvh.h builds it; docs/raytrace.md). Every test is written so that a NaN rejects.
// SL_RAY_PACKETS 1 (the including shader enables GL_KHR_shader_subgroup_vote and _arithmetic):
// the subgroup traverses as one packet. SL_RAY_DIRECT 1: no BVH, a ray tests those of the
// SL_RAY_DIRECT_SPHERES spheres and SL_RAY_DIRECT_TRIANGLES triangles of GpuRayDirect that are its
// candidates (slTraceAmong), or all of them (slTrace).
// SL_RAY_INSTANCED 1: the BVH has two levels, a top one over GpuRayRecords and their bottom ones;
// SL_RAY_WORLD_RECORD 0: none of them is the world record.
// SL_RAY_ALPHA_MASK 1 (the including shader defines slRayAlphaPasses): a triangle hit where the
// material's alpha mask cuts the surface out is no hit.
#ifndef SL_RAY_INTERSECT_GLSL
#define SL_RAY_INTERSECT_GLSL
#extension GL_EXT_control_flow_attributes : require
#ifndef SL_RAY_ALPHA_MASK
#define SL_RAY_ALPHA_MASK 0
#endif
#ifndef SL_RAY_DIRECT
#define SL_RAY_DIRECT 0
#endif
#ifndef SL_RAY_INSTANCED
#define SL_RAY_INSTANCED 0
#endif
#ifndef SL_RAY_WORLD_RECORD
#define SL_RAY_WORLD_RECORD 1
#endif
// Whether the scene has analytic spheres and triangles: a leaf tests only the kinds there are
// (llvmpipe would run both tests for every primitive).
#ifndef SL_RAY_SPHERES
#define SL_RAY_SPHERES 1
#endif
#ifndef SL_RAY_TRIANGLES
#define SL_RAY_TRIANGLES 1
#endif
// What a directly traced shadow ray (anyHit) can meet (SL_RAY_SHADOW_* bits, ray_layout.h): the
// including shader's constant, else both kinds.
#ifndef SL_RAY_SHADOW_KINDS
#define SL_RAY_SHADOW_KINDS (SL_RAY_SHADOW_SPHERES | SL_RAY_SHADOW_TRIANGLES)
#endif

// GpuBvhNode and GpuRayPrimitive arrays, one texel per vec4: 2 texels a node, 4 a primitive.
layout(set = 0, binding = SL_BINDING_RAY_NODES) uniform samplerBuffer slNodeTexels;
layout(set = 0, binding = SL_BINDING_RAY_PRIMITIVES) uniform samplerBuffer slPrimitiveTexels;
layout(set = 0, binding = SL_BINDING_RAY_PRIMITIVE_IDS) uniform usamplerBuffer slPrimitiveIdTexels;

GpuBvhNode slNode(uint i)
{
  int t = 2 * int(i);
  return GpuBvhNode(texelFetch(slNodeTexels, t), texelFetch(slNodeTexels, t + 1));
}

GpuRayPrimitive slPrimitive(uint i)
{
  int t = 4 * int(i);
  return GpuRayPrimitive(texelFetch(slPrimitiveTexels, t), texelFetch(slPrimitiveTexels, t + 1),
                         texelFetch(slPrimitiveTexels, t + 2), texelFetch(slPrimitiveIdTexels, t + 3));
}

struct SlHit {
  float t;
  vec2 barycentrics;  // triangles: of the second and third vertex
  uint primitive;     // in leaf order
  uint candidate;     // directly traced: its bit in a candidate mask (triangles after the spheres)
  uint record;        // two levels: the GpuRayRecord it is under
  uint instance;      // two levels: the scene instance
};

#if SL_RAY_ALPHA_MASK
// Whether the surface of `instance` is there at a triangle hit (barycentrics `uv`): false where an
// alpha mask cuts it out.
bool slRayAlphaPasses(GpuRayPrimitive p, uint instance, vec2 uv);
#endif

// The slab test with the exit scaled up by 1 + 2 gamma(3) (Ize 2013), so a ray along a box's face is
// not lost to rounding.
bool slHitsBox(vec3 o, vec3 invD, float tMin, float tMax, vec3 lo, vec3 hi)
{
  vec3 t0 = (lo - o) * invD, t1 = (hi - o) * invD;
  vec3 near = min(t0, t1), far = max(t0, t1);
  float enter = max(max(near.x, near.y), max(near.z, tMin));
  float exit = min(min(far.x, far.y), min(far.z, tMax));
  return enter <= exit * 1.00000024;
}

// The plane first, then the hit point's barycentrics from the vertex nearest to it: with the
// origin far from a small triangle, Moller-Trumbore's o - p0 loses the barycentrics' precision to
// cancellation (1e-3 at 700 triangle sizes away); here they keep what the hit point's float
// coordinates hold. n = p.a.w, p.b.w, p.c.w: the unnormalised normal e1 x e2. Returns t in
// (tMin, tMax), or tMax when it misses.
float slIntersectTriangle(vec3 o, vec3 d, GpuRayPrimitive p, float tMin, float tMax, out vec2 uv)
{
  vec3 n = vec3(p.a.w, p.b.w, p.c.w);
  float t = dot(p.a.xyz - o, n) / dot(d, n);
  vec3 w = o + t * d - p.a.xyz;
  float inv = 1.0 / dot(n, n);
  float u = dot(cross(w, p.c.xyz), n) * inv;
  float v = dot(cross(p.b.xyz, w), n) * inv;
  uv = vec2(u, v);
  return u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > tMin && t < tMax ? t : tMax;
}

// The nearer root of |o + t d - c|^2 = r^2 in (tMin, tMax), else tMax; the discriminant in the form
// that keeps its precision far from the sphere (Haines et al., Ray Tracing Gems, chapter 7).
float slIntersectSphere(vec3 o, vec3 d, vec4 sphere, float tMin, float tMax)
{
  vec3 f = o - sphere.xyz;
  float a = dot(d, d);
  float b = dot(f, d);
  vec3 l = f - (b / a) * d;
  float r2 = sphere.w * sphere.w;
  float disc = r2 - dot(l, l);
  float q = -b - (b >= 0.0 ? 1.0 : -1.0) * sqrt(max(a * disc, 0.0));
  float c = dot(f, f) - r2;
  float t0 = c / q, t1 = q / a;
  float near = min(t0, t1), far = max(t0, t1);
  // One select, no branch: llvmpipe would run both sides of one anyway.
  float t = near > tMin && near < tMax ? near : far > tMin && far < tMax ? far : tMax;
  return disc >= 0.0 ? t : tMax;
}

#if SL_RAY_DIRECT
// GpuRayDirect's texels: its floats and its ids.
layout(set = 0, binding = SL_BINDING_RAY_DIRECT) uniform samplerBuffer slDirectTexels;
layout(set = 0, binding = SL_BINDING_RAY_DIRECT_IDS) uniform usamplerBuffer slDirectIdTexels;

uint slDirectId(uint k) { return texelFetch(slDirectIdTexels, int(SL_RAY_DIRECT_IDS + k / 4u))[k % 4u]; }

// Candidate masks (ray_layout.h): every primitive's bit.
#define SL_RAY_FIRST_BITS(n) ((n) >= 32u ? 0xffffffffu : (1u << ((n) & 31u)) - 1u)
#define SL_RAY_BITS(n) uvec2(SL_RAY_FIRST_BITS(n), (n) <= 32u ? 0u : SL_RAY_FIRST_BITS((n) - 32u))
const uvec4 SL_RAY_EVERY = uvec4(SL_RAY_BITS(SL_RAY_DIRECT_SPHERES), SL_RAY_BITS(SL_RAY_DIRECT_TRIANGLES));

// The lowest candidate of mask m, taken out of it.
uint slNextCandidate(inout uvec2 m)
{
  bool low = m.x != 0u;
  uint word = low ? m.x : m.y;
  uint i = uint(findLSB(word)) + (low ? 0u : 32u);
  word &= word - 1u;
  m = low ? uvec2(word, m.y) : uvec2(0u, word);
  return i;
}

// The closest of the `candidates` along o + t d with t in (tMin, tMax), lowest first; the rest are
// known not to be hit (render/ray_culling.h), so the hit is the one testing all of them finds, to
// the bit. A shadow ray's (anyHit) is its closest: on llvmpipe an exit from the loop cost more than
// it saved. Loops, not unrolled code: unrolled, the program took longer to set up in every process
// and ran slower (docs/raytrace.md).
bool slTraceAmong(vec3 o, vec3 d, float tMin, float tMax, bool anyHit, uvec4 candidates, out SlHit hit)
{
  hit.t = tMax;
  hit.barycentrics = vec2(0.0);
  hit.primitive = 0u;
  hit.record = 0u;
  hit.instance = 0u;
  uint closest = 0u;
  // A shadow ray leaves out the loop over a kind of primitive that shadows nothing.
#if SL_RAY_DIRECT_SPHERES > 0
  uvec2 m = candidates.xy;
  if (!anyHit || (SL_RAY_SHADOW_KINDS & SL_RAY_SHADOW_SPHERES) != 0u) {
    [[dont_unroll]] while ((m.x | m.y) != 0u) {
      uint i = slNextCandidate(m);
      float t = slIntersectSphere(o, d, texelFetch(slDirectTexels, int(i)), tMin, hit.t);
      bool closer = t < hit.t;
      hit.t = closer ? t : hit.t;
      closest = closer ? i : closest;
    }
  }
#endif
#if SL_RAY_DIRECT_TRIANGLES > 0
  uvec2 n = candidates.zw;
  if (!anyHit || (SL_RAY_SHADOW_KINDS & SL_RAY_SHADOW_TRIANGLES) != 0u) {
    [[dont_unroll]] while ((n.x | n.y) != 0u) {
      uint i = slNextCandidate(n);
      int at = int(SL_RAY_DIRECT_TRIANGLES_AT + 3u * i);
      GpuRayPrimitive p = GpuRayPrimitive(texelFetch(slDirectTexels, at), texelFetch(slDirectTexels, at + 1),
                                          texelFetch(slDirectTexels, at + 2), uvec4(0u));
      vec2 uv;
      float t = slIntersectTriangle(o, d, p, tMin, hit.t, uv);
      bool closer = t < hit.t;
#if SL_RAY_ALPHA_MASK
      GpuRayPrimitive q = slPrimitive(slDirectId(SL_RAY_DIRECT_SPHERES + i));
      closer = closer && slRayAlphaPasses(q, q.ids.x, uv);
#endif
      hit.t = closer ? t : hit.t;
      hit.barycentrics = closer ? uv : hit.barycentrics;
      closest = closer ? SL_RAY_DIRECT_SPHERES + i : closest;
    }
  }
#endif
  hit.primitive = slDirectId(closest);
  hit.candidate = closest;
  return hit.t < tMax;
}

// The closest primitive along o + t d with t in (tMin, tMax), every primitive tested.
bool slTrace(vec3 o, vec3 d, float tMin, float tMax, bool anyHit, out SlHit hit)
{
  return slTraceAmong(o, d, tMin, tMax, anyHit, SL_RAY_EVERY, hit);
}
#else
// Whether the traversal enters a node whose box the ray enters or not (`enter`). The subgroup's
// rays traverse together (packets, Wald et al. 2001): a node is entered when any of them enters it,
// so the lanes take the same branches (llvmpipe runs both sides of a divergent branch). A lane whose
// ray misses the box tests the leaf's primitives for nothing, never wrongly: the primitive tests are
// exact. Lanes that do not run together (no convergence is promised) each traverse as their own
// packet, which is as correct.
bool slEnters(bool enter)
{
#if SL_RAY_PACKETS
  return subgroupAny(enter);
#else
  return enter;
#endif
}

// An interior node's children in the order they are pushed: the nearer last, so it is visited first
// and shortens the ray for the other.
uvec2 slChildren(uint id, GpuBvhNode node, vec3 d)
{
  uint axis = floatBitsToUint(node.hi.w) >> SL_BVH_AXIS_SHIFT;
#if SL_RAY_PACKETS
  bool negative = subgroupAdd(d[axis]) < 0.0;
#else
  bool negative = d[axis] < 0.0;
#endif
  uint left = id + 1u, right = floatBitsToUint(node.lo.w);
  return negative ? uvec2(left, right) : uvec2(right, left);
}

// The BVH from node `root` along o + t d with t in (tMin, hit.t): the closest primitive, or with
// anyHit the first found (shadow rays), into `hit`. Returns whether it found one. `instance` is
// the primitives' (SL_RAY_PER_PRIMITIVE: their ids.x), for the alpha mask.
bool slTraverse(uint root, vec3 o, vec3 d, float tMin, bool anyHit, uint instance, inout SlHit hit)
{
  // A zero component would make 0 * inf a NaN in the slab test.
  vec3 safe = mix(d, vec3(1e-30), lessThan(abs(d), vec3(1e-30)));
  vec3 invD = 1.0 / safe;
  bool found = false;
  uint stack[SL_RAY_STACK_SIZE];
  int top = 0;
  stack[top++] = root;
  while (top > 0) {
    uint id = stack[--top];
    GpuBvhNode node = slNode(id);
    if (!slEnters(slHitsBox(o, invD, tMin, hit.t, node.lo.xyz, node.hi.xyz)))
      continue;
    uint link = floatBitsToUint(node.lo.w), count = floatBitsToUint(node.hi.w) & SL_BVH_COUNT_MASK;
    if (count != 0u) {
      for (uint i = link; i < link + count; ++i) {
        GpuRayPrimitive p = slPrimitive(i);
        vec2 uv = vec2(0.0);
#if SL_RAY_SPHERES && SL_RAY_TRIANGLES
        float t = p.ids.y == SL_RAY_SPHERE ? slIntersectSphere(o, d, p.a, tMin, hit.t)
                                           : slIntersectTriangle(o, d, p, tMin, hit.t, uv);
#elif SL_RAY_SPHERES
        float t = slIntersectSphere(o, d, p.a, tMin, hit.t);
#else
        float t = slIntersectTriangle(o, d, p, tMin, hit.t, uv);
#endif
#if SL_RAY_ALPHA_MASK
        if (t < hit.t && p.ids.y != SL_RAY_SPHERE && !slRayAlphaPasses(p, instance == SL_RAY_PER_PRIMITIVE ? p.ids.x : instance, uv))
          t = hit.t;
#endif
        if (t < hit.t) {
          hit.t = t;
          hit.barycentrics = uv;
          hit.primitive = i;
          found = true;
          if (anyHit)
            return true;
        }
      }
    } else {
      uvec2 children = slChildren(id, node, d);
      stack[top++] = children.x;
      stack[top++] = children.y;
    }
  }
  return found;
}

#if SL_RAY_INSTANCED
layout(set = 0, binding = SL_BINDING_RAY_RECORDS) uniform samplerBuffer slRecordTexels;
layout(set = 0, binding = SL_BINDING_RAY_RECORD_IDS) uniform usamplerBuffer slRecordIdTexels;

// The top BVH, whose leaves hold records: a record's bottom BVH is traversed with the ray moved into
// its object space. The direction is not normalised there, so t is the same along both.
bool slTrace(vec3 o, vec3 d, float tMin, float tMax, bool anyHit, out SlHit hit)
{
  vec3 safe = mix(d, vec3(1e-30), lessThan(abs(d), vec3(1e-30)));
  vec3 invD = 1.0 / safe;
  hit.t = tMax;
  hit.barycentrics = vec2(0.0);
  hit.primitive = 0u;
  hit.candidate = 0u;
  hit.record = 0u;
  hit.instance = 0u;
  bool found = false;
  uint stack[SL_RAY_STACK_SIZE];
  int top = 0;
  stack[top++] = 0u;
  while (top > 0) {
    uint id = stack[--top];
    GpuBvhNode node = slNode(id);
    if (!slEnters(slHitsBox(o, invD, tMin, hit.t, node.lo.xyz, node.hi.xyz)))
      continue;
    uint link = floatBitsToUint(node.lo.w), count = floatBitsToUint(node.hi.w) & SL_BVH_COUNT_MASK;
    if (count != 0u) {
      for (uint r = link; r < link + count; ++r) {
        int t = 7 * int(r);
        vec4 r0 = texelFetch(slRecordTexels, t), r1 = texelFetch(slRecordTexels, t + 1), r2 = texelFetch(slRecordTexels, t + 2);
        uvec4 ids = texelFetch(slRecordIdTexels, t + 6);
        vec4 O = vec4(o, 1.0);
        vec3 ro = vec3(dot(r0, O), dot(r1, O), dot(r2, O)), rd = vec3(dot(r0.xyz, d), dot(r1.xyz, d), dot(r2.xyz, d));
        if (slTraverse(ids.x, ro, rd, tMin, anyHit, ids.y, hit)) {
          hit.record = r;
          hit.instance = ids.y;
          found = true;
          if (anyHit)
            return true;
        }
      }
    } else {
      uvec2 children = slChildren(id, node, d);
      stack[top++] = children.x;
      stack[top++] = children.y;
    }
  }
  // The world record's primitives name their instances (SL_RAY_WORLD_RECORD: there is one).
#if SL_RAY_WORLD_RECORD
  hit.instance = hit.instance == SL_RAY_PER_PRIMITIVE ? texelFetch(slPrimitiveIdTexels, 4 * int(hit.primitive) + 3).x : hit.instance;
#endif
  return found;
}
#else
// The closest primitive along o + t d with t in (tMin, tMax), or with anyHit the first found (shadow
// rays). Returns false on a miss.
bool slTrace(vec3 o, vec3 d, float tMin, float tMax, bool anyHit, out SlHit hit)
{
  hit.t = tMax;
  hit.barycentrics = vec2(0.0);
  hit.primitive = 0u;
  hit.candidate = 0u;
  hit.record = 0u;
  hit.instance = 0u;
  return slTraverse(0u, o, d, tMin, anyHit, SL_RAY_PER_PRIMITIVE, hit);
}
#endif

// Through the BVH every primitive is a candidate.
const uvec4 SL_RAY_EVERY = uvec4(~0u);
bool slTraceAmong(vec3 o, vec3 d, float tMin, float tMax, bool anyHit, uvec4 candidates, out SlHit hit)
{
  return slTrace(o, d, tMin, tMax, anyHit, hit);
}
#endif

// Where a ray leaving P on the side of normal Ng starts: P moved along Ng by a few ulps of its
// coordinates, integer arithmetic on the float bits (Wachter and Binder, Ray Tracing Gems, chapter 6),
// so it neither re-hits its own surface nor jumps over a nearby one at any distance from the origin.
vec3 slOffsetRay(vec3 P, vec3 Ng)
{
  const float origin = 1.0 / 32.0, floatScale = 1.0 / 65536.0, intScale = 256.0;
  ivec3 offset = ivec3(intScale * Ng);
  vec3 moved = vec3(intBitsToFloat(floatBitsToInt(P.x) + (P.x < 0.0 ? -offset.x : offset.x)),
                    intBitsToFloat(floatBitsToInt(P.y) + (P.y < 0.0 ? -offset.y : offset.y)),
                    intBitsToFloat(floatBitsToInt(P.z) + (P.z < 0.0 ? -offset.z : offset.z)));
  return vec3(abs(P.x) < origin ? P.x + floatScale * Ng.x : moved.x, abs(P.y) < origin ? P.y + floatScale * Ng.y : moved.y,
              abs(P.z) < origin ? P.z + floatScale * Ng.z : moved.z);
}

#endif
