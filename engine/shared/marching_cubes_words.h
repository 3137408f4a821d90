// Bit-parallel marching-cubes classification, shared by C++ (engine/marching_cubes.cpp) and GLSL
// (compute/shaders/marching_cubes.comp): written once, compiled by both.
//
// A node row (j, k) is cut into words of 32 nodes: bit b of word w is node i = 32 w + b. Per word
// two masks hold, for each node, `below` (its sample is under the iso value) and `defined` (not
// NaN; bits past the row's end are undefined). Everything marching cubes decides per node or cube
// is then a handful of bitwise operations on the words of the four rows around a cube row:
// which edges cross, which cubes have triangles, and the rank that gives each crossing its
// vertex id. Cube corners and edges are numbered as in engine/marching_cubes_table.h.
#ifndef GS_MARCHING_CUBES_WORDS_H
#define GS_MARCHING_CUBES_WORDS_H

#ifdef __cplusplus
#include <bit>
#include <cstdint>
#define GS_MC_INLINE inline
namespace gs::shared {
using uint = uint32_t;
GS_MC_INLINE uint mcBitCount(uint v) {
  return uint(std::popcount(v));
}
#else
#define GS_MC_INLINE
uint mcBitCount(uint v) {
  return uint(bitCount(v));
}
#endif

const uint kMcWordBits = 32u;

// The word seen one node further along x: bit b holds node i + 1 (the next word's first node
// moves into bit 31).
GS_MC_INLINE uint mcNextNode(uint word, uint nextWord) {
  return (word >> 1u) | (nextWord << 31u);
}

// Bits of the nodes whose edge to the neighbour (b1, d1) changes side with both ends defined.
GS_MC_INLINE uint mcCrossings(uint b0, uint d0, uint b1, uint d1) {
  return (b0 ^ b1) & d0 & d1;
}

// Bits of the cubes with triangles, from the below/defined words of the cube's corners (corner c
// at index c: bit 0 = +x, so odd corners are mcNextNode words): all eight corners defined and on
// both sides of the iso value.
GS_MC_INLINE uint mcBusyCubes(uint b0, uint b1, uint b2, uint b3, uint b4, uint b5, uint b6,
                              uint b7, uint defined) {
  uint any = b0 | b1 | b2 | b3 | b4 | b5 | b6 | b7;
  uint all = b0 & b1 & b2 & b3 & b4 & b5 & b6 & b7;
  return defined & any & ~all;
}

// The case index of the cube at bit `bit`.
GS_MC_INLINE uint mcCubeCase(uint b0, uint b1, uint b2, uint b3, uint b4, uint b5, uint b6, uint b7,
                             uint bit) {
  return ((b0 >> bit) & 1u) | (((b1 >> bit) & 1u) << 1u) | (((b2 >> bit) & 1u) << 2u) |
         (((b3 >> bit) & 1u) << 3u) | (((b4 >> bit) & 1u) << 4u) | (((b5 >> bit) & 1u) << 5u) |
         (((b6 >> bit) & 1u) << 6u) | (((b7 >> bit) & 1u) << 7u);
}

// Vertices come in node order and, within a node, x, y, z. The rank of the crossing on edge
// `axis` of the node at `bit` among its word's crossings (x, y, z = the word's crossing masks).
GS_MC_INLINE uint mcVertexRank(uint x, uint y, uint z, uint bit, uint axis) {
  uint lower = bit == 0u ? 0u : (0xffffffffu >> (32u - bit));
  uint rank = mcBitCount(x & lower) + mcBitCount(y & lower) + mcBitCount(z & lower);
  if (axis > 0u)
    rank += (x >> bit) & 1u;
  if (axis > 1u)
    rank += (y >> bit) & 1u;
  return rank;
}

#ifdef __cplusplus
} // namespace gs::shared
#endif
#undef GS_MC_INLINE

#endif // GS_MARCHING_CUBES_WORDS_H
