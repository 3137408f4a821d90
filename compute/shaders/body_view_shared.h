// Constants and the push-constant block of the GPU body view (compute/body_view_gpu.cpp, shaders
// body_view_*.comp), shared by GLSL and C++: 32-bit scalars and vec4 only. The C++ side pins the
// layout with static_assert in body_view_gpu.cpp.
//
// Buffers (pixel k = i + width * j, engine/pixel_grid.h):
//   triangles: per triangle 3 ivec4: (x0, y0, x1, y1), (x2, y2, 0, 0) vertex positions in fixed
//              point (1/256 pixel from pixel (0, 0)'s centre, as engine/body_view.cpp snaps them),
//              then (floatBits(z0), floatBits(z1), floatBits(z2), 0).
//   items:     uvec4 (triangle, i0 | j0 << 16, i1 | j1 << 16, 0): a tile of at most kBodyViewTile^2
//              pixel centres of the triangle's bounding box, ranges inclusive.
//   crossings: uint per pixel, triangles covering the centre.
//   front, back: uint per pixel; while scattering, z mapped by bodyViewOrderedBits (an unsigned
//              order equal to the float order) kept by atomicMax / atomicMin; the finalize pass
//              turns them into float bits, NaN where no triangle covers the centre.
//   info:      uint[4]; x = ordered bits of the largest front z (0 when nothing is covered).
#ifndef GS_BODY_VIEW_SHARED_H
#define GS_BODY_VIEW_SHARED_H

#include "shared_begin.h"

GS_CONST(uint, kBodyViewTile, 16u);        // pixels per side of a scatter item
GS_CONST(uint, kBodyViewSubpixelBits, 8u); // fixed point: 1/256 pixel

GS_PUSH_BLOCK(BodyViewPush) {
  uvec4 dims; // x = width, y = height (pixels), z = item count, w = unused
}
GS_PUSH_END(BodyViewPush);

#include "shared_end.h"
#endif // GS_BODY_VIEW_SHARED_H
