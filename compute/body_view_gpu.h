#pragma once
// The body seen from the front, on the GPU: same inputs, outputs and semantics as
// gs::renderBodyView (engine/body_view.h): an exact orthographic rasterisation on the PixelGrid
// (pixel (i, j) is the ray x = origin.x + pixel * i, y = origin.y + pixel * j, looking along -Z,
// index i + width * j), with the same 1/256-pixel fixed point and top-left fill rule, so masks and
// crossing counts equal the CPU's exactly. Depths are interpolated in float (the CPU uses double):
// they differ by float rounding, about 1e-7 of the depth's magnitude.
#include <cstdint>

#include "body_view.h"
#include "vk_context.h"
#include "vk_program.h"

namespace gs::gpu {

struct BodyViewGpuTimings {
  std::vector<StageTime> stages; // GPU timestamps per stage (ms)
  double prepareMs = 0.0;        // CPU: vertex snapping, input checks, tile items
  double uploadMs = 0.0, readbackMs = 0.0, wallMs = 0.0;
  uint64_t items = 0; // (triangle, tile) scatter items
};

// Device-resident outputs of the last render, layout of compute/shaders/body_view_shared.h:
// crossings (uint per pixel), front and back (float per pixel, NaN where uncovered), info (uint[4],
// x = largest front z as order-preserving bits, see bodyViewTop). Valid after the batch that
// record() filled has been submitted; overwritten by the next record().
struct BodyViewGpuBuffers {
  Buffer crossings, front, back, info;
  PixelGrid grid;
};

// The largest front depth from info[0] bits, -infinity when nothing is covered.
float bodyViewTop(uint32_t orderedBits);

// Holds the pipelines and the buffers of the last image size. Not thread-safe; one per thread.
class BodyViewGpuSolver {
public:
  // Throws VulkanError when the device lacks 64-bit integers (shaderInt64).
  explicit BodyViewGpuSolver(Context& ctx);

  // renderBodyView on the GPU. Throws InputError for the inputs the CPU refuses, and for a grid
  // side over 65535 pixels.
  BodyView render(const TriangleMesh& mesh, const PixelGrid& grid,
                  BodyViewGpuTimings* timings = nullptr);

  // Buffer level, for a pipeline that keeps the view on the device: checks and uploads the mesh
  // now (blocking; the batch must not yet use the previous upload), records the clear, scatter
  // and finalize passes into `batch` (followed by a barrier), and leaves the result in buffers().
  void record(CommandBatch& batch, const TriangleMesh& mesh, const PixelGrid& grid,
              BodyViewGpuTimings* timings = nullptr);
  const BodyViewGpuBuffers& buffers() const { return out_; }
  // Reads buffers() back into a BodyView (after the recording batch was submitted).
  BodyView download() const;

private:
  Context& ctx_;
  Program scatter_, finalize_;
  Buffer triangles_, items_;
  BodyViewGpuBuffers out_;
};

BodyView renderBodyViewGpu(Context& ctx, const TriangleMesh& mesh, const PixelGrid& grid,
                           BodyViewGpuTimings* timings = nullptr);

} // namespace gs::gpu
