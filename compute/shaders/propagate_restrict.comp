// Restriction: coarse rhs = 4 * mean residual (gs_shared.h) of the block's Free pixels, values 0.
// Bindings: 0 = values, 1 = cls, 2 = inverseWeight, 3 = rhs, 4 = stats (propagate_shared.h); 0 and
// 3 written as R32F storage texel buffers, 1 and 2 read as uniform texel buffers (R32UI, R32F),
// 5 = values and 6 = rhs read as R32F uniform texel buffers (on lavapipe a storage-buffer access
// at a per-lane address runs lane by lane, a texel fetch or image store is one gather or scatter),
// 7 = the block lists (R32UI uniform texel buffer). Dispatch: threads = the length of the fine
// level's padded block list: each invocation serves the kPropagateTransferBlock^2 coarse pixels of
// a listed fine block (an unlisted one has no Free pixel, so its coarse pixels have none either:
// their values stay 0 and their rhs is never read) from the fine window around it, loaded once
// (the 3x3 stencils of neighbouring fine
// pixels share it; on lavapipe the loads are most of the time: a block of 4x4 coarse pixels loads
// 1.6 values and 1.6 classes per fine pixel where one coarse pixel per invocation loaded 4 each).
// Neighbours that are Outside are left out by adding 0, so the sums are those of the loop over
// in-domain neighbours, term for term. Level 0 reads no rhs: it is 0 (select.y = 0).
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "gs_shared.h"
#include "propagate_shared.h"
#include "propagate_common.glsl"

layout(local_size_x = kPropagateListThreads) in;
layout(binding = 0, r32f) uniform writeonly imageBuffer valuesOut;
layout(binding = 1) uniform utextureBuffer cls;
layout(binding = 2) uniform textureBuffer inverseWeight;
layout(binding = 3, r32f) uniform writeonly imageBuffer rhsOut;
layout(std430, binding = 4) readonly buffer Stats { uint stats[]; };
layout(binding = 5) uniform textureBuffer values;
layout(binding = 6) uniform textureBuffer rhs;
layout(binding = 7) uniform utextureBuffer blocks;

const int kBlock = int(kPropagateTransferBlock), kWindow = 2 * kBlock + 2;

void main() {
  uint block = texelFetch(blocks, int(pc.select.w + gl_GlobalInvocationID.x)).x;
  if (block == kPropagateNoBlock || stats[kPropagateDone] != 0u)
    return;
  const int I0 = int(block & 0xFFFFu) * kBlock, J0 = int(block >> 16) * kBlock;
  const int w = int(pc.level.x), h = int(pc.level.y);
  const bool withRhs = pc.select.y != 0u;
  // Window pixel (a, b) is fine pixel (2 I0 - 1 + a, 2 J0 - 1 + b), clamped onto the padding ring
  // past the level's top and right edges (Outside there, never read as a value).
  uint c[kWindow][kWindow];
  float v[kWindow][kWindow];
  [[unroll]] for (int b = 0; b < kWindow; ++b)
    [[unroll]] for (int a = 0; a < kWindow; ++a) {
      uint at = padded(pc.level, min(2 * I0 - 1 + a, w), min(2 * J0 - 1 + b, h));
      c[b][a] = texelFetch(cls, int(at)).x;
      v[b][a] = texelFetch(values, int(pc.select.x + at - pc.level.w)).x;
    }
  [[unroll]] for (int y = 0; y < kBlock; ++y)
    [[unroll]] for (int x = 0; x < kBlock; ++x) {
      const int I = I0 + x, J = J0 + y;
      if (I >= int(pc.coarse.x) || J >= int(pc.coarse.y))
        continue;
      uint P = padded(pc.coarse, I, J);
      imageStore(valuesOut, int(pc.select.z + P - pc.coarse.w), vec4(0.0));
      float result = 0.0;
      if (texelFetch(cls, int(P)).x == kFree) {
        float sum = 0.0;
        int count = 0;
        [[unroll]] for (int dj = 0; dj < 2; ++dj)
          [[unroll]] for (int di = 0; di < 2; ++di) {
            const int a = 1 + 2 * x + di, b = 1 + 2 * y + dj;
            if (2 * I + di >= w || 2 * J + dj >= h || c[b][a] != kFree)
              continue;
            float centre = v[b][a];
#define GS_DIFF(dx, dy) (c[b + (dy)][a + (dx)] != kOutside ? v[b + (dy)][a + (dx)] - centre : 0.0)
            uint p = padded(pc.level, 2 * I + di, 2 * J + dj);
            sum += differenceResidual(GS_DIFF(-1, -1), GS_DIFF(0, -1), GS_DIFF(1, -1),
                                      GS_DIFF(-1, 0), GS_DIFF(1, 0), GS_DIFF(-1, 1), GS_DIFF(0, 1),
                                      GS_DIFF(1, 1), texelFetch(inverseWeight, int(p)).x,
                                      withRhs ? texelFetch(rhs, int(p)).x : 0.0);
#undef GS_DIFF
            ++count;
          }
        result = count > 0 ? 4.0 * sum / float(count) : 0.0;
      }
      imageStore(rhsOut, int(P), vec4(result));
    }
}
