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

#include "propagate_sweep.glsl"

void main() {
  if (gl_WorkGroupID.x != 0u || stats[kPropagateDone] != 0u) // uniform: every thread reads it
    return;
  // select.x and .y are the copies' offsets of the level's first padded pixel.
  uint sweeps = solveCoarsest(pc.level, pc.select.x - pc.level.w, pc.select.y - pc.level.w,
                              pc.params.x, uint(pc.params.w));
  if (gl_LocalInvocationID.x == 0u)
    atomicAdd(stats[kPropagateCoarsestSweeps], sweeps);
}
