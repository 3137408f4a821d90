#pragma once
// Garment depth per outline pixel on the GPU: same inputs, outputs and semantics as
// gs::solveDepth (engine/solve_depth.h): the front-most z on the pixel's view ray where the body's
// signed distance field (metres, engine/grid.h layout) equals the propagated distance d, found by
// the same layer walk, one invocation per pixel; the front-most layer where |field - d| is
// smallest where there is no root; NaN where d is NaN. Results agree with the CPU to float
// rounding (the tests require 0.01 voxel).
#include <cstdint>

#include "body_view_gpu.h"
#include "grid.h"
#include "solve_depth.h"
#include "vk_context.h"
#include "vk_program.h"

namespace gs::gpu {

struct SolveDepthGpuOptions {
  SolveDepthOptions solve; // maxSteps (capped at 60000); tolerance and threads unused
  // Largest storage-buffer binding for a field slab, bytes; 0 = maxStorageBufferRange. Tests set
  // it small to exercise the z-slab split.
  uint64_t maxBindingBytes = 0;
};

struct SolveDepthGpuTimings {
  std::vector<StageTime> stages;
  double uploadMs = 0.0; // view info and distances (a field upload counts in wallMs only)
  double readbackMs = 0.0, wallMs = 0.0;
  uint32_t slabs = 0, layersPerSlab = 0;
};

// Holds the pipeline, the field slabs (reused by every solve until setField is called again: the
// body's field does not change between strokes) and the image buffers of the last size.
// Not thread-safe; one per thread.
class SolveDepthGpuSolver {
public:
  explicit SolveDepthGpuSolver(Context& ctx);

  // solveDepth on the GPU (uploads the field, then solves). Throws InputError where the CPU does.
  Image solve(const ScalarField& field, const BodyView& view, const Image& distance,
              const SolveDepthGpuOptions& options = {}, SolveDepthStats* stats = nullptr,
              SolveDepthGpuTimings* timings = nullptr);
  // The same on the field of the last setField() or solve(): after each stroke only the view and
  // the distances travel.
  Image solve(const BodyView& view, const Image& distance, const SolveDepthOptions& options = {},
              SolveDepthStats* stats = nullptr, SolveDepthGpuTimings* timings = nullptr);

  // Buffer level. setField uploads the field into z-slabs (throws InputError for a field the CPU
  // refuses, VulkanError when it needs more than 8 slabs). record() adds the solve to `batch`:
  // distance = width * height floats (PixelGrid layout, NaN = skip), viewInfo = the body view's
  // info buffer (BodyViewGpuBuffers::info: the top front depth bounds the rays; 16 bytes of zeros
  // = no body). The depth image lands in depth() (its first width * height floats: the buffer
  // is kept and only grows), counts (solved, closest) in counts().
  void setField(const ScalarField& field, uint64_t maxBindingBytes = 0);
  void record(CommandBatch& batch, const Buffer& distance, const PixelGrid& grid,
              const Buffer& viewInfo, const SolveDepthOptions& options = {});
  const Buffer& depth() const { return depth_; }
  const Buffer& counts() const { return counts_; }
  uint32_t slabs() const { return uint32_t(slabs_.size()); }
  uint32_t layersPerSlab() const { return layersPerSlab_; }

private:
  Context& ctx_;
  Program program_, oneSlab_; // any slab count; one slab (no slab switch)
  GridSpec fieldGrid_;
  uint32_t layersPerSlab_ = 0;
  std::vector<Buffer> slabs_; // one slab: an R32F texel buffer, read by texel fetches
  Buffer distance_, info_, depth_, counts_;
  Buffer noTexels_; // bound as the field's texels when there are several slabs (never read)
};

Image solveDepthGpu(Context& ctx, const ScalarField& field, const BodyView& view,
                    const Image& distance, const SolveDepthGpuOptions& options = {},
                    SolveDepthStats* stats = nullptr);

} // namespace gs::gpu
