// Garment depth from the propagated distances on the GPU (Turquin et al. 2004, section 5; the CPU
// reference and the argument for its layer walk are in engine/solve_depth.cpp). Rays are
// independent, so it is one invocation per pixel running the CPU's walk step for step (at most
// maxSteps jumps, then at most one pass over the layers): every loop of an invocation stays far
// below llvmpipe's ~65535-iteration cap. The field is split into z-slabs of whole layers (like
// sdf_gpu); a layer is read from one slab picked by a switch with constant indices, so no
// non-uniform descriptor indexing is needed.
#include "solve_depth_gpu.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>

#include "error.h"
#include "shaders/solve_depth_shared.h"

#include "solve_depth.spv.h"

namespace gs::gpu {

static_assert(sizeof(SolveDepthPush) == 80);
static_assert(offsetof(SolveDepthPush, fieldOriginVoxel) == 0 &&
              offsetof(SolveDepthPush, fieldDims) == 16 && offsetof(SolveDepthPush, view) == 32 &&
              offsetof(SolveDepthPush, image) == 48 && offsetof(SolveDepthPush, params) == 64);

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

} // namespace

SolveDepthGpuSolver::SolveDepthGpuSolver(Context& ctx) : ctx_(ctx) {
  ProgramDesc d;
  d.name = "solve_depth";
  d.spirv = kSolveDepthSpv;
  d.spirvBytes = sizeof(kSolveDepthSpv);
  d.bindings = {kSolveDepthMaxSlabs, 1, 1, 1, 1, 1};
  d.pushConstantBytes = sizeof(SolveDepthPush);
  d.specialization = {0u};
  program_ = Program(ctx, d);
  d.name = "solve_depth one slab";
  d.specialization = {1u};
  oneSlab_ = Program(ctx, d);
  counts_ = ctx.createBuffer(16, MemoryKind::DeviceLocal, "solve depth counts");
  noTexels_ = ctx.createTexelBuffer(16, MemoryKind::DeviceLocal,
                                    "solve depth field texels (unused)", VK_FORMAT_R32_SFLOAT);
}

void SolveDepthGpuSolver::setField(const ScalarField& field, uint64_t maxBindingBytes) {
  const GridSpec& spec = field.grid;
  if (field.values.size() != spec.sampleCount() || spec.sampleCount() == 0 || spec.dims.z < 2 ||
      !(spec.voxel > 0.0f))
    throw InputError("solve depth: field of " + std::to_string(spec.dims.x) + "x" +
                     std::to_string(spec.dims.y) + "x" + std::to_string(spec.dims.z) +
                     " samples (" + std::to_string(field.values.size()) +
                     " stored) needs at least 2 along z and a positive voxel");
  uint64_t limit = ctx_.device().maxStorageBufferRange;
  if (maxBindingBytes)
    limit = std::min(limit, maxBindingBytes);
  const uint64_t layerBytes = 4 * uint64_t(spec.dims.x) * uint64_t(spec.dims.y);
  const uint64_t layers = std::min<uint64_t>(limit / layerBytes, uint64_t(spec.dims.z));
  const uint64_t slabs = layers ? (uint64_t(spec.dims.z) + layers - 1) / layers : 0;
  if (layers == 0 || slabs > kSolveDepthMaxSlabs)
    throw VulkanError(
        "solve depth: field " + std::to_string(spec.dims.x) + "x" + std::to_string(spec.dims.y) +
        "x" + std::to_string(spec.dims.z) + " needs " +
        (layers ? std::to_string(slabs) + " slabs of " + std::to_string(limit) +
                      " bytes, over the " + std::to_string(kSolveDepthMaxSlabs) + " bindings"
                : "a " + std::to_string(layerBytes) + "-byte layer, over the binding limit " +
                      std::to_string(limit)));
  slabs_.clear();
  for (uint64_t s = 0; s < slabs; ++s) {
    uint64_t first = s * layers, count = std::min(layers, uint64_t(spec.dims.z) - first);
    // A lone slab is also a texel buffer: the one-slab shader reads it by texel fetches, which
    // lavapipe gathers (a storage-buffer load runs lane by lane), where the texels fit.
    const std::string name = "solve depth field slab " + std::to_string(s);
    const bool texels =
        slabs == 1 && count * layerBytes / 4 <= ctx_.device().maxTexelBufferElements;
    slabs_.push_back(texels ? ctx_.createTexelBuffer(count * layerBytes, MemoryKind::DeviceLocal,
                                                     name, VK_FORMAT_R32_SFLOAT)
                            : ctx_.createBuffer(count * layerBytes, MemoryKind::DeviceLocal, name));
    ctx_.upload(slabs_.back(), field.values.data() + first * (layerBytes / 4), count * layerBytes);
  }
  fieldGrid_ = spec;
  layersPerSlab_ = uint32_t(layers);
}

