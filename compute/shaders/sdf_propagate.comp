// Propagation of closest triangles along grid lines: each node compares its triangle with the one
// carried from its predecessor on the line (exact point-triangle distance), forward then backward.
// Bindings: 0 = prepared triangles (texel buffer, 5 texels each: engine/prepared_triangle.h),
// 1 = state slabs[]. Spec constant 0 = AXIS.
// Dispatch: one thread per line of the sub-grid of every pc.work.x-th node (the stride, >= 1):
// threads = the two other axes' sizes divided by the stride, rounded up (x-lines: (ny, nz),
// y-lines: (nx, nz), z-lines: (nx, ny)), local 64x1 so that k (hence slab) is workgroup-uniform.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_samplerless_texture_functions : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(constant_id = 0) const uint AXIS = 0u;
layout(local_size_x = 64) in;
layout(binding = 0) uniform textureBuffer prepared;
layout(std430, binding = 1) buffer State { uint64_t v[]; } state[kSdfMaxSlabs];

void main() {
  uvec3 dims = pc.dims.xyz;
  uint stride = pc.work.x;
  uvec2 extent = AXIS == 0u ? dims.yz : (AXIS == 1u ? dims.xz : dims.xy);
  uvec2 line = gl_GlobalInvocationID.xy * stride;
  if (line.x >= extent.x || line.y >= extent.y)
    return;
  uvec3 node = AXIS == 0u ? uvec3(0u, line) : (AXIS == 1u ? uvec3(line.x, 0u, line.y)
                                                          : uvec3(line, 0u));
  uint count = (dims[AXIS] - 1u) / stride + 1u; // nodes on this line of the sub-grid
  uint layers = pc.dims.w, layerNodes = dims.x * dims.y;
  // Slab and in-slab index are tracked incrementally: no division in the loop.
  uint step = stride * (AXIS == 0u ? 1u : (AXIS == 1u ? dims.x : layerNodes));
  uint columnBase = node.x + dims.x * node.y; // z lines: index of layer 0 within a slab
  uint bandBits = floatBitsToUint(pc.params.x);
  for (uint pass = 0u; pass < 2u; ++pass) {
    uint carried = kSdfEmptyId;
    uint t = pass == 0u ? 0u : (count - 1u) * stride;
    node[AXIS] = t;
    uint slab = sdfSlab(node.z); // uniform: k is fixed per workgroup, or the loop counter
    uint index = sdfLocalIndex(node, slab);
    int layer = int(node.z - slab * layers); // z lines only
    for (uint s = 0u; s < count; ++s) {
      if (s > 0u) {
        if (pass == 0u)
          t += stride;
        else
          t -= stride;
        if (AXIS == 2u) {
          layer += pass == 0u ? int(stride) : -int(stride);
          while (layer >= int(layers)) {
            layer -= int(layers);
            ++slab;
          }
          while (layer < 0) {
            layer += int(layers);
            --slab;
          }
          index = columnBase + uint(layer) * layerNodes;
        } else {
          index = pass == 0u ? index + step : index - step;
        }
      }
      uint64_t own = state[slab].v[index];
      uint ownId = sdfStateId(uint(own)), ownBits = uint(own >> 32);
      // Nodes within the band radius (pc.params.x, squared) are exact: no search, but they
      // still pass their triangle on. The test runs as a loop of zero or one trip: lavapipe
      // runs a branch under a lane mask whatever the lanes want, but leaves a loop once no
      // lane is left in it, so groups of lines that agree skip the distance altogether.
      bool test = ownId != carried && carried != kSdfEmptyId && ownBits > bandBits;
      bool took = false;
      for (uint trip = test ? 1u : 0u; trip > 0u; --trip) {
        node[AXIS] = t;
        uint bits = floatBitsToUint(
            SDF_PREPARED_DISTANCE_SQUARED(prepared, sdfNodePosition(node), carried));
        if (sdfCloserBits(bits, ownBits)) {
          state[slab].v[index] = (uint64_t(bits) << 32) | uint64_t(carried);
          took = true;
        }
      }
      if (!took && ownId != kSdfEmptyId)
        carried = ownId;
    }
  }
}
