// Writes the solution back: caller's Free pixels (Free or Frozen) = value + offset, from the copy
// the last executed cycle left; records the residual (largest change one more plain sweep makes).
// Bindings: 0 = image, 1 = cls, 2 = values, 3 = inverseWeight, 4 = stats; 1 to 3 are uniform texel
// buffers (R32UI, R32F, R32F: lavapipe gathers a texel fetch, loads a storage buffer lane by
// lane). Dispatch: threads (w, h).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "propagate_shared.h"
#include "propagate_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 0) buffer Image { float image[]; };
layout(binding = 1) uniform utextureBuffer cls;
layout(binding = 2) uniform textureBuffer valueTexels;
layout(binding = 3) uniform textureBuffer inverseWeight;

float values(uint k) { return texelFetch(valueTexels, int(k)).x; }
layout(std430, binding = 4) buffer Stats { uint stats[]; };

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;
  if (id.x >= pc.level.x || id.y >= pc.level.y)
    return;
  uint p = padded(pc.level, int(id.x), int(id.y));
  uint c = texelFetch(cls, int(p)).x;
  if (c != kFree && c != kFrozen)
    return;
  uint cycles = max(stats[kPropagateCycles], 1u);
  uint copy = (pc.select.x + pc.select.y * (cycles - 1u)) & 1u;
  uint s = copy * pc.coarse.x + p, pw = pc.level.z;
  image[id.x + pc.level.x * id.y] = values(s) + pc.params.y;
  float edges = propagateEdgeSum(values(s - 1u), values(s + 1u), values(s - pw), values(s + pw));
  float corners = propagateCornerSum(values(s - pw - 1u), values(s - pw + 1u), values(s + pw - 1u),
                                     values(s + pw + 1u));
  float inv = texelFetch(inverseWeight, int(p)).x;
  float change = abs(propagateUpdate(values(s), edges, corners, inv, 0.0, inv > 0.0 ? 1.0 : 0.0) -
                     values(s));
  if (floatBitsToUint(change) > stats[kPropagateResidual]) // read first: fewer atomics
    atomicMax(stats[kPropagateResidual], floatBitsToUint(change));
}
