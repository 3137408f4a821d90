// Propagation of closest triangles by plane sweeps: every node of plane t (normal AXIS) compares
// its triangle with those of its 3x3 neighbours in the previous plane (exact point-triangle
// distance) and keeps the closest, so candidates travel in a 45-degree cone per sweep.
// Bindings: 0 = prepared triangles (engine/prepared_triangle.h, a texel buffer of 5 RGBA32F texels
// per triangle), 1 = state slabs[], 2 = the whole state as texels (WHOLE).
// Spec constants 0 = AXIS, 1 = WHOLE, 2 = XMAJOR (below). pc.params.x = squared band radius: nodes closer than that are exact and
// skip the search. pc.work = (t, previous plane, stride, sweep number s >= 1); pc.params.yzw =
// the window's offer limits (below).
// Dispatch: one per plane, on the sub-grid of every stride-th node; one thread per run of kRun
// sub-grid nodes along v (the higher of the two other axes), threads = (ceil(size_u / stride),
// ceil(ceil(size_v / stride) / kRun)), local 64x1: neighbouring lanes hold neighbouring nodes
// along u, and v (hence the slab of every row read or written) is workgroup-uniform; in the
// x-major layout t decides the slab, uniform too.
//
// Offers already made are skipped. Window entry e = 3 * column + row (column, row = 0, 1, 2 for
// u - stride, u, u + stride and v - stride, v, v + stride) sits at an offset from the node that
// some earlier sweeps also had in their windows; the host packs, per entry, the limit L_e = 1 +
// the last such sweep (0 if none) as byte e of params.yzw's bits. A neighbour whose stamp is
// below L_e has not changed since that sweep offered its triangle to this node (in a sweep the
// window's plane is done before the node's, so the node saw the neighbour's final value of
// that sweep), and the node's distance has only fallen since: the offer cannot win again.
//
// Cost on lavapipe: a branch runs both sides under a lane mask unless all eight lanes skip it,
// but a loop stops as soon as every lane is done. So each node first lists the window entries
// worth evaluating (a triangle, not its own, not already offered, not a repeat of a neighbouring
// entry) as bits of `pending`, and one loop evaluates them: a group of eight lanes pays for the
// longest list among them, not for all nine candidates. Row addresses are computed once per node
// row: no division in the inner work.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_samplerless_texture_functions : require
#include "gs_shared.h"
#include "sdf_shared.h"
#include "sdf_common.glsl"

layout(constant_id = 0) const uint AXIS = 0u;
// 1: every state slab is a range of one buffer, slab s at node s * slabStride, and reads go
// through stateImage; 0: reads go through the storage buffers.
layout(constant_id = 1) const uint WHOLE = 0u;
// 1 (only with AXIS 0): the state is in the x-major layout of sdf_transpose.comp, node (i, j, k)
// in slab i / P at local index j + ny * (k + nz * (i % P)), P = pc.dims.w for these dispatches.
// Then a row of an x-plane (along y) is contiguous, as the rows of the y and z planes are in the
// z-slab layout: in that layout neighbouring lanes of an x-plane sit a whole x-row apart, and
// these sweeps measured half of the propagation's time at 496x512x210 while doing a third of
// its work. Same reads, offers and order of evaluation in both layouts: same results.
layout(constant_id = 2) const uint XMAJOR = 0u;
layout(local_size_x = 64) in;
layout(binding = 0) uniform textureBuffer prepared;
layout(std430, binding = 1) buffer State { uint64_t v[]; } state[kSdfMaxSlabs];
// The state as (low word, high word) texels, read only: on lavapipe an image load is one
// vectorised access for all lanes, a storage-buffer load a loop over the lanes (measured 20% of
// this stage's instructions). Nothing a dispatch writes is read in the same dispatch (it reads
// the previous plane, and each node's own state before writing it).
layout(binding = 2, rg32ui) uniform readonly uimageBuffer stateImage;

uint slabStride() {
  return sdfSlabStride(pc.dims.w, XMAJOR == 1u ? pc.dims.y * pc.dims.z : pc.dims.x * pc.dims.y);
}

// Low word, or both words, of the state of node `index` of slab `slab`.
uint stateLow(uint slab, uint index) {
  if (WHOLE == 1u)
    return imageLoad(stateImage, int(slab * slabStride() + index)).x;
  return uint(state[slab].v[index]);
}
uvec2 stateWords(uint slab, uint index) {
  if (WHOLE == 1u)
    return imageLoad(stateImage, int(slab * slabStride() + index)).xy;
  uint64_t packed = state[slab].v[index];
  return uvec2(uint(packed), uint(packed >> 32));
}

const uint kRun = 8u; // nodes per thread: the 3x3 window slides along v, 3 new reads per node

uvec3 planeNode(uint t, uint u, uint v) {
  return AXIS == 0u ? uvec3(t, u, v) : (AXIS == 1u ? uvec3(u, t, v) : uvec3(u, v, t));
}

// Slab and local index of node u = 0 of row v of plane t; valid = false outside the grid.
struct Row {
  uint slab, base;
  bool valid;
};

Row planeRow(uint t, int v, uint extentV) {
  Row row;
  row.valid = v >= 0 && uint(v) < extentV;
  uvec3 node = planeNode(t, 0u, row.valid ? uint(v) : 0u);
  if (XMAJOR == 1u) { // node = (t, 0, v)
    row.slab = t / pc.dims.w;
    row.base = pc.dims.y * (node.z + pc.dims.z * (t - row.slab * pc.dims.w));
  } else {
    row.slab = sdfSlab(node.z);
    row.base = sdfLocalIndex(node, row.slab);
  }
  return row;
}

