// Restriction: coarse rhs = 4 * mean residual (gs_shared.h) of the block's Free pixels, values 0.
// Bindings: 0 = values, 1 = cls, 2 = inverseWeight, 3 = rhs, 4 = stats (propagate_shared.h).
// Dispatch: threads = the coarse level's (w, h).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "propagate_shared.h"
#include "propagate_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 0) buffer Values { float values[]; };
layout(std430, binding = 1) readonly buffer Classes { uint cls[]; };
layout(std430, binding = 2) readonly buffer InverseWeight { float inverseWeight[]; };
layout(std430, binding = 3) buffer Rhs { float rhs[]; };
layout(std430, binding = 4) readonly buffer Stats { uint stats[]; };

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;
  if (id.x >= pc.coarse.x || id.y >= pc.coarse.y || stats[kPropagateDone] != 0u)
    return;
  uint P = padded(pc.coarse, int(id.x), int(id.y));
  values[pc.select.z + P - pc.coarse.w] = 0.0;
  float result = 0.0;
  if (cls[P] == kFree) {
    const int pw = int(pc.level.z);
    float sum = 0.0;
    int count = 0;
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        int i = 2 * int(id.x) + di, j = 2 * int(id.y) + dj;
        if (i >= int(pc.level.x) || j >= int(pc.level.y))
          continue;
        uint p = padded(pc.level, i, j);
        if (cls[p] != kFree)
          continue;
        uint x = pc.select.x + p - pc.level.w;
        float centre = values[x];
        float edges = 0.0, corners = 0.0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            int o = dx + pw * dy;
            if (o == 0 || cls[uint(int(p) + o)] == kOutside)
              continue;
            float difference = values[uint(int(x) + o)] - centre;
            if (dx == 0 || dy == 0)
              edges += difference;
            else
              corners += difference;
          }
        sum += propagateResidual(edges, corners, inverseWeight[p], rhs[p]);
        ++count;
      }
    result = count > 0 ? 4.0 * sum / float(count) : 0.0;
  }
  rhs[P] = result;
}
