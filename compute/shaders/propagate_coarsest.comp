// The coarsest level solved by plain sweeps to a fixed point (no change) or pc.params.w sweeps,
// in one workgroup ping-ponging between the level's two copies; the result ends in copy select.x.
// Bindings: 0 = values, 1 = inverseWeight, 2 = rhs, 3 = stats. Dispatch: exactly one workgroup.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "propagate_shared.h"
#include "propagate_common.glsl"

layout(local_size_x = kPropagateCoarsestThreads) in;
layout(std430, binding = 0) coherent buffer Values { float values[]; };
layout(std430, binding = 1) readonly buffer InverseWeight { float inverseWeight[]; };
layout(std430, binding = 2) readonly buffer Rhs { float rhs[]; };
layout(std430, binding = 3) buffer Stats { uint stats[]; };

shared uint changed; // any pixel changed in this sweep

void main() {
  if (gl_WorkGroupID.x != 0u || stats[kPropagateDone] != 0u) // uniform: every thread reads it
    return;
  const uint w = pc.level.x, n = pc.level.x * pc.level.y, pw = pc.level.z;
  uint src = pc.select.x, dst = pc.select.y;
  uint sweeps = 0u;
  for (uint sweep = 0u; sweep < uint(pc.params.w); ++sweep) {
    barrier(); // everyone has read `changed`
    if (gl_LocalInvocationID.x == 0u)
      changed = 0u;
    barrier();
    for (uint q = gl_LocalInvocationID.x; q < n; q += gl_WorkGroupSize.x) {
      uint p = padded(pc.level, int(q % w), int(q / w)), o = p - pc.level.w;
      uint s = src + o;
      float edges =
          propagateEdgeSum(values[s - 1u], values[s + 1u], values[s - pw], values[s + pw]);
      float corners = propagateCornerSum(values[s - pw - 1u], values[s - pw + 1u],
                                         values[s + pw - 1u], values[s + pw + 1u]);
      float inv = inverseWeight[p];
      float value =
          propagateUpdate(values[s], edges, corners, inv, rhs[p], inv > 0.0 ? pc.params.x : 0.0);
      if (value != values[s])
        changed = 1u;
      values[dst + o] = value;
    }
    memoryBarrierBuffer();
    memoryBarrierShared();
    barrier();
    ++sweeps;
    uint t = src;
    src = dst;
    dst = t;
    if (changed == 0u)
      break;
  }
  if (src != pc.select.x) { // the result is in the other copy: copy it back
    for (uint q = gl_LocalInvocationID.x; q < n; q += gl_WorkGroupSize.x) {
      uint o = padded(pc.level, int(q % w), int(q / w)) - pc.level.w;
      values[pc.select.x + o] = values[src + o];
    }
  }
  if (gl_LocalInvocationID.x == 0u)
    atomicAdd(stats[kPropagateCoarsestSweeps], sweeps);
}
