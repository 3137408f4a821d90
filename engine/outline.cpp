// Turquin, Cani, Hughes, "Sketching garments for virtual characters", SBIM 2004, sections 3 to 5:
// the pipeline from a closed outline to the front and back surfaces of the garment, run against
// a body whose distance field (section 4's data structure) is computed once. The back panel is
// solved exactly like the front one, in a frame mirrored in z, so that "front-most" searches
// toward -Z.
#include "outline.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <thread>

#include <glm/geometric.hpp>

#include "avx2_clone.h"
#include "error.h"
#include "parallel.h"

namespace gs {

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

// The view `full` cut (or padded) to `grid`, written into `out` (whose arrays keep their capacity
// between calls: no fresh pages per panel); both grids on the same lattice and pixel size.
// Each pixel is written once (copied where the view has it, else no body: mask 0, NaN depths).
// Serial: a pass this short gains less from two threads than a fork-join costs on a busy machine.
void viewWindow(const BodyView& full, const PixelGrid& grid, BodyView& out) {
  out.grid = grid;
  const size_t count = grid.pixelCount();
  out.mask.resize(count);
  out.crossings.resize(count);
  out.front.grid = out.back.grid = grid;
  out.front.values.resize(count);
  out.back.values.resize(count);
  const int di = int(std::lround((grid.origin.x - full.grid.origin.x) / grid.pixel));
  const int dj = int(std::lround((grid.origin.y - full.grid.origin.y) / grid.pixel));
  const int i0 = std::max(0, -di), i1 = std::min(grid.width, full.grid.width - di);
  auto none = [&](size_t begin, size_t end) {
    std::fill(out.mask.begin() + ptrdiff_t(begin), out.mask.begin() + ptrdiff_t(end), uint8_t(0));
    std::fill(out.crossings.begin() + ptrdiff_t(begin), out.crossings.begin() + ptrdiff_t(end),
              uint8_t(0));
    std::fill(out.front.values.begin() + ptrdiff_t(begin),
              out.front.values.begin() + ptrdiff_t(end), NAN);
    std::fill(out.back.values.begin() + ptrdiff_t(begin), out.back.values.begin() + ptrdiff_t(end),
              NAN);
  };
  for (int j = 0; j < grid.height; ++j) {
    const int fj = j + dj;
    const size_t row = grid.index(0, j);
    if (i1 <= i0 || fj < 0 || fj >= full.grid.height) {
      none(row, row + size_t(grid.width));
      continue;
    }
    none(row, row + size_t(i0));
    none(row + size_t(i1), row + size_t(grid.width));
    size_t to = row + size_t(i0), from = full.grid.index(i0 + di, fj), n = size_t(i1 - i0);
    std::copy_n(full.mask.begin() + ptrdiff_t(from), n, out.mask.begin() + ptrdiff_t(to));
    std::copy_n(full.crossings.begin() + ptrdiff_t(from), n, out.crossings.begin() + ptrdiff_t(to));
    std::copy_n(full.front.values.begin() + ptrdiff_t(from), n,
                out.front.values.begin() + ptrdiff_t(to));
    std::copy_n(full.back.values.begin() + ptrdiff_t(from), n,
                out.back.values.begin() + ptrdiff_t(to));
  }
}

} // namespace

ClosedOutline closedOutlineOrThrow(const Outline& outline, const std::string& name) {
  if (outline.empty())
    throw InputError(name + ": there is no outline; draw a closed one");
  std::vector<Chain> chains = outline.chains();
  for (const Chain& chain : chains)
    if (!chain.closed) {
      glm::vec2 a = outline.breakpoint(chain.breakpoints.front())->position;
      glm::vec2 b = outline.breakpoint(chain.breakpoints.back())->position;
      throw InputError(name + ": the outline is open: its chain has free ends at " + point(a) +
                       " and " + point(b) + "; join them to close it");
    }
  if (chains.size() > 1)
    throw InputError(name + ": the outline has " + std::to_string(chains.size()) +
                     " separate closed chains; a garment outline is one");
  std::vector<SegmentCrossing> crossings = outline.crossings();
  if (!crossings.empty())
    throw InputError(name + ": the outline crosses itself at " + point(crossings.front().point));
  std::optional<ClosedOutline> closed = outline.closedOutline();
  if (!closed)
    throw InputError(name + ": the outline encloses no area");
  return *closed;
}

