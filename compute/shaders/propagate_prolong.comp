// Bilinear (9:3:3:1) prolongation of the coarse values to the Free fine pixels, Outside coarse
// pixels left out; added (correction) or replacing (full multigrid); largest magnitude to a slot.
// Bindings: 0 = values (R32F storage texel buffer), 1 = cls (R32UI uniform texel buffer), 2 = stats
// (on lavapipe a storage-buffer access at a per-lane address runs lane by lane, an image load or
// store is one gather or scatter). Dispatch: threads = the coarse level's (w, h): each
// invocation serves the 2x2 fine block of its coarse pixel from the 3x3 coarse window around it,
// loaded once (on lavapipe a fine pixel per invocation spent most of its time loading the same
// coarse pixels four times). Outside coarse pixels add 0 to both sums, so the sums are those of
// the loop over the others, term for term.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "gs_shared.h"
#include "propagate_shared.h"
#include "propagate_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, r32f) uniform imageBuffer values;
layout(binding = 1) uniform utextureBuffer cls;
layout(std430, binding = 2) buffer Stats { uint stats[]; };

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;
  if (id.x >= pc.coarse.x || id.y >= pc.coarse.y || stats[kPropagateDone] != 0u)
    return;
  const int I = int(id.x), J = int(id.y);
  // Coarse window (a, b), a, b in 0..2, is coarse pixel (I - 1 + a, J - 1 + b): the padding ring
  // covers the window's edge.
  float cv[3][3], cw[3][3];
  [[unroll]] for (int b = 0; b < 3; ++b)
    [[unroll]] for (int a = 0; a < 3; ++a) {
      uint q = padded(pc.coarse, I - 1 + a, J - 1 + b);
      bool inDomain = texelFetch(cls, int(q)).x != kOutside;
      cw[b][a] = inDomain ? 1.0 : 0.0;
      cv[b][a] = inDomain ? imageLoad(values, int(pc.select.z + q - pc.coarse.w)).x : 0.0;
    }
  const float weights[4] = float[4](9.0, 3.0, 3.0, 1.0);
  float largest = 0.0;
  [[unroll]] for (int dj = 0; dj < 2; ++dj)
    [[unroll]] for (int di = 0; di < 2; ++di) {
      int i = 2 * I + di, j = 2 * J + dj;
      if (i >= int(pc.level.x) || j >= int(pc.level.y))
        continue;
      uint p = padded(pc.level, i, j);
      if (texelFetch(cls, int(p)).x != kFree)
        continue;
      // The cells (I, J), (I2, J), (I, J2), (I2, J2) with I2 = I +- 1 toward the fine pixel.
      const int a2 = di != 0 ? 2 : 0, b2 = dj != 0 ? 2 : 0;
      float sum = 0.0, weight = 0.0;
      sum += weights[0] * cv[1][1];
      weight += weights[0] * cw[1][1];
      sum += weights[1] * cv[1][a2];
      weight += weights[1] * cw[1][a2];
      sum += weights[2] * cv[b2][1];
      weight += weights[2] * cw[b2][1];
      sum += weights[3] * cv[b2][a2];
      weight += weights[3] * cw[b2][a2];
      float value = sum / weight; // the block's own coarse pixel is never Outside
      int x = int(pc.select.x + p - pc.level.w);
      imageStore(values, x, vec4(pc.params.z > 0.5 ? imageLoad(values, x).x + value : value));
      largest = max(largest, abs(value));
    }
  if (pc.select.w != kPropagateNoSlot && floatBitsToUint(largest) > stats[pc.select.w])
    atomicMax(stats[pc.select.w], floatBitsToUint(largest)); // read first: fewer atomics
}
