// Final signed distance: along each z line the z winding number (prefix sum of the z deltas) gives
// the third inside vote; the majority decides the sign of sqrt(d2), which replaces the scratch
// word, and nodes with split votes are listed for the winding-number fallback (sdf_fallback.comp).
// Bindings: 0 = fallback list (uint count, then flat node indices), 1 = state slabs[],
// 2 = scratch slabs[]. Dispatch: one thread per z line, threads = (nx, ny), local 64x1 (k, hence
// slab, is uniform); pc.work.y = list capacity.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer Fallback {
  uint fallbackCount; // may pass the capacity: the caller reports the overflow
  uint fallbackNodes[];
};
layout(std430, binding = 1) readonly buffer State { uint64_t v[]; } state[kSdfMaxSlabs];
layout(std430, binding = 2) buffer Scratch { int v[]; } scratch[kSdfMaxSlabs];

void main() {
  uvec3 dims = pc.dims.xyz;
  uvec2 line = gl_GlobalInvocationID.xy;
  if (line.x >= dims.x || line.y >= dims.y)
    return;
  int winding = 0;
  for (uint k = 0u; k < dims.z; ++k) {
    uvec3 node = uvec3(line, k);
    uint slab = sdfSlab(k); // the loop counter: uniform
    uint index = sdfLocalIndex(node, slab);
    int packed = scratch[slab].v[index];
    winding += sdfUnpackField(packed, 2u);
    int votes = sdfUnpackField(packed, 0u) + sdfUnpackField(packed, 1u) + (winding > 0 ? 1 : 0);
    bool inside = votes >= 2;
    if (votes == 1 || votes == 2) {
      uint slot = atomicAdd(fallbackCount, 1u);
      if (slot < pc.work.y)
        fallbackNodes[slot] = line.x + dims.x * (line.y + dims.y * k);
    }
    uint bits = uint(state[slab].v[index] >> 32);
    float distance = bits == kSdfEmptyBits ? 3.0e38 : sqrt(uintBitsToFloat(bits));
    scratch[slab].v[index] = floatBitsToInt(inside ? -distance : distance);
  }
}
