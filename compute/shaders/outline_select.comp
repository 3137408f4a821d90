// Per-pixel selection between two images by pixel class: the Free distances the depth solve
// reads (NaN elsewhere), or the rim's depths laid over the solved ones.
// Bindings: 0 = classes (uint), 1 = a, 2 = b, 3 = out (float), each holding whole groups of 4
// (the last group padded), read and written as vec4: lavapipe runs a storage-buffer access at a
// per-lane address lane by lane, so one access per 4 pixels is a quarter of the work. Dispatch:
// threads = ceil(count / kOutlineSelectPerThread), one invocation per run of consecutive pixels
// (whole groups of 4; the last group's padding is written too).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "outline_shared.h"

layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Classes {
  uvec4 cls[];
};
layout(std430, binding = 1) readonly buffer A {
  vec4 a[];
};
layout(std430, binding = 2) readonly buffer B {
  vec4 b[];
};
layout(std430, binding = 3) writeonly buffer Out {
  vec4 outValues[];
};

void main() {
  uint first = gl_GlobalInvocationID.x * (kOutlineSelectPerThread / 4u);
  uint groups = (pc.size.x + 3u) / 4u;
  if (first >= groups)
    return;
  uint last = min(first + kOutlineSelectPerThread / 4u, groups);
  for (uint g = first; g < last; ++g) {
    uvec4 c = cls[g];
    if (pc.size.y == kOutlineSelectFree)
      outValues[g] = mix(vec4(uintBitsToFloat(0x7FC00000u)), a[g], equal(c, uvec4(2u)));
    else
      outValues[g] = mix(a[g], b[g], equal(c, uvec4(1u)));
  }
}
