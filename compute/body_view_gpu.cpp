// GPU front view of the body for outline sketching (Turquin et al. 2004, section 4; the CPU
// reference is engine/body_view.cpp, whose fixed point and fill rule this follows exactly).
//
// The host snaps every vertex to 1/256 pixel exactly as the CPU does (double arithmetic, llround),
// so both paths see identical integer vertices, and cuts each triangle's pixel bounding box into
// tiles of at most 16 x 16 centres: every shader loop is then bounded (llvmpipe caps loops near
// 65535 iterations; a triangle may cover the whole image). The GPU orients each triangle, tests
// the centres with exact 64-bit edge functions and scatters: atomicAdd of the crossing count and
// atomicMax / atomicMin of the depth under an order-preserving float-to-uint map. A finalize pass
// writes float depths (NaN where uncovered) and the largest front depth, which solve_depth_gpu
// reads to bound its rays without a readback.
#include "body_view_gpu.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>

#include "error.h"
#include "shaders/body_view_shared.h"

#include "body_view_finalize.spv.h"
#include "body_view_scatter.spv.h"

namespace gs::gpu {

static_assert(sizeof(BodyViewPush) == 16 && offsetof(BodyViewPush, dims) == 0);

namespace {

using Clock = std::chrono::steady_clock;
constexpr int64_t kSubpixel = int64_t(1) << kBodyViewSubpixelBits;
static_assert(kBodyViewSubpixelBits == kBodyViewSnapBits, "the CPU and GPU body views snap alike");

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// A buffer of at least `bytes`, reallocated (with headroom) only when too small.
void ensure(Context& ctx, Buffer& buffer, uint64_t bytes, const char* name) {
  bytes = std::max<uint64_t>(bytes, 16);
  if (buffer && buffer.size() >= bytes)
    return;
  buffer = ctx.createBuffer(bytes + bytes / 4, MemoryKind::DeviceLocal, name);
}

int floorPixel(int64_t a) {
  return int(a >= 0 ? a / kSubpixel : -((-a + kSubpixel - 1) / kSubpixel));
}
int ceilPixel(int64_t a) {
  return -floorPixel(-a);
}

glm::uvec3 itemThreads(size_t count) {
  const size_t row = size_t(4096) * 64;
  size_t x = std::min(count, row);
  return glm::uvec3(uint32_t(x), x ? uint32_t((count + x - 1) / x) : 0u, 1u);
}

} // namespace

float bodyViewTop(uint32_t o) {
  if (o == 0)
    return -INFINITY;
  uint32_t u = (o & 0x80000000u) ? (o & 0x7FFFFFFFu) : ~o;
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

BodyViewGpuSolver::BodyViewGpuSolver(Context& ctx) : ctx_(ctx) {
  if (!ctx.device().int64Atomics)
    throw VulkanError("body view: device \"" + ctx.device().name +
                      "\" lacks 64-bit integers (shaderInt64)");
  ProgramDesc d;
  d.pushConstantBytes = sizeof(BodyViewPush);
  d.name = "body_view_scatter";
  d.spirv = kBodyViewScatterSpv;
  d.spirvBytes = sizeof(kBodyViewScatterSpv);
  d.bindings = {1, 1, 1, 1, 1};
  scatter_ = Program(ctx, d);
  d.name = "body_view_finalize";
  d.spirv = kBodyViewFinalizeSpv;
  d.spirvBytes = sizeof(kBodyViewFinalizeSpv);
  d.bindings = {1, 1, 1, 1};
  finalize_ = Program(ctx, d);
}

void BodyViewGpuSolver::record(CommandBatch& batch, const TriangleMesh& mesh, const PixelGrid& grid,
                               BodyViewGpuTimings* timings) {
  Clock::time_point prepareStart = Clock::now();
  validateBodyViewGrid(grid);
  if (grid.width > 65535 || grid.height > 65535)
    throw InputError("body view: grid size " + std::to_string(grid.width) + "x" +
                     std::to_string(grid.height) + " has a side over the GPU limit of 65535");
  // The CPU reference's snapping; |coordinates| <= 2^29, so they fit the shader's ints.
  std::vector<glm::ivec2> snapped;
  snapped.reserve(mesh.positions.size());
  for (SnappedVertex v : snapBodyVertices(mesh, grid))
    snapped.push_back({int(v.x), int(v.y)});
  const size_t triangleCount = mesh.triangleCount();
  std::vector<glm::ivec4> triData;
  std::vector<glm::uvec4> itemData;
  triData.reserve(3 * triangleCount);
  const int tile = int(kBodyViewTile);
  for (size_t t = 0; t < triangleCount; ++t) {
    uint32_t idx[3];
    for (int k = 0; k < 3; ++k) {
      idx[k] = mesh.indices[3 * t + size_t(k)];
      if (idx[k] >= mesh.positions.size())
        throw InputError("body view: triangle " + std::to_string(t) + " uses vertex " +
                         std::to_string(idx[k]) + ", but only " +
                         std::to_string(mesh.positions.size()) + " vertices exist");
    }
    glm::ivec2 a = snapped[idx[0]], b = snapped[idx[1]], c = snapped[idx[2]];
    int i0 = std::max(0, ceilPixel(std::min({a.x, b.x, c.x})));
    int i1 = std::min(grid.width - 1, floorPixel(std::max({a.x, b.x, c.x})));
    int j0 = std::max(0, ceilPixel(std::min({a.y, b.y, c.y})));
    int j1 = std::min(grid.height - 1, floorPixel(std::max({a.y, b.y, c.y})));
    if (i0 > i1 || j0 > j1)
      continue;
    const uint32_t slot = uint32_t(triData.size() / 3);
    int zBits[3];
    for (int k = 0; k < 3; ++k)
      std::memcpy(&zBits[k], &mesh.positions[idx[k]].z, 4);
    triData.push_back(glm::ivec4(a, b));
    triData.push_back(glm::ivec4(c, 0, 0));
    triData.push_back(glm::ivec4(zBits[0], zBits[1], zBits[2], 0));
    for (int j = j0; j <= j1; j += tile)
      for (int i = i0; i <= i1; i += tile) {
        int ie = std::min(i + tile - 1, i1), je = std::min(j + tile - 1, j1);
        itemData.push_back(glm::uvec4(slot, uint32_t(i) | (uint32_t(j) << 16),
                                      uint32_t(ie) | (uint32_t(je) << 16), 0u));
      }
  }
  double prepareMs = msSince(prepareStart);

  Clock::time_point uploadStart = Clock::now();
  const uint64_t pixels = std::max<uint64_t>(grid.pixelCount(), 1);
  ensure(ctx_, triangles_, triData.size() * sizeof(glm::ivec4), "body view triangles");
  ensure(ctx_, items_, itemData.size() * sizeof(glm::uvec4), "body view items");
  if (!triData.empty())
    ctx_.upload(triangles_, triData.data(), triData.size() * sizeof(glm::ivec4));
  if (!itemData.empty())
    ctx_.upload(items_, itemData.data(), itemData.size() * sizeof(glm::uvec4));
  if (!out_.crossings || out_.crossings.size() != 4 * pixels) {
    out_.crossings = ctx_.createBuffer(4 * pixels, MemoryKind::DeviceLocal, "body view crossings");
    out_.front = ctx_.createBuffer(4 * pixels, MemoryKind::DeviceLocal, "body view front");
    out_.back = ctx_.createBuffer(4 * pixels, MemoryKind::DeviceLocal, "body view back");
  }
  if (!out_.info)
    out_.info = ctx_.createBuffer(16, MemoryKind::DeviceLocal, "body view info");
  out_.grid = grid;
  double uploadMs = msSince(uploadStart);

  BodyViewPush push{};
  push.dims = glm::uvec4(uint32_t(grid.width), uint32_t(grid.height), uint32_t(itemData.size()), 0);
  batch.beginStage("body view");
  batch.fill(out_.crossings, 0u);
  batch.fill(out_.front, 0u);         // below every ordered depth
  batch.fill(out_.back, 0xFFFFFFFFu); // above every ordered depth
  batch.fill(out_.info, 0u);
  batch.barrier();
  batch.dispatch(scatter_, {{triangles_}, {items_}, {out_.crossings}, {out_.front}, {out_.back}},
                 push, itemThreads(itemData.size()));
  batch.barrier();
  batch.dispatch(finalize_, {{out_.crossings}, {out_.front}, {out_.back}, {out_.info}}, push,
                 glm::uvec3(uint32_t(grid.width), uint32_t(grid.height), 1));
  batch.barrier();
  batch.endStage();
  if (timings) {
    timings->prepareMs = prepareMs;
    timings->uploadMs = uploadMs;
    timings->items = itemData.size();
  }
}

BodyView BodyViewGpuSolver::download() const {
  const PixelGrid& grid = out_.grid;
  const size_t count = grid.pixelCount();
  BodyView view;
  view.grid = grid;
  view.front.grid = view.back.grid = grid;
  view.front.values.resize(count);
  view.back.values.resize(count);
  std::vector<uint32_t> crossings(count);
  if (count) {
    ctx_.readback(out_.crossings, crossings.data(), 4 * count);
    ctx_.readback(out_.front, view.front.values.data(), 4 * count);
    ctx_.readback(out_.back, view.back.values.data(), 4 * count);
  }
  view.mask.resize(count);
  view.crossings.resize(count);
  for (size_t k = 0; k < count; ++k) {
    view.mask[k] = crossings[k] > 0 ? 1 : 0;
    view.crossings[k] = uint16_t(std::min<uint32_t>(crossings[k], 65535u));
  }
  return view;
}

BodyView BodyViewGpuSolver::render(const TriangleMesh& mesh, const PixelGrid& grid,
                                   BodyViewGpuTimings* timings) {
  Clock::time_point wallStart = Clock::now();
  CommandBatch batch(ctx_, 4);
  record(batch, mesh, grid, timings);
  batch.submit();
  Clock::time_point readbackStart = Clock::now();
  BodyView view = download();
  if (timings) {
    timings->readbackMs = msSince(readbackStart);
    timings->stages = batch.stageTimes();
    timings->wallMs = msSince(wallStart);
  }
  return view;
}

BodyView renderBodyViewGpu(Context& ctx, const TriangleMesh& mesh, const PixelGrid& grid,
                           BodyViewGpuTimings* timings) {
  Clock::time_point start = Clock::now();
  BodyViewGpuSolver solver(ctx);
  BodyView view = solver.render(mesh, grid, timings);
  if (timings)
    timings->wallMs = msSince(start);
  return view;
}

} // namespace gs::gpu
