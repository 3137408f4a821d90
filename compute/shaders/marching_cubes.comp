// Marching cubes, bit-parallel over words of 32 nodes of a row (marching_cubes_words.h, the logic
// engine/marching_cubes.cpp runs too), one invocation per word, in six modes (specialization
// constant 0): classify a word's nodes into below/defined bits, count its vertices and triangles,
// sum blocks of words, scan the blocks, scan words within blocks, emit. Words are numbered in node
// order, so vertex and triangle order match the CPU's. Bindings: 0 field slabs[], 1 case table,
// 2 word counts, 3 word starts, 4 blocks (+ totals), 5 positions, 6 normals, 7 indices, 8 words
// (marching_cubes_shared.h). Dispatch: classify, count and emit (wordsPerRow * ny, nz) threads
// over the box (ny, nz its sizes);
// sum and scan-words blockCount threads; scan-blocks 1.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "marching_cubes_shared.h"
#include "marching_cubes_words.h"

layout(constant_id = 0) const uint kMode = 0;
// 1 when the field is one slab: sampleAt needs no switch over the slabs, which lavapipe runs
// case by case under lane masks (measured on the dress at 5 mm, loaded machine: emit 473 ms
// with the switch, 148 without).
layout(constant_id = 1) const uint kOneSlab = 0u;
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Field {
  float v[];
}
field[kMarchingCubesMaxSlabs];
layout(std430, binding = 1) readonly buffer Table {
  uint table[];
};
layout(std430, binding = 2) buffer WordCounts {
  uvec2 wordCounts[];
};
layout(std430, binding = 3) buffer WordStarts {
  uvec2 wordStarts[];
};
layout(std430, binding = 4) buffer Blocks {
  uvec2 blocks[];
};
layout(std430, binding = 5) writeonly buffer Positions {
  float positions[];
};
layout(std430, binding = 6) writeonly buffer Normals {
  float normals[];
};
layout(std430, binding = 7) writeonly buffer Indices {
  uint indices[];
};
layout(std430, binding = 8) buffer Words {
  uvec2 words[];
}; // (below, defined)

float nanValue() {
  return uintBitsToFloat(0x7fc00000u);
}

// The sample at node n, NaN outside the grid. Each branch indexes the slab array with a constant,
// so no non-uniform descriptor indexing is needed.
float sampleAt(ivec3 n) {
  ivec3 dims = ivec3(pc.dims.xyz);
  if (any(lessThan(n, ivec3(0))) || any(greaterThanEqual(n, dims)))
    return nanValue();
  if (kOneSlab != 0u || pc.dims.w >= pc.dims.z) // one slab
    return field[0].v[uint(n.x) + pc.dims.x * (uint(n.y) + pc.dims.y * uint(n.z))];
  uint slab = uint(n.z) / pc.dims.w;
  uint local = uint(n.x) + pc.dims.x * (uint(n.y) + pc.dims.y * (uint(n.z) - slab * pc.dims.w));
  switch (slab) {
#define GS_SLAB(s)                                                                                 \
  case s:                                                                                          \
    return field[s].v[local];
    GS_SLAB(0) GS_SLAB(1) GS_SLAB(2) GS_SLAB(3) GS_SLAB(4) GS_SLAB(5) GS_SLAB(6) GS_SLAB(7)
#undef GS_SLAB
  }
  return nanValue();
}

uint wordsPerRow() {
  return pc.counts.w;
}
// The box being meshed (marching_cubes_shared.h): rows, words and cubes are the box's.
uvec3 boxDims() {
  return pc.boxDims.xyz;
}
ivec3 boxMin() {
  return ivec3(pc.boxMin.xyz);
}

// Word w of a row, (0, 0) (all undefined) past the row's end or for rows outside the grid.
uvec2 wordAt(uint row, uint w, bool rowExists) {
  return (rowExists && w < wordsPerRow()) ? words[row * wordsPerRow() + w] : uvec2(0u);
}

// Crossing masks (x, y, z) of word w of row (j, k).
uvec3 crossingsAt(uint row, uint j, uint k, uint w) {
  uvec2 here = wordAt(row, w, true), next = wordAt(row, w + 1u, true);
  uvec2 above = wordAt(row + 1u, w, j + 1u < boxDims().y);
  uvec2 behind = wordAt(row + boxDims().y, w, k + 1u < boxDims().z);
  return uvec3(mcCrossings(here.x, here.y, mcNextNode(here.x, next.x), mcNextNode(here.y, next.y)),
               mcCrossings(here.x, here.y, above.x, above.y),
               mcCrossings(here.x, here.y, behind.x, behind.y));
}

