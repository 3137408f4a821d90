// Constants and the push-constant block of the panel mesh's grid part on the GPU
// (compute/outline_mesh_gpu.cpp, shaders/outline_mesh.comp), shared by GLSL and C++: 32-bit
// scalars and vec4 only. The C++ side pins the layout with static_assert.
//
// Pixels are the panel's PixelGrid (engine/pixel_grid.h: index i + width * j); cells are the
// squares between pixel centres (i, j) and (i + 1, j + 1), index i + cellsX * j with cellsX =
// width - 1, cellsY = height - 1. keep: one uint per cell (1 = kept); next: one uint per pixel
// (the end of the kept cells' boundary edge leaving it, kOutlineMeshNone if none).
#ifndef GS_OUTLINE_MESH_SHARED_H
#define GS_OUTLINE_MESH_SHARED_H

#include "shared_begin.h"

GS_CONST(uint, kOutlineMeshNone, 0xFFFFFFFFu);

// Modes (specialization constant 0) of outline_mesh.comp, in the order they run.
GS_CONST(uint, kOutlineMeshCells, 0u);         // per cell: kept when its centre is in a row span
GS_CONST(uint, kOutlineMeshBlock, 1u);         // per blocked cell (near the rim): not kept
GS_CONST(uint, kOutlineMeshRowPattern, 2u);    // per cell row: whether it has a corner-only touch
GS_CONST(uint, kOutlineMeshSeparate, 3u);      // one thread: the CPU's corner separation passes
GS_CONST(uint, kOutlineMeshTrace, 4u);         // per cell: the boundary edges leaving its corners
GS_CONST(uint, kOutlineMeshLoops, 5u);         // one thread: boundary loops, largest outer loop
GS_CONST(uint, kOutlineMeshFlood, 6u);         // one thread: keep only the largest loop's part
GS_CONST(uint, kOutlineMeshRowCounts, 7u);     // per pixel row: vertices and kept cells
GS_CONST(uint, kOutlineMeshScan, 8u);          // one thread: prefix sums over rows
GS_CONST(uint, kOutlineMeshVertices, 9u);      // per pixel row: vertex numbers, positions, uvs
GS_CONST(uint, kOutlineMeshTriangles, 10u);    // per cell row: the two triangles of each kept cell
GS_CONST(uint, kOutlineMeshRowBoundary, 11u);  // per pixel row: pixels with a boundary edge
GS_CONST(uint, kOutlineMeshBoundaryScan, 12u); // one thread: prefix sum of those over rows
GS_CONST(uint, kOutlineMeshBoundaryList, 13u); // per pixel row: those pixels, row-major

// Info words (uint[16]).
GS_CONST(uint, kOutlineMeshInfoOuter, 0u);       // outer loops of the first tracing
GS_CONST(uint, kOutlineMeshInfoLargest, 1u);     // start pixel of the largest outer loop
GS_CONST(uint, kOutlineMeshInfoLargestArea, 2u); // its twice signed area, pixels^2
GS_CONST(uint, kOutlineMeshInfoInnerStart, 3u);  // start of the final outer loop (none: none)
GS_CONST(uint, kOutlineMeshInfoHoles, 4u);       // inner boundaries of the final kept cells
GS_CONST(uint, kOutlineMeshInfoDropped, 5u);     // cells dropped with the smaller parts
GS_CONST(uint, kOutlineMeshInfoVertices, 6u);    // grid vertices
GS_CONST(uint, kOutlineMeshInfoCells, 7u);       // kept cells
GS_CONST(uint, kOutlineMeshInfoSeparated, 8u);   // cells dropped by the corner separation
GS_CONST(uint, kOutlineMeshInfoBoundary, 9u);    // pixels with a boundary edge
GS_CONST(uint, kOutlineMeshInfoWords, 16u);

GS_PUSH_BLOCK(OutlineMeshPush) {
  uvec4 size;  // x = width, y = height (pixels), z = cellsX, w = cellsY
  vec4 grid;   // xy = centre of pixel (0, 0), z = pixel (metres), w = unused
  vec4 uvBox;  // xy = the uv box's min (metres), zw = its size (metres, > 0)
  vec4 uvRect; // xy = the uv rectangle's min, zw = its max
  uvec4 flags; // x = mirror u, y = back side (triangles wound the other way), z = blocked
               // cells, w = loops phase (0: first tracing, 1: after the flood)
}
GS_PUSH_END(OutlineMeshPush);

#include "shared_end.h"
#endif // GS_OUTLINE_MESH_SHARED_H
