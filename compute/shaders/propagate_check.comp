// End of a cycle: its change (the sum of its level-0 slots, as engine/propagate.cpp's vCycle
// returns) is compared with the threshold and the stall rule; sets kPropagateDone to skip the rest.
// Bindings: 0 = stats. Dispatch: one thread.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "propagate_shared.h"

layout(local_size_x = 1) in;
layout(std430, binding = 0) buffer Stats { uint stats[]; };

void main() {
  if (gl_GlobalInvocationID.x != 0u || stats[kPropagateDone] != 0u)
    return;
  float change = 0.0;
  for (uint s = 0u; s < pc.level.y; ++s)
    change += uintBitsToFloat(stats[pc.level.x + s]);
  stats[kPropagateCycles] += 1u;
  stats[kPropagateLastChange] = floatBitsToUint(change);
  float best = uintBitsToFloat(stats[kPropagateBest]);
  if (change < pc.params.x) {
    stats[kPropagateConverged] = 1u;
    stats[kPropagateDone] = 1u;
    return;
  }
  if (stats[kPropagateCycles] == 1u || change < 0.9 * best) { // the first cycle sets the best
    stats[kPropagateBest] = floatBitsToUint(change);
    stats[kPropagateStalled] = 0u;
  } else if (++stats[kPropagateStalled] >= 4u) {
    stats[kPropagateDone] = 1u;
  }
}
