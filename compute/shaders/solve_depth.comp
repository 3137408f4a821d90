// Garment depth per pixel: march down the ray by |field - d|, then regula falsi or golden section.
// Bindings: 0 = field slabs[], 1 = distance d (NaN = skip), 2 = view info, 3 = z, 4 = counts.
// Dispatch: one thread per pixel, threads (width, height); layouts in solve_depth_shared.h.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "gs_shared.h"
#include "solve_depth_shared.h"

layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 0) readonly buffer Field { float v[]; } field[kSolveDepthMaxSlabs];
layout(std430, binding = 1) readonly buffer Distance { float distance[]; };
layout(std430, binding = 2) readonly buffer Info { uint info[]; };
layout(std430, binding = 3) writeonly buffer Depth { float depth[]; };
layout(std430, binding = 4) buffer Counts { uint counts[]; };

// The ray of this invocation: trilinear set-up of its x and y (gs_shared.h), done once.
ivec3 rayCell;
vec2 rayT;
uint rayColumn[4]; // local index of the (x, y) corners 00, 10, 01, 11 in layer 0
float rayD;

// The four (x, y) corners of z-layer k. Each branch indexes the slab array with a constant, so
// no non-uniform descriptor indexing is needed.
vec4 layerCorners(uint k) {
  uint slab = k / pc.fieldDims.w;
  uint base = (k - slab * pc.fieldDims.w) * pc.fieldDims.x * pc.fieldDims.y;
  uvec4 i = uvec4(rayColumn[0], rayColumn[1], rayColumn[2], rayColumn[3]) + base;
  switch (slab) {
#define GS_SLAB(s)                                                                                \
  case s:                                                                                         \
    return vec4(field[s].v[i.x], field[s].v[i.y], field[s].v[i.z], field[s].v[i.w]);
    GS_SLAB(0) GS_SLAB(1) GS_SLAB(2) GS_SLAB(3) GS_SLAB(4) GS_SLAB(5) GS_SLAB(6)
    GS_SLAB(7)
#undef GS_SLAB
  }
  return vec4(0.0);
}

// field - d at height z on the ray, the z part of trilinearSetup and trilinearBlend.
float g(float z) {
  ivec3 dims = ivec3(pc.fieldDims.xyz);
  float gz = clamp((z - pc.fieldOriginVoxel.z) / pc.fieldOriginVoxel.w, 0.0, float(dims.z - 1));
  int k = min(int(floor(gz)), max(dims.z - 2, 0));
  float tz = gz - float(k);
  vec4 c0 = layerCorners(uint(k)), c1 = layerCorners(uint(min(k + 1, dims.z - 1)));
  return trilinearBlend(c0.x, c0.y, c0.z, c0.w, c1.x, c1.y, c1.z, c1.w, vec3(rayT, tz)) - rayD;
}

// Illinois regula falsi on [lo, hi] with g(lo) <= 0 < g(hi).
float refineRoot(float lo, float glo, float hi, float ghi, float width) {
  int side = 0;
  float z = lo;
  for (int iteration = 0; iteration < 100 && hi - lo > width; ++iteration) {
    z = (glo * hi - ghi * lo) / (glo - ghi);
    if (!(z > lo && z < hi))
      z = 0.5 * (lo + hi);
    float gz = g(z);
    if (gz == 0.0)
      return z;
    if (gz < 0.0) {
      lo = z;
      glo = gz;
      if (side == -1)
        ghi *= 0.5;
      side = -1;
    } else {
      hi = z;
      ghi = gz;
      if (side == 1)
        glo *= 0.5;
      side = 1;
    }
  }
  z = (glo * hi - ghi * lo) / (glo - ghi);
  return (z >= lo && z <= hi) ? z : 0.5 * (lo + hi);
}

// Golden-section search for the minimum of |g| on [lo, hi].
float refineClosest(float lo, float hi, float width) {
  const float invPhi = 0.6180339887;
  float a = lo, b = hi;
  float c = b - invPhi * (b - a), e = a + invPhi * (b - a);
  float gc = abs(g(c)), ge = abs(g(e));
  for (int iteration = 0; iteration < 100 && b - a > width; ++iteration) {
    if (gc <= ge) {
      b = e;
      e = c;
      ge = gc;
      c = b - invPhi * (b - a);
      gc = abs(g(c));
    } else {
      a = c;
      c = e;
      gc = ge;
      e = a + invPhi * (b - a);
      ge = abs(g(e));
    }
  }
  return gc <= ge ? c : e;
}

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;
  if (id.x >= pc.image.x || id.y >= pc.image.y)
    return;
  uint pixel = id.x + pc.image.x * id.y;
  float d = distance[pixel];
  if (isnan(d)) {
    depth[pixel] = uintBitsToFloat(0x7FC00000u);
    return;
  }
  vec3 origin = pc.fieldOriginVoxel.xyz;
  float voxel = pc.fieldOriginVoxel.w;
  ivec3 dims = ivec3(pc.fieldDims.xyz);
  vec2 c = pc.view.xy + pc.view.z * vec2(id);
  ivec3 cell;
  vec3 t;
  trilinearSetup(vec3(c, origin.z), origin, voxel, dims, cell, t);
  rayCell = cell;
  rayT = t.xy;
  for (int corner = 0; corner < 4; ++corner) {
    ivec2 q = min(cell.xy + ivec2(corner & 1, corner >> 1), dims.xy - 1);
    rayColumn[corner] = uint(q.x) + uint(dims.x) * uint(q.y);
  }
  rayD = d;

  const float zTop = pc.params.z, zBottom = pc.params.w;
  float start = zTop;
  uint top = info[0];
  if (top != 0u) {
    float bodyTop = uintBitsToFloat((top & 0x80000000u) != 0u ? (top & 0x7FFFFFFFu) : ~top);
    start = min(zTop, bodyTop + max(d, 0.0) + 2.0 * voxel + pc.view.z);
  }
  start = max(start, zBottom);

  const float minStep = pc.params.x, width = pc.params.y;
  float z = start, gv = g(z);
  bool solved = false;
  float result = z;
  if (gv <= 0.0) { // the d-surface reaches past the top of the grid
    solved = gv == 0.0;
  } else {
    float bestG = gv, bestZ = z, aboveBest = z, belowBest = z;
    bool bestIsLast = true, found = false;
    for (uint step = 0u; step < pc.image.z && z > zBottom; ++step) {
      float zn = max(zBottom, z - max(gv, minStep));
      float gn = g(zn);
      if (bestIsLast)
        belowBest = zn;
      bestIsLast = false;
      if (gn <= 0.0) {
        result = refineRoot(zn, gn, z, gv, width);
        found = true;
        break;
      }
      if (gn < bestG) {
        bestG = gn;
        aboveBest = z;
        bestZ = belowBest = zn;
        bestIsLast = true;
      }
      z = zn;
      gv = gn;
    }
    solved = found;
    if (!found)
      result = belowBest >= aboveBest ? bestZ : refineClosest(belowBest, aboveBest, width);
  }
  depth[pixel] = result;
  atomicAdd(counts[solved ? 0 : 1], 1u);
}
