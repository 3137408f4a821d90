// Constants and the push-constant block of the chained outline stages
// (compute/outline_gpu.cpp, shaders/outline_select.comp), shared by GLSL and C++: 32-bit scalars
// and vec4 only. The C++ side pins the layout with static_assert in outline_gpu.cpp.
//
// Every image is one panel's PixelGrid (engine/pixel_grid.h: index i + width * j): classes one
// uint per pixel (PixelClass: 0 Outside, 1 Fixed, 2 Free), values one float per pixel.
#ifndef GS_OUTLINE_SHARED_H
#define GS_OUTLINE_SHARED_H

#include "shared_begin.h"

GS_CONST(uint, kOutlineSelectPerThread, 8u); // pixels per invocation, a multiple of 4 (lavapipe:
                                              // few threads pay)
GS_CONST(uint, kOutlineSelectFree, 0u);      // out = Free ? a : NaN (the distances to solve)
GS_CONST(uint, kOutlineSelectFixed, 1u);     // out = Fixed ? b : a (rim depths over solved ones)

GS_PUSH_BLOCK(OutlineSelectPush) {
  uvec4 size; // x = pixel count, y = mode (kOutlineSelect*), zw = unused
}
GS_PUSH_END(OutlineSelectPush);

#include "shared_end.h"
#endif // GS_OUTLINE_SHARED_H
