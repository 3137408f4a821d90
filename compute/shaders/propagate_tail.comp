// The small end of a V-cycle in one workgroup: from level pc.level.x, whose values and rhs the
// restriction above has set, down to the coarsest and back (pre-smoothing, restriction, the
// coarsest solve, prolongation, post-smoothing per level), each step a loop over the level's
// pixels with a barrier after it. The arithmetic per pixel is that of propagate_smooth,
// propagate_restrict, propagate_coarsest and propagate_prolong (the functions of
// propagate_common.glsl and propagate_sweep.glsl, which those passes call too), so the result is
// the same bit for bit; what changes is that the coarse levels, a few thousand pixels and fewer,
// cost one dispatch instead of four per level (on lavapipe a small dispatch costs about 55 us,
// more than its work). Every level here has a right-hand side (level 0 never takes this path).
// Bindings: 0 = values, 1 = cls, 2 = inverseWeight, 3 = rhs, 4 = stats, 5 = the levels' (w, h,
// pw, base) (propagate_shared.h layouts). Dispatch: exactly one workgroup.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "propagate_shared.h"
#include "propagate_common.glsl"

layout(local_size_x = kPropagateTailThreads) in;
layout(std430, binding = 0) coherent buffer Values { float values[]; };
layout(std430, binding = 1) readonly buffer Cls { uint cls[]; };
layout(std430, binding = 2) readonly buffer InverseWeight { float inverseWeight[]; };
layout(std430, binding = 3) coherent buffer Rhs { float rhs[]; };
layout(std430, binding = 4) buffer Stats { uint stats[]; };
layout(std430, binding = 5) readonly buffer Levels { uvec4 levels[]; };

shared uint changed; // any pixel changed in this sweep of the coarsest level

#include "propagate_sweep.glsl"

void main() {
  if (gl_WorkGroupID.x != 0u || stats[kPropagateDone] != 0u) // uniform: every thread reads it
    return;
  const uint first = pc.level.x, count = pc.level.y, total = pc.coarse.z;
  const uint pre = pc.coarse.x, post = pc.coarse.y;
  const float damping = pc.params.x;
  uint cur = pc.level.z; // bit l: the copy holding level l's values
  // Down: smooth, then restrict into the next level (its values 0, its rhs the residual's).
  for (uint l = first; l + 1u < count; ++l) {
    const uvec4 lv = levels[l], cv = levels[l + 1u];
    for (uint s = 0u; s < pre; ++s) {
      uint c = (cur >> l) & 1u;
      sweepLevel(lv, c * total, (1u - c) * total, damping);
      cur ^= 1u << l;
    }
    const uint fine = ((cur >> l) & 1u) * total, coarse = ((cur >> (l + 1u)) & 1u) * total;
    const uint pw = lv.z, n = cv.x * cv.y;
    for (uint q = gl_LocalInvocationID.x; q < n; q += gl_WorkGroupSize.x) {
      const int I = int(q % cv.x), J = int(q / cv.x);
      uint P = padded(cv, I, J);
      values[coarse + P] = 0.0;
      float result = 0.0;
      if (cls[P] == kFree) {
        float sum = 0.0;
        int used = 0;
        for (int dj = 0; dj < 2; ++dj)
          for (int di = 0; di < 2; ++di) {
            const int i = 2 * I + di, j = 2 * J + dj;
            if (i >= int(lv.x) || j >= int(lv.y))
              continue;
            uint p = padded(lv, i, j);
            if (cls[p] != kFree)
              continue;
            float centre = values[fine + p];
#define GS_AT(dx, dy) (p + uint(int(dx) + int(pw) * int(dy)))
#define GS_DIFF(dx, dy)                                                                            \
  (cls[GS_AT(dx, dy)] != kOutside ? values[fine + GS_AT(dx, dy)] - centre : 0.0)
            sum += differenceResidual(GS_DIFF(-1, -1), GS_DIFF(0, -1), GS_DIFF(1, -1),
                                      GS_DIFF(-1, 0), GS_DIFF(1, 0), GS_DIFF(-1, 1), GS_DIFF(0, 1),
                                      GS_DIFF(1, 1), inverseWeight[p], rhs[p]);
#undef GS_DIFF
#undef GS_AT
            ++used;
          }
        result = used > 0 ? 4.0 * sum / float(used) : 0.0;
      }
      rhs[P] = result;
    }
    workgroupSync();
  }

  // The coarsest level (propagate_coarsest.comp).
  {
    const uint l = count - 1u, home = ((cur >> l) & 1u) * total;
    uint sweeps = solveCoarsest(levels[l], home, total - home, damping, uint(pc.params.y));
    if (gl_LocalInvocationID.x == 0u)
      atomicAdd(stats[kPropagateCoarsestSweeps], sweeps);
  }

  // Up: add the bilinear (9:3:3:1) prolongation of the correction, then smooth.
  for (uint l = count - 2u; l + 1u > first; --l) {
    const uvec4 lv = levels[l], cv = levels[l + 1u];
    const uint fine = ((cur >> l) & 1u) * total, coarse = ((cur >> (l + 1u)) & 1u) * total;
    const uint n = lv.x * lv.y;
    for (uint q = gl_LocalInvocationID.x; q < n; q += gl_WorkGroupSize.x) {
      const int i = int(q % lv.x), j = int(q / lv.x);
      uint p = padded(lv, i, j);
      if (cls[p] != kFree)
        continue;
      // The cells (I, J), (I2, J), (I, J2), (I2, J2) of the fine pixel's coarse pixel (I, J),
      // with I2 = I +- 1 toward the fine pixel (the padding ring past the level's edges).
      const int I = i / 2, J = j / 2;
      const int I2 = (i & 1) != 0 ? I + 1 : I - 1, J2 = (j & 1) != 0 ? J + 1 : J - 1;
      const uint q00 = padded(cv, I, J), q10 = padded(cv, I2, J), q01 = padded(cv, I, J2),
                 q11 = padded(cv, I2, J2);
#define GS_IN(Q) (cls[Q] != kOutside ? 1.0 : 0.0)
      const vec4 inDomain = vec4(GS_IN(q00), GS_IN(q10), GS_IN(q01), GS_IN(q11));
#undef GS_IN
      const vec4 value = vec4(inDomain.x > 0.0 ? values[coarse + q00] : 0.0,
                              inDomain.y > 0.0 ? values[coarse + q10] : 0.0,
                              inDomain.z > 0.0 ? values[coarse + q01] : 0.0,
                              inDomain.w > 0.0 ? values[coarse + q11] : 0.0);
      values[fine + p] = values[fine + p] + prolongBilinear(value, inDomain);
    }
    workgroupSync();
    for (uint s = 0u; s < post; ++s) {
      uint c = (cur >> l) & 1u;
      sweepLevel(lv, c * total, (1u - c) * total, damping);
      cur ^= 1u << l;
    }
  }
}
