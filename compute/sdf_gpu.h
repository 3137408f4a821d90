#pragma once
// Signed distance field of a body on the GPU: same inputs, outputs and semantics as
// gs::computeSdfCpu (engine/sdf.h). Every node of the grid (engine/grid.h: origin + voxel * (i, j,
// k), flat index i + nx * (j + ny * k)) gets the signed Euclidean distance in metres to the
// nearest point of the mesh, negative inside; the sign is robust to small holes.
//
// Accuracy (see sdf_gpu.cpp for the argument): nodes within options.bandVoxels of the mesh get
// the exact distance (float rounding); every other node gets the exact distance to *some*
// triangle, never less than the true distance, and in the tests 99.9% of nodes are within 0.1
// voxel of it and all within 0.5 voxel.
#include <cstdint>
#include <string>
#include <vector>

#include "grid.h"
#include "mesh.h"
#include "vk_context.h"
#include "vk_program.h"

namespace gs::gpu {

struct SdfGpuOptions {
  // Nodes within this many voxels of a triangle get its exact distance in the band pass.
  float bandVoxels = 2.0f;
  // Rounds of line sweeps (x, y, z lines, each forward and backward; one dispatch per axis) after
  // the band, then rounds of plane sweeps (3x3 neighbours of the previous plane, planes along
  // +-x, +-y, +-z; one dispatch per plane).
  int lineRounds = 4;
  int planeRounds = 0;
  // Largest storage-buffer binding to use, bytes; 0 = the device's maxStorageBufferRange. Tests
  // set it small to exercise the z-slab split on small grids.
  uint64_t maxBindingBytes = 0;
};

struct SdfGpuTimings {
  std::vector<StageTime> stages; // GPU timestamps per stage, in order (ms)
  double gpuTotalMs = 0.0;       // sum of stages
  double prepareMs = 0.0;        // CPU: mesh checks and work-item lists
  double uploadMs = 0.0;         // triangles and items to the device
  double readbackMs = 0.0;       // field to the host
  double wallMs = 0.0;           // the whole call, pipelines included
  uint64_t bandItems = 0, crossingItems = 0;
  uint32_t slabs = 0, layersPerSlab = 0;
};

// Holds the compiled pipelines so that repeated fields skip shader compilation.
class SdfGpuSolver {
public:
  explicit SdfGpuSolver(Context& ctx);
  // Throws InputError for a mesh the CPU reference would refuse (no triangles, an index past the
  // vertex count, a non-finite position) or an empty grid; VulkanError when the device cannot
  // hold the grid (names the grid, the bytes needed and the limit) or lacks 64-bit atomics.
  ScalarField compute(const TriangleMesh& mesh, const GridSpec& grid,
                      const SdfGpuOptions& options = {}, SdfGpuTimings* timings = nullptr);

private:
  Context& ctx_;
  Program clear_, band_, crossings_, propagate_[3], propagatePlane_[3], winding_[2], finalize_;
};

ScalarField computeSdfGpu(Context& ctx, const TriangleMesh& mesh, const GridSpec& grid,
                          SdfGpuTimings* timings = nullptr);
ScalarField computeSdfGpu(Context& ctx, const TriangleMesh& mesh, const GridSpec& grid,
                          const SdfGpuOptions& options, SdfGpuTimings* timings = nullptr);

} // namespace gs::gpu
