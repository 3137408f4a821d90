#pragma once
// Depth of the garment at each inside pixel of the outline (Turquin, Cani, Hughes, SBIM 2004,
// section 5): the z along the pixel's view ray where the body's distance field equals the
// propagated distance d of that pixel.
//
// Frames and units: the field is the body's signed distance in metres (negative inside) on the
// node grid of engine/grid.h; pixel (i, j) of the front view (engine/pixel_grid.h) is the ray
// x = origin.x + pixel * i, y = origin.y + pixel * j, z decreasing away from the viewer.
#include <cstddef>

#include "body_view.h"
#include "grid.h"
#include "pixel_grid.h"

namespace gs {

struct SolveDepthOptions {
  // The change of d worth re-solving, in voxels (tension re-solves pixels whose d moved by more).
  // The solvers themselves find the root of the trilinear field exactly, up to float rounding.
  float tolerance = 1e-3f;
  int maxSteps = 4096;  // per ray: layer jumps before giving up (CPU and GPU walk alike)
  unsigned threads = 0; // 0 = all hardware threads
  // Walk 8 rays at once with AVX2 where the CPU has it (x86-64); false: one ray at a time
  // everywhere. Both give the same bits (tests compare them); the choice is for those tests.
  bool vectorWalk = true;
};

struct SolveDepthStats {
  size_t solved = 0;  // pixels where field = d was found
  size_t closest = 0; // pixels with no such depth: given the depth minimising |field - d|
  size_t skipped = 0; // pixels whose d is NaN (not part of the garment): z is NaN
};

// Returns an Image on distance.grid (allocated here) holding, per pixel with a finite d, the
// front-most z (largest, nearest the viewer) with field(x, y, z) = d, found by walking down the
// ray from a start above which no root can lie. Along the ray the trilinear field is linear
// between node layers, so the walk evaluates it at layers only, skipping (field - d) / voxel
// layers at a time (safe: the samples of an exact distance change by at most one voxel per
// layer), and returns the exact linear root in the first cell that reaches d (the GPU stage,
// compute/solve_depth_gpu.h, walks the same way, one invocation per ray). The start is
// d + 2 voxels + 1 pixel above the highest front depth of the view (the body's distance grows at
// least as fast as the height above its top), clamped to the top of the field's grid; with no
// body in the view it is the top of the grid. (The CPU walk rounds it up to the next node layer,
// which is as safe.) A pixel with no such z gets the z minimising
// |field - d| along the ray inside the grid: the front-most node layer at or below the start with
// the smallest |field - d| (the minimum of a piecewise-linear function). The field is clamped at
// the grid border as ScalarField::sample does.
//
// Throws InputError when distance.grid and view.grid differ in size, or when the field is empty
// or has fewer than 2 samples along z.
Image solveDepth(const ScalarField& field, const BodyView& view, const Image& distance,
                 const SolveDepthOptions& options = {}, SolveDepthStats* stats = nullptr);
// The same into `z` (resized to the grid; its storage reused when large enough, as a caller that
// solves again and again wants: fresh pages cost more than the walk on small windows). `z` must not
// be `distance`.
void solveDepth(const ScalarField& field, const BodyView& view, const Image& distance,
                const SolveDepthOptions& options, Image& z, SolveDepthStats* stats = nullptr);

} // namespace gs