ClosedOutline backViewOutline(const Outline& front, const SketchView& back,
                              const SketchSettings& settings, const std::string& name) {
  Outline outline = front;
  for (size_t s = 0; s < back.strokes.size(); ++s) {
    const Polyline2& stroke = back.strokes[s];
    std::vector<Chain> chains = outline.chains();
    if (chains.size() != 1 || !chains[0].closed)
      closedOutlineOrThrow(outline, name); // throws, saying why
    const Chain& chain = chains[0];
    auto nearest = [&](glm::vec2 p) {
      size_t best = chain.breakpoints.size();
      float bestDistance = settings.joinDistance;
      for (size_t i = 0; i < chain.breakpoints.size(); ++i) {
        float d = glm::distance(outline.breakpoint(chain.breakpoints[i])->position, p);
        if (d <= bestDistance)
          bestDistance = d, best = i;
      }
      return best;
    };
    const size_t m = chain.breakpoints.size();
    size_t a = stroke.empty() ? m : nearest(stroke.front());
    size_t b = stroke.empty() ? m : nearest(stroke.back());
    if (a == m || b == m || a == b)
      throw InputError(name + " stroke " + std::to_string(s) + ": its ends " +
                       point(stroke.empty() ? glm::vec2(0.0f) : stroke.front()) + " and " +
                       point(stroke.empty() ? glm::vec2(0.0f) : stroke.back()) +
                       " must lie within " + std::to_string(settings.joinDistance) +
                       " m of two different breakpoints of the front outline");
    // Segments from a forward to b, and from b forward to a; the shorter way is replaced.
    auto path = [&](size_t from, size_t to) {
      std::vector<SegmentId> ids;
      for (size_t i = from; i != to; i = (i + 1) % m)
        ids.push_back(chain.segments[i].id);
      return ids;
    };
    auto length = [&](const std::vector<SegmentId>& ids) {
      float sum = 0.0f;
      for (SegmentId id : ids)
        sum += polylineLength(outline.segment(id)->points);
      return sum;
    };
    std::vector<SegmentId> forward = path(a, b), backward = path(b, a);
    outline.deleteSegments(length(forward) <= length(backward) ? forward : backward);
    outline.addSegment(stroke);
  }
  return closedOutlineOrThrow(outline, name + " outline");
}

OutlineSolver::OutlineSolver(const TriangleMesh& body, const OutlineSolverOptions& options)
    : OutlineSolver(
          body,
          [&] {
            SdfOptions sdf = options.sdf;
            if (options.threads)
              sdf.threads = options.threads;
            return computeSdfCpu(body, makeGridSpec(computeBounds(body), options.field), sdf);
          }(),
          options) {}

OutlineSolver::OutlineSolver(const TriangleMesh& body, ScalarField field,
                             const OutlineSolverOptions& options)
    : body_(body), options_(options), field_(std::move(field)) {
  const glm::ivec3 d = field_.grid.dims;
  if (d.x < 2 || d.y < 2 || d.z < 2 || field_.values.size() != field_.grid.sampleCount())
    throw InputError("outline solver: the distance field needs at least 2 samples per axis");
  mirroredField_ = mirrorFieldZ(field_);
}

const BodyView& OutlineSolver::bodyView(float pixel) {
  if (pixel != viewPixel_) {
    if (!(pixel > 0.0f) || !std::isfinite(pixel))
      throw InputError("outline solver: pixel = " + std::to_string(pixel) +
                       " m; it must be positive and finite");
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
    view_ = renderBodyView(body_, grid, BodyViewOptions{options_.threads});
    mirroredView_ = mirrorViewZ(view_);
    viewPixel_ = pixel;
  }
  return view_;
}

void setPanelRim(const ClosedOutline& outline, const InferredOutline& inferred,
                 const std::string& name, Panel& panel) {
  const size_t n = inferred.points.size();
  panel.rim.resize(n);
  panel.rimDistance.resize(n);
  for (size_t k = 0; k < n; ++k) {
    panel.rim[k] = glm::vec3(inferred.points[k]);
    panel.rimDistance[k] = inferred.points[k].w;
  }
  std::vector<SegmentSpan> spans = segmentSpans(outline, name);
  panel.pieces.resize(spans.size());
  for (size_t s = 0; s < spans.size(); ++s) {
    OutlineRimPiece& piece = panel.pieces[s];
    piece.kind = inferred.classes[s];
    piece.seam = piece.kind == SegmentClass::Silhouette;
    piece.open = piece.kind == SegmentClass::Border;
    piece.begin = spans[s].begin;
    piece.count = spans[s].count;
  }
}

