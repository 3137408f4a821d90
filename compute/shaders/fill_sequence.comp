// Computes values[i] = scale * i + offset for every i < count: the runtime's self-test kernel.
// Bindings: 0 = uint values[] (written).
// Dispatch: count threads (any count; the guard drops the excess of the last workgroup).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "runtime_shared.h"

layout(local_size_x = 64) in;
layout(std430, binding = 0) writeonly buffer Values { uint values[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.count)
    return;
  values[i] = pc.scale * i + pc.offset;
}
