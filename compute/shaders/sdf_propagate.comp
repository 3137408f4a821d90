// Propagation of closest triangles along grid lines: each node compares its triangle with the one
// carried from its predecessor on the line (exact point-triangle distance), forward then backward.
// Bindings: 0 = triangles (3 vec4 per triangle), 1 = state slabs[]. Spec constant 0 = AXIS.
// Dispatch: one thread per line, threads = the two other axes' sizes (x-lines: (ny, nz), y-lines:
// (nx, nz), z-lines: (nx, ny)), local size 64x1 so that k (hence the slab) is workgroup-uniform.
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

void main() {
  uvec3 dims = pc.dims.xyz;
  uvec2 extent = AXIS == 0u ? dims.yz : (AXIS == 1u ? dims.xz : dims.xy);
  uvec2 line = gl_GlobalInvocationID.xy;
  if (line.x >= extent.x || line.y >= extent.y)
    return;
  uvec3 node = AXIS == 0u ? uvec3(0u, line) : (AXIS == 1u ? uvec3(line.x, 0u, line.y)
                                                          : uvec3(line, 0u));
  uint count = dims[AXIS];
  uint layers = pc.dims.w, layerNodes = dims.x * dims.y;
  // Slab and in-slab index are tracked incrementally: no division in the loop.
  uint step = AXIS == 0u ? 1u : (AXIS == 1u ? dims.x : layerNodes);
  uint columnBase = node.x + dims.x * node.y; // z lines: index of layer 0 within a slab
  for (uint pass = 0u; pass < 2u; ++pass) {
    uint carried = kSdfEmptyId;
    vec3 a = vec3(0.0), b = vec3(0.0), c = vec3(0.0);
    uint t = pass == 0u ? 0u : count - 1u;
    node[AXIS] = t;
    uint slab = sdfSlab(node.z); // uniform: k is fixed per workgroup, or the loop counter
    uint index = sdfLocalIndex(node, slab);
    uint layer = node.z - slab * layers; // z lines only
    for (uint s = 0u; s < count; ++s) {
      if (s > 0u) {
        if (pass == 0u) {
          ++t;
          if (AXIS == 2u && ++layer == layers) {
            ++slab;
            layer = 0u;
            index = columnBase;
          } else {
            index += step;
          }
        } else {
          --t;
          if (AXIS == 2u && layer == 0u) {
            --slab;
            layer = layers - 1u;
            index = columnBase + layer * layerNodes;
          } else {
            if (AXIS == 2u)
              --layer;
            index -= step;
          }
        }
      }
      uint64_t own = state[slab].v[index];
      uint ownId = uint(own & 0xFFFFFFFFul);
      if (ownId == carried)
        continue;
      if (carried != kSdfEmptyId) {
        node[AXIS] = t;
        uint bits = floatBitsToUint(pointTriangleDistanceSquared(sdfNodePosition(node), a, b, c));
        if (bits < uint(own >> 32)) {
          state[slab].v[index] = (uint64_t(bits) << 32) | uint64_t(carried);
          continue;
        }
      }
      if (ownId != kSdfEmptyId) {
        carried = ownId;
        a = triangles[3u * carried].xyz;
        b = triangles[3u * carried + 1u].xyz;
        c = triangles[3u * carried + 2u].xyz;
      }
    }
  }
}