OutlineSolver::PanelScratch::PanelScratch() = default;
OutlineSolver::PanelScratch::~PanelScratch() = default;

OutlineSolver::PendingPanel OutlineSolver::pixelPanel(const InferredOutline& inferred,
                                                      const BodyView& fullView,
                                                      const PanelOptions& options,
                                                      const std::string& name, PanelStats stats,
                                                      PanelScratch& scratch) {
  BodyView& view = scratch.view;
  const auto totalStart = Clock::now();
  auto start = Clock::now();
  OutlinePixelsOptions pixelOptions;
  pixelOptions.pixel = options.pixel;
  pixelOptions.marginPixels = options.marginPixels;
  pixelOptions.maxPixels = options.maxPixels;
  pixelOptions.threads = options.threads;
  PendingPanel pending;
  OutlinePixels& pixels = pending.pixels;
  pixels = outlinePixels(inferred.points, pixelOptions, &scratch.nearest);
  stats.pixelsMs = msSince(start);

  start = Clock::now();
  viewWindow(fullView, pixels.grid, view);
  stats.viewMs += msSince(start);
  const size_t count = pixels.grid.pixelCount();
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
  stats.totalMs += msSince(totalStart);
  pending.stats = stats;
  return pending;
}

void OutlineSolver::propagatePending(PendingPanel& pending, const PanelOptions& options) {
  const auto start = Clock::now();
  OutlinePixels& pixels = pending.pixels;
  PanelStats& stats = pending.stats;
  const size_t count = pixels.grid.pixelCount();
  PropagateOptions propagateOptions = options.propagate;
  propagateOptions.threads = options.threads;
  // The back panel of the front outline has the same pixels and, since its rim distances are
  // interpolated between the same breakpoint distances, usually bit-identical contour values:
  // then the front's propagated distances are reused instead of propagating again.
  const bool reuse = lastContour_.grid.width == pixels.grid.width &&
                     lastContour_.grid.height == pixels.grid.height &&
                     lastContour_.grid.origin == pixels.grid.origin &&
                     lastContour_.grid.pixel == pixels.grid.pixel &&
                     lastClasses_ == pixels.classes &&
                     std::memcmp(lastContour_.values.data(), pixels.distance.values.data(),
                                 count * sizeof(float)) == 0;
  if (reuse) {
    pixels.distance.values = lastPropagated_.values;
    stats.propagate = lastPropagateStats_;
    stats.propagateReused = true;
  } else {
    lastContour_ = pixels.distance;
    lastClasses_ = pixels.classes;
    stats.propagate =
        propagate(pixels.distance, pixels.classes, propagateOptions, propagateWorkspace_);
    lastPropagated_ = pixels.distance;
    lastPropagateStats_ = stats.propagate;
  }
  stats.propagateMs = msSince(start);
  stats.totalMs += stats.propagateMs;
}

