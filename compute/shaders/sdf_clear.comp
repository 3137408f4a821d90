// Clears one slab: state to kSdfEmpty (no triangle yet) and scratch to 0 (no crossings). A shader,
// not vkCmdFillBuffer, because lavapipe fills at well under 1 GB/s.
// Bindings: 0 = state slabs[], 1 = scratch slabs[].
// Dispatch: one thread per 4 nodes of slab pc.work.z (pc.work.y = its node count), 2D-folded.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "gs_shared.h"
#include "sdf_shared.h"

layout(local_size_x = 64) in;
layout(std430, binding = 0) writeonly buffer State { uint64_t v[]; } state[kSdfMaxSlabs];
layout(std430, binding = 1) writeonly buffer Scratch { int v[]; } scratch[kSdfMaxSlabs];

void main() {
  uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  uint n = gl_GlobalInvocationID.x + stride * gl_GlobalInvocationID.y;
  if (gl_GlobalInvocationID.x >= stride || gl_GlobalInvocationID.y >= gl_NumWorkGroups.y)
    return;
  uint slab = pc.work.z; // uniform over the dispatch
  uint end = min(4u * n + 4u, pc.work.y);
  for (uint i = 4u * n; i < end; ++i) {
    state[slab].v[i] = 0xFFFFFFFFFFFFFFFFul;
    scratch[slab].v[i] = 0;
  }
}
