#pragma once
// Tension (Turquin, Cani, Hughes, SBIM 2004, section 5, figure 7) on the GPU: the rules, inputs
// and outputs of gs::applyTension (engine/tension.h, which states them), applied in place to a
// solved panel that lives on the device, so that the panel's d and z need not travel between the
// depth solve and the mesh. Checked against the CPU on every shipped example through the outline
// garment (tests/test_outline_gpu.cpp) and on its own (tests/test_tension_gpu.cpp).
//
// What runs where: erosion and bridges (one invocation per row, as the CPU's row loop), the
// bridged pixels' d (per pixel), the window's classes and d, the re-propagation
// (PropagateGpuSolver), the selection of the d that moved, the window's depth re-solve (the
// caller's SolveDepthGpuSolver), the merge, and the smoothing sweeps with their undo test run on
// the GPU. The host reads back the counters (bridges and their bounding box, which size the
// window), the window's classes and d (the multigrid hierarchy is built on the host,
// propagate_gpu.h prepare(); the contour mean and spread come from the window's fixed values), and
// at the end the bridged mask.
//
// Layouts: the panel's PixelGrid (engine/pixel_grid.h, index i + width * j); classes one uint per
// pixel (PixelClass), d and z one float per pixel, metres.
#include <cstdint>
#include <vector>

#include "body_view.h"
#include "field_slabs.h"
#include "propagate_gpu.h"
#include "solve_depth_gpu.h"
#include "tension.h"
#include "vk_context.h"
#include "vk_program.h"

namespace gs::gpu {

struct TensionGpuTimings {
  std::vector<StageTime> stages; // GPU timestamps per stage, in recording order
  double prepareMs = 0.0;        // CPU: the window's propagation hierarchy
  double transferMs = 0.0;       // uploads (mask, counters, window view info) and readbacks
  double wallMs = 0.0;
};

// Holds the pipelines, the field's slabs (for the bridged pixels' d and the undo test), the
// window's propagation hierarchy and the scratch buffers of the last panel size. Not
// thread-safe; one per thread.
class TensionGpuSolver {
public:
  explicit TensionGpuSolver(Context& ctx);

  // The body's field (engine/grid.h layout; the z-mirrored one for back panels). Throws
  // InputError or VulkanError as uploadFieldSlabs does.
  void setField(const ScalarField& field);

  // applyTension on the device: `classes` (uint per pixel), `distance` and `depth` (float per
  // pixel) on `grid`, the last two modified in place; `view` the body's view on the same grid
  // (host: mask and front depth); `depthSolver` must hold the same field as setField() (it
  // re-solves the window; its depth() buffer is reused). `bridged` gets the pixel count, 1 on
  // bridged pixels. Same TensionStats as the CPU's (times from GPU timestamps). Throws
  // InputError when the view's size differs from the grid's or no field was set.
  TensionStats apply(const PixelGrid& grid, const BodyView& view, const Buffer& classes,
                     const Buffer& distance, const Buffer& depth, SolveDepthGpuSolver& depthSolver,
                     const TensionOptions& options, std::vector<uint8_t>& bridged,
                     TensionGpuTimings* timings = nullptr);

  // The next apply() builds its window's propagation hierarchy afresh (as a new outline would).
  void forgetHierarchy() { windowSolver_.forgetHierarchy(); }

private:
  Context& ctx_;
  Program bridge_, bridgedDistance_, window_, unknown_, merge_, rowNear_, setup_, smooth_, undo_;
  Program bridgedDistanceOneSlab_, undoOneSlab_; // the field's readers without the slab switch
  FieldSlabs slabs_;
  PropagateGpuSolver windowSolver_;
  Buffer mask_, bridged_, scratch_, counters_, windowClasses_, windowDistance_, unknownDistance_,
      ping_, pong_, inverseWeight_, moveWeight_, info_;
};

} // namespace gs::gpu
