#pragma once
// Contour-distance propagation inside the outline on the GPU: same inputs, outputs and semantics
// as gs::propagate (engine/propagate.h): Free pixels of `values` become the discrete harmonic
// interpolation of the Fixed ones under the 4:1 3x3 stencil (gs_shared.h), by the same full
// multigrid (2x2 cell-centred levels, fixed dominates, same smoother, residual restriction,
// bilinear prolongation, V-cycles until a cycle's change falls under the tolerance or stalls).
// The converged result agrees with the CPU's within float rounding of the solve (the tests
// require 1e-3 of the fixed values' range).
//
// Differences from the CPU: the residual is computed in float from neighbour differences
// (gs_shared.h propagateResidual) instead of in double; the stop test runs on the GPU (passes
// after it return at once), and the work cap is maxCycles as well as maxSweepEquivalents.
#include <cstdint>
#include <memory>
#include <vector>

#include "propagate.h"
#include "shaders/propagate_shared.h"
#include "vk_context.h"
#include "vk_program.h"

namespace gs::gpu {

struct PropagateGpuOptions {
  PropagateOptions solve; // tolerance, damping, preSmooth, postSmooth; threads unused
  // V-cycles allowed after the full-multigrid pass; record() records them all, those after
  // convergence skipped on the GPU; run() records about as many as run. Capped further by
  // maxSweepEquivalents.
  int maxCycles = 16;
  int coarsestSweeps = 400; // cap of the plain sweeps on the coarsest level (as the CPU)
  // V-cycles take the levels below level 0 of at most this many pixels in one dispatch
  // (propagate_tail.comp; the same result bit for bit); 0: every level in passes of its own.
  int tailPixels = int(kPropagateTailPixels);
};

struct PropagateGpuTimings {
  std::vector<StageTime> stages;
  double prepareMs = 0.0; // CPU: checks, connectivity, level classes and weights
  double uploadMs = 0.0, readbackMs = 0.0, wallMs = 0.0;
  uint32_t levels = 0;
};

// Holds the pipelines, the level hierarchy of the last classes (rebuilt only when the classes or
// the size change) and its buffers (kept and grown only). Not thread-safe; one per thread.
class PropagateGpuSolver {
public:
  explicit PropagateGpuSolver(Context& ctx);
  ~PropagateGpuSolver();

  // propagate() on the GPU. Throws InputError where the CPU does.
  PropagateStats solve(Image& values, const std::vector<uint8_t>& classes,
                       const PropagateGpuOptions& options = {},
                       PropagateGpuTimings* timings = nullptr);

  // Buffer level. prepare() builds the hierarchy from the classes (one PixelClass byte per pixel
  // of `grid`; CPU work: connectivity, coarse classes, weights) and uploads it. record() adds the
  // whole solve to `batch`, in place on `image` (width * height floats, PixelGrid layout, made by
  // Context::createTexelBuffer as R32F: the import and export read and write it as texels): Fixed
  // pixels supply the boundary values, Free pixels are overwritten, others are left alone.
  // `offset` is subtracted from every value while solving and is what Free pixels cut off from
  // every Fixed one keep (pass the contour mean, as solve() does; float rounding then scales with
  // the spread of the values, not their magnitude); `scale` is the
  // spread of the fixed values the tolerance is relative to. After submit, stats() reads the
  // result of the solve.
  void prepare(const std::vector<uint8_t>& classes, const PixelGrid& grid);
  void record(CommandBatch& batch, const Buffer& image, float offset, float scale,
              const PropagateGpuOptions& options = {});
  // The same solve, submitted here, in as few batches as it takes without recording cycles it
  // will not run: the first batch holds the set-up and the cycle count of this solver's last solve
  // (a guess: similar outlines need similar counts), then the host reads the GPU's stop flag and
  // records two more cycles at a time until the solve has stopped or hit the caps. Same result as
  // record() (the same passes run). The batches' stage times are appended to `stages`.
  void run(const Buffer& image, float offset, float scale, const PropagateGpuOptions& options,
           std::vector<StageTime>& stages);
  PropagateStats stats() const;
  // The next prepare() builds the hierarchy even for the same classes (as a new outline would);
  // the buffers are kept.
  void forgetHierarchy() { classes_.clear(); }

private:
  struct Level {
    int w = 0, h = 0, pw = 0;
    uint32_t base = 0; // offset of the padded level in the per-pixel arrays
    // The level's block list in blocks_ (propagate_shared.h): offset and padded length.
    uint32_t blockList = 0, blockSlots = 0;
    double cost = 1.0; // pixels over the finest level's
  };
  uint32_t copyOffset(int level, int copy) const;
  // The schedule of a solve (checks the options, sizes the stats buffer): returns the V-cycles
  // allowed after the full-multigrid pass.
  int plan(float scale, const PropagateGpuOptions& options);
  // Records the set-up (fills, import, full multigrid) when `setup`, the V-cycles firstCycle to
  // lastCycle with their checks, and the export.
  void recordPasses(CommandBatch& batch, const Buffer& image, float offset, bool setup,
                    int firstCycle, int lastCycle);

  Context& ctx_;
  Program import_, export_, smooth_, restrict_, prolong_, coarsen_, coarsest_, check_, tail_;
  std::vector<uint8_t> classes_; // of the current hierarchy
  // prepare()'s host arrays, kept so that a new outline reuses their memory (fresh pages fault in
  // at about 10 ms per MiB on a busy VM, and the 0.5 mm skirt's hierarchy is 40 MB of them).
  struct HostLevel;
  struct HostScratch {
    std::vector<HostLevel> levels;
    std::vector<size_t> free, stack;
    std::vector<uint8_t> reached;
    std::vector<uint32_t> cls, blocks;
    std::vector<float> inverseWeight;
  };
  std::unique_ptr<HostScratch> host_;
  PixelGrid grid_;
  std::vector<Level> levels_;
  uint32_t total_ = 0; // padded pixels over all levels
  size_t freePixels_ = 0, unconnected_ = 0;
  Buffer cls_, inverseWeight_, rhs_, values_, stats_, image_, blocks_;
  Buffer levelTable_; // (w, h, pw, base) per level, for propagate_tail.comp
  int tailLevel_ = 0; // V-cycles from this level on run in one dispatch; 0: none does (plan())
  // Of the last record(): its schedule, to turn the GPU counters into PropagateStats.
  int recordedCycles_ = 0, slotsPerCycle_ = 0, preSmooth_ = 0, postSmooth_ = 0;
  bool singleLevel_ = false, nothingToSolve_ = false;
  float threshold_ = 0.0f, damping_ = 1.0f;
  float scale_ = 1.0f; // the spread the tolerance is relative to (PropagateOptions::scale)
  int coarsestSweeps_ = 1;
  std::vector<int> cur_;   // per level, the copy holding its current values while recording
  int copyAfterFirst_ = 0; // level 0's copy after the full-multigrid pass
  int lastCycles_ = 4;     // V-cycles the last run() needed: its next first batch records these
};

PropagateStats propagateGpu(Context& ctx, Image& values, const std::vector<uint8_t>& classes,
                            const PropagateGpuOptions& options = {});

} // namespace gs::gpu
