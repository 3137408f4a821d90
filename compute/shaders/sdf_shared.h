// Constants and the push-constant block of the GPU signed distance field (compute/sdf_gpu.cpp,
// shaders sdf_*.comp), shared by GLSL and C++: 32-bit scalars and vec4 only. The C++ side pins
// the layout with static_assert in sdf_gpu.cpp.
//
// Field storage. The grid (engine/grid.h: node (i, j, k) at origin + voxel * (i, j, k), flat index
// i + nx * (j + ny * k)) is cut along z into slabs of `layersPerSlab` whole z-layers, so that each
// slab fits one storage-buffer binding (maxStorageBufferRange, 128 MiB on lavapipe). Node (i, j, k)
// lives in slab k / layersPerSlab at local index i + nx * (j + ny * (k % layersPerSlab)). Two
// fields use this layout:
//   state   (uint64 per node): (floatBits(squared distance) << 32) | (stamp << 24) | triangle
//           id, the closest triangle found so far; all bits set when none (distance bits
//           kSdfEmptyBits, id kSdfEmptyId). Non-negative floats order like their bits, so the
//           band's 64-bit atomicMin (stamp 0) keeps the nearest triangle, smallest id on ties.
//           The stamp is the number of the plane sweep that last changed the node (0: before
//           any), which lets later sweeps skip offers a node has already been made
//           (sdf_propagate_plane.comp). Ids have 24 bits: at most kSdfMaxTriangles triangles.
//   scratch (uint32 per node): first the signed ray-crossing deltas of the three axes packed as
//           dx + dy * 2^10 + dz * 2^20 (each |d| < 512; see sdfUnpackField), then the per-axis
//           inside votes replacing their field, and last the float result (its bits).
// The plane sweeps along x work on an x-major copy of the state in slabs of whole x-planes
// (sdf_transpose.comp states its index formula).
// Shaders index the slab arrays only with workgroup-uniform slab numbers (lavapipe lacks
// non-uniform descriptor indexing), which the dispatch rules of each shader guarantee.
#ifndef GS_SDF_SHARED_H
#define GS_SDF_SHARED_H

#include "shared_begin.h"

GS_CONST(uint, kSdfMaxSlabs, 12u);          // slab bindings per field (2 fields + 2 = 26 <= 32)
GS_CONST(uint, kSdfBrick, 4u);              // band items cover up to 4^3 nodes
GS_CONST(uint, kSdfTile, 8u);               // crossing items cover up to 8^2 grid lines
GS_CONST(uint, kSdfWalkRun, 4u);            // nodes per thread of the vertex-star walk
GS_CONST(uint, kSdfEmptyId, 0x00FFFFFFu);   // id field of an empty state
GS_CONST(uint, kSdfEmptyBits, 0xFFFFFFFFu); // distance field of an empty state
GS_CONST(uint, kSdfIdMask, 0x00FFFFFFu);
GS_CONST(uint, kSdfStampShift, 24u);
GS_CONST(uint, kSdfMaxTriangles, 0x00FFFFFEu);
GS_CONST(uint, kSdfMaxSweeps, 255u); // plane sweeps a stamp can number
GS_CONST(uint, kSdfSlabAlignNodes, 32u); // slabs of one whole state buffer start at multiples
GS_CONST(uint, kSdfFieldBits, 10u);  // bits per axis in the packed crossing deltas
// Crossing rays run along grid lines shifted by this fraction of a voxel in their two other
// coordinates, so that they never hit a vertex or edge placed exactly on a grid line.
GS_CONST(float, kSdfRayShiftU, 0.00123457f);
GS_CONST(float, kSdfRayShiftV, 0.00234568f);

// Nodes from one slab's start to the next in a whole state buffer (the plane sweeps' texel
// view): a slab's nodes rounded up to kSdfSlabAlignNodes, so that each slab starts at an aligned
// storage-buffer offset. A slab holds at most maxStorageBufferRange / 8 nodes, so the product
// fits 32 bits.
GS_INLINE uint sdfSlabStride(uint layersPerSlab, uint layerNodes) {
  return (layersPerSlab * layerNodes + kSdfSlabAlignNodes - 1u) / kSdfSlabAlignNodes *
         kSdfSlabAlignNodes;
}

// One block for every SDF kernel.
GS_PUSH_BLOCK(SdfPush) {
  vec4 originVoxel; // xyz = grid origin (metres), w = voxel (metres)
  uvec4 dims;       // xyz = samples per axis, w = layersPerSlab
  uvec4 work;       // band/crossings: (first item, item count, slab, unused);
                    // finalize: (triangle count, unused...);
                    // walk: (star offsets, star triangles, slab, max steps)
  vec4 params;      // x = squared band radius (metres^2); y = squared walk radius, or in plane
                    // sweeps the bits of four 8-bit offer limits (see sdf_propagate_plane.comp),
                    // z the next four, w the last
}
GS_PUSH_END(SdfPush);

#include "shared_end.h"
#endif // GS_SDF_SHARED_H
