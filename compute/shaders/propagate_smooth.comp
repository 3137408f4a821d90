// One smoothing sweep of a level: dst = damped 3x3 weighted mean of src (gs_shared.h
// propagateUpdate) for Free pixels, a copy elsewhere; the largest change into a stats slot.
// Bindings: 0 = values, 1 = inverseWeight, 2 = rhs, 3 = stats. Dispatch: threads
// (ceil(w / kPropagateSmoothRun), h): each invocation sweeps a run of kPropagateSmoothRun pixels
// of one row, loading the 3 x (run + 2) window once (on lavapipe a pixel per invocation spent
// most of its time on the 9 loads and the loop over invocations; neighbours loaded once serve
// three pixels each). The arithmetic per pixel is that of one pixel per invocation, term for term.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "gs_shared.h"
#include "propagate_common.glsl"
#include "propagate_shared.h"

layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 0) buffer Values {
  float values[];
};
layout(std430, binding = 1) readonly buffer InverseWeight {
  float inverseWeight[];
};
layout(std430, binding = 2) readonly buffer Rhs {
  float rhs[];
};
layout(std430, binding = 3) buffer Stats {
  uint stats[];
};

const uint kRun = kPropagateSmoothRun;

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;
  uint i0 = id.x * kRun;
  if (i0 >= pc.level.x || id.y >= pc.level.y || stats[kPropagateDone] != 0u)
    return;
  uint w = pc.level.x, pw = pc.level.z;
  // Padded column c (0 .. w + 1) of padded rows j, j + 1, j + 2 (image rows j - 1, j, j + 1) in
  // the source copy; window columns past the right padding are clamped onto it (never used).
  uint below = pc.select.x + pw * id.y, mid = below + pw, above = mid + pw;
  float b[kRun + 2], m[kRun + 2], a[kRun + 2];
  [[unroll]] for (uint c = 0u; c < kRun + 2u; ++c) {
    uint col = min(i0 + c, w + 1u);
    b[c] = values[below + col];
    m[c] = values[mid + col];
    a[c] = values[above + col];
  }
  float largest = 0.0;
  uint pixel = pc.level.w + pw * (id.y + 1u) + i0 + 1u; // padded index of (i0, j)
  uint d = pc.select.y + pixel - pc.level.w;
  [[unroll]] for (uint t = 0u; t < kRun; ++t) {
    if (i0 + t >= w)
      break;
    float edges = (m[t] + m[t + 2u]) + (b[t + 1u] + a[t + 1u]);
    float corners = (b[t] + b[t + 2u]) + (a[t] + a[t + 2u]);
    float inv = inverseWeight[pixel + t];
    float centre = m[t + 1u];
    float value =
        propagateUpdate(centre, edges, corners, inv, rhs[pixel + t], inv > 0.0 ? pc.params.x : 0.0);
    values[d + t] = value;
    largest = max(largest, abs(value - centre));
  }
  // A plain read first skips most atomics: few changes beat the running maximum.
  if (pc.select.w != kPropagateNoSlot && floatBitsToUint(largest) > stats[pc.select.w])
    atomicMax(stats[pc.select.w], floatBitsToUint(largest));
}
