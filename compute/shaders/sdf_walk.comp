// Vertex-star walk: every node outside the exact band (and within the walk radius) starting from
// its propagated triangle repeatedly tests the triangles around the current one's vertex nearest
// to the node and moves to the closest, until none is closer or pc.work.w steps were taken.
// Bindings: 0 = triangles (3 vec4 per triangle), 1 = adjacency (uint: welded vertex of each
// corner, then CSR offsets of the vertex stars at pc.work.x, then star triangles at pc.work.y),
// 2 = state slabs[]. Dispatch: one thread per kSdfWalkRun nodes of slab pc.work.z, 2D-folded;
// pc.params.x = squared band radius, pc.params.y = squared walk radius (metres^2).
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Triangles { vec4 triangles[]; };
layout(std430, binding = 1) readonly buffer Adjacency { uint adjacency[]; };
layout(std430, binding = 2) buffer State { uint64_t v[]; } state[kSdfMaxSlabs];

void main() {
  uint threadStride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  uint n = gl_GlobalInvocationID.x + threadStride * gl_GlobalInvocationID.y;
  if (gl_GlobalInvocationID.x >= threadStride || gl_GlobalInvocationID.y >= gl_NumWorkGroups.y)
    return;
  uvec3 dims = pc.dims.xyz;
  uint slab = pc.work.z; // uniform over the dispatch
  uint layerNodes = dims.x * dims.y;
  uint kBegin = slab * pc.dims.w, kEnd = min(kBegin + pc.dims.w, dims.z);
  uint slabNodes = (kEnd - kBegin) * layerNodes;
  uint bandBits = floatBitsToUint(pc.params.x), walkBits = floatBitsToUint(pc.params.y);
  uint first = n * kSdfWalkRun, last = min(first + kSdfWalkRun, slabNodes);
  for (uint index = first; index < last; ++index) {
    uint64_t own = state[slab].v[index];
    uint bestId = sdfStateId(uint(own)), bestBits = uint(own >> 32);
    if (bestId == kSdfEmptyId || bestBits <= bandBits || bestBits > walkBits)
      continue; // exact already, or beyond the walk radius
    uint k = index / layerNodes, rest = index - k * layerNodes;
    vec3 p = sdfNodePosition(uvec3(rest % dims.x, rest / dims.x, kBegin + k));
    uint startId = bestId;
    for (uint step = 0u; step < pc.work.w; ++step) {
      uint current = bestId;
      // Only the star of the current triangle's vertex nearest to the node: it measured as
      // accurate as all three stars (max 0.06 voxel on the mannequin at 256x239x99) at a third of
      // the distance evaluations.
      vec3 a = triangles[3u * current].xyz - p, b = triangles[3u * current + 1u].xyz - p,
           c = triangles[3u * current + 2u].xyz - p;
      float da = dot(a, a), db = dot(b, b), dc = dot(c, c);
      uint corner = da <= db && da <= dc ? 0u : (db <= dc ? 1u : 2u);
      uint vertex = adjacency[3u * current + corner];
      uint begin = adjacency[pc.work.x + vertex], end = adjacency[pc.work.x + vertex + 1u];
      for (uint e = begin; e < end; ++e) {
        uint t = adjacency[pc.work.y + e];
        if (t == current)
          continue;
        uint bits = floatBitsToUint(pointTriangleDistanceSquared(
            p, triangles[3u * t].xyz, triangles[3u * t + 1u].xyz, triangles[3u * t + 2u].xyz));
        if (sdfCloserBits(bits, bestBits)) {
          bestBits = bits;
          bestId = t;
        }
      }
      if (bestId == current)
        break;
    }
    if (bestId != startId)
      state[slab].v[index] = (uint64_t(bestBits) << 32) | uint64_t(bestId);
  }
}
