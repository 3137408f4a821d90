// Clears one slab: state to kSdfEmpty (no triangle yet) and scratch to 0 (no crossings), 16 bytes
// per store. A shader, not vkCmdFillBuffer, which lavapipe runs at well under 1 GB/s.
// Bindings: 0 = state slabs[], 1 = scratch slabs[] (as uvec4; sizes padded to 16 bytes).
// Dispatch: one thread per 8 nodes of slab pc.work.z, 2D-folded; pc.work.y = the state slab's
// node count, pc.work.w = the scratch slab's (the state may be the x-major copy of
// sdf_transpose.comp, whose slabs differ; 0 = leave that slab).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "sdf_shared.h"

layout(local_size_x = 64) in;
layout(std430, binding = 0) writeonly buffer State { uvec4 v[]; } state[kSdfMaxSlabs];
layout(std430, binding = 1) writeonly buffer Scratch { uvec4 v[]; } scratch[kSdfMaxSlabs];

void main() {
  uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  uint n = gl_GlobalInvocationID.x + stride * gl_GlobalInvocationID.y;
  if (gl_GlobalInvocationID.x >= stride || gl_GlobalInvocationID.y >= gl_NumWorkGroups.y)
    return;
  uint slab = pc.work.z; // uniform over the dispatch
  uint stateVectors = (pc.work.y + 1u) / 2u, scratchVectors = (pc.work.w + 3u) / 4u;
  for (uint i = 4u * n; i < min(4u * n + 4u, stateVectors); ++i)
    state[slab].v[i] = uvec4(0xFFFFFFFFu);
  for (uint i = 2u * n; i < min(2u * n + 2u, scratchVectors); ++i)
    scratch[slab].v[i] = uvec4(0u);
}
