// Bilinear (9:3:3:1) prolongation of the coarse values to the Free fine pixels, Outside coarse
// pixels left out; added (correction) or replacing (full multigrid); largest magnitude to a slot.
// Bindings: 0 = values (R32F storage texel buffer), 1 = cls (R32UI uniform texel buffer), 2 = stats
// (on lavapipe a storage-buffer access at a per-lane address runs lane by lane, an image load or
// store is one gather or scatter), 3 = the block lists (R32UI uniform texel buffer). Dispatch:
// threads = the length of the fine level's padded block list: each invocation serves a listed
// fine block (an unlisted one has no Free pixel to correct), the fine pixels of a block of
// kPropagateTransferBlock^2 coarse pixels, from the coarse window around it, loaded once (one
// coarse pixel per invocation loaded each coarse pixel nine times). Outside coarse
// pixels add 0 to both sums, so the sums are those of the loop over the others, term for term.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "gs_shared.h"
#include "propagate_shared.h"
#include "propagate_common.glsl"

layout(local_size_x = kPropagateListThreads) in;
layout(binding = 0, r32f) uniform imageBuffer values;
layout(binding = 1) uniform utextureBuffer cls;
layout(std430, binding = 2) buffer Stats { uint stats[]; };
layout(binding = 3) uniform utextureBuffer blocks;

const int kBlock = int(kPropagateTransferBlock), kWindow = kBlock + 2;

void main() {
  uint block = texelFetch(blocks, int(pc.select.y + gl_GlobalInvocationID.x)).x;
  if (block == kPropagateNoBlock || stats[kPropagateDone] != 0u)
    return;
  const int I0 = int(block & 0xFFFFu) * kBlock, J0 = int(block >> 16) * kBlock;
  // Coarse window (a, b) is coarse pixel (I0 - 1 + a, J0 - 1 + b), clamped onto the padding ring
  // past the level's top and right edges (Outside there).
  float cv[kWindow][kWindow], cw[kWindow][kWindow];
  [[unroll]] for (int b = 0; b < kWindow; ++b)
    [[unroll]] for (int a = 0; a < kWindow; ++a) {
      uint q = padded(pc.coarse, min(I0 - 1 + a, int(pc.coarse.x)),
                      min(J0 - 1 + b, int(pc.coarse.y)));
      bool inDomain = texelFetch(cls, int(q)).x != kOutside;
      cw[b][a] = inDomain ? 1.0 : 0.0;
      cv[b][a] = inDomain ? imageLoad(values, int(pc.select.z + q - pc.coarse.w)).x : 0.0;
    }
  float largest = 0.0;
  [[unroll]] for (int y = 0; y < kBlock; ++y)
    [[unroll]] for (int x = 0; x < kBlock; ++x)
      [[unroll]] for (int dj = 0; dj < 2; ++dj)
        [[unroll]] for (int di = 0; di < 2; ++di) {
          int i = 2 * (I0 + x) + di, j = 2 * (J0 + y) + dj;
          if (i >= int(pc.level.x) || j >= int(pc.level.y))
            continue;
          uint p = padded(pc.level, i, j);
          if (texelFetch(cls, int(p)).x != kFree)
            continue;
          // The cells (I, J), (I2, J), (I, J2), (I2, J2) of the fine pixel's coarse pixel (I, J),
          // with I2 = I +- 1 toward the fine pixel.
          const int a = 1 + x, b = 1 + y, a2 = di != 0 ? a + 1 : a - 1, b2 = dj != 0 ? b + 1 : b - 1;
          float value = prolongBilinear(vec4(cv[b][a], cv[b][a2], cv[b2][a], cv[b2][a2]),
                                        vec4(cw[b][a], cw[b][a2], cw[b2][a], cw[b2][a2]));
          int at = int(pc.select.x + p - pc.level.w);
          imageStore(values, at, vec4(pc.params.z > 0.5 ? imageLoad(values, at).x + value : value));
          largest = max(largest, abs(value));
        }
  if (pc.select.w != kPropagateNoSlot && floatBitsToUint(largest) > stats[pc.select.w])
    atomicMax(stats[pc.select.w], floatBitsToUint(largest)); // read first: fewer atomics
}