Panel OutlineSolver::finishPanel(const ClosedOutline& outline, const InferredOutline& inferred,
                                 const ScalarField& field, PendingPanel& pending,
                                 const PanelOptions& options, const std::string& name,
                                 PanelScratch& scratch) {
  const auto totalStart = Clock::now();
  OutlinePixels& pixels = pending.pixels;
  PanelStats& stats = pending.stats;
  const BodyView& view = scratch.view;
  const size_t count = pixels.grid.pixelCount();
  auto start = Clock::now();
  Image& unknown = scratch.unknown;
  unknown.grid = pixels.distance.grid;
  unknown.values.resize(count);
  // Selects, not branches, in these per-pixel loops, as bit masks (avx2_clone.h): they vectorise.
  const uint8_t* classes = pixels.classes.data();
  const float* propagated = pixels.distance.values.data();
  float* unknownValues = unknown.values.data();
  for (size_t k = 0; k < count; ++k)
    unknownValues[k] = selectBits(classes[k] == uint8_t(PixelClass::Free), propagated[k], NAN);
  SolveDepthOptions solveOptions = options.solveDepth;
  solveOptions.threads = options.threads;
  Image depth = solveDepth(field, view, unknown, solveOptions, &stats.solveDepth);
  const float* rimDepth = pixels.depth.values.data();
  float* solved = depth.values.data();
  for (size_t k = 0; k < count; ++k)
    solved[k] = selectBits(classes[k] == uint8_t(PixelClass::Fixed), rimDepth[k], solved[k]);
  stats.solveMs = msSince(start);

  Panel panel;
  if (options.tension) {
    start = Clock::now();
    TensionOptions tensionOptions = options.tensionOptions;
    tensionOptions.threads = options.threads;
    tensionOptions.propagate = options.propagate;
    tensionOptions.propagate.threads = options.threads;
    tensionOptions.propagate.scale = stats.propagate.scale; // the window's error budget
    tensionOptions.solveDepth = solveOptions;
    tensionOptions.workspace = &scratch.workspace;
    tensionOptions.scratch = &scratch.tension;
    stats.tension = applyTension(field, view, pixels.classes, pixels.distance, depth,
                                 tensionOptions, &panel.bridged);
    stats.tensionMs = msSince(start);
  } else {
    panel.bridged.assign(count, 0);
  }

  panel.grid = pixels.grid;
  panel.inside.resize(count);
  for (size_t k = 0; k < count; ++k)
    panel.inside[k] = pixels.classes[k] != uint8_t(PixelClass::Outside);
  panel.classes = std::move(pixels.classes);
  panel.depth = std::move(depth);
  panel.distance = std::move(pixels.distance);
  setPanelRim(outline, inferred, name, panel);
  stats.totalMs += msSince(totalStart);
  panel.stats = stats;
  return panel;
}

InferredOutline OutlineSolver::inferFront(const ClosedOutline& outline, const PanelOptions& options,
                                          const std::string& name, PanelStats& stats) {
  const auto start = Clock::now();
  segmentSpans(outline, name);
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
  return inferred;
}

Panel OutlineSolver::solveFront(const ClosedOutline& outline, const PanelOptions& options,
                                const std::string& name) {
  PanelStats stats;
  const InferredOutline inferred = inferFront(outline, options, name, stats);
  PendingPanel pending = pixelPanel(inferred, view_, options, name, stats, frontScratch_);
  propagatePending(pending, options);
  return finishPanel(outline, inferred, field_, pending, options, name, frontScratch_);
}

