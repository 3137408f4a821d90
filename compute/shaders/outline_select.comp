// Per-pixel selection between two images by pixel class: the Free distances the depth solve
// reads (NaN elsewhere), or the rim's depths laid over the solved ones.
// Bindings: 0 = classes (uint), 1 = a, 2 = b, 3 = out (float). Dispatch: threads =
// ceil(count / kOutlineSelectPerThread), one invocation per run of consecutive pixels.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "outline_shared.h"

layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Classes {
  uint cls[];
};
layout(std430, binding = 1) readonly buffer A {
  float a[];
};
layout(std430, binding = 2) readonly buffer B {
  float b[];
};
layout(std430, binding = 3) writeonly buffer Out {
  float outValues[];
};

void main() {
  uint first = gl_GlobalInvocationID.x * kOutlineSelectPerThread;
  if (first >= pc.size.x)
    return;
  uint last = min(first + kOutlineSelectPerThread, pc.size.x);
  for (uint k = first; k < last; ++k) {
    uint c = cls[k];
    if (pc.size.y == kOutlineSelectFree)
      outValues[k] = c == 2u ? a[k] : uintBitsToFloat(0x7FC00000u);
    else
      outValues[k] = c == 1u ? b[k] : a[k];
  }
}
