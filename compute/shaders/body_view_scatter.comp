// Exact rasterisation scatter: 64-bit fixed-point edge tests, top-left rule (as body_view.cpp).
// Bindings: 0 = triangles, 1 = items, 2 = crossings, 3 = front, 4 = back (body_view_shared.h).
// Dispatch: one thread per (triangle, <= 16x16-pixel tile) item, pc.dims.z items, 2D-folded.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "gs_shared.h"
#include "body_view_shared.h"
#include "body_view_common.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Triangles { ivec4 triangles[]; };
layout(std430, binding = 1) readonly buffer Items { uvec4 items[]; };
layout(std430, binding = 2) buffer Crossings { uint crossings[]; };
layout(std430, binding = 3) buffer Front { uint front[]; };
layout(std430, binding = 4) buffer Back { uint back[]; };

// (b - a) x (p - a), exact: |coordinates| <= 2^29 (engine/body_view.cpp), products below 2^61.
int64_t edgeFunction(ivec2 a, ivec2 b, ivec2 p) {
  return int64_t(b.x - a.x) * int64_t(p.y - a.y) - int64_t(b.y - a.y) * int64_t(p.x - a.x);
}

bool covers(int64_t e, bool ownsBoundary) { return e > 0l || (e == 0l && ownsBoundary); }

void main() {
  uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  uint n = gl_GlobalInvocationID.x + stride * gl_GlobalInvocationID.y;
  if (gl_GlobalInvocationID.x >= stride || gl_GlobalInvocationID.y >= gl_NumWorkGroups.y ||
      n >= pc.dims.z)
    return;
  uvec4 item = items[n];
  ivec4 t0 = triangles[3u * item.x], t1 = triangles[3u * item.x + 1u];
  vec4 tz = intBitsToFloat(triangles[3u * item.x + 2u]);
  ivec2 v0 = t0.xy, v1 = t0.zw, v2 = t1.xy;
  float z0 = tz.x, z1 = tz.y, z2 = tz.z;
  int64_t area2 = edgeFunction(v0, v1, v2);
  if (area2 == 0l)
    return; // seen edge-on
  if (area2 < 0l) { // wind counter-clockwise in the image
    ivec2 v = v1;
    v1 = v2;
    v2 = v;
    float z = z1;
    z1 = z2;
    z2 = z;
    area2 = -area2;
  }
  bool own0 = edgeOwnsBoundary(v0, v1), own1 = edgeOwnsBoundary(v1, v2),
       own2 = edgeOwnsBoundary(v2, v0);
  float inverseArea = 1.0 / float(area2);
  uvec2 lo = uvec2(item.y & 0xFFFFu, item.y >> 16), hi = uvec2(item.z & 0xFFFFu, item.z >> 16);
  for (uint j = lo.y; j <= hi.y; ++j)
    for (uint i = lo.x; i <= hi.x; ++i) {
      if (i >= pc.dims.x || j >= pc.dims.y)
        continue;
      ivec2 p = ivec2(i, j) << int(kBodyViewSubpixelBits);
      int64_t e0 = edgeFunction(v1, v2, p); // weight of v0
      int64_t e1 = edgeFunction(v2, v0, p); // weight of v1
      int64_t e2 = edgeFunction(v0, v1, p); // weight of v2
      if (!covers(e0, own1) || !covers(e1, own2) || !covers(e2, own0))
        continue;
      // Barycentric interpolation relative to z0: the weights carry float rounding only.
      float z = z0 + (float(e1) * inverseArea) * (z1 - z0) + (float(e2) * inverseArea) * (z2 - z0);
      uint k = i + pc.dims.x * j;
      uint bits = bodyViewOrderedBits(z);
      atomicAdd(crossings[k], 1u);
      atomicMax(front[k], bits);
      atomicMin(back[k], bits);
    }
}
