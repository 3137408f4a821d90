// Bilinear (9:3:3:1) prolongation of the coarse values to the Free fine pixels, Outside coarse
// pixels left out; added (correction) or replacing (full multigrid); largest magnitude to a slot.
// Bindings: 0 = values, 1 = cls, 2 = stats. Dispatch: threads = the fine level's (w, h).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "propagate_shared.h"
#include "propagate_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 0) buffer Values { float values[]; };
layout(std430, binding = 1) readonly buffer Classes { uint cls[]; };
layout(std430, binding = 2) buffer Stats { uint stats[]; };

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;
  if (id.x >= pc.level.x || id.y >= pc.level.y || stats[kPropagateDone] != 0u)
    return;
  int i = int(id.x), j = int(id.y);
  uint p = padded(pc.level, i, j);
  if (cls[p] != kFree)
    return;
  int I = i / 2, J = j / 2;
  int I2 = (i & 1) != 0 ? I + 1 : I - 1, J2 = (j & 1) != 0 ? J + 1 : J - 1;
  uint cells[4] = uint[4](padded(pc.coarse, I, J), padded(pc.coarse, I2, J),
                          padded(pc.coarse, I, J2), padded(pc.coarse, I2, J2));
  const float weights[4] = float[4](9.0, 3.0, 3.0, 1.0);
  float sum = 0.0, weight = 0.0;
  for (int k = 0; k < 4; ++k)
    if (cls[cells[k]] != kOutside) {
      sum += weights[k] * values[pc.select.z + cells[k] - pc.coarse.w];
      weight += weights[k];
    }
  float value = sum / weight; // the block's own coarse pixel is never Outside
  uint x = pc.select.x + p - pc.level.w;
  values[x] = pc.params.z > 0.5 ? values[x] + value : value;
  if (pc.select.w != kPropagateNoSlot && floatBitsToUint(abs(value)) > stats[pc.select.w])
    atomicMax(stats[pc.select.w], floatBitsToUint(abs(value))); // read first: fewer atomics
}