// Low words (id and stamp) of row `row` at columns u - stride, u, u + stride; kSdfEmptyId
// outside the grid.
uvec3 rowWords(uint u, uint uStep, uint extentU, Row row) {
  uvec3 words = uvec3(kSdfEmptyId);
  if (!row.valid)
    return words;
  uint stride = pc.work.z;
  if (u >= stride)
    words.x = stateLow(row.slab, row.base + (u - stride) * uStep);
  words.y = stateLow(row.slab, row.base + u * uStep);
  if (u + stride < extentU)
    words.z = stateLow(row.slab, row.base + (u + stride) * uStep);
  return words;
}

uint offerLimit(uint e) {
  uint word = floatBitsToUint(e < 4u ? pc.params.y : (e < 8u ? pc.params.z : pc.params.w));
  return bitfieldExtract(word, int(8u * (e & 3u)), 8);
}

// Whether window entry `word` (at e) must be evaluated for a node holding triangle `own`;
// `before` are the ids of neighbouring entries tested earlier (repeats are evaluated once).
bool worthOffering(uint word, uint e, uint own, uint before0, uint before1) {
  uint id = sdfStateId(word);
  return id != kSdfEmptyId && id != own && id != before0 && id != before1 &&
         sdfStateStamp(word) >= offerLimit(e);
}

void main() {
  uvec3 dims = pc.dims.xyz;
  uvec2 extent = AXIS == 0u ? dims.yz : (AXIS == 1u ? dims.xz : dims.xy);
  uint stride = pc.work.z;
  uint u = gl_GlobalInvocationID.x * stride, vBegin = gl_GlobalInvocationID.y * kRun * stride;
  if (u >= extent.x || vBegin >= extent.y)
    return;
  uint vEnd = min(vBegin + kRun * stride, extent.y);
  // x planes run along y (contiguous only in the x-major layout), the others along x.
  uint uStep = AXIS == 0u && XMAJOR == 0u ? dims.x : 1u;
  uint bandBits = floatBitsToUint(pc.params.x);
  uint stamp = min(pc.work.w, kSdfMaxSweeps) << kSdfStampShift;
  uvec3 below =
      rowWords(u, uStep, extent.x, planeRow(pc.work.y, int(vBegin) - int(stride), extent.y));
  uvec3 middle = rowWords(u, uStep, extent.x, planeRow(pc.work.y, int(vBegin), extent.y));
  for (uint v = vBegin; v < vEnd; v += stride) {
    uvec3 above = rowWords(u, uStep, extent.x, planeRow(pc.work.y, int(v + stride), extent.y));
    Row own = planeRow(pc.work.x, int(v), extent.y);
    uint index = own.base + u * uStep;
    uvec2 packed = stateWords(own.slab, index);
    uint bestId = sdfStateId(packed.x), bestBits = packed.y;
    // Nodes within the band radius hold their exact nearest triangle.
    if (bestBits > bandBits) {
      uvec3 b = uvec3(sdfStateId(below.x), sdfStateId(below.y), sdfStateId(below.z));
      uvec3 m = uvec3(sdfStateId(middle.x), sdfStateId(middle.y), sdfStateId(middle.z));
      uvec3 a = uvec3(sdfStateId(above.x), sdfStateId(above.y), sdfStateId(above.z));
      const uint none = kSdfEmptyId;
      uint pending = 0u;
      // Entry e = 3 * column + row; each compared with its left and lower neighbours.
      pending |= worthOffering(below.x, 0u, bestId, none, none) ? 1u : 0u;
      pending |= worthOffering(middle.x, 1u, bestId, b.x, none) ? 2u : 0u;
      pending |= worthOffering(above.x, 2u, bestId, m.x, none) ? 4u : 0u;
      pending |= worthOffering(below.y, 3u, bestId, b.x, none) ? 8u : 0u;
      pending |= worthOffering(middle.y, 4u, bestId, b.y, m.x) ? 16u : 0u;
      pending |= worthOffering(above.y, 5u, bestId, m.y, a.x) ? 32u : 0u;
      pending |= worthOffering(below.z, 6u, bestId, b.y, none) ? 64u : 0u;
      pending |= worthOffering(middle.z, 7u, bestId, b.z, m.y) ? 128u : 0u;
      pending |= worthOffering(above.z, 8u, bestId, m.z, a.y) ? 256u : 0u;
      uint startId = bestId;
      vec3 p = sdfNodePosition(planeNode(pc.work.x, u, v));
      while (pending != 0u) {
        uint slot = uint(findLSB(pending));
        pending &= pending - 1u;
        uint column = slot / 3u, row = slot - 3u * column;
        uvec3 ids = column == 0u ? uvec3(b.x, m.x, a.x)
                                 : (column == 1u ? uvec3(b.y, m.y, a.y) : uvec3(b.z, m.z, a.z));
        uint id = row == 0u ? ids.x : (row == 1u ? ids.y : ids.z);
        uint bits = floatBitsToUint(SDF_PREPARED_DISTANCE_SQUARED(prepared, p, id));
        if (sdfCloserBits(bits, bestBits)) {
          bestBits = bits;
          bestId = id;
        }
      }
      if (bestId != startId)
        state[own.slab].v[index] = (uint64_t(bestBits) << 32) | uint64_t(stamp | bestId);
    }
    below = middle;
    middle = above;
  }
}
