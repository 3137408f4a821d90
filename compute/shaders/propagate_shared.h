// Constants and the push-constant block of the GPU propagation (compute/propagate_gpu.cpp, shaders
// propagate*.comp), shared by GLSL and C++: 32-bit scalars and vec4 only. The C++ side pins the
// layout with static_assert in propagate_gpu.cpp.
//
// Levels (engine/propagate.cpp: cell-centred 2x2 coarsening) are stored one after another, each
// padded by one Outside pixel per side: pixel (i, j) of a level at `base` with padded row `pw`
// sits at base + (i + 1) + pw * (j + 1). Per pixel: cls (uint: 0 Outside, 1 Fixed, 2 Free,
// 3 Fixed at the contour mean: a caller's Free pixel frozen because it cannot be averaged),
// inverseWeight and rhs (float), and values twice (ping-pong copies at 0 and `total`).
// stats (uint): the words kPropagate* below, then one float-bits slot per recorded measurement.
//
// Blocks: smoothing, restriction, prolongation and export work on a level in blocks of
// kPropagateBlock^2 pixels, and only on the blocks that hold a Free pixel (the others cannot
// change; level 0 lists the blocks with a Frozen pixel too, for the export), taken from a
// per-level list (uint: block column | block row << 16, rows in order, padded to a whole
// workgroup with kPropagateNoBlock). Skipping a block is exact because a pixel that is not Free
// holds the same value in both copies: import and coarsen write both, and the set-up zeroes a
// coarse level in both copies once its full-multigrid values are used up, before it holds
// corrections (whose pixels that are not Free are 0).
#ifndef GS_PROPAGATE_SHARED_H
#define GS_PROPAGATE_SHARED_H

#include "shared_begin.h"

GS_CONST(uint, kPropagateNoSlot, 0xFFFFFFFFu);
// stats words
GS_CONST(uint, kPropagateCoarsestSweeps, 0u); // sweeps run by the coarsest solves, summed
GS_CONST(uint, kPropagateResidual, 1u);       // float bits: largest change of one more sweep
GS_CONST(uint, kPropagateDone, 2u);           // 1 once converged or stalled: later work skips
GS_CONST(uint, kPropagateCycles, 3u);         // cycles checked (the full-multigrid one included)
GS_CONST(uint, kPropagateBest, 4u);           // float bits: best cycle change so far
GS_CONST(uint, kPropagateStalled, 5u);        // cycles in a row without a 10% gain
GS_CONST(uint, kPropagateLastChange, 6u);     // float bits: change of the last checked cycle
GS_CONST(uint, kPropagateConverged, 7u);      // 1 when the last change fell under the threshold
GS_CONST(uint, kPropagateFirstSlot, 8u);
// Local size of propagate_coarsest.comp. Coarsest levels are a few dozen pixels; lavapipe runs a
// workgroup's lanes 8 at a time between barriers, idle ones too: on the skirt at 1 mm its 36
// solves took 7.6 ms with 256 threads, 3.5-5.7 with 32 or 64.
GS_CONST(uint, kPropagateCoarsestThreads, 64u);
// V-cycles run their levels of at most kPropagateTailPixels pixels (below level 0) in one
// dispatch of propagate_tail.comp, a workgroup of kPropagateTailThreads. On lavapipe that is a
// small gain at this size (the skirt at 1 mm: propagation 2-3% faster, five pairs) and a loss at
// 2048 (levels of 1.6k pixels cost more in one workgroup than in passes of 8x8 blocks); on a
// real GPU each pass it saves is a dispatch and a barrier, which cost more than these levels'
// work.
GS_CONST(uint, kPropagateTailPixels, 1024u);
GS_CONST(uint, kPropagateTailThreads, 64u);
GS_CONST(uint, kPropagateBlock, 8u);             // pixels per side of a listed block
GS_CONST(uint, kPropagateListThreads, 64u);      // local size of the passes over block lists
GS_CONST(uint, kPropagateNoBlock, 0xFFFFFFFFu);  // a list's padding
// The block of pixels per invocation of propagate_smooth.comp: columns, rows (a listed block). On
// lavapipe, two sweeps of the skirt's 606x686 front panel take 2.2 ms in 8x8 blocks, 2.7 ms in
// 4x4 ones, and 3.7 ms as two single sweeps in 4x4 blocks.
GS_CONST(uint, kPropagateSmoothCols, kPropagateBlock);
GS_CONST(uint, kPropagateSmoothRows, kPropagateBlock);
// The block of coarse pixels per invocation of propagate_restrict.comp and propagate_prolong.comp
// (each side): the coarse pixels of a listed block of the finer level.
GS_CONST(uint, kPropagateTransferBlock, kPropagateBlock / 2u);

GS_PUSH_BLOCK(PropagatePush) {
  uvec4 level;  // (w, h, pw, base) of the level written; check: (first slot, slot count, 0, 0)
  uvec4 coarse; // (w, h, pw, base) of the next coarser level; export: x = values per copy;
                // smooth: x = sweeps (1 or 2), y = offset of the level's block list
  uvec4 select; // x = values offset read, y = values offset written, z = coarse values offset
                // (smooth: 1 when the level has a right-hand side, 0 on level 0, whose rhs is 0),
                // w = stats slot for the largest change (kPropagateNoSlot: none); restrict: y = 1
                // when the fine level has a right-hand side, w = offset of the fine level's block
                // list; prolong: y = offset of the fine level's block list; import: y = the
                // second copy's offset; coarsen: y = the coarse level's second copy's offset;
                // export: x = level-0 copy after the first cycle, y = copy flip per cycle,
                // z = offset of level 0's block list
                // tail: level = (first level, level count, bit l = copy of level l, 0),
                // coarse = (pre-smoothing sweeps, post-smoothing sweeps, values per copy, 0)
  vec4 params;  // x = damping, y = value offset (import, export), z = 1 to add (prolong),
                // w = sweep cap (coarsest); check: x = threshold
}
GS_PUSH_END(PropagatePush);

#include "shared_end.h"
#endif // GS_PROPAGATE_SHARED_H
