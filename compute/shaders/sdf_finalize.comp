// Final signed distance: along each z line the z winding number (prefix sum of the z deltas) gives
// the third inside vote; unanimous votes decide the sign, split votes fall back to the generalized
// winding number over all triangles; the result sqrt(d2) * sign replaces the scratch word.
// Bindings: 0 = triangles (3 vec4 per triangle), 1 = state slabs[], 2 = scratch slabs[].
// Dispatch: one thread per z line, threads = (nx, ny), local 64x1 (k, hence slab, is uniform).
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Triangles { vec4 triangles[]; };
layout(std430, binding = 1) readonly buffer State { uint64_t v[]; } state[kSdfMaxSlabs];
layout(std430, binding = 2) buffer Scratch { int v[]; } scratch[kSdfMaxSlabs];

float windingNumberAt(vec3 p) {
  float total = 0.0;
  for (uint t = 0u; t < pc.work.x; ++t)
    total += triangleSolidAngle(p, triangles[3u * t].xyz, triangles[3u * t + 1u].xyz,
                                triangles[3u * t + 2u].xyz);
  return total * (1.0 / (4.0 * 3.14159265358979));
}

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
    bool inside = votes == 3 || (votes != 0 && windingNumberAt(sdfNodePosition(node)) > 0.5);
    uint bits = uint(state[slab].v[index] >> 32);
    float distance = bits == kSdfEmptyId ? 3.0e38 : sqrt(uintBitsToFloat(bits));
    scratch[slab].v[index] = floatBitsToInt(inside ? -distance : distance);
  }
}
