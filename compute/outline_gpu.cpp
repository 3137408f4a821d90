// The outline-sketching garment (Turquin, Cani, Hughes, SBIM 2004, sections 3 to 5) with
// propagation and the depth solve chained on the GPU, data resident between them; the CPU
// reference and the argument for each stage are engine/outline.cpp and the stage files it names.
//
// The flow mirrors OutlineSolver (engine/outline.cpp) step for step: the same classify and infer
// calls, the same back-panel rules for the inferred rim (copied from solveBack, whose comments
// argue them), the same reuse of the front's propagation when the back's contour is bit-identical,
// the same merge of the back depth under the front. Only the per-pixel stages in the middle
// differ: instead of propagate() and solveDepth() on host images, the contour is uploaded once and
// propagation, the selection of the Free distances, the depth solve on the resident field and the
// rim-depth merge run back to back on the device; tension (tension_gpu.h) then works on the same
// resident d and z, and d and z are read back once, at the end, for the CPU mesher.
// tests/test_outline_gpu.cpp holds both paths to the same meshes on every shipped example, which
// is what keeps the copied rules in step with the engine's.
#include "outline_gpu.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

#include <glm/geometric.hpp>

#include "error.h"
#include "infer.h"
#include "shaders/outline_shared.h"

#include "outline_select.spv.h"

