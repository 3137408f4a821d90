// Coarse to fine: every node of the sub-grid of stride h = pc.work.x / 2 that is not on the
// coarse sub-grid of stride pc.work.x tests the triangles of the (up to 8) coarse nodes at the
// corners of the coarse cell holding it, keeping the closest (exact point-triangle distance).
// Bindings: 0 = triangles (3 vec4 per triangle), 1 = state slabs[].
// Dispatch: threads = ceil(dims / h) per axis, local 64x1x1 (k, hence every slab, is uniform);
// pc.params.x = squared band radius: nodes closer than that are exact and skip the search.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Triangles { vec4 triangles[]; };
layout(std430, binding = 1) buffer State { uint64_t v[]; } state[kSdfMaxSlabs];

void main() {
  uvec3 dims = pc.dims.xyz;
  uint coarse = pc.work.x, halfStride = coarse / 2u;
  uvec3 node = gl_GlobalInvocationID * halfStride;
  if (node.x >= dims.x || node.y >= dims.y || node.z >= dims.z)
    return;
  uvec3 rem = node % coarse;
  if (rem == uvec3(0u))
    return; // a coarse node: already propagated
  uint slab = sdfSlab(node.z); // k is fixed per workgroup
  uint index = sdfLocalIndex(node, slab);
  uint64_t own = state[slab].v[index];
  uint ownId = sdfStateId(uint(own)), bestId = ownId, bestBits = uint(own >> 32);
  if (bestBits <= floatBitsToUint(pc.params.x))
    return;
  uvec3 base = node - rem;
  // Corner c of the coarse cell: base + coarse * (c & 1, c >> 1 & 1, c >> 2 & 1), only along the
  // axes where the node is strictly inside the cell (the other corners coincide with it) and
  // only where the corner lies in the grid.
  uvec3 span = uvec3(greaterThan(rem, uvec3(0u))) *
               uvec3(lessThan(base + uvec3(coarse), dims));
  vec3 p = sdfNodePosition(node);
  uint last = kSdfEmptyId;
  for (uint dz = 0u; dz <= span.z; ++dz) {
    uint k = base.z + dz * coarse;
    uint cornerSlab = sdfSlab(k); // uniform: k depends only on the workgroup's layer
    for (uint dy = 0u; dy <= span.y; ++dy)
      for (uint dx = 0u; dx <= span.x; ++dx) {
        uvec3 corner = uvec3(base.x + dx * coarse, base.y + dy * coarse, k);
        uint id = sdfStateId(uint(state[cornerSlab].v[sdfLocalIndex(corner, cornerSlab)]));
        if (id == kSdfEmptyId || id == bestId || id == last || id == ownId)
          continue;
        last = id;
        uint bits = floatBitsToUint(pointTriangleDistanceSquared(
            p, triangles[3u * id].xyz, triangles[3u * id + 1u].xyz, triangles[3u * id + 2u].xyz));
        if (sdfCloserBits(bits, bestBits)) {
          bestBits = bits;
          bestId = id;
        }
      }
  }
  if (bestId != ownId)
    state[slab].v[index] = (uint64_t(bestBits) << 32) | uint64_t(bestId);
}
