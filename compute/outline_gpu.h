#pragma once
// The outline-sketching garment (Turquin, Cani, Hughes, SBIM 2004, sections 3 to 5) with its
// per-pixel stages chained on the GPU: same inputs, outputs and semantics as gs::OutlineSolver and
// gs::buildOutlineGarment (engine/outline.h, engine/outline_garment.h), checked against them on
// every shipped example (tests/test_outline_gpu.cpp).
//
// What runs where, per regeneration (one panel):
//  - CPU: classify, infer and outline pixels (per stroke point and per rim pixel: sequential,
//    cheap); the multigrid hierarchy of the pixel classes (propagate_gpu.h prepare(), cached while
//    the classes do not change); the panel mesh and the stitching.
//  - GPU: propagation (in place on the contour image, in the batches propagate_gpu.h run()
//    sizes), then one command batch: the selection of the Free distances, the depth solve on the
//    resident distance field, and the rim depths laid over the solved ones. Uploaded per panel:
//    the contour image (d on the rim, the rim mean inside), the rim depths and the classes; read
//    back: the propagated d (kept for reuse by the next panel) and the counters.
//  - GPU, then: tension and smoothing (tension_gpu.h) on the resident d and z, after which the
//    panel's d, z and bridged mask are read back for the mesh (setTensionOnGpu(false): read back
//    first, tension on the CPU).
//  - Cached on the device between regenerations: the distance field and its z-mirror (uploaded
//    once, at construction) and every pipeline. The body's view at a pixel size is rendered on the
//    GPU (body_view_gpu.h) once per pixel size and kept on the host for classify and infer.
//
// Frames, units and layouts are those of engine/outline.h (metres, body frame, Y up, panels on
// their PixelGrid, index i + width * j).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "body_view_gpu.h"
#include "outline.h"
#include "outline_garment.h"
#include "propagate_gpu.h"
#include "solve_depth_gpu.h"
#include "tension_gpu.h"
#include "vk_context.h"
#include "vk_program.h"

namespace gs::gpu {

// Device-side timings of one panel, milliseconds.
struct OutlineGpuPanelTimings {
  std::vector<StageTime> stages; // GPU timestamps per stage, in recording order
  double prepareMs = 0.0;        // CPU: propagation hierarchy (0 when the classes were cached)
  double uploadMs = 0.0;         // contour, rim depths, classes, view top
  double submitMs = 0.0;         // wall time of the batch (record, submit, wait)
  double readbackMs = 0.0;       // propagated d, depth, counters
  TensionGpuTimings tension;     // of the panel's tension on the GPU (empty otherwise)
  // GPU time of `stages` (propagation and depth; tension's stages are not in it).
  double gpuMs() const {
    double sum = 0.0;
    for (const StageTime& s : stages)
      sum += s.ms;
    return sum;
  }
  // GPU time of tension's stages (0 when tension did not run on the GPU).
  double tensionGpuMs() const {
    double sum = 0.0;
    for (const StageTime& s : tension.stages)
      sum += s.ms;
    return sum;
  }
};

// Holds the device copies of the body's field (and its z-mirror), the pipelines and the buffers of
// the last panel size, for reuse between regenerations. Not thread-safe; one per thread. The
// Context must outlive it.
class OutlineGpuSolver {
public:
  // Uses `field`, the body's distance field (engine/grid.h layout; e.g. computeSdfGpu's or
  // computeSdfCpu's): uploads it and its z-mirror. Throws InputError for a field with fewer than 2
  // samples per axis, VulkanError when the device cannot hold it.
  OutlineGpuSolver(Context& ctx, const TriangleMesh& body, ScalarField field,
                   const OutlineSolverOptions& options = {});

