#pragma once
// Propagation of contour distances over the inside of a sketched outline (Turquin, Cani, Hughes,
// "Sketching garments for virtual characters", SBIM 2004, section 5): the pixels on the outline
// know their distance to the body; every inside pixel gets the value that repeated 3x3 weighted
// neighbour averaging converges to, a discrete harmonic interpolation of the contour values.
//
// Inputs live on a PixelGrid (engine/pixel_grid.h: index i + width * j, row 0 at the bottom).
// Values are in whatever unit the caller uses (metres for distances); nothing here depends on
// the pixel size.
//
// The smoother (engine/shared/gs_shared.h, propagateUpdate): a free pixel becomes the weighted
// mean of its 8 neighbours, edge neighbours weighing 4 and diagonal ones 1 (sum 20), neighbours
// that are Outside (or past the image border) left out and the weights renormalised. Fixed and
// Outside pixels are never changed.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "pixel_grid.h"

namespace gs {

// Per-pixel role, one byte per pixel in the PixelGrid layout.
enum class PixelClass : uint8_t {
  Outside = 0, // not part of the domain: never read, never written
  Fixed = 1,   // known value (the contour): read, never written
  Free = 2,    // unknown (inside): written
};

struct PropagateOptions {
  // Relative to the scale, max - min of the fixed values (1 when they are all equal). Multigrid
  // stops when one whole cycle changes no pixel by more than tolerance * scale (a cycle shrinks
  // the error by a roughly constant factor, so its change bounds the error left: about 4x the
  // change, measured). Plain Jacobi stops when its estimated remaining error, the last sweep's
  // change times rho / (1 - rho) with rho the measured decay rate of the change, falls under
  // tolerance * scale: a single sweep's change is 10^4-10^6 times smaller than the error left.
  // The default buys multigrid an error of 0.9-1.4e-4 of the largest distance on the skirt at 2
  // to 0.5 mm pixels (against multigrid run to the float floor; the goal is 1e-3) in 31-40 sweep
  // equivalents. Each tenfold tightening costs about two more cycles (8 sweep equivalents each):
  // 1e-4 gave 4-7e-5 in 39-48. Measured effect on the skirt's mesh: from 1e-4 to this default,
  // vertices move by at most 0.04 pixel at 1 mm and 0.10 pixel at 0.5 mm; 1e-3 would move them
  // by up to 0.36 pixel (near grazing rays z amplifies a change of d, and tension re-solves a
  // slightly different set).
  float tolerance = 3e-4f;
  // The spread the tolerance is relative to; 0: this problem's own (max - min of its fixed values,
  // 1 when they are all equal). Tension's window (engine/tension.h) passes the first
  // propagation's: its values are the same distances, so its error budget in metres is that one's,
  // whereas the window's own, narrower spread had asked for two more cycles (7 against 5 on the
  // skirt at 1 mm) and half the error.
  float scale = 0.0f;
  // Cap on the work, in fine-grid sweep equivalents (plain Jacobi: sweeps). Plain Jacobi to
  // convergence (a tolerance of 1e-4) needs 3.2e5 sweeps on the skirt at 1 mm (606x686 pixels), and
  // about four times that for each halving of the pixel; multigrid stays under 100. Multigrid
  // cannot push the change under the float rounding of the values (about 1e-6 of the range): it
  // stops, not converged, after 4 cycles without a 10% gain.
  int maxSweepEquivalents = 1000000;
  // Damping of every averaging step: new = old + damping * (mean - old). 1 is the paper's plain
  // averaging. propagatePlainJacobi uses it too.
  float damping = 1.0f;
  int preSmooth = 2;    // multigrid: smoothing sweeps before the coarse-grid correction
  int postSmooth = 2;   // multigrid: smoothing sweeps after it
  unsigned threads = 0; // 0 = all hardware threads
};

struct PropagateStats {
  // Work done, in passes over the full-resolution image: a pass over a coarse level counts its
  // pixel count over the fine one. Smoothing sweeps, residual/restriction, prolongation, the
  // set-up of the coarse problems, the connectivity labelling and the final residual pass each
  // count as one pass of the level they read.
  double sweepEquivalents = 0.0;
  int fineSweeps = 0;      // smoothing sweeps on the full-resolution image
  int cycles = 0;          // multigrid cycles (0 for plain Jacobi)
  float lastChange = 0.0f; // largest change of the last sweep (Jacobi) or cycle (multigrid)
  float scale = 1.0f;      // the spread the tolerance was relative to (see PropagateOptions)
  // Plain Jacobi: the estimated remaining error when converged (see tolerance), else infinity;
  // multigrid: 0.
  double errorEstimate = 0.0;
  float residual = 0.0f;  // largest change one more plain averaging sweep would make
  bool converged = false; // lastChange fell under the tolerance before the cap (or the stall)
  size_t freePixels = 0;
  size_t unconnectedPixels = 0; // free pixels with no path of free pixels to a fixed one
};

// Fills the Free pixels of `values` in place; Fixed pixels supply the boundary values, Outside
// pixels are left untouched. `classes` holds one PixelClass per pixel of values.grid. Free pixels
// start at the mean of all Fixed values (the paper's "contour mean"); Free pixels not
// 8-connected through Free pixels to any Fixed pixel keep that mean. With no Fixed pixel at all,
// Free pixels are set to 0. Throws InputError when classes.size() or values.values.size() differs
// from values.grid.pixelCount(), a class byte is not a PixelClass, or a Fixed value is not finite.
//
// propagate: full multigrid (coarse-to-fine start, then V-cycles) with the same smoother on every
// level. propagatePlainJacobi: the reference, plain Jacobi sweeps (ping-pong, the paper's
// iteration) in double precision until the estimated remaining error falls under the tolerance
// (see PropagateOptions::tolerance); the result is rounded to float at the end. It needs O(n^2)
// sweeps on an n-pixel-wide domain: about 10^5 at 600^2 for a tolerance of 1e-4.
PropagateStats propagate(Image& values, const std::vector<uint8_t>& classes,
                         const PropagateOptions& options = {});
PropagateStats propagatePlainJacobi(Image& values, const std::vector<uint8_t>& classes,
                                    const PropagateOptions& options = {});

// Memory that propagate() reuses between calls (its grid hierarchy), for callers that propagate
// again and again (OutlineSolver, tension): fresh arrays of a 600^2 image cost ~10 MB of page
// faults per call. It holds no state that changes a result. One call at a time per workspace.
class PropagateWorkspace {
public:
  PropagateWorkspace();
  ~PropagateWorkspace();
  PropagateWorkspace(PropagateWorkspace&&) noexcept;
  PropagateWorkspace& operator=(PropagateWorkspace&&) noexcept;
  // A copy is a fresh workspace: scratch memory is not worth copying.
  PropagateWorkspace(const PropagateWorkspace&);
  PropagateWorkspace& operator=(const PropagateWorkspace&);
  struct Impl;
  Impl& impl() { return *impl_; }

private:
  std::unique_ptr<Impl> impl_;
};

// propagate() with the hierarchy's memory taken from (and left in) `workspace`; the same result.
PropagateStats propagate(Image& values, const std::vector<uint8_t>& classes,
                         const PropagateOptions& options, PropagateWorkspace& workspace);

} // namespace gs
