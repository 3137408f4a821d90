// One jump-flooding pass of closest-triangle propagation (Rong and Tan 2006, "Jump flooding in
// GPU with applications to Voronoi diagram and distance transform"), carrying triangle ids and
// comparing exact point-triangle distances. Every node of the sub-grid of stride h = pc.work.x
// tests the triangles of the 26 nodes at offsets {-s, 0, s}^3 (s = pc.work.y, a multiple of h)
// and keeps the closest. It reads `src` and writes every sub-grid node of `dst` (ping-pong), so
// the result does not depend on thread order or on the slab split.
// Bindings: 0 = triangles (3 vec4 per triangle), 1 = src state slabs[], 2 = dst state slabs[],
// 3 = bounding spheres (vec4 per triangle: centre, radius) that cull most candidates unevaluated.
// Dispatch: threads = (J * ceil(m.x / (kRun * J)), m.y, m.z), m = sub-grid size ceil(dims / h),
// J = s / h; local 8x8x1, so k (hence every slab read or written) is workgroup-uniform. Thread x
// = b * J + r walks the kRun sub-grid nodes x_m = (b * kRun * J + r + m * J) with a sliding
// 3x3x3 window: 9 new reads per node. pc.params.x = squared band radius (nodes closer are exact).
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 0) readonly buffer Triangles { vec4 triangles[]; };
layout(std430, binding = 1) readonly buffer Src { uint64_t v[]; } src[kSdfMaxSlabs];
layout(std430, binding = 2) writeonly buffer Dst { uint64_t v[]; } dst[kSdfMaxSlabs];
layout(std430, binding = 3) readonly buffer Spheres { vec4 spheres[]; };

const uint kRun = 8u; // sub-grid nodes per thread

// Ids at x of the three rows (y - s, y, y + s) of one layer; kSdfEmptyId outside the grid.
// `slab` is uniform (the layer is fixed per workgroup).
uvec3 row3(uint slab, bool layerOk, uvec3 rowBase, bvec3 rowOk, uint x, bool xOk) {
  uvec3 ids = uvec3(kSdfEmptyId);
  if (!layerOk || !xOk)
    return ids;
  if (rowOk.x)
    ids.x = sdfStateId(uint(src[slab].v[rowBase.x + x]));
  if (rowOk.y)
    ids.y = sdfStateId(uint(src[slab].v[rowBase.y + x]));
  if (rowOk.z)
    ids.z = sdfStateId(uint(src[slab].v[rowBase.z + x]));
  return ids;
}

// Tests candidate `id` unless it is the current best or the candidate tested just before it
// (neighbouring ids repeat in runs, so this skips most duplicate distance evaluations).
void consider(uint id, vec3 p, inout uint bestId, inout uint bestBits, inout uint lastId) {
  if (id == kSdfEmptyId || id == bestId || id == lastId)
    return;
  lastId = id;
  // |p - centre| - radius is a lower bound of the distance: a candidate whose bound is not below
  // the best distance cannot win (up to float rounding, which only keeps a slightly worse one).
  vec4 sphere = spheres[id];
  vec3 offset = p - sphere.xyz;
  float centreDistance = sqrt(dot(offset, offset));
  float bound = centreDistance - sphere.w;
  if (bound > 0.0 && bound * bound >= uintBitsToFloat(bestBits))
    return;
  uint bits = floatBitsToUint(pointTriangleDistanceSquared(
      p, triangles[3u * id].xyz, triangles[3u * id + 1u].xyz, triangles[3u * id + 2u].xyz));
  if (sdfCloserBits(bits, bestBits)) {
    bestBits = bits;
    bestId = id;
  }
}

void considerRow(uvec3 ids, vec3 p, inout uint bestId, inout uint bestBits, inout uint lastId) {
  consider(ids.x, p, bestId, bestBits, lastId);
  consider(ids.y, p, bestId, bestBits, lastId);
  consider(ids.z, p, bestId, bestBits, lastId);
}

