// Tension (Turquin, Cani, Hughes, SBIM 2004, section 5, figure 7) on the GPU. engine/tension.cpp
// is the reference and argues every rule; this file only orders the stages on the device. Command
// batches: (1) the per-row erosion and bridges, after which the host reads the counters (no
// bridge: nothing else to do; else their bounding box sizes the window); (2) the bridged pixels'
// d (over their box only), the window's classes and d, read back for the host-built multigrid
// hierarchy and the contour mean; (3) the window's propagation (in the batches propagate_gpu.h
// run() sizes); (4) the re-solve of the pixels whose d moved, the merge and the smoothing.
#include "tension_gpu.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>

#include "error.h"
#include "shaders/tension_shared.h"

#include "tension.spv.h"

namespace gs::gpu {

static_assert(sizeof(TensionPush) == 112);
static_assert(offsetof(TensionPush, fieldDims) == 16 && offsetof(TensionPush, grid) == 32 &&
              offsetof(TensionPush, image) == 48 && offsetof(TensionPush, window) == 64 &&
              offsetof(TensionPush, params) == 80 && offsetof(TensionPush, bridgedRows) == 96);

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

Program makeProgram(Context& ctx, uint32_t mode, const char* name, uint32_t oneSlab = 0u) {
  ProgramDesc d;
  d.name = name;
  d.spirv = kTensionSpv;
  d.spirvBytes = sizeof(kTensionSpv);
  d.bindings.assign(22, 1u);
  d.bindings[0] = kTensionMaxSlabs;
  d.pushConstantBytes = sizeof(TensionPush);
  d.specialization = {mode, oneSlab};
  return Program(ctx, d);
}

// The order-preserving bits of the highest front depth over the masked pixels of the window
// (solve_depth_shared.h view info), 0 when none is covered: as outline_gpu.cpp's viewTopBits.
uint32_t windowTopBits(const BodyView& view, int i0, int j0, int w, int h) {
  float top = -INFINITY;
  for (int j = j0; j < j0 + h; ++j)
    for (int i = i0; i < i0 + w; ++i) {
      const size_t k = view.grid.index(i, j);
      if (view.mask[k])
        top = std::max(top, view.front.values[k]);
    }
  if (!(top > -INFINITY))
    return 0u;
  uint32_t u;
  std::memcpy(&u, &top, 4);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

} // namespace

TensionGpuSolver::TensionGpuSolver(Context& ctx)
    : ctx_(ctx), bridge_(makeProgram(ctx, kTensionBridge, "tension bridge")),
      bridgedDistance_(makeProgram(ctx, kTensionBridgedDistance, "tension bridged distance")),
      window_(makeProgram(ctx, kTensionWindow, "tension window")),
      unknown_(makeProgram(ctx, kTensionUnknown, "tension unknown")),
      merge_(makeProgram(ctx, kTensionMerge, "tension merge")),
      rowNear_(makeProgram(ctx, kTensionRowNear, "tension row near")),
      setup_(makeProgram(ctx, kTensionSetup, "tension smoothing setup")),
      smooth_(makeProgram(ctx, kTensionSmooth, "tension smooth")),
      undo_(makeProgram(ctx, kTensionUndo, "tension undo")),
      bridgedDistanceOneSlab_(
          makeProgram(ctx, kTensionBridgedDistance, "tension bridged distance, one slab", 1u)),
      undoOneSlab_(makeProgram(ctx, kTensionUndo, "tension undo, one slab", 1u)),
      windowSolver_(ctx) {}

void TensionGpuSolver::setField(const ScalarField& field) {
  uploadFieldSlabs(ctx_, field, kTensionMaxSlabs, 0, "tension", slabs_);
}

TensionStats TensionGpuSolver::apply(const PixelGrid& grid, const BodyView& view,
                                     const Buffer& classes, const Buffer& distance,
                                     const Buffer& depth, SolveDepthGpuSolver& depthSolver,
                                     const TensionOptions& options, std::vector<uint8_t>& bridged,
                                     TensionGpuTimings* timings) {
  const auto wallStart = Clock::now();
  if (slabs_.empty())
    throw InputError("tension: apply() before setField()");
  const size_t count = grid.pixelCount();
  if (view.mask.size() != count || view.grid.width != grid.width || view.grid.height != grid.height)
    throw InputError("tension: the classes, distance, depth and view must share one " +
                     std::to_string(grid.width) + "x" + std::to_string(grid.height) + " grid");
  TensionGpuTimings local;
  TensionGpuTimings& t = timings ? *timings : local;
  t = {};
  TensionStats stats;
  const int width = grid.width, height = grid.height;
  const float pixel = grid.pixel;

  auto start = Clock::now();
  const uint64_t bytes = 4 * uint64_t(std::max<size_t>(count, 1));
  ensureTexelBuffer(ctx_, mask_, bytes, "tension body mask", VK_FORMAT_R32_UINT);
  ensureDeviceBuffer(ctx_, bridged_, bytes, "tension bridged");
  ensureDeviceBuffer(ctx_, scratch_, bytes, "tension scratch");
  ensureTexelBuffer(ctx_, ping_, bytes, "tension smoothing ping", VK_FORMAT_R32_SFLOAT);
  ensureTexelBuffer(ctx_, pong_, bytes, "tension smoothing pong", VK_FORMAT_R32_SFLOAT);
  ensureTexelBuffer(ctx_, inverseWeight_, bytes, "tension inverse weight", VK_FORMAT_R32_SFLOAT);
  ensureTexelBuffer(ctx_, moveWeight_, bytes, "tension move weight", VK_FORMAT_R32_SFLOAT);
  ensureDeviceBuffer(ctx_, counters_, 4 * kTensionCounterWords, "tension counters");
  ensureDeviceBuffer(ctx_, info_, 16, "tension window view info");
  ensureDeviceBuffer(ctx_, windowClasses_, 16, "tension window classes");
  ensureTexelBuffer(ctx_, windowDistance_, 16, "tension window distance", VK_FORMAT_R32_SFLOAT);
  ensureDeviceBuffer(ctx_, unknownDistance_, 16, "tension unknown distance");
  {
    std::vector<uint32_t> words(view.mask.begin(), view.mask.end());
    ctx_.upload(mask_, words.data(), 4 * count);
    const uint32_t counters[kTensionCounterWords] = {0u, 0u, ~0u, 0u, ~0u, 0u, 0u, 0u};
    ctx_.upload(counters_, counters, sizeof counters);
  }
  t.transferMs += msSince(start);

  const GridSpec& field = slabs_.grid;
  TensionPush push{};
  push.fieldOriginVoxel = glm::vec4(field.origin, field.voxel);
  push.fieldDims = glm::uvec4(glm::uvec3(field.dims), slabs_.layersPerSlab);
  push.grid = glm::vec4(grid.origin, pixel, options.erosion);
  push.image = glm::uvec4(uint32_t(width), uint32_t(height),
                          uint32_t(std::max(0, options.smoothingReach)), 0u);
  push.params = glm::vec4(
      options.solveDepth.tolerance * field.voxel,
      options.smoothingDistance > 0.0f ? 1.0f / options.smoothingDistance : 1e30f, 0.0f, 0.0f);
  const std::vector<BufferView> slabViews = slabs_.views(kTensionMaxSlabs);
  const bool oneSlab = slabs_.buffers.size() == 1;
  // `solved` is bound only where it is read: the depth solver may replace its buffer when it
  // records the window's solve.
  auto bindings = [&](const Buffer& solved, const Buffer& ping, const Buffer& pong) {
    return Bindings{
        slabViews,          {classes},  {mask_},          {distance},       {depth},
        {bridged_},         {scratch_}, {counters_},      {windowClasses_}, {windowDistance_},
        {unknownDistance_}, {solved},   {ping},           {pong},           {inverseWeight_},
        {moveWeight_},      {ping},     {inverseWeight_}, {moveWeight_},    {pong},
        {classes},          {distance}};
  };

  // 1 and 2: erosion and bridges per row; the bridged pixels' d.
  {
    CommandBatch batch(ctx_, 1);
    batch.fill(bridged_, 0u);
    batch.barrier();
    batch.beginStage("tension bridges");
    batch.dispatch(bridge_, bindings(unknownDistance_, ping_, pong_), push,
                   glm::uvec3(uint32_t(height), 1, 1));
    batch.barrier();
    batch.endStage();
    batch.submit();
    for (const StageTime& s : batch.stageTimes())
      t.stages.push_back(s), stats.bridgeMs += s.ms;
  }
  start = Clock::now();
  uint32_t counters[kTensionCounterWords];
  ctx_.readback(counters_, counters, sizeof counters);
  t.transferMs += msSince(start);
  stats.bridges = counters[0];
  stats.bridgedPixels = counters[1];

  if (stats.bridgedPixels > 0) {
    // 3: the window around the bridges (tension.h), its classes and d.
    const int bi0 = int(counters[2]), bi1 = int(counters[3]);
    const int bj0 = int(counters[4]), bj1 = int(counters[5]);
    const TensionWindow box = tensionWindow(grid, bi0, bi1, bj0, bj1, options.windowMargin);
    const int wi0 = box.i0, wi1 = box.i1, wj0 = box.j0, wj1 = box.j1;
    const PixelGrid& window = box.grid;
    const size_t windowCount = window.pixelCount();
    stats.windowPixels = windowCount;
    ensureDeviceBuffer(ctx_, windowClasses_, 4 * windowCount, "tension window classes");
    ensureTexelBuffer(ctx_, windowDistance_, 4 * windowCount, "tension window distance",
                      VK_FORMAT_R32_SFLOAT);
    ensureDeviceBuffer(ctx_, unknownDistance_, 4 * windowCount, "tension unknown distance");
    TensionPush windowPush = push;
    windowPush.window =
        glm::uvec4(uint32_t(wi0), uint32_t(wj0), uint32_t(window.width), uint32_t(window.height));
    windowPush.bridgedRows.z = (wi0 > 0 ? 1u : 0u) | (wj0 > 0 ? 2u : 0u) |
                               (wi1 < width - 1 ? 4u : 0u) | (wj1 < height - 1 ? 8u : 0u);
    const glm::uvec3 windowThreads(uint32_t(window.width), uint32_t(window.height), 1);
    {
      CommandBatch batch(ctx_, 2);
      // Step 3's first loop, over the bridged pixels' box only.
      TensionPush bridgedPush = push;
      bridgedPush.window = glm::uvec4(uint32_t(bi0), uint32_t(bj0), uint32_t(bi1 - bi0 + 1),
                                      uint32_t(bj1 - bj0 + 1));
      batch.beginStage("tension bridges");
      batch.dispatch(oneSlab ? bridgedDistanceOneSlab_ : bridgedDistance_,
                     bindings(unknownDistance_, ping_, pong_), bridgedPush,
                     glm::uvec3(bridgedPush.window.z, bridgedPush.window.w, 1));
      batch.barrier();
      batch.endStage();
      batch.beginStage("tension window");
      batch.dispatch(window_, bindings(unknownDistance_, ping_, pong_), windowPush, windowThreads);
      batch.barrier();
      batch.endStage();
      batch.submit();
      const std::vector<StageTime>& stages = batch.stageTimes();
      t.stages.insert(t.stages.end(), stages.begin(), stages.end());
      stats.bridgeMs += stages[0].ms;
      stats.propagateMs += stages[1].ms;
    }
    start = Clock::now();
    std::vector<uint32_t> windowWords(windowCount);
    std::vector<float> windowValues(windowCount);
    ctx_.readback(windowClasses_, windowWords.data(), 4 * windowCount);
    ctx_.readback(windowDistance_, windowValues.data(), 4 * windowCount);
    const uint32_t info[4] = {windowTopBits(view, wi0, wj0, window.width, window.height), 0u, 0u,
                              0u};
    ctx_.upload(info_, info, sizeof info);
    t.transferMs += msSince(start);

    // The contour mean and spread of engine/propagate.cpp's prepare, over the window's fixed
    // pixels in the same order; then the hierarchy of the window's classes.
    start = Clock::now();
    std::vector<uint8_t> windowClasses(windowWords.begin(), windowWords.end());
    double sum = 0.0;
    size_t fixedCount = 0;
    float lo = INFINITY, hi = -INFINITY;
    for (size_t k = 0; k < windowCount; ++k)
      if (windowClasses[k] == uint8_t(PixelClass::Fixed)) {
        const float v = windowValues[k];
        if (!std::isfinite(v))
          throw InputError("tension: window pixel " + std::to_string(k % size_t(window.width)) +
                           ", " + std::to_string(k / size_t(window.width)) +
                           " is fixed with d = " + std::to_string(v));
        sum += v;
        ++fixedCount;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    const float mean = fixedCount ? float(sum / double(fixedCount)) : 0.0f;
    const float scale = fixedCount && hi > lo ? hi - lo : 1.0f;
    windowSolver_.prepare(windowClasses, window);
    t.prepareMs = msSince(start);

    PropagateGpuOptions propagateOptions;
    propagateOptions.solve = options.propagate;
    {
      std::vector<StageTime> stages; // the propagation's own batches (propagate_gpu.h run())
      windowSolver_.run(windowDistance_, mean, scale, propagateOptions, stages);
      for (const StageTime& s : stages)
        t.stages.push_back(s), stats.propagateMs += s.ms;
    }
    CommandBatch batch(ctx_, 8);
    batch.beginStage("tension unknown");
    batch.dispatch(unknown_, bindings(unknownDistance_, ping_, pong_), windowPush, windowThreads);
    batch.barrier();
    batch.endStage();
    depthSolver.record(batch, unknownDistance_, window, info_, options.solveDepth);
    batch.beginStage("tension merge");
    batch.dispatch(merge_, bindings(depthSolver.depth(), ping_, pong_), windowPush, windowThreads);
    batch.barrier();
    batch.endStage();

    // 4: distance-weighted smoothing in the bridged pixels' box grown by the reach.
    const int iterations = options.smoothingIterations;
    if (iterations > 0) {
      const int reach = std::max(0, options.smoothingReach);
      const int si0 = std::max(0, bi0 - reach), si1 = std::min(width - 1, bi1 + reach);
      const int sj0 = std::max(0, bj0 - reach), sj1 = std::min(height - 1, bj1 + reach);
      TensionPush boxPush = push;
      boxPush.window = glm::uvec4(uint32_t(si0), uint32_t(sj0), uint32_t(si1 - si0 + 1),
                                  uint32_t(sj1 - sj0 + 1));
      boxPush.bridgedRows = glm::uvec4(uint32_t(bj0), uint32_t(bj1), 0u, 0u);
      const glm::uvec3 boxThreads(boxPush.window.z, boxPush.window.w, 1);
      batch.beginStage("tension smooth");
      batch.dispatch(rowNear_, bindings(unknownDistance_, ping_, pong_), boxPush,
                     glm::uvec3(boxPush.window.z, uint32_t(bj1 - bj0 + 1), 1));
      batch.barrier();
      batch.dispatch(setup_, bindings(unknownDistance_, ping_, pong_), boxPush,
                     boxThreads + glm::uvec3(2, 2, 0));
      batch.barrier();
      // Two sweeps per pass (tension.comp), each pass ping -> pong, then the roles swap.
      const glm::uvec3 blocks((boxPush.window.z + kTensionSmoothBlock - 1) / kTensionSmoothBlock,
                              (boxPush.window.w + kTensionSmoothBlock - 1) / kTensionSmoothBlock,
                              1);
      int passes = 0;
      for (int done = 0; done < iterations; done += 2, ++passes) {
        const bool even = passes % 2 == 0;
        TensionPush passPush = boxPush;
        passPush.image.w = iterations - done >= 2 ? 2u : 1u;
        batch.dispatch(smooth_,
                       bindings(unknownDistance_, even ? ping_ : pong_, even ? pong_ : ping_),
                       passPush, blocks);
        batch.barrier();
      }
      // The last pass wrote pong after an odd count of passes, ping after an even one.
      const bool inPong = passes % 2 == 1;
      batch.dispatch(oneSlab ? undoOneSlab_ : undo_,
                     bindings(unknownDistance_, inPong ? pong_ : ping_, inPong ? ping_ : pong_),
                     boxPush, boxThreads);
      batch.barrier();
      batch.endStage();
    }
    batch.submit();
    for (const StageTime& s : batch.stageTimes()) {
      t.stages.push_back(s);
      if (s.name == "tension smooth")
        stats.smoothMs += s.ms;
      else
        stats.solveMs += s.ms;
    }
    stats.propagate = windowSolver_.stats();
    start = Clock::now();
    ctx_.readback(counters_, counters, sizeof counters);
    t.transferMs += msSince(start);
    stats.smoothUndone = counters[6];
  }

  start = Clock::now();
  std::vector<uint32_t> words(count);
  ctx_.readback(bridged_, words.data(), 4 * count);
  bridged.assign(words.begin(), words.end());
  t.transferMs += msSince(start);
  t.wallMs = msSince(wallStart);
  return stats;
}

} // namespace gs::gpu
