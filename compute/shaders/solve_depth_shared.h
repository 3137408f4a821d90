// Constants and the push-constant block of the GPU depth solve (compute/solve_depth_gpu.cpp,
// shaders/solve_depth.comp), shared by GLSL and C++: 32-bit scalars and vec4 only. The C++ side
// pins the layout with static_assert in solve_depth_gpu.cpp.
//
// The field (engine/grid.h: node (i, j, k) at origin + voxel * (i, j, k), index
// i + nx * (j + ny * k)) is cut along z into slabs of `layersPerSlab` whole z-layers so that each
// fits one storage-buffer binding: node (i, j, k) lives in slab k / layersPerSlab at local index
// i + nx * (j + ny * (k % layersPerSlab)). Images are PixelGrid layout (i + width * j): distance d
// (float, NaN = skip) in, z (float, NaN where skipped) out. The view info is the body view's
// (body_view_shared.h: uint[4], x = order-preserving bits of the top front z, 0 = no body); counts
// (uint[4]) get x = pixels solved, y = pixels given the closest depth.
#ifndef GS_SOLVE_DEPTH_SHARED_H
#define GS_SOLVE_DEPTH_SHARED_H

#include "shared_begin.h"

GS_CONST(uint, kSolveDepthMaxSlabs, 8u); // field slab bindings (8 x 128 MiB on lavapipe)

GS_PUSH_BLOCK(SolveDepthPush) {
  vec4 fieldOriginVoxel; // xyz = field node (0, 0, 0), w = voxel (metres)
  uvec4 fieldDims;       // xyz = samples per axis, w = layersPerSlab
  vec4 view;             // xy = centre of pixel (0, 0), z = pixel (metres), w = unused
  uvec4 image;           // x = width, y = height (pixels), z = maxSteps, w = unused
  vec4 params;           // x, y = unused, z = zTop, w = zBottom
}
GS_PUSH_END(SolveDepthPush);

#include "shared_end.h"
#endif // GS_SOLVE_DEPTH_SHARED_H
