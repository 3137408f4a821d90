#pragma once
// Marching cubes on the GPU: same inputs, outputs and contract as gs::marchingCubes
// (engine/marching_cubes.h) — the same case table, the same vertex and triangle order, the same
// undefined-sample rule — so the two meshes agree index for index and in positions to float
// rounding. Words of 32 nodes are classified, counted, prefix-summed and emitted
// (shaders/marching_cubes.comp).
#include <cstdint>
#include <vector>

#include "field_slabs.h"
#include "marching_cubes.h"
#include "vk_context.h"
#include "vk_program.h"

namespace gs::gpu {

struct MarchingCubesGpuTimings {
  std::vector<StageTime> stages; // GPU timestamps: count + scan, emit
  double uploadMs = 0.0;         // the field (only when extract() is given one)
  double readbackMs = 0.0;       // totals and the mesh
  double wallMs = 0.0;
  uint32_t slabs = 0;
};

// Holds the pipelines, the field slabs and the row buffers for reuse between extractions (the
// field changes with every stroke, the grid does not). Not thread-safe; one per thread.
class MarchingCubesGpu {
public:
  explicit MarchingCubesGpu(Context& ctx);

  // Uploads `field` (maxBindingBytes > 0 caps each slab, for tests of the split).
  void setField(const ScalarField& field, uint64_t maxBindingBytes = 0);
  // Extracts the surface of the last field set. options.threads is unused. Throws InputError
  // when a result buffer would pass the device's binding limit (naming the bytes needed).
  IsoSurface extract(const MarchingCubesOptions& options = {},
                     MarchingCubesGpuTimings* timings = nullptr);
  IsoSurface extract(const ScalarField& field, const MarchingCubesOptions& options = {},
                     MarchingCubesGpuTimings* timings = nullptr);
  // Extracts the surface of a field already on the device, in the layout uploadFieldSlabs makes
  // (for chains whose field never leaves the GPU, compute/profile_gpu.h). `field` is only read
  // during the call; the last field set with setField() is kept.
  IsoSurface extract(const FieldSlabs& field, const MarchingCubesOptions& options = {},
                     MarchingCubesGpuTimings* timings = nullptr);

private:
  Context& ctx_;
  Program classify_, count_, sumBlocks_, scanBlocks_, scanWords_, emit_;
  Program classifyOneSlab_, emitOneSlab_; // the variants that read a one-slab field
  FieldSlabs slabs_;
  Buffer table_, words_, wordCounts_, wordStarts_, blocks_, positions_, normals_, indices_, dummy_;
};

} // namespace gs::gpu