  const ScalarField& field() const { return field_; }
  // buildOutlineGarmentGpu's intermediates, kept between regenerations (as
  // OutlineSolver::garmentScratch()).
  OutlineGarmentScratch& garmentScratch() { return garmentScratch_; }
  // As OutlineSolver::forgetPropagation, and the next solves build their multigrid hierarchies
  // (the panel's and the tension windows') afresh, as after a stroke that changes the outline
  // (the CPU path builds them on every solve).
  void forgetPropagation() {
    lastClasses_.clear();
    propagateSolver_.forgetHierarchy();
    tension_.forgetHierarchy();
    mirroredTension_.forgetHierarchy();
  }
  // The body's front view over the whole body at pixel size `pixel`, rendered on the GPU on first
  // use (the grid is OutlineSolver::bodyView's).
  const BodyView& bodyView(float pixel);

  // As OutlineSolver::solveFront, solveBack and solve (same rules, same InputErrors).
  Panel solveFront(const ClosedOutline& outline, const PanelOptions& options = {},
                   const std::string& name = "front outline");
  Panel solveBack(const ClosedOutline& frontOutline, const Panel& front,
                  const ClosedOutline* backOutline = nullptr, const PanelOptions& options = {},
                  const std::string& name = "back outline");
  Garment solve(const ClosedOutline& front, const ClosedOutline* back = nullptr,
                const PanelOptions& options = {});

  // Where tension runs (PanelOptions::tension still decides whether it runs): on the GPU on the
  // resident d and z (tension_gpu.h, the default), or on the CPU (engine/tension.h) after d and z
  // are read back, as before tension_gpu existed. Both give the same panel within the tests'
  // tolerances; the CPU is faster where the device is a software one (lavapipe: its window
  // re-propagation costs several times the CPU's multigrid).
  void setTensionOnGpu(bool onGpu) { tensionOnGpu_ = onGpu; }
  bool tensionOnGpu() const { return tensionOnGpu_; }

  // Of the last solveFront / solveBack.
  const OutlineGpuPanelTimings& frontTimings() const { return frontTimings_; }
  const OutlineGpuPanelTimings& backTimings() const { return backTimings_; }
  // Time of the last body view render (0 when it was cached), milliseconds.
  double bodyViewMs() const { return bodyViewMs_; }

private:
  Panel solvePanel(const ClosedOutline& outline, const InferredOutline& inferred, bool mirrored,
                   const BodyView& fullView, const PanelOptions& options, const std::string& name,
                   PanelStats stats, OutlineGpuPanelTimings& timings);

  Context& ctx_;
  TriangleMesh body_;
  OutlineSolverOptions options_;
  ScalarField field_, mirroredField_;
  BodyViewGpuSolver viewSolver_;
  PropagateGpuSolver propagateSolver_;
  SolveDepthGpuSolver depthSolver_, mirroredDepthSolver_;
  TensionGpuSolver tension_, mirroredTension_;
  Program select_;
  Buffer classes_, contour_, rimDepth_, free_, depth_, info_;
  float viewPixel_ = 0.0f;
  bool tensionOnGpu_ = true;
  double bodyViewMs_ = 0.0;
  BodyView view_, mirroredView_;
  // The last propagation, reused when the next panel has the same contour and classes (as
  // OutlineSolver does: the back panel of the front outline).
  Image lastContour_, lastPropagated_;
  std::vector<uint8_t> lastClasses_;
  PropagateStats lastPropagateStats_;
  OutlineGpuPanelTimings frontTimings_, backTimings_;
  OutlineGarmentScratch garmentScratch_;
};

// buildOutlineGarment (engine/outline_garment.h, whose flow it calls) with the panels solved by
// `solver`; the meshing, stitching and push-out run on the CPU as there. Same InputErrors.
OutlineGarment buildOutlineGarmentGpu(OutlineGpuSolver& solver, const Sketch& sketch,
                                      const Sketch* backSketch,
                                      const OutlineGarmentOptions& options,
                                      const std::string& source);
// The same into `out`, whose storage is reused (as the CPU overload with `out`: bit-identical to
// the by-value result; after a throw `out` is left in an unspecified state).
void buildOutlineGarmentGpu(OutlineGpuSolver& solver, const Sketch& sketch,
                            const Sketch* backSketch, const OutlineGarmentOptions& options,
                            const std::string& source, OutlineGarment& out);

} // namespace gs::gpu
