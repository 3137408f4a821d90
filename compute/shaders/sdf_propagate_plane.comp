// Propagation of closest triangles by plane sweeps: every node of plane t (normal AXIS) compares
// its triangle with those of its 3x3 neighbours in the previous plane (exact point-triangle
// distance) and keeps the closest, so candidates travel in a 45-degree cone per sweep.
// Bindings: 0 = triangles (3 vec4 per triangle), 1 = state slabs[]. Spec constant 0 = AXIS.
// pc.params.x = squared band radius: nodes closer than that are exact and skip the search.
// Dispatch: one per plane, pc.work = (t, previous plane, stride); on the sub-grid of every
// stride-th node, one thread per run of kRun sub-grid nodes along u (the lower of the two other
// axes): threads = (ceil(ceil(size_u / stride) / kRun), ceil(size_v / stride)), local 64x1 so
// that v (hence the slab) is workgroup-uniform.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(constant_id = 0) const uint AXIS = 0u;
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Triangles { vec4 triangles[]; };
layout(std430, binding = 1) buffer State { uint64_t v[]; } state[kSdfMaxSlabs];

const uint kRun = 8u; // nodes per thread: the 3x3 window slides, 3 new reads per node

uvec3 planeNode(uint t, uint u, uint v) {
  return AXIS == 0u ? uvec3(t, u, v) : (AXIS == 1u ? uvec3(u, t, v) : uvec3(u, v, t));
}

// Triangle ids of column u of the previous plane at rows v - stride, v, v + stride (kSdfEmptyId
// outside the grid).
uvec3 previousColumn(uint u, uint v, uvec2 extent, uint stride) {
  uvec3 ids = uvec3(kSdfEmptyId);
  if (u >= extent.x)
    return ids;
  for (uint r = 0u; r < 3u; ++r) {
    uint row = v + r * stride; // v - stride + r * stride, shifted to stay unsigned
    if (row < stride || row - stride >= extent.y)
      continue;
    uvec3 from = planeNode(pc.work.y, u, row - stride);
    uint slab = sdfSlab(from.z); // uniform: v is fixed per workgroup, or the plane is
    ids[r] = uint(state[slab].v[sdfLocalIndex(from, slab)] & 0xFFFFFFFFul);
  }
  return ids;
}

// Tests candidate `id` unless it is the current best or equals one of three window entries tested
// just before it (neighbouring ids repeat, so this leaves few duplicate distance evaluations).
void consider(uint id, vec3 p, inout uint bestId, inout uint bestBits, inout bool improved,
              uint seen0, uint seen1, uint seen2) {
  if (id == kSdfEmptyId || id == bestId || id == seen0 || id == seen1 || id == seen2)
    return;
  uint bits = floatBitsToUint(pointTriangleDistanceSquared(
      p, triangles[3u * id].xyz, triangles[3u * id + 1u].xyz, triangles[3u * id + 2u].xyz));
  if (bits < bestBits) {
    bestBits = bits;
    bestId = id;
    improved = true;
  }
}

void main() {
  uvec3 dims = pc.dims.xyz;
  uvec2 extent = AXIS == 0u ? dims.yz : (AXIS == 1u ? dims.xz : dims.xy);
  uint stride = pc.work.z;
  uint uBegin = gl_GlobalInvocationID.x * kRun * stride, v = gl_GlobalInvocationID.y * stride;
  if (uBegin >= extent.x || v >= extent.y)
    return;
  uint uEnd = min(uBegin + kRun * stride, extent.x);
  uvec3 left = uBegin >= stride ? previousColumn(uBegin - stride, v, extent, stride)
                                : uvec3(kSdfEmptyId);
  uvec3 centre = previousColumn(uBegin, v, extent, stride);
  uvec3 node = planeNode(pc.work.x, uBegin, v);
  uint slab = sdfSlab(node.z); // uniform as above
  uint index = sdfLocalIndex(node, slab);
  uint uStep = (AXIS == 0u ? dims.x : 1u) * stride;
  for (uint u = uBegin; u < uEnd; u += stride, index += uStep) {
    uvec3 right = previousColumn(u + stride, v, extent, stride);
    node = planeNode(pc.work.x, u, v);
    uint64_t own = state[slab].v[index];
    uint bestId = uint(own & 0xFFFFFFFFul), bestBits = uint(own >> 32);
    vec3 p = sdfNodePosition(node);
    bool improved = false;
    // Nodes within the band radius (pc.params.x, squared) hold their exact nearest triangle.
    if (bestBits <= floatBitsToUint(pc.params.x)) {
      left = centre;
      centre = right;
      continue;
    }
    // The nine candidates, unrolled (a local array would live in slow scratch memory on
    // lavapipe); each distinct id is evaluated once.
    consider(left.x, p, bestId, bestBits, improved, kSdfEmptyId, kSdfEmptyId, kSdfEmptyId);
    consider(left.y, p, bestId, bestBits, improved, left.x, kSdfEmptyId, kSdfEmptyId);
    consider(left.z, p, bestId, bestBits, improved, left.y, left.x, kSdfEmptyId);
    consider(centre.x, p, bestId, bestBits, improved, left.x, left.y, kSdfEmptyId);
    consider(centre.y, p, bestId, bestBits, improved, centre.x, left.y, left.z);
    consider(centre.z, p, bestId, bestBits, improved, centre.y, centre.x, left.z);
    consider(right.x, p, bestId, bestBits, improved, centre.x, centre.y, kSdfEmptyId);
    consider(right.y, p, bestId, bestBits, improved, right.x, centre.y, centre.z);
    consider(right.z, p, bestId, bestBits, improved, right.y, right.x, centre.z);
    if (improved)
      state[slab].v[index] = (uint64_t(bestBits) << 32) | uint64_t(bestId);
    left = centre;
    centre = right;
  }
}