// Busy cubes of word w of cube row `row` (which has cubes) and the below words of the corners.
uint busyCubesAt(uint row, uint w, out uint corners[8]) {
  uint rows[4] = uint[4](row, row + 1u, row + boxDims().y, row + boxDims().y + 1u);
  uint allDefined = 0xffffffffu;
  for (int r = 0; r < 4; ++r) {
    uvec2 here = wordAt(rows[r], w, true), next = wordAt(rows[r], w + 1u, true);
    corners[2 * r] = here.x;
    corners[2 * r + 1] = mcNextNode(here.x, next.x);
    allDefined &= here.y & mcNextNode(here.y, next.y);
  }
  return mcBusyCubes(corners[0], corners[1], corners[2], corners[3], corners[4], corners[5],
                     corners[6], corners[7], allDefined);
}

uint tableByte(uint c, uint slot) {
  return (table[4u * c + slot / 4u] >> (8u * (slot % 4u))) & 0xffu;
}

// Lower corner of each cube edge (engine/marching_cubes_table.h kEdgeLowerCorner).
const uint kEdgeLowerCorner[12] = uint[12](0, 2, 4, 6, 0, 1, 4, 5, 0, 1, 2, 3);

vec3 gradientAt(ivec3 n) {
  float centre = sampleAt(n);
  vec3 g = vec3(0.0);
  for (int axis = 0; axis < 3; ++axis) {
    ivec3 step = ivec3(0);
    step[axis] = 1;
    float lo = sampleAt(n - step), hi = sampleAt(n + step);
    if (!isnan(lo) && !isnan(hi))
      g[axis] = (hi - lo) / (2.0 * pc.originVoxel.w);
    else if (!isnan(hi))
      g[axis] = (hi - centre) / pc.originVoxel.w;
    else if (!isnan(lo))
      g[axis] = (centre - lo) / pc.originVoxel.w;
  }
  return g;
}

void writeVertex(uint id, ivec3 node, int axis) {
  ivec3 next = node;
  next[axis] += 1;
  float f0 = sampleAt(node), f1 = sampleAt(next);
  float t = (pc.iso.x - f0) / (f1 - f0);
  vec3 p = pc.originVoxel.xyz + pc.originVoxel.w * vec3(node);
  p[axis] += t * pc.originVoxel.w;
  positions[3u * id + 0u] = p.x;
  positions[3u * id + 1u] = p.y;
  positions[3u * id + 2u] = p.z;
  if (pc.counts.z != 0u) {
    vec3 g = gradientAt(node) * (1.0 - t) + gradientAt(next) * t;
    float len = length(g);
    vec3 n = len > 0.0 ? g / len : vec3(0.0);
    normals[3u * id + 0u] = n.x;
    normals[3u * id + 1u] = n.y;
    normals[3u * id + 2u] = n.z;
  }
}

void classifyWord(uint row, uint j, uint k, uint w) {
  uint first = w * kMcWordBits;
  uint n = min(kMcWordBits, boxDims().x - first);
  uint below = 0u, defined = 0u;
  for (uint b = 0u; b < n; ++b) {
    float v = sampleAt(boxMin() + ivec3(int(first + b), int(j), int(k)));
    below |= (v < pc.iso.x ? 1u : 0u) << b;
    defined |= (isnan(v) ? 0u : 1u) << b;
  }
  words[row * wordsPerRow() + w] = uvec2(below, defined);
}

uvec2 countWord(uint row, uint j, uint k, uint w) {
  uvec3 c = crossingsAt(row, j, k, w);
  uint vertices = mcBitCount(c.x) + mcBitCount(c.y) + mcBitCount(c.z);
  uint triangles = 0u;
  if (j + 1u < boxDims().y && k + 1u < boxDims().z) {
    uint corners[8];
    for (uint busy = busyCubesAt(row, w, corners); busy != 0u; busy &= busy - 1u) {
      uint cube = mcCubeCase(corners[0], corners[1], corners[2], corners[3], corners[4], corners[5],
                             corners[6], corners[7], uint(findLSB(busy)));
      triangles += tableByte(cube, 15u);
    }
  }
  return uvec2(vertices, triangles);
}

