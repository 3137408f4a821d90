// Writes the solution back: caller's Free pixels (Free or Frozen) = value + offset, from the copy
// the last executed cycle left; records the residual (largest change one more plain sweep makes).
// Bindings: 0 = image (R32F storage texel buffer, PixelGrid layout), 1 = cls, 2 = values,
// 3 = inverseWeight (uniform texel buffers: R32UI, R32F, R32F; lavapipe gathers a texel fetch,
// loads a storage buffer lane by lane), 4 = stats, 5 = the block lists (R32UI uniform texel
// buffer). Dispatch: threads = the length of level 0's padded block list (its blocks with a Free
// or Frozen pixel): each invocation loads its block's window grown by one pixel once, so the
// residual's 3x3 stencils share their loads.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "gs_shared.h"
#include "propagate_shared.h"
#include "propagate_common.glsl"

layout(local_size_x = kPropagateListThreads) in;
layout(binding = 0, r32f) uniform writeonly imageBuffer image;
layout(binding = 1) uniform utextureBuffer cls;
layout(binding = 2) uniform textureBuffer values;
layout(binding = 3) uniform textureBuffer inverseWeight;
layout(std430, binding = 4) buffer Stats { uint stats[]; };
layout(binding = 5) uniform utextureBuffer blocks;

const uint kSide = kPropagateBlock;

void main() {
  uint block = texelFetch(blocks, int(pc.select.z + gl_GlobalInvocationID.x)).x;
  if (block == kPropagateNoBlock)
    return;
  const uint i0 = (block & 0xFFFFu) * kSide, j0 = (block >> 16) * kSide;
  const int w = int(pc.level.x), h = int(pc.level.y);
  const uint pw = pc.level.z;
  uint cycles = max(stats[kPropagateCycles], 1u);
  uint copy = (pc.select.x + pc.select.y * (cycles - 1u)) & 1u;
  // Window v (c, r) is padded column i0 + c and padded row j0 + r of the copy (image column
  // i0 + c - 1), clamped onto the padding ring past the level's edges (never stored).
  float v[kSide + 2][kSide + 2];
  [[unroll]] for (uint r = 0u; r < kSide + 2u; ++r) {
    uint row = copy * pc.coarse.x + pc.level.w + pw * min(j0 + r, uint(h) + 1u);
    [[unroll]] for (uint c = 0u; c < kSide + 2u; ++c)
      v[r][c] = texelFetch(values, int(row + min(i0 + c, uint(w) + 1u))).x;
  }
  float largest = 0.0;
  [[unroll]] for (uint r = 0u; r < kSide; ++r) {
    if (j0 + r >= uint(h))
      break;
    [[unroll]] for (uint t = 0u; t < kSide; ++t) {
      if (i0 + t >= uint(w))
        break;
      uint p = padded(pc.level, int(i0 + t), int(j0 + r));
      uint c = texelFetch(cls, int(p)).x;
      if (c != kFree && c != kFrozen)
        continue;
      float centre = v[r + 1u][t + 1u];
      imageStore(image, int(i0 + t + uint(w) * (j0 + r)), vec4(centre + pc.params.y));
      float edges =
          propagateEdgeSum(v[r + 1u][t], v[r + 1u][t + 2u], v[r][t + 1u], v[r + 2u][t + 1u]);
      float corners = propagateCornerSum(v[r][t], v[r][t + 2u], v[r + 2u][t], v[r + 2u][t + 2u]);
      float inv = texelFetch(inverseWeight, int(p)).x;
      largest = max(largest, abs(propagateUpdate(centre, edges, corners, inv, 0.0,
                                                 inv > 0.0 ? 1.0 : 0.0) -
                                 centre));
    }
  }
  if (floatBitsToUint(largest) > stats[kPropagateResidual]) // read first: fewer atomics
    atomicMax(stats[kPropagateResidual], floatBitsToUint(largest));
}
