// One smoothing sweep of a level: dst = damped 3x3 weighted mean of src (gs_shared.h
// propagateUpdate) for Free pixels, a copy elsewhere; the largest change into a stats slot.
// Bindings: 0 = values (written, R32F storage texel buffer), 1 = inverseWeight, 2 = rhs, 3 = stats,
// 4 = values (read); 1, 2 and 4 are R32F uniform texel buffers. Dispatch: threads (ceil(w / kPropagateSmoothCols),
// ceil(h / kPropagateSmoothRows)): each invocation sweeps a block of kPropagateSmoothCols x
// kPropagateSmoothRows pixels, loading the (cols + 2) x (rows + 2) window once. On lavapipe a
// storage-buffer load or store at a per-invocation address is a loop over the lanes while a texel
// fetch is one gather (an image store one scatter), and they are the sweep's cost: hence texels, a 4 x 4 block (2.25 value
// loads per pixel where a row of 4 loaded 4.5), and no rhs read on level 0, whose rhs is 0
// (select.z = 0). The arithmetic per pixel is that of one pixel per invocation, term for term.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "gs_shared.h"
#include "propagate_common.glsl"
#include "propagate_shared.h"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, r32f) uniform writeonly imageBuffer destination;
layout(binding = 1) uniform textureBuffer inverseWeight;
layout(binding = 2) uniform textureBuffer rhs;
layout(std430, binding = 3) buffer Stats {
  uint stats[];
};
layout(binding = 4) uniform textureBuffer source;

const uint kCols = kPropagateSmoothCols, kRows = kPropagateSmoothRows;

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;
  uint i0 = id.x * kCols, j0 = id.y * kRows;
  if (i0 >= pc.level.x || j0 >= pc.level.y || stats[kPropagateDone] != 0u)
    return;
  uint w = pc.level.x, h = pc.level.y, pw = pc.level.z;
  const bool withRhs = pc.select.z != 0u;
  // Window (c, r) is padded column i0 + c and padded row j0 + r of the source copy (image column
  // i0 + c - 1, row j0 + r - 1); columns and rows past the right and top padding are clamped onto
  // it (never used).
  float v[kRows + 2][kCols + 2];
  [[unroll]] for (uint r = 0u; r < kRows + 2u; ++r) {
    uint row = pc.select.x + pw * min(j0 + r, h + 1u);
    [[unroll]] for (uint c = 0u; c < kCols + 2u; ++c)
      v[r][c] = texelFetch(source, int(row + min(i0 + c, w + 1u))).x;
  }
  float largest = 0.0;
  [[unroll]] for (uint r = 0u; r < kRows; ++r) {
    if (j0 + r >= h)
      break;
    uint pixel = pc.level.w + pw * (j0 + r + 1u) + i0 + 1u; // padded index of (i0, j0 + r)
    uint d = pc.select.y + pixel - pc.level.w;
    [[unroll]] for (uint t = 0u; t < kCols; ++t) {
      if (i0 + t >= w)
        break;
      float edges = (v[r + 1u][t] + v[r + 1u][t + 2u]) + (v[r][t + 1u] + v[r + 2u][t + 1u]);
      float corners = (v[r][t] + v[r][t + 2u]) + (v[r + 2u][t] + v[r + 2u][t + 2u]);
      float inv = texelFetch(inverseWeight, int(pixel + t)).x;
      float centre = v[r + 1u][t + 1u];
      float value = propagateUpdate(centre, edges, corners, inv,
                                    withRhs ? texelFetch(rhs, int(pixel + t)).x : 0.0,
                                    inv > 0.0 ? pc.params.x : 0.0);
      imageStore(destination, int(d + t), vec4(value));
      largest = max(largest, abs(value - centre));
    }
  }
  // A plain read first skips most atomics: few changes beat the running maximum.
  if (pc.select.w != kPropagateNoSlot && floatBitsToUint(largest) > stats[pc.select.w])
    atomicMax(stats[pc.select.w], floatBitsToUint(largest));
}