InferredOutline inferBackOutline(const ClosedOutline& frontOutline, const Panel& front,
                                 const ClosedOutline* backOutline, const ScalarField& mirroredField,
                                 const BodyView& view, const PanelOptions& options,
                                 const std::string& name, PanelStats& stats) {
  const ClosedOutline& outline = backOutline ? *backOutline : frontOutline;
  std::vector<SegmentSpan> spans = segmentSpans(outline, name);
  if (front.rim.size() != frontOutline.points.size())
    throw InputError(name + ": the front panel has " + std::to_string(front.rim.size()) +
                     " rim points but its outline " + std::to_string(frontOutline.points.size()));
  auto t = Clock::now();
  std::vector<SegmentClass> classes;
  if (backOutline)
    classes = classifySegments(outline, view, options.classify);
  else
    for (const OutlineRimPiece& piece : front.pieces)
      classes.push_back(piece.kind);
  stats.classifyMs = msSince(t);

  t = Clock::now();
  // Mirrored frame: z' = -z.
  InferredOutline inferred = inferOutline(outline, classes, mirroredField, view, options.infer);
  const size_t n = outline.points.size();
  if (!backOutline) {
    // The same outline. A breakpoint off the body is the point where its ray passes closest to
    // the body, one point for both panels: it takes the front's values. A silhouette between two
    // such breakpoints is then the front's, exactly (the seam is shared); one ending on the body
    // runs to the body's back surface there (the front's runs to the front surface, and the rim
    // of each panel stays continuous). Borders interpolate the same breakpoint distances; copying
    // the front's makes them bit-identical, so the front's propagation is reused when no
    // silhouette ends on the body.
    for (size_t index : outline.breakpointIndices)
      if (!overBody(view, outline.points[index])) {
        inferred.points[index].z = -front.rim[index].z;
        inferred.points[index].w = front.rimDistance[index];
      }
    for (size_t s = 0; s < spans.size(); ++s) {
      const size_t first = spans[s].begin, last = (first + spans[s].count - 1) % n;
      const bool sharedEnds =
          !overBody(view, outline.points[first]) && !overBody(view, outline.points[last]);
      if (classes[s] == SegmentClass::Silhouette && !sharedEnds)
        continue;
      for (size_t k = 1; k + 1 < spans[s].count; ++k) {
        size_t index = (first + k) % n;
        inferred.points[index].w = front.rimDistance[index];
        if (classes[s] == SegmentClass::Silhouette)
          inferred.points[index].z = -front.rim[index].z;
      }
    }
  } else {
    // A back outline of its own: each point of a silhouette between breakpoints off the body
    // takes the nearest front seam point's values.
    std::vector<size_t> frontSeam;
    for (const OutlineRimPiece& piece : front.pieces)
      if (piece.seam)
        for (size_t k = 0; k < piece.count; ++k)
          frontSeam.push_back((piece.begin + k) % front.rim.size());
    for (size_t s = 0; s < spans.size() && !frontSeam.empty(); ++s) {
      const size_t first = spans[s].begin, last = (first + spans[s].count - 1) % n;
      if (classes[s] != SegmentClass::Silhouette || overBody(view, outline.points[first]) ||
          overBody(view, outline.points[last]))
        continue; // as above: a silhouette ending on the body keeps its own, back-side values
      for (size_t k = 0; k < spans[s].count; ++k) {
        size_t index = (spans[s].begin + k) % n, source = frontSeam.front();
        float best = std::numeric_limits<float>::max();
        glm::vec2 p = outline.points[index];
        for (size_t f : frontSeam) {
          float d2 = glm::dot(glm::vec2(front.rim[f]) - p, glm::vec2(front.rim[f]) - p);
          if (d2 < best)
            best = d2, source = f;
        }
        inferred.points[index].z = -front.rim[source].z;
        inferred.points[index].w = front.rimDistance[source];
      }
    }
  }
  stats.inferMs = msSince(t);
  return inferred;
}

OutlineSolver::PanelStart OutlineSolver::pixelBack(const ClosedOutline& frontOutline,
                                                   const Panel& front,
                                                   const ClosedOutline* backOutline,
                                                   const PanelOptions& options,
                                                   const std::string& name) {
  const auto start = Clock::now();
  PanelStats stats;
  auto t = Clock::now();
  bodyView(options.pixel);
  stats.viewMs = msSince(t);
  PanelStart back;
  back.inferred = inferBackOutline(frontOutline, front, backOutline, mirroredField_, mirroredView_,
                                   options, name, stats);
  stats.totalMs = msSince(start);
  back.pending = pixelPanel(back.inferred, mirroredView_, options, name, stats, backScratch_);
  return back;
}

Panel OutlineSolver::finishBack(const ClosedOutline& outline, PanelStart& back,
                                const PanelOptions& options, const std::string& name) {
  Panel panel = finishPanel(outline, back.inferred, mirroredField_, back.pending, options, name,
                            backScratch_);
  for (glm::vec3& p : panel.rim)
    p.z = -p.z;
  return panel;
}

void joinBackDepth(const Panel& front, Panel& panel) {
  // Back to the body frame (z negated), in one pass with this: where the asked distance is beyond
  // the ray's closest approach to the body both panels take that closest depth: they meet (a
  // pinched, flat double layer, e.g. a poncho hanging between arm and torso). The two searches run
  // from opposite sides and may differ there by rounding; the back is kept from passing in front
  // of the front.
  const PixelGrid& a = panel.grid;
  const PixelGrid& b = front.grid;
  const bool sameGrid =
      a.width == b.width && a.height == b.height && a.origin == b.origin && a.pixel == b.pixel;
  float* depth = panel.depth.values.data();
  const size_t count = panel.depth.values.size();
  if (!sameGrid) {
    for (size_t k = 0; k < count; ++k)
      depth[k] = -depth[k];
    return;
  }
  // std::min(z, f) where both panels hold the pixel, as selects that vectorise (a NaN f keeps z,
  // as std::min does).
  const float* frontDepth = front.depth.values.data();
  const uint8_t* inside = panel.inside.data();
  const uint8_t* frontInside = front.inside.data();
  for (size_t k = 0; k < count; ++k) {
    const float z = -depth[k], f = frontDepth[k];
    depth[k] = selectBits((inside[k] != 0) & (frontInside[k] != 0) & (f < z), f, z);
  }
}

