// Constants and the push-constant block of GPU marching cubes (compute/marching_cubes_gpu.cpp,
// shaders/marching_cubes.comp), shared by GLSL and C++: 32-bit scalars and vec4 only. The C++
// side pins the layout with static_assert.
//
// The field (engine/grid.h layout, NaN = undefined) is cut along z into slabs of layersPerSlab
// whole layers, one storage binding each: node (i, j, k) lives in slab k / layersPerSlab at local
// index i + nx * (j + ny * (k % layersPerSlab)). Only the node box [boxMin, boxMin + boxDims) is
// meshed (engine/marching_cubes.h: the whole grid's mesh when nothing crosses outside it), and
// rows, words and cubes are the box's: a node row is (j, k) of the box, numbered j + ny * k. The
// case table is engine/marching_cubes_table.h packed 16 bytes a case: bytes 0..14 the edge of each
// triangle corner (0xff unused), byte 15 the triangle count. Each row is cut into words of 32
// nodes (engine/shared/marching_cubes_words.h), numbered w + wordsPerRow * row (node order); the
// words buffer holds uvec2 (below, defined) bits per word, word counts and starts are uvec2
// (vertices, triangles); blocks of kMarchingCubesScanBlock words are summed, scanned, and the
// block array's entry blockCount holds the totals.
#ifndef GS_MARCHING_CUBES_SHARED_H
#define GS_MARCHING_CUBES_SHARED_H

#include "shared_begin.h"

GS_CONST(uint, kMarchingCubesMaxSlabs, 8u);
GS_CONST(uint, kMarchingCubesScanBlock, 256u);
// Values of the shader's mode specialization constant, in dispatch order.
GS_CONST(uint, kMarchingCubesClassify, 0u);
GS_CONST(uint, kMarchingCubesCount, 1u);
GS_CONST(uint, kMarchingCubesSumBlocks, 2u);
GS_CONST(uint, kMarchingCubesScanBlocks, 3u);
GS_CONST(uint, kMarchingCubesScanWords, 4u);
GS_CONST(uint, kMarchingCubesEmit, 5u);

GS_PUSH_BLOCK(MarchingCubesPush) {
  vec4 originVoxel; // xyz = node (0, 0, 0), w = voxel (metres)
  uvec4 dims;       // xyz = samples per axis, w = layersPerSlab
  uvec4 counts;     // x = words, y = blockCount, z = 1 to write normals, w = wordsPerRow
  vec4 iso;         // x = iso value, yzw = unused
  uvec4 boxMin;     // xyz = first node of the box meshed, w unused
  uvec4 boxDims;    // xyz = nodes of the box per axis (>= 1), w unused
}
GS_PUSH_END(MarchingCubesPush);

#include "shared_end.h"
#endif // GS_MARCHING_CUBES_SHARED_H
