// Body view finalize: ordered depth bits -> float bits (NaN if uncovered); top front z -> info[0].
// Bindings: 0 = crossings, 1 = front, 2 = back, 3 = info (layouts in body_view_shared.h).
// Dispatch: one thread per pixel, threads (width, height).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "body_view_shared.h"
#include "body_view_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 0) readonly buffer Crossings { uint crossings[]; };
layout(std430, binding = 1) buffer Front { uint front[]; };
layout(std430, binding = 2) buffer Back { uint back[]; };
layout(std430, binding = 3) buffer Info { uint info[]; };

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;
  if (id.x >= pc.dims.x || id.y >= pc.dims.y)
    return;
  uint k = id.x + pc.dims.x * id.y;
  if (crossings[k] == 0u) {
    front[k] = 0x7FC00000u; // quiet NaN
    back[k] = 0x7FC00000u;
    return;
  }
  uint f = front[k];
  if (f > info[0]) // a plain read skips most atomics
    atomicMax(info[0], f);
  front[k] = floatBitsToUint(bodyViewFromOrderedBits(f));
  back[k] = floatBitsToUint(bodyViewFromOrderedBits(back[k]));
}
