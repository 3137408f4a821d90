// Marching cubes, one invocation per chunk of kMarchingCubesChunk nodes of a row, in five modes
// (specialization constant 0): count a chunk's vertices and triangles, sum blocks of chunks, scan
// the blocks, scan chunks within blocks, emit. Chunks are walked along x as engine/marching_cubes.cpp
// walks rows, and numbered in node order, so vertex and triangle order match the CPU's. Bindings:
// 0 field slabs[], 1 case table, 2 chunk counts, 3 chunk starts, 4 blocks (+ totals), 5 positions,
// 6 normals, 7 indices (marching_cubes_shared.h). Dispatch: count and emit (chunksPerRow * ny, nz)
// threads; sum and scan-chunks blockCount threads; scan-blocks 1.
#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "marching_cubes_shared.h"

layout(constant_id = 0) const uint kMode = 0;
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Field { float v[]; } field[kMarchingCubesMaxSlabs];
layout(std430, binding = 1) readonly buffer Table { uint table[]; };
layout(std430, binding = 2) buffer ChunkCounts { uvec2 chunkCounts[]; };
layout(std430, binding = 3) buffer ChunkStarts { uvec2 chunkStarts[]; };
layout(std430, binding = 4) buffer Blocks { uvec2 blocks[]; };
layout(std430, binding = 5) writeonly buffer Positions { float positions[]; };
layout(std430, binding = 6) writeonly buffer Normals { float normals[]; };
layout(std430, binding = 7) writeonly buffer Indices { uint indices[]; };

float nanValue() { return uintBitsToFloat(0x7fc00000u); }

// The sample at node (i, j, k), NaN outside the grid. Each branch indexes the slab array with a
// constant, so no non-uniform descriptor indexing is needed.
float sampleAt(ivec3 n) {
  ivec3 dims = ivec3(pc.dims.xyz);
  if (any(lessThan(n, ivec3(0))) || any(greaterThanEqual(n, dims)))
    return nanValue();
  uint slab = uint(n.z) / pc.dims.w;
  uint local = uint(n.x) + pc.dims.x * (uint(n.y) + pc.dims.y * (uint(n.z) - slab * pc.dims.w));
  switch (slab) {
#define GS_SLAB(s)                                                                                \
  case s:                                                                                         \
    return field[s].v[local];
    GS_SLAB(0) GS_SLAB(1) GS_SLAB(2) GS_SLAB(3) GS_SLAB(4) GS_SLAB(5) GS_SLAB(6) GS_SLAB(7)
#undef GS_SLAB
  }
  return nanValue();
}

bool below(float v) { return v < pc.iso.x; }
// 1 when the edge between samples a and b changes side with both defined.
uint crosses(float a, float b) {
  return (!isnan(a) && !isnan(b) && below(a) != below(b)) ? 1u : 0u;
}

// Eight columns along x around row (j, k): column c = (dj, dk) for dj in 0..2, dk in 0..2 but
// (2, 2), numbered dj + 3 * dk. Window slot s holds the columns at i + s.
const int kColumns = 8;
float window[3][kColumns];

int column(int dj, int dk) { return dj + 3 * dk; }

// Loads window slot `slot` with the first `columns` columns at x = i.
void loadSlot(int slot, int i, int j, int k, int columns) {
  [[unroll]] for (int c = 0; c < kColumns; ++c)
    if (c < columns)
      window[slot][c] = sampleAt(ivec3(i, j + c % 3, k + c / 3));
}

// Crossing mask (bit a = edge towards +axis a) of the node at window slot s in the row of cube
// corner rows r = 0..3 (bit 0 = +y, bit 1 = +z).
uint maskAt(int s, int r) {
  int dj = r & 1, dk = r >> 1;
  float centre = window[s][column(dj, dk)];
  uint m = crosses(centre, window[s + 1][column(dj, dk)]);
  m |= crosses(centre, window[s][column(dj + 1, dk)]) << 1;
  m |= crosses(centre, window[s][column(dj, dk + 1)]) << 2;
  return m;
}

uint tableByte(uint c, uint slot) { return (table[4u * c + slot / 4u] >> (8u * (slot % 4u))) & 0xffu; }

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

void writeVertex(uint id, ivec3 node, int axis, float f0, float f1) {
  float t = (pc.iso.x - f0) / (f1 - f0);
  vec3 p = pc.originVoxel.xyz + pc.originVoxel.w * vec3(node);
  p[axis] += t * pc.originVoxel.w;
  positions[3u * id + 0u] = p.x;
  positions[3u * id + 1u] = p.y;
  positions[3u * id + 2u] = p.z;
  if (pc.counts.z != 0u) {
    ivec3 next = node;
    next[axis] += 1;
    vec3 g = gradientAt(node) * (1.0 - t) + gradientAt(next) * t;
    float len = length(g);
    vec3 n = len > 0.0 ? g / len : vec3(0.0);
    normals[3u * id + 0u] = n.x;
    normals[3u * id + 1u] = n.y;
    normals[3u * id + 2u] = n.z;
  }
}

