// Exact narrow band: for each (triangle, brick of <= 4^3 nodes) item, the squared distance from
// every node of the brick to the triangle, kept per node by a 64-bit atomicMin on (distance, id).
// Bindings: 0 = triangles (3 vec4 per triangle), 1 = band items (uvec4), 2 = state slabs[].
// Dispatch: one thread per item of one slab (pc.work = first item, count, slab), 2D-folded;
// pc.params.x = squared band radius (metres^2). Spec constant 0 = XMAJOR: 0 = the z-slab layout
// (sdf_shared.h), 1 = the x-major layout of sdf_transpose.comp (items bucketed by x-slab,
// pc.dims.w = x-planes per slab).
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(constant_id = 0) const uint XMAJOR = 0u;
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Triangles { vec4 triangles[]; };
layout(std430, binding = 1) readonly buffer Items { uvec4 items[]; };
layout(std430, binding = 2) buffer State { uint64_t v[]; } state[kSdfMaxSlabs];

void main() {
  uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  uint n = gl_GlobalInvocationID.x + stride * gl_GlobalInvocationID.y;
  if (gl_GlobalInvocationID.x >= stride || gl_GlobalInvocationID.y >= gl_NumWorkGroups.y ||
      n >= pc.work.y)
    return;
  // Item: (triangle, i0 | j0 << 16, k0 | k1 << 16, i1 | j1 << 16), node ranges half-open.
  uvec4 item = items[pc.work.x + n];
  uint t = item.x;
  vec3 a = triangles[3u * t].xyz, b = triangles[3u * t + 1u].xyz, c = triangles[3u * t + 2u].xyz;
  uvec3 lo = uvec3(item.y & 0xFFFFu, item.y >> 16, item.z & 0xFFFFu);
  uvec3 hi = uvec3(item.w & 0xFFFFu, item.w >> 16, item.z >> 16);
  uint slab = pc.work.z; // uniform over the dispatch
  for (uint k = lo.z; k < hi.z; ++k)
    for (uint j = lo.y; j < hi.y; ++j)
      for (uint i = lo.x; i < hi.x; ++i) {
        uvec3 node = uvec3(i, j, k);
        float d2 = pointTriangleDistanceSquared(sdfNodePosition(node), a, b, c);
        if (d2 > pc.params.x)
          continue; // beyond the band: the set of writes must not depend on the bricking
        uint64_t key = (uint64_t(floatBitsToUint(d2)) << 32) | uint64_t(t);
        uint index = XMAJOR == 1u ? j + pc.dims.y * (k + pc.dims.z * (i - slab * pc.dims.w))
                                  : sdfLocalIndex(node, slab);
        if (key < state[slab].v[index]) // a plain read skips most atomics
          atomicMin(state[slab].v[index], key);
      }
}