Panel OutlineSolver::solveBack(const ClosedOutline& frontOutline, const Panel& front,
                               const ClosedOutline* backOutline, const PanelOptions& options,
                               const std::string& name) {
  PanelStart back = pixelBack(frontOutline, front, backOutline, options, name);
  propagatePending(back.pending, options);
  Panel panel = finishBack(backOutline ? *backOutline : frontOutline, back, options, name);
  joinBackDepth(front, panel);
  return panel;
}

Garment
OutlineSolver::solveGarment(const ClosedOutline& frontOutline,
                            const std::function<std::optional<ClosedOutline>()>& backOutline,
                            const PanelOptions& options, const std::string& frontName,
                            const std::string& backName, std::exception_ptr& backError) {
  backError = nullptr;
  Garment garment;
  PanelStats frontStats;
  PanelStart front;
  front.inferred = inferFront(frontOutline, options, frontName, frontStats);
  // Each stage's result does not depend on its thread count.
  PanelOptions half = options;
  half.threads = std::max(1u, (options.threads ? options.threads : defaultThreadCount()) / 2);

  // The back panel on a thread of its own. Its start needs only the front's inferred outline: its
  // pixels are found beside the front's, one thread each. The front's propagation then gets all
  // the threads (beside a third busy thread, a worker of its team preempted inside a chunk would
  // stall the loop). The back's propagation waits for the front's, whose result it may reuse
  // (propagatePending).
  enum : int { kFrontPending, kFrontPropagated, kFrontFailed };
  std::atomic<int> frontState{kFrontPending};
  std::atomic<bool> backPixelsDone{false};
  auto backPixelsFound = [&] {
    backPixelsDone.store(true, std::memory_order_release);
    backPixelsDone.notify_all();
  };
  std::exception_ptr backStartError; // backOutline()'s or setPanelRim's: thrown after the front's
  std::thread backThread([&] {
    Panel frontRim;
    std::optional<ClosedOutline> back;
    try {
      setPanelRim(frontOutline, front.inferred, frontName, frontRim);
      back = backOutline();
    } catch (...) {
      backStartError = std::current_exception();
      backPixelsFound();
      return;
    }
    try {
      const ClosedOutline& outline = back ? *back : frontOutline;
      PanelStart started =
          pixelBack(frontOutline, frontRim, back ? &*back : nullptr, half, backName);
      backPixelsFound();
      frontState.wait(kFrontPending, std::memory_order_acquire);
      if (frontState.load(std::memory_order_acquire) == kFrontFailed)
        return; // the front's error is thrown
      propagatePending(started.pending, half);
      garment.back = finishBack(outline, started, half, backName);
    } catch (...) {
      backError = std::current_exception();
    }
    backPixelsFound(); // when pixelBack threw
  });
  auto frontPropagated = [&](int state) {
    frontState.store(state, std::memory_order_release);
    frontState.notify_all();
  };
  try {
    front.pending = pixelPanel(front.inferred, view_, half, frontName, frontStats, frontScratch_);
    backPixelsDone.wait(false, std::memory_order_acquire);
    propagatePending(front.pending, options);
  } catch (...) {
    frontPropagated(kFrontFailed);
    backThread.join();
    throw;
  }
  frontPropagated(kFrontPropagated);
  std::exception_ptr frontError;
  try {
    garment.front = finishPanel(frontOutline, front.inferred, field_, front.pending, half,
                                frontName, frontScratch_);
  } catch (...) {
    frontError = std::current_exception();
  }
  backThread.join();
  if (frontError)
    std::rethrow_exception(frontError);
  if (backStartError)
    std::rethrow_exception(backStartError); // after the front's, as a serial caller meets it
  if (!backError)
    joinBackDepth(garment.front, garment.back);
  return garment;
}

Garment OutlineSolver::solve(const ClosedOutline& front, const ClosedOutline* back,
                             const PanelOptions& options) {
  Garment garment;
  garment.front = solveFront(front, options);
  garment.back = solveBack(front, garment.front, back, options);
  return garment;
}

} // namespace gs
