// One smoothing sweep of a level: dst = damped 3x3 weighted mean of src (gs_shared.h
// propagateUpdate) for Free pixels, a copy elsewhere; the largest change into a stats slot.
// Bindings: 0 = values, 1 = inverseWeight, 2 = rhs, 3 = stats. Dispatch: threads (w, h).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "propagate_shared.h"
#include "propagate_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 0) buffer Values { float values[]; };
layout(std430, binding = 1) readonly buffer InverseWeight { float inverseWeight[]; };
layout(std430, binding = 2) readonly buffer Rhs { float rhs[]; };
layout(std430, binding = 3) buffer Stats { uint stats[]; };

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;
  if (id.x >= pc.level.x || id.y >= pc.level.y || stats[kPropagateDone] != 0u)
    return;
  uint p = padded(pc.level, int(id.x), int(id.y)), pw = pc.level.z;
  uint s = pc.select.x + p - pc.level.w; // src and dst are the level's copies
  uint d = pc.select.y + p - pc.level.w;
  float edges = (values[s - 1u] + values[s + 1u]) + (values[s - pw] + values[s + pw]);
  float corners =
      (values[s - pw - 1u] + values[s - pw + 1u]) + (values[s + pw - 1u] + values[s + pw + 1u]);
  float inv = inverseWeight[p];
  float centre = values[s];
  float value = propagateUpdate(centre, edges, corners, inv, rhs[p], inv > 0.0 ? pc.params.x : 0.0);
  values[d] = value;
  float change = abs(value - centre);
  // A plain read first skips most atomics: few changes beat the running maximum.
  if (pc.select.w != kPropagateNoSlot && floatBitsToUint(change) > stats[pc.select.w])
    atomicMax(stats[pc.select.w], floatBitsToUint(change));
}
