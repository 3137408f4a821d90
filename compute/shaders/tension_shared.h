// Constants and the push-constant block of tension on the GPU (compute/tension_gpu.cpp,
// shaders/tension.comp), shared by GLSL and C++: 32-bit scalars and vec4 only. The C++ side pins
// the layout with static_assert in tension_gpu.cpp.
//
// Images are one panel's PixelGrid (engine/pixel_grid.h: index i + width * j): classes and the
// body mask one uint per pixel, d and z one float per pixel, bridged one uint per pixel (0 or 1).
// The window images are the window's PixelGrid (index i + windowWidth * j, pixel (0, 0) at panel
// pixel window.xy). The field is in z-slabs as in solve_depth_shared.h.
#ifndef GS_TENSION_SHARED_H
#define GS_TENSION_SHARED_H

#include "shared_begin.h"

GS_CONST(uint, kTensionMaxSlabs, 8u); // field slab bindings, as kSolveDepthMaxSlabs

// Modes (specialization constant 0) of tension.comp, in the order the stages run.
GS_CONST(uint, kTensionBridge, 0u);  // per row: erosion and bridges; counters
GS_CONST(uint, kTensionWindow, 1u);  // per window pixel: window classes and d
GS_CONST(uint, kTensionUnknown, 2u); // per window pixel: the d to re-solve (NaN = keep z)
GS_CONST(uint, kTensionMerge, 3u);   // per window pixel: d and re-solved z back to the panel
GS_CONST(uint, kTensionRowNear, 4u); // per box pixel of the bridged rows: bridged within reach
GS_CONST(uint, kTensionSetup, 5u);   // per box pixel: smoothing weights; ping = z
GS_CONST(uint, kTensionSmooth, 6u);  // per block of box pixels: one or two sweeps, ping -> pong
GS_CONST(uint, kTensionUndo, 7u);    // per box pixel: smoothed z kept unless inside the body
GS_CONST(uint, kTensionBridgedDistance, 8u); // per pixel: a bridged pixel's d from its z

GS_CONST(uint, kTensionSmoothBlock, 8u); // box pixels per kTensionSmooth invocation, each side

// Counter words (uint[8]): bridges, bridged pixels, bounding box of the bridged pixels (min i,
// max i, min j, max j; min starts at 0xFFFFFFFF, max at 0), smoothed pixels undone, unused.
GS_CONST(uint, kTensionCounterWords, 8u);

GS_PUSH_BLOCK(TensionPush) {
  vec4 fieldOriginVoxel; // xyz = field node (0, 0, 0), w = voxel (metres)
  uvec4 fieldDims;       // xyz = samples per axis, w = layersPerSlab
  vec4 grid;             // xy = centre of panel pixel (0, 0), z = pixel (metres), w = erosion
  uvec4 image;           // x = width, y = height (panel pixels), z = smoothing reach,
                         // w = sweeps of a kTensionSmooth pass (1 or 2)
  uvec4 window;          // xy = first pixel, zw = size (window modes) or the smoothed box
                         // (kTensionSmooth, kTensionSetup, kTensionUndo, kTensionRowNear) or the
                         // bridged pixels' box (kTensionBridgedDistance)
  vec4 params;           // x = re-solve threshold (metres), y = 1 / smoothingDistance, zw = 0
  uvec4 bridgedRows;     // x = first, y = last row holding bridged pixels, z = window edge
                         // flags (1 left, 2 bottom, 4 right, 8 top: edges that are not the
                         // image's), w = unused
}
GS_PUSH_END(TensionPush);

#include "shared_end.h"
#endif // GS_TENSION_SHARED_H
