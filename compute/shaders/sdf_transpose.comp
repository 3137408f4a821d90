// Copies the propagation state between its z-slab layout (sdf_shared.h) and the x-major layout
// of the x plane sweeps (node (i, j, k) in x-slab i / P at local index j + ny * (k + nz * (i % P)),
// P = pc.work.x planes per slab), so that those sweeps read and write whole contiguous x-planes.
// Bindings: 0 = z-layout state slabs[], 1 = x-major state slabs[] (8 bytes per node, as uvec2).
// Spec constant 0 = TO_X (1: z-layout to x-major, 0: back). pc.dims.w = z-layers per slab.
// Dispatch: threads = (ny, ceil(nx / kRun), nz), local 64x1x1: lanes are neighbouring j, so the
// x-major side is one contiguous run per node and the z-layout side reads (or writes) each lane's
// kRun consecutive nodes along i, one cache line; k and i, hence both slabs, are uniform.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(constant_id = 0) const uint TO_X = 1u;
layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer State { uvec2 v[]; } state[kSdfMaxSlabs];
layout(std430, binding = 1) buffer StateX { uvec2 v[]; } stateX[kSdfMaxSlabs];

const uint kRun = 8u; // nodes along i per thread: 64 bytes of the z-layout side

void main() {
  uvec3 dims = pc.dims.xyz;
  uint j = gl_GlobalInvocationID.x, iBegin = gl_GlobalInvocationID.y * kRun,
       k = gl_GlobalInvocationID.z;
  if (j >= dims.y || iBegin >= dims.x || k >= dims.z)
    return;
  uint planesPerSlab = pc.work.x;
  uint slab = sdfSlab(k);
  uint base = sdfLocalIndex(uvec3(0u, j, k), slab);
  uint iEnd = min(iBegin + kRun, dims.x);
  for (uint i = iBegin; i < iEnd; ++i) {
    uint slabX = i / planesPerSlab; // uniform: i is the same in every lane
    uint indexX = j + dims.y * (k + dims.z * (i - slabX * planesPerSlab));
    if (TO_X == 1u)
      stateX[slabX].v[indexX] = state[slab].v[base + i];
    else
      state[slab].v[base + i] = stateX[slabX].v[indexX];
  }
}
