#pragma once
// Tension (Turquin, Cani, Hughes, SBIM 2004, section 5, figure 7): a garment does not follow
// the body into its concave parts. Under a skirt, the front panel should hang as a taut,
// straight-ish surface across the gap between the legs instead of dipping toward the back
// there, as the plain d-offset of the legs does.
//
// What is implemented (the paper gives the idea, not the details; the choices are ours):
//  1. Erosion. Per row, each run of body-mask pixels loses, at each end, the pixels whose
//     horizontal distance (centre to the run's edge) is at most erosion * d (d: the pixel's
//     propagated distance): the looser the garment, the less of the body's silhouette it feels.
//  2. Bridges. Per row, within each run of garment pixels, every gap between two eroded-body
//     pixels a < b (with no eroded-body pixel between them) gets, on its inside (Free) pixels,
//     the z of a cubic Bezier curve in the (x, z) plane from (x_a, z_a) to (x_b, z_b), control
//     points a third of the way along, whose end slopes are the panel's one-sided slopes at a and b
//     clamped to bulge toward the viewer: slope(a) >= chord >= slope(b), and each excess over the
//     chord at most twice the other, so the curve is above its chord and concave (no dip toward
//     the back). A bridged pixel keeps the larger of its bridge z and its solved z (the solved z
//     is on the d-surface, so the pixel stays outside the body).
//  3. Re-derived distances. Bridged pixels take d = field(x, y, z_bridge) (at least 0) and join
//     the border as fixed pixels; propagate() spreads d again over the other inside pixels and
//     solveDepth() re-solves the z of those whose d changed by more than its tolerance (in
//     metres: tolerance * voxel). This is done in a window: the bounding box of the bridged
//     pixels grown by windowMargin, whose edge pixels (where not the image's edge) keep the first
//     propagation's d as fixed values; the change a bridge makes to the harmonic d decays away
//     from it, and the window keeps regeneration cheap. Border pixels are never changed (the rim
//     stays where the outline inference put it).
//  4. Distance-weighted smoothing of z, where the bridges changed the surface: on the inside
//     pixels within smoothingReach pixels (Chebyshev) of a bridged pixel, smoothingIterations
//     Jacobi sweeps of the 3x3 average of the garment neighbours (weights 4 edge, 1 corner, as
//     propagate), moving each pixel by w = min(1, d / smoothingDistance) of the way: the garment
//     stays put where it touches the body and relaxes where it is loose, and the seam between
//     bridged rows and the rows above (the crotch) is softened. It is kept local because the
//     untensioned surface is already smooth, and because near a silhouette z rises like a square
//     root (the fold to the back panel), which global averaging would flatten. A smoothed z that
//     would put the pixel inside the body (field < 0) is undone for that pixel.
//
// Arrays are on one PixelGrid (engine/pixel_grid.h: index i + width * j); z as for the front
// view (larger z nearer the viewer). For the back panel use the z-mirrored field and view
// (engine/infer.h) and negated depths.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "body_view.h"
#include "grid.h"
#include "propagate.h"
#include "solve_depth.h"

namespace gs {

// Arrays applyTension fills and drops on every call (the window's problem and the smoothing box),
// kept by a caller that regenerates again and again so that their storage is reused: a fresh
// megabyte costs page faults and a clearing pass on every call. Holds no state that changes a
// result. One call at a time per scratch.
struct TensionScratch {
  std::vector<uint8_t> windowClasses;
  Image windowDistance, unknown, solved;
  BodyView windowView;
  std::vector<uint8_t> rowNear, active;
  std::vector<uint32_t> nearCount;
  std::vector<float> a, b, mask, inverseWeight, moveWeight;
};

struct TensionOptions {
  float erosion = 0.5f;            // body runs shrink by erosion * d at each end (0: no erosion)
  float windowMargin = 0.05f;      // metres around the bridged pixels re-propagated (<= 0: all)
  int smoothingIterations = 8;     // z smoothing sweeps (0: none)
  int smoothingReach = 8;          // pixels around the bridged ones that are smoothed
  float smoothingDistance = 0.03f; // metres: d at which the smoothing weight reaches 1
  PropagateOptions propagate;
  SolveDepthOptions solveDepth;
  unsigned threads = 0; // 0 = all hardware threads
  // Scratch memory for the window's propagation (engine/propagate.h), kept by the caller between
  // calls; null: a fresh one per call. Either gives the same result.
  PropagateWorkspace* workspace = nullptr;
  // The other per-call arrays (see TensionScratch), kept by the caller; null: fresh ones per call.
  // Either gives the same result.
  TensionScratch* scratch = nullptr;
};

struct TensionStats {
  size_t bridges = 0;       // row gaps bridged
  size_t bridgedPixels = 0; // inside pixels given a bridge z
  size_t smoothUndone = 0;  // pixels whose smoothed z was undone (it entered the body)
  size_t windowPixels = 0;  // pixels of the re-propagated window
  PropagateStats propagate; // of the second propagation
  double bridgeMs = 0.0;    // erosion and bridges
  double propagateMs = 0.0; // second propagation
  double solveMs = 0.0;     // re-solved depth
  double smoothMs = 0.0;    // z smoothing
};

// The window of step 3 (see above): the bounding box of the bridged pixels, columns bi0..bi1 and
// rows bj0..bj1 of `grid`, grown by windowMargin metres (<= 0: the whole image) and clipped to
// the image; i0..i1 and j0..j1 are its first and last column and row, `grid` its PixelGrid (on
// the panel's lattice, pixel (0, 0) at panel pixel (i0, j0)). Shared by the GPU stage.
struct TensionWindow {
  int i0 = 0, i1 = 0, j0 = 0, j1 = 0;
  PixelGrid grid;
};
TensionWindow tensionWindow(const PixelGrid& grid, int bi0, int bi1, int bj0, int bj1,
                            float windowMargin);

// Applies tension in place to a solved panel: `classes` (PixelClass: Fixed = border, Free =
// inside, Outside) and `distance` / `depth` (d and z, finite on Fixed and Free pixels), with
// `view` the body's view on the same grid (mask and front depth). `bridged`, when given, is
// resized to the pixel count and gets 1 on bridged pixels. Throws InputError when the sizes of
// the arrays and the grids differ.
TensionStats applyTension(const ScalarField& field, const BodyView& view,
                          const std::vector<uint8_t>& classes, Image& distance, Image& depth,
                          const TensionOptions& options = {},
                          std::vector<uint8_t>* bridged = nullptr);

} // namespace gs
