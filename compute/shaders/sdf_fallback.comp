// Generalized winding number (Jacobson et al. 2013) of the nodes whose axis votes split: each
// thread sums the solid angles of one chunk of triangles at one listed node; the host adds the
// chunks and fixes the sign (the list is short: only nodes where a ray met a hole or a sliver).
// Bindings: 0 = triangles (3 vec4 per triangle), 1 = fallback list (count, flat node indices),
// 2 = partial sums (float per node and chunk). Dispatch: threads = (list capacity, chunks);
// pc.work = (triangle count, triangles per chunk, chunks, list capacity).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Triangles { vec4 triangles[]; };
layout(std430, binding = 1) readonly buffer Fallback {
  uint fallbackCount;
  uint fallbackNodes[];
};
layout(std430, binding = 2) writeonly buffer Partials { float partials[]; };

void main() {
  uint entry = gl_GlobalInvocationID.x, chunk = gl_GlobalInvocationID.y;
  if (entry >= min(fallbackCount, pc.work.w) || chunk >= pc.work.z)
    return;
  uint flatIndex = fallbackNodes[entry];
  uvec3 dims = pc.dims.xyz;
  uvec3 node = uvec3(flatIndex % dims.x, (flatIndex / dims.x) % dims.y, flatIndex / (dims.x * dims.y));
  vec3 p = sdfNodePosition(node);
  // Chunks stay far below llvmpipe's cap of 65535 loop iterations per invocation.
  uint begin = chunk * pc.work.y, end = min(begin + pc.work.y, pc.work.x);
  float total = 0.0;
  for (uint t = begin; t < end; ++t)
    total += triangleSolidAngle(p, triangles[3u * t].xyz, triangles[3u * t + 1u].xyz,
                                triangles[3u * t + 2u].xyz);
  partials[entry * pc.work.z + chunk] = total;
}
