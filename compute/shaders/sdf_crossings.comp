// Signed ray crossings: for each (triangle, axis, tile of <= 8x8 grid lines along that axis) item,
// where each line (shifted by kSdfRayShift*) pierces the triangle, +1 (entering: the normal faces
// against +axis) or -1 is added to the first node past the crossing, into the axis's packed field.
// Bindings: 0 = triangles (3 vec4 per triangle), 1 = crossing items (uvec4), 2 = scratch slabs[].
// Dispatch: one thread per item of one slab (pc.work = first item, count, slab), 2D-folded.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Triangles { vec4 triangles[]; };
layout(std430, binding = 1) readonly buffer Items { uvec4 items[]; };
layout(std430, binding = 2) buffer Scratch { int v[]; } scratch[kSdfMaxSlabs];

void main() {
  uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  uint n = gl_GlobalInvocationID.x + stride * gl_GlobalInvocationID.y;
  if (gl_GlobalInvocationID.x >= stride || gl_GlobalInvocationID.y >= gl_NumWorkGroups.y ||
      n >= pc.work.y)
    return;
  // Item: (triangle, axis, u0 | v0 << 16, u1 | v1 << 16): lines (u, v) of the two other axes
  // (u the lower-numbered one), half-open ranges.
  uvec4 item = items[pc.work.x + n];
  uint t = item.x, axis = item.y;
  uint au = axis == 0u ? 1u : 0u, av = axis == 2u ? 1u : 2u;
  vec3 a = triangles[3u * t].xyz, b = triangles[3u * t + 1u].xyz, c = triangles[3u * t + 2u].xyz;
  float normal = cross(b - a, c - a)[axis];
  if (normal == 0.0)
    return; // edge-on: no line pierces it
  int add = (normal < 0.0 ? 1 : -1) * sdfFieldUnit(axis);
  float voxel = pc.originVoxel.w;
  vec3 origin = pc.originVoxel.xyz;
  uint slab = pc.work.z; // uniform over the dispatch
  uint kBegin = slab * pc.dims.w, kEnd = min(kBegin + pc.dims.w, pc.dims.z);
  uint lineCount = pc.dims[axis];
  for (uint v = item.z >> 16; v < (item.w >> 16); ++v)
    for (uint u = item.z & 0xFFFFu; u < (item.w & 0xFFFFu); ++u) {
      float pu = origin[au] + voxel * (float(u) + kSdfRayShiftU);
      float pv = origin[av] + voxel * (float(v) + kSdfRayShiftV);
      // 2D edge functions relative to the line. `precise` forbids fused multiply-adds, so a
      // shared edge gives exactly opposite values in its two triangles (x*y - z*w is then
      // antisymmetric under swapping the edge's ends) and the line counts in exactly one of them.
      precise float e0 = (a[au] - pu) * (b[av] - pv) - (a[av] - pv) * (b[au] - pu);
      precise float e1 = (b[au] - pu) * (c[av] - pv) - (b[av] - pv) * (c[au] - pu);
      precise float e2 = (c[au] - pu) * (a[av] - pv) - (c[av] - pv) * (a[au] - pu);
      bool inside = (e0 > 0.0 && e1 > 0.0 && e2 > 0.0) || (e0 < 0.0 && e1 < 0.0 && e2 < 0.0);
      if (!inside)
        continue;
      float r = (e1 * a[axis] + e2 * b[axis] + e0 * c[axis]) / (e0 + e1 + e2);
      float first = floor((r - origin[axis]) / voxel) + 1.0; // first node past the crossing
      if (first >= float(lineCount))
        continue;
      uvec3 node;
      node[axis] = uint(max(first, 0.0));
      node[au] = u;
      node[av] = v;
      if (node.z < kBegin || node.z >= kEnd)
        continue; // another slab's item has it
      atomicAdd(scratch[slab].v[sdfLocalIndex(node, slab)], add);
    }
}