// Walks chunk `chunk` (nodes [i0, i0 + kMarchingCubesChunk) of row (j, k)): counts (emit false)
// or writes (emit true) the vertices of its nodes and the triangles of its cubes.
uvec2 walkChunk(int i0, int j, int k, uint chunk, bool emit) {
  const int nx = int(pc.dims.x);
  const int i1 = min(nx, i0 + int(kMarchingCubesChunk));
  const bool hasCubes = j + 1 < int(pc.dims.y) && k + 1 < int(pc.dims.z);
  // The counting pass needs the four columns around the cube row; emitting also needs the masks
  // of the three rows above and behind, and so their neighbours.
  const int columns = emit ? kColumns : 5; // columns 0, 1, 3, 4 (and 2, unused) suffice to count
  uint cursor[4] = uint[4](0u, 0u, 0u, 0u); // vertex id of the first crossing of node i, per row
  uint nextVertex = 0u, nextTriangle = 0u;
  if (emit) {
    const uint chunksPerRow = pc.counts.w;
    const uint rowChunks[4] = uint[4](0u, chunksPerRow, chunksPerRow * pc.dims.y,
                                      chunksPerRow * (pc.dims.y + 1u));
    for (int r = 0; r < (hasCubes ? 4 : 1); ++r)
      cursor[r] = chunkStarts[chunk + rowChunks[r]].x;
    nextVertex = chunkStarts[chunk].x;
    nextTriangle = chunkStarts[chunk].y;
  }
  loadSlot(0, i0, j, k, columns);
  loadSlot(1, i0 + 1, j, k, columns);
  // Crossing masks of the four rows at node i (low) and i + 1 (high); high becomes the next low.
  uint lowMasks[4] = uint[4](0u, 0u, 0u, 0u), highMasks[4] = uint[4](0u, 0u, 0u, 0u);
  uint vertices = 0u, triangles = 0u;
  for (int i = i0; i < i1; ++i) {
    loadSlot(2, i + 2, j, k, columns);
    if (i == i0 || !emit)
      lowMasks[0] = maskAt(0, 0);
    if (emit && hasCubes)
      for (int r = 0; r < 4; ++r) {
        if (i == i0)
          lowMasks[r] = maskAt(0, r);
        highMasks[r] = maskAt(1, r);
      }
    uint mask0 = lowMasks[0];
    vertices += bitCount(mask0);
    if (emit && mask0 != 0u) {
      float f0 = window[0][column(0, 0)];
      if ((mask0 & 1u) != 0u)
        writeVertex(nextVertex++, ivec3(i, j, k), 0, f0, window[1][column(0, 0)]);
      if ((mask0 & 2u) != 0u)
        writeVertex(nextVertex++, ivec3(i, j, k), 1, f0, window[0][column(1, 0)]);
      if ((mask0 & 4u) != 0u)
        writeVertex(nextVertex++, ivec3(i, j, k), 2, f0, window[0][column(0, 1)]);
    }
    if (hasCubes && i + 1 < nx) {
      uint c = 0u;
      bool defined = true;
      [[unroll]] for (uint corner = 0u; corner < 8u; ++corner) {
        int r = int(corner >> 1);
        float v = window[corner & 1u][column(r & 1, r >> 1)];
        defined = defined && !isnan(v);
        c |= (below(v) ? 1u : 0u) << corner;
      }
      uint count = defined ? tableByte(c, 15u) : 0u;
      triangles += count;
      if (emit && count > 0u) {
        for (uint s = 0u; s < 3u * count; ++s) {
          uint e = tableByte(c, s);
          uint corner = kEdgeLowerCorner[e];
          uint r = corner >> 1, axis = e / 4u;
          uint id = cursor[r];
          uint m = lowMasks[r];
          if ((corner & 1u) != 0u) {
            id += bitCount(m);
            m = highMasks[r];
          }
          id += bitCount(m & ((1u << axis) - 1u));
          indices[3u * nextTriangle + s] = id;
        }
        nextTriangle += count;
      }
    }
    if (emit && hasCubes)
      for (int r = 0; r < 4; ++r) {
        cursor[r] += bitCount(lowMasks[r]);
        lowMasks[r] = highMasks[r];
      }
    else if (emit)
      lowMasks[0] = maskAt(1, 0);
    [[unroll]] for (int col = 0; col < kColumns; ++col) {
      if (col < columns) {
        window[0][col] = window[1][col];
        window[1][col] = window[2][col];
      }
    }
  }
  return uvec2(vertices, triangles);
}

void main() {
  if (kMode == kMarchingCubesCount || kMode == kMarchingCubesEmit) {
    // Threads (chunksPerRow * ny, nz): x = chunk + chunksPerRow * j, y = k.
    const uint chunksPerRow = pc.counts.w;
    uint x = gl_GlobalInvocationID.x, k = gl_GlobalInvocationID.y;
    if (x >= chunksPerRow * pc.dims.y || k >= pc.dims.z)
      return;
    uint j = x / chunksPerRow, c = x - j * chunksPerRow;
    uint chunk = x + chunksPerRow * pc.dims.y * k;
    if (kMode == kMarchingCubesCount) {
      chunkCounts[chunk] = walkChunk(int(c * kMarchingCubesChunk), int(j), int(k), chunk, false);
    } else if (chunkCounts[chunk] != uvec2(0u)) {
      walkChunk(int(c * kMarchingCubesChunk), int(j), int(k), chunk, true);
    }
    return;
  }
  uint block = gl_GlobalInvocationID.x;
  uint chunks = pc.counts.x, blockCount = pc.counts.y;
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
  uint last = min(chunks, first + kMarchingCubesScanBlock);
  if (kMode == kMarchingCubesSumBlocks) {
    uvec2 sum = uvec2(0u);
    for (uint r = first; r < last; ++r)
      sum += chunkCounts[r];
    blocks[block] = sum;
  } else { // kMarchingCubesScanRows
    uvec2 running = blocks[block];
    for (uint r = first; r < last; ++r) {
      chunkStarts[r] = running;
      running += chunkCounts[r];
    }
  }
}
