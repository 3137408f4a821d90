// Copies the propagation state between its z-slab layout (sdf_shared.h) and the x-major layout
// of the x plane sweeps (node (i, j, k) in x-slab i / P at local index j + ny * (k + nz * (i % P)),
// P = pc.work.x planes per slab), so that those sweeps read and write whole contiguous x-planes.
// Bindings: 0 = z-layout state slabs[], 1 = x-major state slabs[] (8 bytes per node, as uvec2),
// 2 = the source layout's slabs as one texel buffer (WHOLE; sdf_gpu.cpp's whole views).
// Spec constants 0 = TO_X (1: z-layout to x-major, 0: back), 1 = WHOLE (1: read the source
// through binding 2, slabs pc.work.y nodes apart). pc.dims.w = z-layers per slab.
// Dispatch: threads = (ny, ceil(nx / kRun), nz), local 64x1x1: lanes are neighbouring j, so the
// x-major side is one contiguous run per node and the z-layout side reads (or writes) each lane's
// kRun consecutive nodes along i, one cache line; k and i, hence both slabs, are uniform.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(constant_id = 0) const uint TO_X = 1u;
layout(constant_id = 1) const uint WHOLE = 0u;
layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer State { uvec2 v[]; } state[kSdfMaxSlabs];
layout(std430, binding = 1) buffer StateX { uvec2 v[]; } stateX[kSdfMaxSlabs];
// On lavapipe a texel load is one gather for all lanes, a storage-buffer load a loop over them.
layout(binding = 2, rg32ui) uniform readonly uimageBuffer source;

const uint kRun = 8u; // nodes along i per thread: 64 bytes of the z-layout side

void main() {
  uvec3 dims = pc.dims.xyz;
  uint j = gl_GlobalInvocationID.x, iBegin = gl_GlobalInvocationID.y * kRun,
       k = gl_GlobalInvocationID.z;
  if (j >= dims.y || iBegin >= dims.x || k >= dims.z)
    return;
  uint planesPerSlab = pc.work.x, sourceStride = pc.work.y;
  uint slab = sdfSlab(k);
  uint base = sdfLocalIndex(uvec3(0u, j, k), slab);
  uint iEnd = min(iBegin + kRun, dims.x);
  // x-slab and plane within it of node iBegin, stepped along i (no division per node); the same
  // in every lane.
  uint slabX = iBegin / planesPerSlab, plane = iBegin - slabX * planesPerSlab;
  uint planeStep = dims.y * dims.z;
  uint indexX = j + dims.y * k + planeStep * plane;
  for (uint i = iBegin; i < iEnd; ++i) {
    if (TO_X == 1u) {
      stateX[slabX].v[indexX] = WHOLE == 1u
                                    ? imageLoad(source, int(slab * sourceStride + base + i)).xy
                                    : state[slab].v[base + i];
    } else {
      state[slab].v[base + i] = WHOLE == 1u
                                    ? imageLoad(source, int(slabX * sourceStride + indexX)).xy
                                    : stateX[slabX].v[indexX];
    }
    indexX += planeStep;
    if (++plane == planesPerSlab) {
      ++slabX;
      plane = 0u;
      indexX -= planeStep * planesPerSlab;
    }
  }
}
