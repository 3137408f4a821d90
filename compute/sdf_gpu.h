#pragma once
// Signed distance field of a body on the GPU: same inputs, outputs and semantics as
// gs::computeSdfCpu (engine/sdf.h). Every node of the grid (engine/grid.h: origin + voxel * (i, j,
// k), flat index i + nx * (j + ny * k)) gets the signed Euclidean distance in metres to the
// nearest point of the mesh, negative inside; the sign is robust to small holes.
//
// Accuracy (see sdf_gpu.cpp for the argument): nodes within options.bandVoxels of the mesh get
// the exact distance (float rounding); every other node gets the exact distance to *some*
// triangle, never less than the true distance; with the default schedule the tests find 99.9% of
// nodes within 0.1 voxel of the truth and all within 0.5 voxel.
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
  // Propagation schedule. First lineRounds of line sweeps (x, y, z lines, each forward and
  // backward; one dispatch per axis), then planeRounds of plane sweeps (planes along +-x, +-y,
  // +-z, each node testing the 3x3 neighbours of the previous plane; one dispatch per plane).
  // Line sweeps move candidates only along axes, so diagonal directions need several rounds, and
  // on finely tessellated meshes even 4 rounds left 2-4% of nodes over 0.1 voxel (max 0.3). One
  // plane round alone seeds every node from the band and measured 99.9997% of nodes within 0.1
  // voxel of the CPU reference on the female T-pose body at 248x256x105 (max 0.14), the same as
  // with a line round before it, which (on lavapipe) only added cost: 19% more instructions at
  // 124x128x53. Plane rounds are limited to 42 (stamps number the sweeps in 8 bits).
  int lineRounds = 0;
  int planeRounds = 1;
  // Coarse to fine: the schedule above runs on the sub-grid of every 2^coarseLevels-th node, then
  // refineRounds of line sweeps on each finer sub-grid down to the full grid (0 = full grid
  // only, the default). Cheaper, but near the surface the nearest triangles' regions are thinner
  // than the coarse spacing: one level left 1.3% of nodes over 0.1 voxel on the female T-pose
  // body at 248x256x105 (max 0.29) and 0.4% at 496x512x210, against the 0.1% the accuracy goal
  // allows; at 64^3 0.1-0.6% of samples.
  int coarseLevels = 0;
  int refineRounds = 2;
  // Opt-in alternative to all of the above (which it then ignores): jump flooding on the full
  // grid (sdf_jump.comp; Rong and Tan 2006), jumps of half the longest side halving down to one
  // node, then jumpExtraPasses more one-node passes; one dispatch per pass (10 at 512^3), each
  // node testing the triangles of its 26 neighbours at the jump. Needs a second state buffer
  // (ping-pong, 8 bytes per node). Meant for real GPUs: on lavapipe a pass costs about one
  // distance evaluation per neighbour while the jumps are long, and measured several times
  // slower than the default schedule (see sdf_gpu.cpp); the female T-pose body at 124x128x53
  // measured 100% of 4000 samples within 0.1 voxel (max 0.068) with one extra pass.
  bool jumpFlood = false;
  int jumpExtraPasses = 1;
  // Before the refine rounds of a finer sub-grid, each of its new nodes tests the triangles of
  // the corners of the coarse cell holding it (sdf_upsample.comp, one dispatch).
  bool upsample = false;
  // Vertex-star walk after propagation (sdf_walk.comp, one dispatch per slab): each node outside
  // the band and within walkVoxels of the surface (0 = everywhere) moves greedily, up to walkSteps
  // times, to a closer triangle around the current one's vertex nearest to it; 0 = off. Opt-in:
  // on the 72796-triangle mannequin at 256x239x99 (lavapipe) upsample + walkSteps 3 with no
  // refine rounds measured 100% of 3000 samples within 0.1 voxel, max 0.06, against 99.97% and
  // max 0.11 for the default, but took ~1.3x the default's fine propagation time. It does not
  // replace the plane sweeps: with line rounds only on the coarse grid, 97.5-99.9% (max 1.0).
  int walkSteps = 0;
  float walkVoxels = 0.0f;
  // Run the x plane sweeps on an x-major copy of the state (8 more bytes per node), copied
  // there before them and back after, when the plane sweeps run on the full grid and the copy's
  // x-slabs fit the bindings (SdfGpuTimings::xMajorSlabs). Same results either way; faster on
  // lavapipe, where the x-planes of the z-slab layout stride through memory (sdf_gpu.cpp).
  bool xMajorSweeps = true;
  // Largest storage-buffer binding to use, bytes; 0 = the device's maxStorageBufferRange. Tests
  // set it small to exercise the z-slab split on small grids; 16 bytes of it are kept for padding.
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
  uint32_t xMajorSlabs = 0; // slabs of the x-major copy; 0 = the x sweeps ran without one
  // Nodes whose three axis votes split (they get the generalized winding number; only the first
  // 65536 do, the rest keep the majority vote).
  uint32_t fallbackNodes = 0;
};

// Holds the compiled pipelines, and the field buffers of the last grid layout, so that repeated
// fields skip shader compilation and fresh allocations. Not thread-safe; one per thread.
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
  // Field buffers of the last call, reused while the slab layout stays the same.
  std::vector<Buffer> state_, scratch_;
  std::vector<Buffer> stateNext_; // ping-pong partner of state_ for jumpFlood, made on first use
  std::vector<uint64_t> cachedSlabNodes_;
  bool cachedWholeView_ = false;
  std::vector<Buffer> stateX_; // x-major copy for the x plane sweeps (SdfGpuOptions::xMajorSweeps)
  std::vector<uint64_t> cachedSlabNodesX_;
  bool cachedWholeViewX_ = false;
  Buffer stateImageDummy_; // bound in place of the whole-state view when there is none
  Program clear_, band_[2], crossings_, propagate_[3], propagatePlane_[3], propagatePlaneWhole_[3],
      propagatePlaneXMajor_[2], transpose_[2][2], winding_[2], finalize_, fallback_, walk_,
      upsample_, jump_;
};

ScalarField computeSdfGpu(Context& ctx, const TriangleMesh& mesh, const GridSpec& grid,
                          SdfGpuTimings* timings = nullptr);
ScalarField computeSdfGpu(Context& ctx, const TriangleMesh& mesh, const GridSpec& grid,
                          const SdfGpuOptions& options, SdfGpuTimings* timings = nullptr);

} // namespace gs::gpu
