// One or two smoothing sweeps of a level in one pass: dst = damped 3x3 weighted mean of src
// (gs_shared.h propagateUpdate) for Free pixels, a copy elsewhere, applied coarse.x times (1 or 2);
// each sweep's largest change into its stats slot (select.w, then select.w + 1).
// Bindings: 0 = values (written, R32F storage texel buffer), 1 = inverseWeight, 2 = rhs, 3 = stats,
// 4 = values (read); 1, 2 and 4 are R32F uniform texel buffers; 5 = the block lists (R32UI uniform
// texel buffer, propagate_shared.h). Dispatch: threads = the length of the level's padded block
// list: each invocation owns a listed block of kPropagateSmoothCols x kPropagateSmoothRows pixels
// (blocks with no Free pixel are not listed: they would only copy). It loads the block's window
// grown by 2 pixels
// per side once, computes the first sweep on the block grown by 1 (its ring is the neighbouring
// blocks' first sweep, computed again here, bit for bit) and the second on the block, and stores
// only that: two sweeps cost one pass of loads and stores, which on lavapipe are the sweep's cost
// (a storage-buffer load or store at a per-invocation address is a loop over the lanes, a texel
// fetch one gather, an image store one scatter: hence texels). Level 0 reads no rhs: it is 0
// (select.z = 0). The arithmetic per pixel is that of one sweep per dispatch, term for term.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "gs_shared.h"
#include "propagate_common.glsl"
#include "propagate_shared.h"

layout(local_size_x = kPropagateListThreads) in;
layout(binding = 0, r32f) uniform writeonly imageBuffer destination;
layout(binding = 1) uniform textureBuffer inverseWeight;
layout(binding = 2) uniform textureBuffer rhs;
layout(std430, binding = 3) buffer Stats {
  uint stats[];
};
layout(binding = 4) uniform textureBuffer source;
layout(binding = 5) uniform utextureBuffer blocks;

const uint kCols = kPropagateSmoothCols, kRows = kPropagateSmoothRows;

void recordLargest(uint slot, float largest) {
  // A plain read first skips most atomics: few changes beat the running maximum.
  if (floatBitsToUint(largest) > stats[slot])
    atomicMax(stats[slot], floatBitsToUint(largest));
}

void main() {
  uint block = texelFetch(blocks, int(pc.coarse.y + gl_GlobalInvocationID.x)).x;
  if (block == kPropagateNoBlock || stats[kPropagateDone] != 0u)
    return;
  uint i0 = (block & 0xFFFFu) * kCols, j0 = (block >> 16) * kRows;
  const int w = int(pc.level.x), h = int(pc.level.y);
  const uint pw = pc.level.z;
  const bool withRhs = pc.select.z != 0u, twoSweeps = pc.coarse.x == 2u;
  // Window v (c, r) is padded column i0 + c - 1 and padded row j0 + r - 1 of the source copy
  // (image column i0 + c - 2), clamped onto the padding ring: a clamped sample is only ever read
  // by a ring pixel, whose weight is 0, or by a pixel past the level's edge, never stored.
  float v[kRows + 4][kCols + 4];
  [[unroll]] for (uint r = 0u; r < kRows + 4u; ++r) {
    uint row = pc.select.x + pw * uint(clamp(int(j0 + r) - 1, 0, h + 1));
    [[unroll]] for (uint c = 0u; c < kCols + 4u; ++c)
      v[r][c] = texelFetch(source, int(row + uint(clamp(int(i0 + c) - 1, 0, w + 1)))).x;
  }
  // First sweep m (c, r) at padded column i0 + c, row j0 + r (the block grown by one pixel).
  float m[kRows + 2][kCols + 2], inv[kRows + 2][kCols + 2], b[kRows + 2][kCols + 2];
  float largest = 0.0;
  [[unroll]] for (uint r = 0u; r < kRows + 2u; ++r) {
    uint row = pc.level.w + pw * min(j0 + r, uint(h) + 1u);
    [[unroll]] for (uint c = 0u; c < kCols + 2u; ++c) {
      uint p = row + min(i0 + c, uint(w) + 1u);
      float edges =
          propagateEdgeSum(v[r + 1u][c], v[r + 1u][c + 2u], v[r][c + 1u], v[r + 2u][c + 1u]);
      float corners = propagateCornerSum(v[r][c], v[r][c + 2u], v[r + 2u][c], v[r + 2u][c + 2u]);
      float centre = v[r + 1u][c + 1u];
      inv[r][c] = texelFetch(inverseWeight, int(p)).x;
      b[r][c] = withRhs ? texelFetch(rhs, int(p)).x : 0.0;
      m[r][c] = propagateUpdate(centre, edges, corners, inv[r][c], b[r][c],
                                inv[r][c] > 0.0 ? pc.params.x : 0.0);
      // The block's own pixels (past the level's edge they are padding: change 0).
      if (r >= 1u && r <= kRows && c >= 1u && c <= kCols)
        largest = max(largest, abs(m[r][c] - centre));
    }
  }
  const bool recording = pc.select.w != kPropagateNoSlot;
  if (recording)
    recordLargest(pc.select.w, largest);
  largest = 0.0;
  [[unroll]] for (uint r = 0u; r < kRows; ++r) {
    if (j0 + r >= uint(h))
      break;
    uint d = pc.select.y + pw * (j0 + r + 1u) + i0 + 1u; // padded index of (i0, j0 + r)
    [[unroll]] for (uint t = 0u; t < kCols; ++t) {
      if (i0 + t >= uint(w))
        break;
      float value = m[r + 1u][t + 1u];
      if (twoSweeps) {
        float edges =
            propagateEdgeSum(m[r + 1u][t], m[r + 1u][t + 2u], m[r][t + 1u], m[r + 2u][t + 1u]);
        float corners = propagateCornerSum(m[r][t], m[r][t + 2u], m[r + 2u][t], m[r + 2u][t + 2u]);
        float weight = inv[r + 1u][t + 1u];
        value = propagateUpdate(m[r + 1u][t + 1u], edges, corners, weight, b[r + 1u][t + 1u],
                                weight > 0.0 ? pc.params.x : 0.0);
        largest = max(largest, abs(value - m[r + 1u][t + 1u]));
      }
      imageStore(destination, int(d + t), vec4(value));
    }
  }
  if (recording && twoSweeps)
    recordLargest(pc.select.w + 1u, largest);
}
