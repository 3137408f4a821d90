#pragma once
// Profile garments on the GPU: the threshold field of each garment as a compute shader
// (shaders/profile_threshold.comp, the same cases as engine/profile.cpp's node loop) feeding the
// GPU marching cubes (compute/marching_cubes_gpu.h) on the device-resident field; only the mesh
// is read back, and the openings are cut on the CPU by the same code as the CPU path
// (cutProfileOpenings). Same inputs, outputs and errors as gs::ProfileSolver; the meshes agree with
// the CPU's in topology, vertices to float rounding (the device may contract multiply-adds).
#include <cstdint>
#include <string>
#include <vector>

#include "field_slabs.h"
#include "marching_cubes_gpu.h"
#include "profile.h"
#include "vk_context.h"
#include "vk_program.h"

namespace gs::gpu {

struct ProfileGpuTimings {
  std::vector<StageTime> stages; // GPU timestamps, per garment: threshold, then marching cubes
  double thresholdMs = 0.0;      // GPU time of the threshold dispatches, all garments
  double marchMs = 0.0;          // GPU time of marching cubes, all garments
  double uploadMs = 0.0;         // strokes, axes and (skirt mode) the prism
  double readbackMs = 0.0;       // the meshes (and marching cubes' totals)
  double clipMs = 0.0;           // cutting the openings, on the CPU
  double wallMs = 0.0;           // the whole build
  uint32_t activeBricks = 0;     // the work bound's bricks evaluated (0 unbounded)
  uint32_t haloBricks = 0;       // their neighbours, given the cheap values
  bool groundSent = false;       // `over` was uploaded (not the device copy of its version reused)
};

// Holds the body field on the device (uploaded once), the pipelines, the garment and envelope
// fields and the marching-cubes buffers, for regeneration after each stroke change. Not
// thread-safe; `bodyDistance` must outlive the solver.
class ProfileGpuSolver {
public:
  // maxBindingBytes > 0 caps each field slab (for tests of the split; compute/field_slabs.h).
  ProfileGpuSolver(Context& ctx, const ScalarField& bodyDistance,
                   const ProfileOptions& options = {}, uint64_t maxBindingBytes = 0);

  // ProfileSolver::build on the device, `over` (the ground of garments beneath the design)
  // included. `overVersion` names the ground's contents: a call with the same nonzero version as
  // the last upload reuses the device copy (a 1 cm field of the mannequin is 22 MB to send);
  // 0 uploads it every call. Each garment's `field` is left empty (grid set, no values): the
  // field stays on the device. Throws InputError as ProfileSolver::build does.
  void build(const BodyAxes& axes, const Design& design, const std::string& source,
             std::vector<ProfileGarment>& garments, ProfileGpuTimings* timings = nullptr,
             const ScalarField* over = nullptr, uint64_t overVersion = 0);

private:
  Context& ctx_;
  const ScalarField& field_;
  ProfileOptions options_;
  uint64_t maxBindingBytes_ = 0;
  Program threshold_, bricks_; // the threshold shader's modes (profile_shared.h)
  FieldSlabs body_, garment_, envelope_;
  FieldSlabs ground_;          // the last `over` uploaded, copied into the envelope each build
  uint64_t groundVersion_ = 0; // its overVersion (0: none kept)
  Buffer prism_, params_, strokes_, points_, activeBricks_;
  std::vector<float> prismHost_; // the prism uploaded, for the work bound
  ProfileFieldSummary summary_;  // for the work bound (empty unbounded)
  float prismHipY_ = 0.0f;
  bool prismReady_ = false;
  MarchingCubesGpu mesher_;
};

} // namespace gs::gpu
