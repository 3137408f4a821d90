// Constants and the push-constant block of the GPU threshold field of profile garments
// (compute/profile_gpu.cpp, shaders/profile_threshold.comp), shared by GLSL and C++: 32-bit
// scalars and vec4 only. The C++ side pins the layout with static_assert.
//
// Fields (the body's distance, the garment's F, the envelope of the inner layers) are z-slabs of
// one layout (compute/field_slabs.h): node (i, j, k) in slab k / layersPerSlab at local index
// i + nx * (j + ny * (k % layersPerSlab)). The prism holds one float per (i, k) column, index
// i + nx * k. Params are vec4 slots (kProfileParam*); strokes are uvec2 (first point, point
// count) into the points, vec2 (t, d) each, sorted by t (engine/design.h).
#ifndef GS_PROFILE_SHARED_H
#define GS_PROFILE_SHARED_H

#include "shared_begin.h"

GS_CONST(uint, kProfileMaxSlabs, 8u);
// Values of the threshold shader's mode specialization constant. Every node: the full evaluation
// at each node of a box (the unbounded path: the whole grid). Bricks: over the listed bricks
// (engine/profile.h's work bound), the full evaluation at every node of an active brick,
// envelope included, and in the others (the active bricks' neighbours) the values the full
// evaluation gives where no stroke reaches (far, deep or NaN), envelope left alone.
GS_CONST(uint, kProfileModeEveryNode, 0u);
GS_CONST(uint, kProfileModeBricks, 1u);
// Bricks are listed as bx | by << 10 | bz << 20 (bricks of kProfileBrickNodes^3 nodes), with
// kProfileBrickEvaluate set for an active brick and clear for a neighbour;
// the bricks dispatch is (kProfileBrickNodes^2, min(count, kProfileBricksPerRow),
// ceil(count / kProfileBricksPerRow)) threads, brick y + kProfileBricksPerRow * z, one thread
// per (x, y) column of a brick.
GS_CONST(uint, kProfileBrickNodes, 8u);
GS_CONST(uint, kProfileBrickEvaluate, 0x40000000u);
GS_CONST(uint, kProfileBricksPerRow, 65535u);
// Param slots: the body axis's start (xyz) and length (w), its unit direction (xyz); then per arm
// present a (0, 1; left first) slots 2 + 2a (start, length) and 3 + 2a (direction, w = the
// arm's side: 0 left, 1 right).
GS_CONST(uint, kProfileParamBodyStart, 0u);
GS_CONST(uint, kProfileParamBodyDir, 1u);
GS_CONST(uint, kProfileParamArms, 2u);
GS_CONST(uint, kProfileParamCount, 6u);

GS_PUSH_BLOCK(ProfilePush) {
  vec4 originVoxel;   // xyz = node (0, 0, 0), w = voxel (metres)
  uvec4 dims;         // xyz = samples per axis, w = layersPerSlab
  vec4 band;          // x = far, y = deep, z = maxD, w = clip margin (metres; engine/profile.h)
  vec4 blend;         // x = blendWidth, y = skirtBlend, z = layer gap (metres), w = hipT
  uvec4 flags;        // x = this garment is skirt mode, y = any garment is, z = has inner
                      // layers or a ground (read the envelope), w = arms present (0..2)
  uvec4 strokes;      // x, y = first stroke and count on the body axis; z, w = on the left arm
  uvec4 strokesRight; // x, y = first stroke and count on the right arm; z = 1 to write the
                      // envelope (a later layer reads it); w unused
  uvec4 box;          // xyz = first node of the dispatch (node = thread id + box; every-node
                      // mode), w = the number of listed bricks (bricks mode)
}
GS_PUSH_END(ProfilePush);

#include "shared_end.h"
#endif // GS_PROFILE_SHARED_H
