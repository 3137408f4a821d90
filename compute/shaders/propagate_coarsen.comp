// Full-multigrid set-up: the coarse problem's values are the block means of the fine Fixed values
// (Fixed or Frozen pixels), else of the fine Free ones, else 0 (engine/propagate.cpp, coarsen),
// written to both copies of the coarse level.
// Bindings: 0 = values (R32F storage texel buffer), 1 = cls (R32UI uniform texel buffer).
// Dispatch: threads = the coarse level's (w, h).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "propagate_shared.h"
#include "propagate_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, r32f) uniform imageBuffer values;
layout(binding = 1) uniform utextureBuffer cls;

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;
  if (id.x >= pc.coarse.x || id.y >= pc.coarse.y)
    return;
  float fixedSum = 0.0, freeSum = 0.0;
  int fixedCount = 0, freeCount = 0;
  for (int dj = 0; dj < 2; ++dj)
    for (int di = 0; di < 2; ++di) {
      int i = 2 * int(id.x) + di, j = 2 * int(id.y) + dj;
      if (i >= int(pc.level.x) || j >= int(pc.level.y))
        continue;
      uint p = padded(pc.level, i, j);
      float v = imageLoad(values, int(pc.select.x + p - pc.level.w)).x;
      uint c = texelFetch(cls, int(p)).x;
      if (c == kFixed || c == kFrozen) {
        fixedSum += v;
        ++fixedCount;
      } else if (c == kFree) {
        freeSum += v;
        ++freeCount;
      }
    }
  uint P = padded(pc.coarse, int(id.x), int(id.y));
  const vec4 value = vec4(fixedCount > 0  ? fixedSum / float(fixedCount)
                         : freeCount > 0 ? freeSum / float(freeCount)
                                         : 0.0);
  imageStore(values, int(pc.select.z + P - pc.coarse.w), value);
  imageStore(values, int(pc.select.y + P - pc.coarse.w), value);
}