void emitWord(uint row, uint j, uint k, uint w, uint wordIndex) {
  uvec2 start = wordStarts[wordIndex];
  uvec3 c = crossingsAt(row, j, k, w);
  uint vertex = start.x;
  for (uint any = c.x | c.y | c.z; any != 0u; any &= any - 1u) {
    uint bit = uint(findLSB(any));
    ivec3 node = boxMin() + ivec3(int(w * kMcWordBits + bit), int(j), int(k));
    for (int axis = 0; axis < 3; ++axis)
      if (((c[axis] >> bit) & 1u) != 0u)
        writeVertex(vertex++, node, axis);
  }
  if (!(j + 1u < boxDims().y && k + 1u < boxDims().z))
    return;
  uint corners[8];
  uint busy = busyCubesAt(row, w, corners);
  if (busy == 0u)
    return;
  uint rows[4] = uint[4](row, row + 1u, row + boxDims().y, row + boxDims().y + 1u);
  uvec3 here[4], next[4];
  uint hereStart[4], nextStart[4];
  for (int r = 0; r < 4; ++r) {
    uint rj = rows[r] % boxDims().y, rk = rows[r] / boxDims().y;
    here[r] = crossingsAt(rows[r], rj, rk, w);
    hereStart[r] = wordStarts[rows[r] * wordsPerRow() + w].x;
    // The next word's first node, for the cube at bit 31 (its start is valid only when w + 1 is).
    next[r] = w + 1u < wordsPerRow() ? crossingsAt(rows[r], rj, rk, w + 1u) : uvec3(0u);
    nextStart[r] =
        hereStart[r] + mcBitCount(here[r].x) + mcBitCount(here[r].y) + mcBitCount(here[r].z);
  }
  uint triangle = start.y;
  for (; busy != 0u; busy &= busy - 1u) {
    uint bit = uint(findLSB(busy));
    uint cube = mcCubeCase(corners[0], corners[1], corners[2], corners[3], corners[4], corners[5],
                           corners[6], corners[7], bit);
    uint count = tableByte(cube, 15u);
    for (uint s = 0u; s < 3u * count; ++s) {
      uint e = tableByte(cube, s);
      uint corner = kEdgeLowerCorner[e];
      uint r = corner >> 1, axis = e / 4u, nodeBit = bit + (corner & 1u);
      uint id = nodeBit < kMcWordBits
                    ? hereStart[r] + mcVertexRank(here[r].x, here[r].y, here[r].z, nodeBit, axis)
                    : nextStart[r] + mcVertexRank(next[r].x, next[r].y, next[r].z, 0u, axis);
      indices[3u * triangle + s] = id;
    }
    triangle += count;
  }
}

void main() {
  if (kMode == kMarchingCubesClassify || kMode == kMarchingCubesCount ||
      kMode == kMarchingCubesEmit) {
    // Threads (wordsPerRow * box ny, box nz): x = w + wordsPerRow * j, y = k (box-local).
    uint x = gl_GlobalInvocationID.x, k = gl_GlobalInvocationID.y;
    if (x >= wordsPerRow() * boxDims().y || k >= boxDims().z)
      return;
    uint j = x / wordsPerRow(), w = x - j * wordsPerRow();
    uint row = j + boxDims().y * k;
    uint wordIndex = row * wordsPerRow() + w;
    if (kMode == kMarchingCubesClassify)
      classifyWord(row, j, k, w);
    else if (kMode == kMarchingCubesCount)
      wordCounts[wordIndex] = countWord(row, j, k, w);
    else if (wordCounts[wordIndex] != uvec2(0u))
      emitWord(row, j, k, w, wordIndex);
    return;
  }
  uint block = gl_GlobalInvocationID.x;
  uint total = pc.counts.x, blockCount = pc.counts.y;
  if (kMode == kMarchingCubesScanBlocks) {
    if (block != 0u)
      return;
    uvec2 running = uvec2(0u);
    for (uint b = 0u; b < blockCount; ++b) {
      uvec2 sum = blocks[b];
      blocks[b] = running;
      running += sum;
    }
    blocks[blockCount] = running;
    return;
  }
  if (block >= blockCount)
    return;
  uint first = block * kMarchingCubesScanBlock;
  uint last = min(total, first + kMarchingCubesScanBlock);
  if (kMode == kMarchingCubesSumBlocks) {
    uvec2 sum = uvec2(0u);
    for (uint i = first; i < last; ++i)
      sum += wordCounts[i];
    blocks[block] = sum;
  } else { // kMarchingCubesScanWords
    uvec2 running = blocks[block];
    for (uint i = first; i < last; ++i) {
      wordStarts[i] = running;
      running += wordCounts[i];
    }
  }
}