void SolveDepthGpuSolver::record(CommandBatch& batch, const Buffer& distance, const PixelGrid& grid,
                                 const Buffer& viewInfo, const SolveDepthOptions& options) {
  if (slabs_.empty())
    throw InputError("solve depth: record() before setField()");
  const uint64_t pixels = std::max<uint64_t>(grid.pixelCount(), 1);
  // Grown only: a panel and its tension window alternate sizes, and on lavapipe a fresh buffer's
  // pages fault in while the pass first writes them.
  // Whole groups of 4 floats (outline_select.comp reads them as vec4).
  const uint64_t depthBytes = 16 * ((pixels + 3) / 4);
  if (!depth_ || depth_.size() < depthBytes)
    depth_ = ctx_.createBuffer(depthBytes, MemoryKind::DeviceLocal, "solve depth z");
  const GridSpec& spec = fieldGrid_;
  SolveDepthPush push{};
  push.fieldOriginVoxel = glm::vec4(spec.origin, spec.voxel);
  push.fieldDims = glm::uvec4(glm::uvec3(spec.dims), layersPerSlab_);
  push.view = glm::vec4(grid.origin, grid.pixel, 0.0f);
  push.image = glm::uvec4(uint32_t(grid.width), uint32_t(grid.height),
                          uint32_t(std::clamp(options.maxSteps, 0, 60000)), 0u);
  push.params =
      glm::vec4(0.0f, 0.0f, spec.origin.z + spec.voxel * float(spec.dims.z - 1), spec.origin.z);
  std::vector<BufferView> slabViews;
  for (uint32_t s = 0; s < kSolveDepthMaxSlabs; ++s) // unused entries repeat slab 0, never read
    slabViews.emplace_back(slabs_[s < slabs_.size() ? s : 0]);
  batch.beginStage("solve depth");
  batch.fill(counts_, 0u);
  batch.barrier();
  const bool texels = slabs_.size() == 1 && slabs_[0].texelView();
  batch.dispatch(
      texels ? oneSlab_ : program_,
      {slabViews, {distance}, {viewInfo}, {depth_}, {counts_}, {texels ? slabs_[0] : noTexels_}},
      push, glm::uvec3(uint32_t(grid.width), uint32_t(grid.height), 1));
  batch.barrier();
  batch.endStage();
}

Image SolveDepthGpuSolver::solve(const ScalarField& field, const BodyView& view,
                                 const Image& distance, const SolveDepthGpuOptions& options,
                                 SolveDepthStats* stats, SolveDepthGpuTimings* timings) {
  Clock::time_point wallStart = Clock::now();
  setField(field, options.maxBindingBytes);
  Image z = solve(view, distance, options.solve, stats, timings);
  if (timings)
    timings->wallMs = msSince(wallStart);
  return z;
}

Image SolveDepthGpuSolver::solve(const BodyView& view, const Image& distance,
                                 const SolveDepthOptions& options, SolveDepthStats* stats,
                                 SolveDepthGpuTimings* timings) {
  Clock::time_point wallStart = Clock::now();
  if (slabs_.empty())
    throw InputError("solve depth: no field loaded (setField)");
  const PixelGrid& grid = distance.grid;
  if (grid.width != view.grid.width || grid.height != view.grid.height ||
      distance.values.size() != grid.pixelCount() ||
      view.front.values.size() != view.grid.pixelCount())
    throw InputError("solve depth: distance image is " + std::to_string(grid.width) + "x" +
                     std::to_string(grid.height) + " with " +
                     std::to_string(distance.values.size()) + " values, body view is " +
                     std::to_string(view.grid.width) + "x" + std::to_string(view.grid.height));
  if (grid.width > 65535 || grid.height > 65535)
    throw InputError("solve depth: image " + std::to_string(grid.width) + "x" +
                     std::to_string(grid.height) + " has a side over the GPU limit of 65535");
  Clock::time_point uploadStart = Clock::now();
  // The top of the body as the body view's info word (order-preserving bits, 0 = none).
  float bodyTop = -INFINITY;
  for (size_t k = 0; k < view.front.values.size(); ++k)
    if (!view.mask.empty() && view.mask[k])
      bodyTop = std::max(bodyTop, view.front.values[k]);
  uint32_t info[4] = {0, 0, 0, 0};
  if (bodyTop > -INFINITY) {
    uint32_t u;
    std::memcpy(&u, &bodyTop, 4);
    info[0] = (u & 0x80000000u) ? ~u : (u | 0x80000000u);
  }
  if (!info_)
    info_ = ctx_.createBuffer(16, MemoryKind::DeviceLocal, "solve depth view info");
  ctx_.upload(info_, info, sizeof(info));
  const uint64_t pixels = std::max<uint64_t>(grid.pixelCount(), 1);
  if (!distance_ || distance_.size() < 4 * pixels)
    distance_ = ctx_.createBuffer(4 * pixels, MemoryKind::DeviceLocal, "solve depth distance");
  if (grid.pixelCount())
    ctx_.upload(distance_, distance.values.data(), 4 * grid.pixelCount());
  double uploadMs = msSince(uploadStart);

  CommandBatch batch(ctx_, 2);
  record(batch, distance_, grid, info_, options);
  batch.submit();

  Clock::time_point readbackStart = Clock::now();
  Image z;
  z.grid = grid;
  z.values.resize(grid.pixelCount());
  if (grid.pixelCount())
    ctx_.readback(depth_, z.values.data(), 4 * grid.pixelCount());
  uint32_t counts[4] = {};
  ctx_.readback(counts_, counts, sizeof(counts));
  if (stats) {
    *stats = {};
    stats->solved = counts[0];
    stats->closest = counts[1];
    stats->skipped = grid.pixelCount() - stats->solved - stats->closest;
  }
  if (timings) {
    timings->stages = batch.stageTimes();
    timings->uploadMs = uploadMs;
    timings->readbackMs = msSince(readbackStart);
    timings->slabs = slabs();
    timings->layersPerSlab = layersPerSlab_;
    timings->wallMs = msSince(wallStart);
  }
  return z;
}

Image solveDepthGpu(Context& ctx, const ScalarField& field, const BodyView& view,
                    const Image& distance, const SolveDepthGpuOptions& options,
                    SolveDepthStats* stats) {
  SolveDepthGpuSolver solver(ctx);
  return solver.solve(field, view, distance, options, stats);
}

} // namespace gs::gpu
