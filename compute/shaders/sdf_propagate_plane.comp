// Propagation of closest triangles by plane sweeps: every node of plane t (normal AXIS) compares
// its triangle with those of its 3x3 neighbours in the previous plane t - direction (exact
// point-triangle distance) and keeps the closest, so candidates travel in a 45-degree cone.
// Bindings: 0 = triangles (3 vec4 per triangle), 1 = state slabs[]. Spec constant 0 = AXIS.
// Dispatch: one per plane, pc.work = (t, previous plane); threads = the plane's sizes along the
// two other axes (u = the lower axis, v = the higher), local 64x1 so v (hence slab) is uniform.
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

uvec3 planeNode(uint t, uint u, uint v) {
  return AXIS == 0u ? uvec3(t, u, v) : (AXIS == 1u ? uvec3(u, t, v) : uvec3(u, v, t));
}

void main() {
  uvec3 dims = pc.dims.xyz;
  uvec2 extent = AXIS == 0u ? dims.yz : (AXIS == 1u ? dims.xz : dims.xy);
  uvec2 uv = gl_GlobalInvocationID.xy;
  if (uv.x >= extent.x || uv.y >= extent.y)
    return;
  uvec3 node = planeNode(pc.work.x, uv.x, uv.y);
  uint slab = sdfSlab(node.z); // uniform: v is fixed per workgroup, or t is the plane
  uint index = sdfLocalIndex(node, slab);
  uint64_t own = state[slab].v[index];
  uint bestId = uint(own & 0xFFFFFFFFul), bestBits = uint(own >> 32);
  uint tried = bestId;
  vec3 p = sdfNodePosition(node);
  bool improved = false;
  uint v0 = max(uv.y, 1u) - 1u, v1 = min(uv.y + 1u, extent.y - 1u);
  uint u0 = max(uv.x, 1u) - 1u, u1 = min(uv.x + 1u, extent.x - 1u);
  for (uint v = v0; v <= v1; ++v)
    for (uint u = u0; u <= u1; ++u) {
      uvec3 from = planeNode(pc.work.y, u, v);
      uint fromSlab = sdfSlab(from.z); // uniform as above
      uint id = uint(state[fromSlab].v[sdfLocalIndex(from, fromSlab)] & 0xFFFFFFFFul);
      if (id == kSdfEmptyId || id == bestId || id == tried)
        continue;
      tried = id;
      uint bits = floatBitsToUint(pointTriangleDistanceSquared(
          p, triangles[3u * id].xyz, triangles[3u * id + 1u].xyz, triangles[3u * id + 2u].xyz));
      if (bits < bestBits) {
        bestBits = bits;
        bestId = id;
        improved = true;
      }
    }
  if (improved)
    state[slab].v[index] = (uint64_t(bestBits) << 32) | uint64_t(bestId);
}