namespace gs::gpu {

static_assert(sizeof(OutlineSelectPush) == 16 && offsetof(OutlineSelectPush, size) == 0);

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::string point(glm::vec2 p) {
  char text[64];
  std::snprintf(text, sizeof text, "(%.4g, %.4g)", double(p.x), double(p.y));
  return text;
}

// The view `full` cut (or padded) to `grid`; both grids on the same lattice and pixel size.
BodyView viewWindow(const BodyView& full, const PixelGrid& grid) {
  BodyView out;
  out.grid = grid;
  const size_t count = grid.pixelCount();
  out.mask.assign(count, 0);
  out.crossings.assign(count, 0);
  out.front.grid = out.back.grid = grid;
  out.front.values.assign(count, NAN);
  out.back.values.assign(count, NAN);
  const int di = int(std::lround((grid.origin.x - full.grid.origin.x) / grid.pixel));
  const int dj = int(std::lround((grid.origin.y - full.grid.origin.y) / grid.pixel));
  const int i0 = std::max(0, -di), i1 = std::min(grid.width, full.grid.width - di);
  if (i1 <= i0)
    return out;
  for (int j = 0; j < grid.height; ++j) {
    const int fj = j + dj;
    if (fj < 0 || fj >= full.grid.height)
      continue;
    const size_t to = grid.index(i0, j), from = full.grid.index(i0 + di, fj);
    const size_t n = size_t(i1 - i0);
    std::copy_n(full.mask.begin() + ptrdiff_t(from), n, out.mask.begin() + ptrdiff_t(to));
    std::copy_n(full.crossings.begin() + ptrdiff_t(from), n, out.crossings.begin() + ptrdiff_t(to));
    std::copy_n(full.front.values.begin() + ptrdiff_t(from), n,
                out.front.values.begin() + ptrdiff_t(to));
    std::copy_n(full.back.values.begin() + ptrdiff_t(from), n,
                out.back.values.begin() + ptrdiff_t(to));
  }
  return out;
}

// The body view info word of solve_depth_shared.h for a view: the order-preserving bits of its
// highest front depth, 0 when nothing is covered. solveDepth bounds the rays by this window's top,
// so the device gets the window's, not the whole body's.
uint32_t viewTopBits(const BodyView& view) {
  float top = -INFINITY;
  for (size_t k = 0; k < view.front.values.size(); ++k)
    if (view.mask[k])
      top = std::max(top, view.front.values[k]);
  if (!(top > -INFINITY))
    return 0u;
  uint32_t u;
  std::memcpy(&u, &top, 4);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

ProgramDesc selectDesc() {
  ProgramDesc d;
  d.name = "outline_select";
  d.spirv = kOutlineSelectSpv;
  d.spirvBytes = sizeof(kOutlineSelectSpv);
  d.bindings = {1, 1, 1, 1};
  d.pushConstantBytes = sizeof(OutlineSelectPush);
  return d;
}

} // namespace

OutlineGpuSolver::OutlineGpuSolver(Context& ctx, const TriangleMesh& body, ScalarField field,
                                   const OutlineSolverOptions& options)
    : ctx_(ctx), body_(body), options_(options), field_(std::move(field)), viewSolver_(ctx),
      propagateSolver_(ctx), depthSolver_(ctx), mirroredDepthSolver_(ctx), tension_(ctx),
      mirroredTension_(ctx), select_(ctx, selectDesc()) {
  const glm::ivec3 d = field_.grid.dims;
  if (d.x < 2 || d.y < 2 || d.z < 2 || field_.values.size() != field_.grid.sampleCount())
    throw InputError("outline solver: the distance field needs at least 2 samples per axis");
  mirroredField_ = mirrorFieldZ(field_);
  depthSolver_.setField(field_);
  mirroredDepthSolver_.setField(mirroredField_);
  tension_.setField(field_);
  mirroredTension_.setField(mirroredField_);
}

const BodyView& OutlineGpuSolver::bodyView(float pixel) {
  bodyViewMs_ = 0.0;
  if (pixel != viewPixel_) {
    const auto start = Clock::now();
    if (!(pixel > 0.0f) || !std::isfinite(pixel))
      throw InputError("outline solver: pixel = " + std::to_string(pixel) +
                       " m; it must be positive and finite");
    // The grid of OutlineSolver::bodyView: the body's box on the pixel lattice, 2 pixels margin.
    Bounds bounds = computeBounds(body_);
    PixelGrid grid;
    grid.pixel = pixel;
    double i0 = std::floor(double(bounds.min.x) / pixel) - 2.0;
    double j0 = std::floor(double(bounds.min.y) / pixel) - 2.0;
    double i1 = std::ceil(double(bounds.max.x) / pixel) + 2.0;
    double j1 = std::ceil(double(bounds.max.y) / pixel) + 2.0;
    if ((i1 - i0 + 1.0) * (j1 - j0 + 1.0) > double(size_t(1) << 28))
      throw InputError("outline solver: the body's view at pixel " + std::to_string(pixel) +
                       " m would exceed 2^28 pixels");
    grid.width = int(i1 - i0 + 1.0);
    grid.height = int(j1 - j0 + 1.0);
    grid.origin = glm::vec2(float(i0 * pixel), float(j0 * pixel));
    view_ = viewSolver_.render(body_, grid);
    mirroredView_ = mirrorViewZ(view_);
    viewPixel_ = pixel;
    bodyViewMs_ = msSince(start);
  }
  return view_;
}

Panel OutlineGpuSolver::solvePanel(const ClosedOutline& outline, const InferredOutline& inferred,
                                   bool mirrored, const BodyView& fullView,
                                   const PanelOptions& options, const std::string& name,
                                   PanelStats stats, OutlineGpuPanelTimings& timings) {
  const auto totalStart = Clock::now();
  timings = {};
  auto start = Clock::now();
  OutlinePixelsOptions pixelOptions;
  pixelOptions.pixel = options.pixel;
  pixelOptions.marginPixels = options.marginPixels;
  pixelOptions.maxPixels = options.maxPixels;
  pixelOptions.threads = options.threads;
  OutlinePixels pixels = outlinePixels(inferred.points, pixelOptions);
  stats.pixelsMs = msSince(start);

  start = Clock::now();
  BodyView view = viewWindow(fullView, pixels.grid);
  stats.viewMs += msSince(start);
  const PixelGrid& grid = pixels.grid;
  const size_t count = grid.pixelCount();
  bool touches = false;
  for (size_t k = 0; k < count && !touches; ++k)
    touches = view.mask[k] && pixels.classes[k] != uint8_t(PixelClass::Outside);
  if (!touches) {
    glm::vec2 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const glm::vec4& q : inferred.points)
      lo = glm::min(lo, glm::vec2(q)), hi = glm::max(hi, glm::vec2(q));
    glm::vec2 bLo = fullView.grid.origin;
    glm::vec2 bHi = fullView.grid.centre(fullView.grid.width - 1, fullView.grid.height - 1);
    throw InputError(name + ": no part of the outline lies over the body: the outline spans " +
                     point(lo) + " to " + point(hi) + ", the body " + point(bLo) + " to " +
                     point(bHi));
  }
  if (grid.width > 65535 || grid.height > 65535)
    throw InputError(name + ": panel " + std::to_string(grid.width) + "x" +
                     std::to_string(grid.height) + " has a side over the GPU limit of 65535");

