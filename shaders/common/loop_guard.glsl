// The guard brdf/compat.cpp puts first in the condition of every loop of a user model's code
// (`while (slBrdfLoopGuard(2u) && (c))`). lavapipe silently ends an invocation's loops once they
// have run 65535 iterations together and carries on with whatever the variables hold, so an endless
// or very long loop would give wrong pixels without a word. The guard counts the iterations of the
// model's loops in the invocation, all together; at SL_BRDF_LOOP_LIMIT it ends the loop, and every
// later one at once, and the BRDF's wrapper reports it (GpuLoopReport), which the host turns into
// an error naming the model and the loop. A shader whose own loops take part of lavapipe's count
// defines a lower limit.
#ifndef SL_LOOP_GUARD_GLSL
#define SL_LOOP_GUARD_GLSL

#include "common/shared_layout.h"

#ifndef SL_BRDF_LOOP_LIMIT
#define SL_BRDF_LOOP_LIMIT 65000u
#endif
// 0 in raster stages of a device that cannot write storage buffers there: the loop still ends.
#ifndef SL_BRDF_LOOP_REPORT
#define SL_BRDF_LOOP_REPORT 1
#endif

#if SL_BRDF_LOOP_REPORT
layout(std430, set = 0, binding = SL_BINDING_BRDF_LOOPS) buffer SlBrdfLoopBlock { GpuLoopReport slBrdfLoops; };
#endif

uint slBrdfLoopIterations = 0u;
uint slBrdfLoopStopped = ~0u;  // the lowest id of a loop the guard ended
bool slBrdfLoopReported = false;

// In every loop condition: a count and a select, no branch (lavapipe executes both sides of one,
// and an atomic here would run at every iteration).
bool slBrdfLoopGuard(uint loop)
{
  slBrdfLoopIterations += 1u;
  bool go = slBrdfLoopIterations < SL_BRDF_LOOP_LIMIT;
  slBrdfLoopStopped = go ? slBrdfLoopStopped : min(slBrdfLoopStopped, loop);
  return go;
}

// After each call of the model's BRDF (brdfModelGlsl wraps it): the report, once an invocation.
void slBrdfLoopReport()
{
#if SL_BRDF_LOOP_REPORT
  if (slBrdfLoopStopped != ~0u && !slBrdfLoopReported) {
    atomicAdd(slBrdfLoops.stops, 1u);
    atomicMin(slBrdfLoops.firstLoop, slBrdfLoopStopped);
    atomicMax(slBrdfLoops.limit, SL_BRDF_LOOP_LIMIT);
    slBrdfLoopReported = true;
  }
#endif
}

#endif
