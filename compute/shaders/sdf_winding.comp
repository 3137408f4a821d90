// Winding numbers along x or y lines: a prefix sum of the axis's crossing deltas gives the signed
// crossing count from -infinity (the winding number along that axis); its field is replaced by the
// inside vote (count > 0), leaving the other fields as they were.
// Bindings: 0 = scratch slabs[]. Spec constant 0 = AXIS (0 or 1; z is done by sdf_finalize).
// Dispatch: one thread per line, threads = (ny, nz) for x-lines, (nx, nz) for y-lines, local 64x1.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(constant_id = 0) const uint AXIS = 0u;
layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer Scratch { int v[]; } scratch[kSdfMaxSlabs];

void main() {
  uvec3 dims = pc.dims.xyz;
  uvec2 extent = AXIS == 0u ? dims.yz : dims.xz;
  uvec2 line = gl_GlobalInvocationID.xy;
  if (line.x >= extent.x || line.y >= extent.y)
    return;
  uvec3 node = AXIS == 0u ? uvec3(0u, line) : uvec3(line.x, 0u, line.y);
  uint slab = sdfSlab(node.z); // k is fixed per workgroup
  int unit = sdfFieldUnit(AXIS);
  int winding = 0;
  for (uint s = 0u; s < dims[AXIS]; ++s) {
    node[AXIS] = s;
    uint index = sdfLocalIndex(node, slab);
    int packed = scratch[slab].v[index];
    int delta = sdfUnpackField(packed, AXIS);
    winding += delta;
    int vote = winding > 0 ? 1 : 0;
    if (vote != delta)
      scratch[slab].v[index] = packed + (vote - delta) * unit;
  }
}