  // As OutlineSolver: the back panel of the front outline usually has a bit-identical contour.
  const bool reuse = lastContour_.grid.width == grid.width &&
                     lastContour_.grid.height == grid.height &&
                     lastContour_.grid.origin == grid.origin &&
                     lastContour_.grid.pixel == grid.pixel && lastClasses_ == pixels.classes &&
                     std::memcmp(lastContour_.values.data(), pixels.distance.values.data(),
                                 count * sizeof(float)) == 0;
  float mean = 0.0f, scale = 1.0f;
  if (!reuse) {
    double sum = 0.0;
    size_t fixedCount = 0;
    float lo = INFINITY, hi = -INFINITY;
    for (size_t k = 0; k < count; ++k)
      if (pixels.classes[k] == uint8_t(PixelClass::Fixed)) {
        const float v = pixels.distance.values[k];
        sum += v;
        ++fixedCount;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    mean = fixedCount ? float(sum / double(fixedCount)) : 0.0f;
    scale = fixedCount && hi > lo ? hi - lo : 1.0f;
    start = Clock::now();
    propagateSolver_.prepare(pixels.classes, grid);
    timings.prepareMs = msSince(start);
  }

  start = Clock::now();
  // Whole groups of 4 floats: outline_select.comp reads and writes them as vec4.
  const uint64_t bytes = 16 * ((uint64_t(std::max<size_t>(count, 1)) + 3) / 4);
  // The classes and d as texel buffers: tension's per-row pass reads both as texels
  // (tension_gpu.h), and the propagation runs in place on d (propagate_gpu.h).
  ensureTexelBuffer(ctx_, classes_, bytes, "outline classes", VK_FORMAT_R32_UINT);
  ensureTexelBuffer(ctx_, contour_, bytes, "outline distance", VK_FORMAT_R32_SFLOAT);
  ensureDeviceBuffer(ctx_, rimDepth_, bytes, "outline rim depth");
  ensureDeviceBuffer(ctx_, free_, bytes, "outline free distance");
  ensureDeviceBuffer(ctx_, depth_, bytes, "outline depth");
  ensureDeviceBuffer(ctx_, info_, 16, "outline view info");
  {
    std::vector<uint32_t> words(pixels.classes.begin(), pixels.classes.end());
    ctx_.upload(classes_, words.data(), 4 * count);
  }
  ctx_.upload(contour_, reuse ? lastPropagated_.values.data() : pixels.distance.values.data(),
              4 * count);
  ctx_.upload(rimDepth_, pixels.depth.values.data(), 4 * count);
  const uint32_t info[4] = {viewTopBits(view), 0u, 0u, 0u};
  ctx_.upload(info_, info, sizeof info);
  timings.uploadMs = msSince(start);

  start = Clock::now();
  PropagateGpuOptions propagateOptions;
  propagateOptions.solve = options.propagate;
  SolveDepthGpuSolver& depthSolver = mirrored ? mirroredDepthSolver_ : depthSolver_;
  const uint32_t threads =
      uint32_t((count + kOutlineSelectPerThread - 1) / kOutlineSelectPerThread);
  if (!reuse) // in batches of its own, sized by the GPU's stop test (propagate_gpu.h run())
    propagateSolver_.run(contour_, mean, scale, propagateOptions, timings.stages);
  CommandBatch batch(ctx_, 3);
  batch.beginStage("select free");
  batch.dispatch(select_, {{classes_}, {contour_}, {contour_}, {free_}},
                 OutlineSelectPush{glm::uvec4(uint32_t(count), kOutlineSelectFree, 0u, 0u)},
                 glm::uvec3(threads, 1, 1));
  batch.barrier();
  batch.endStage();
  depthSolver.record(batch, free_, grid, info_, options.solveDepth);
  batch.beginStage("rim depth");
  batch.dispatch(select_, {{classes_}, {depthSolver.depth()}, {rimDepth_}, {depth_}},
                 OutlineSelectPush{glm::uvec4(uint32_t(count), kOutlineSelectFixed, 0u, 0u)},
                 glm::uvec3(threads, 1, 1));
  batch.barrier();
  batch.endStage();
  batch.submit();
  timings.submitMs = msSince(start);
  for (const StageTime& s : batch.stageTimes())
    timings.stages.push_back(s);

  start = Clock::now();
  uint32_t counts[4] = {};
  ctx_.readback(depthSolver.counts(), counts, sizeof counts);
  if (reuse) {
    stats.propagate = lastPropagateStats_;
    stats.propagateReused = true;
  } else {
    // The propagation before tension, for the next panel to reuse (as OutlineSolver keeps it).
    stats.propagate = propagateSolver_.stats();
    lastContour_ = pixels.distance;
    lastClasses_ = pixels.classes;
    lastPropagated_.grid = grid;
    lastPropagated_.values.resize(count);
    ctx_.readback(contour_, lastPropagated_.values.data(), 4 * count);
    lastPropagateStats_ = stats.propagate;
  }
  timings.readbackMs = msSince(start);
  stats.solveDepth.solved = counts[0];
  stats.solveDepth.closest = counts[1];
  stats.solveDepth.skipped = count - counts[0] - counts[1];
  for (const StageTime& s : timings.stages)
    (s.name == "propagate" ? stats.propagateMs : stats.solveMs) += s.ms;

  Panel panel;
  TensionOptions tensionOptions = options.tensionOptions;
  tensionOptions.threads = options.threads;
  tensionOptions.propagate = options.propagate;
  tensionOptions.propagate.threads = options.threads;
  tensionOptions.propagate.scale = stats.propagate.scale; // the window's error budget
  tensionOptions.solveDepth = options.solveDepth;
  tensionOptions.solveDepth.threads = options.threads;
  const bool tensionOnGpu = options.tension && tensionOnGpu_;
  if (tensionOnGpu) {
    start = Clock::now();
    TensionGpuSolver& tension = mirrored ? mirroredTension_ : tension_;
    stats.tension = tension.apply(grid, view, classes_, contour_, depth_, depthSolver,
                                  tensionOptions, panel.bridged, &timings.tension);
    stats.tensionMs = msSince(start);
  }

  start = Clock::now();
  Image distance;
  distance.grid = grid;
  distance.values.resize(count);
  ctx_.readback(contour_, distance.values.data(), 4 * count);
  Image depth;
  depth.grid = grid;
  depth.values.resize(count);
  ctx_.readback(depth_, depth.values.data(), 4 * count);
  timings.readbackMs += msSince(start);

  if (options.tension && !tensionOnGpu) {
    start = Clock::now();
    stats.tension = applyTension(mirrored ? mirroredField_ : field_, view, pixels.classes, distance,
                                 depth, tensionOptions, &panel.bridged);
    stats.tensionMs = msSince(start);
  } else if (!options.tension) {
    panel.bridged.assign(count, 0);
  }

  panel.grid = grid;
  panel.inside.resize(count);
  for (size_t k = 0; k < count; ++k)
    panel.inside[k] = pixels.classes[k] != uint8_t(PixelClass::Outside);
  panel.classes = std::move(pixels.classes);
  panel.depth = std::move(depth);
  panel.distance = std::move(distance);
  setPanelRim(outline, inferred, name, panel);
  stats.totalMs += msSince(totalStart);
  panel.stats = stats;
  return panel;
}

Panel OutlineGpuSolver::solveFront(const ClosedOutline& outline, const PanelOptions& options,
                                   const std::string& name) {
  const auto start = Clock::now();
  segmentSpans(outline, name);
  PanelStats stats;
  auto t = Clock::now();
  const BodyView& view = bodyView(options.pixel);
  stats.viewMs = msSince(t);
  t = Clock::now();
  std::vector<SegmentClass> classes = classifySegments(outline, view, options.classify);
  stats.classifyMs = msSince(t);
  t = Clock::now();
  InferredOutline inferred = inferOutline(outline, classes, field_, view, options.infer);
  stats.inferMs = msSince(t);
  stats.totalMs = msSince(start);
  return solvePanel(outline, inferred, false, view, options, name, stats, frontTimings_);
}

Panel OutlineGpuSolver::solveBack(const ClosedOutline& frontOutline, const Panel& front,
                                  const ClosedOutline* backOutline, const PanelOptions& options,
                                  const std::string& name) {
  const auto start = Clock::now();
  const ClosedOutline& outline = backOutline ? *backOutline : frontOutline;
  PanelStats stats;
  auto t = Clock::now();
  bodyView(options.pixel);
  const BodyView& view = mirroredView_;
  stats.viewMs = msSince(t);
  // OutlineSolver::solveBack's rules, in the mirrored frame z' = -z.
  InferredOutline inferred = inferBackOutline(frontOutline, front, backOutline, mirroredField_,
                                              view, options, name, stats);
  stats.totalMs = msSince(start);
  Panel panel = solvePanel(outline, inferred, true, view, options, name, stats, backTimings_);
  for (glm::vec3& p : panel.rim)
    p.z = -p.z;
  joinBackDepth(front, panel);
  return panel;
}

Garment OutlineGpuSolver::solve(const ClosedOutline& front, const ClosedOutline* back,
                                const PanelOptions& options) {
  Garment garment;
  garment.front = solveFront(front, options);
  garment.back = solveBack(front, garment.front, back, options);
  return garment;
}

OutlineGarment buildOutlineGarmentGpu(OutlineGpuSolver& solver, const Sketch& sketch,
                                      const Sketch* backSketch,
                                      const OutlineGarmentOptions& options,
                                      const std::string& source) {
  OutlineGarment garment;
  buildOutlineGarmentGpu(solver, sketch, backSketch, options, source, garment);
  return garment;
}

void buildOutlineGarmentGpu(OutlineGpuSolver& solver, const Sketch& sketch,
                            const Sketch* backSketch, const OutlineGarmentOptions& options,
                            const std::string& source, OutlineGarment& out) {
  // The flow of buildOutlineGarment (engine/outline_garment.cpp) itself, with the GPU solves.
  buildOutlineGarment(panelSolverOf(solver, solver.garmentScratch()), sketch, backSketch, options,
                      source, out);
}

} // namespace gs::gpu