void main() {
  uvec3 dims = pc.dims.xyz;
  uint h = pc.work.x, s = pc.work.y, jump = s / h;
  uvec3 sub = (dims + uvec3(h - 1u)) / h; // sub-grid size
  uint residue = gl_GlobalInvocationID.x % jump, block = gl_GlobalInvocationID.x / jump;
  uint xsFirst = block * kRun * jump + residue; // first sub-grid x of this thread
  uint ys = gl_GlobalInvocationID.y, zs = gl_GlobalInvocationID.z;
  if (xsFirst >= sub.x || ys >= sub.y || zs >= sub.z)
    return;
  uint j = ys * h, k = zs * h;
  uint layers = pc.dims.w;
  // The three layers k - s, k, k + s: slab, in-slab row bases of rows j - s, j, j + s.
  bool lowOk = k >= s, highOk = k + s < dims.z;
  uint kLow = lowOk ? k - s : k, kHigh = highOk ? k + s : k;
  uint slabLow = sdfSlab(kLow), slabMid = sdfSlab(k), slabHigh = sdfSlab(kHigh);
  bvec3 rowOk = bvec3(j >= s, true, j + s < dims.y);
  uvec3 rows = uvec3(rowOk.x ? j - s : j, j, rowOk.z ? j + s : j);
  uvec3 baseLow = dims.x * (rows + dims.y * (kLow - slabLow * layers));
  uvec3 baseMid = dims.x * (rows + dims.y * (k - slabMid * layers));
  uvec3 baseHigh = dims.x * (rows + dims.y * (kHigh - slabHigh * layers));

  // Window columns at x - s (left), x (centre), x + s (right), each 3 layers of 3 rows.
  uint x = xsFirst * h;
  bool leftOk = x >= s;
  uint xl = leftOk ? x - s : 0u;
  uvec3 leftLow = row3(slabLow, lowOk, baseLow, rowOk, xl, leftOk);
  uvec3 leftMid = row3(slabMid, true, baseMid, rowOk, xl, leftOk);
  uvec3 leftHigh = row3(slabHigh, highOk, baseHigh, rowOk, xl, leftOk);
  uvec3 centreLow = row3(slabLow, lowOk, baseLow, rowOk, x, true);
  uvec3 centreMid = row3(slabMid, true, baseMid, rowOk, x, true);
  uvec3 centreHigh = row3(slabHigh, highOk, baseHigh, rowOk, x, true);
  uint bandBits = floatBitsToUint(pc.params.x);
  for (uint m = 0u; m < kRun; ++m) {
    if (x >= dims.x)
      break;
    bool rightOk = x + s < dims.x;
    uint xr = x + s;
    uvec3 rightLow = row3(slabLow, lowOk, baseLow, rowOk, xr, rightOk);
    uvec3 rightMid = row3(slabMid, true, baseMid, rowOk, xr, rightOk);
    uvec3 rightHigh = row3(slabHigh, highOk, baseHigh, rowOk, xr, rightOk);
    uint index = baseMid.y + x;
    uint64_t own = src[slabMid].v[index];
    uint bestId = sdfStateId(uint(own)), bestBits = uint(own >> 32);
    // Nodes within the band radius hold their exact nearest triangle: copied as they are.
    if (bestId == kSdfEmptyId || bestBits > bandBits) {
      vec3 p = sdfNodePosition(uvec3(x, j, k));
      uint lastId = kSdfEmptyId;
      considerRow(centreMid, p, bestId, bestBits, lastId);
      considerRow(leftMid, p, bestId, bestBits, lastId);
      considerRow(rightMid, p, bestId, bestBits, lastId);
      considerRow(centreLow, p, bestId, bestBits, lastId);
      considerRow(centreHigh, p, bestId, bestBits, lastId);
      considerRow(leftLow, p, bestId, bestBits, lastId);
      considerRow(rightLow, p, bestId, bestBits, lastId);
      considerRow(leftHigh, p, bestId, bestBits, lastId);
      considerRow(rightHigh, p, bestId, bestBits, lastId);
    }
    dst[slabMid].v[index] = (uint64_t(bestBits) << 32) | uint64_t(bestId);
    leftLow = centreLow;
    leftMid = centreMid;
    leftHigh = centreHigh;
    centreLow = rightLow;
    centreMid = rightMid;
    centreHigh = rightHigh;
    x += s;
  }
}
