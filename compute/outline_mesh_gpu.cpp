// The grid part of the panel mesh on the GPU (Turquin, Cani, Hughes, SBIM 2004, figure 8).
// engine/outline_mesh.cpp is the reference and argues each rule; its steps 1 to 3 (rim vertices,
// blocked cells, inside spans) are per rim vertex and run here on the host with the same
// arithmetic (copied, in double as there: a cell on the margin's edge must land on the same side),
// and steps 3 to 6 and the grid triangles run in one command batch (shaders/outline_mesh.comp).
// Sequential steps (corner separation, loop tracing, the flood of the largest part) run in one
// GPU thread each, as the CPU runs them: their order decides which cells survive.
#include "outline_mesh_gpu.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "error.h"
#include "shaders/outline_mesh_shared.h"

#include "outline_mesh.spv.h"

namespace gs::gpu {

static_assert(sizeof(OutlineMeshPush) == 80);
static_assert(offsetof(OutlineMeshPush, grid) == 16 && offsetof(OutlineMeshPush, uvBox) == 32 &&
              offsetof(OutlineMeshPush, uvRect) == 48 && offsetof(OutlineMeshPush, flags) == 64);

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

struct Vec2d {
  double x = 0.0, y = 0.0;
};

// As engine/outline_mesh.cpp.
double pointSegmentDistance2(Vec2d p, Vec2d a, Vec2d b) {
  double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  double ex = a.x + t * dx - p.x, ey = a.y + t * dy - p.y;
  return ex * ex + ey * ey;
}

double pointSquareDistance2(Vec2d p, double x0, double y0) {
  double dx = std::max({x0 - p.x, 0.0, p.x - (x0 + 1.0)});
  double dy = std::max({y0 - p.y, 0.0, p.y - (y0 + 1.0)});
  return dx * dx + dy * dy;
}

bool segmentHitsSquare(Vec2d a, Vec2d b, double x0, double y0) {
  double t0 = 0.0, t1 = 1.0;
  double d[2] = {b.x - a.x, b.y - a.y}, lo[2] = {x0 - a.x, y0 - a.y};
  for (int axis = 0; axis < 2; ++axis) {
    double hi = lo[axis] + 1.0;
    if (d[axis] == 0.0) {
      if (lo[axis] > 0.0 || hi < 0.0)
        return false;
      continue;
    }
    double ta = lo[axis] / d[axis], tb = hi / d[axis];
    if (ta > tb)
      std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1)
      return false;
  }
  return true;
}

double segmentSquareDistance2(Vec2d a, Vec2d b, double x0, double y0) {
  if (segmentHitsSquare(a, b, x0, y0))
    return 0.0;
  double best = std::min(pointSquareDistance2(a, x0, y0), pointSquareDistance2(b, x0, y0));
  for (int c = 0; c < 4; ++c)
    best = std::min(best, pointSegmentDistance2({x0 + (c & 1), y0 + (c >> 1)}, a, b));
  return best;
}

} // namespace

OutlineMeshGpu::OutlineMeshGpu(Context& ctx) : ctx_(ctx) {
  const char* names[] = {
      "outline mesh cells",         "outline mesh block",        "outline mesh row pattern",
      "outline mesh separate",      "outline mesh trace",        "outline mesh loops",
      "outline mesh flood",         "outline mesh row counts",   "outline mesh scan",
      "outline mesh vertices",      "outline mesh triangles",    "outline mesh row boundary",
      "outline mesh boundary scan", "outline mesh boundary list"};
  static_assert(sizeof(names) / sizeof(names[0]) == kOutlineMeshBoundaryList + 1);
  for (uint32_t mode = 0; mode <= kOutlineMeshBoundaryList; ++mode) {
    ProgramDesc d;
    d.name = names[mode];
    d.spirv = kOutlineMeshSpv;
    d.spirvBytes = sizeof(kOutlineMeshSpv);
    d.bindings = std::vector<uint32_t>(19, 1);
    d.pushConstantBytes = sizeof(OutlineMeshPush);
    d.specialization = {mode};
    programs_.emplace_back(ctx, d);
  }
}

PanelGridMesh OutlineMeshGpu::extract(const PixelGrid& grid, const Buffer& depth,
                                      const PanelRim& rim, const PanelMeshOptions& options,
                                      OutlineMeshGpuTimings* timings) {
  OutlineMeshGpuTimings local;
  OutlineMeshGpuTimings& t = timings ? *timings : local;
  t = {};
  auto start = Clock::now();
  const int width = grid.width, height = grid.height;
  if (width < 3 || height < 3 || !(grid.pixel > 0.0f) || !std::isfinite(grid.pixel))
    throw InputError("panel mesh: grid " + std::to_string(width) + " x " + std::to_string(height) +
                     " with pixel " + std::to_string(grid.pixel) +
                     " m; need at least 3 x 3 pixels of positive size");
  if (rim.points.size() < 3 || rim.z.size() != rim.points.size())
    throw InputError("panel mesh: the rim has " + std::to_string(rim.points.size()) +
                     " points and " + std::to_string(rim.z.size()) +
                     " depths; need at least 3 of each, as many depths as points");
  const int cellsX = width - 1, cellsY = height - 1;
  const float spacing = options.rimSpacing > 0.0f ? options.rimSpacing : grid.pixel;
  const float tolerance = options.rimTolerance * spacing;

  // 1. The rim-vertex loop (engine/outline_mesh.cpp step 1).
  std::vector<RimPiece> pieces = rim.pieces;
  if (pieces.empty())
    pieces.push_back({0, RimKind::Open});
  std::vector<glm::vec3> rimLoop;
  const size_t n = rim.points.size();
  for (size_t k = 0; k < pieces.size(); ++k) {
    size_t begin = pieces[k].start;
    size_t end = k + 1 < pieces.size() ? pieces[k + 1].start : pieces[0].start + n;
    Polyline2 points;
    std::vector<float> zs;
    for (size_t p = begin; p <= end; ++p) {
      points.push_back(rim.points[p % n]);
      zs.push_back(rim.z[p % n]);
    }
    if (!(polylineLength(points) > 0.0f))
      throw InputError("panel mesh: rim piece " + std::to_string(k) + " has zero length");
    std::vector<glm::vec3> samples = sampleRimPiece(points, zs, spacing, tolerance);
    rimLoop.insert(rimLoop.end(), samples.begin(), samples.end() - 1);
  }
  const size_t rimCount = rimLoop.size();
  if (rimCount < 3)
    throw InputError("panel mesh: the rim gives " + std::to_string(rimCount) +
                     " rim vertices at spacing " + std::to_string(spacing) + " m; need 3");
  std::vector<Vec2d> rimPx(rimCount);
  for (size_t r = 0; r < rimCount; ++r) {
    glm::vec2 q = grid.toPixel(glm::vec2(rimLoop[r]));
    rimPx[r] = {double(q.x), double(q.y)};
  }

  // 2. Cells within rimMargin pixels of a rim edge.
  std::vector<uint32_t> blocked;
  const double margin = options.rimMargin;
  for (size_t r = 0; r < rimCount; ++r) {
    Vec2d a = rimPx[r], b = rimPx[(r + 1) % rimCount];
    int i0 = std::max(0, int(std::floor(std::min(a.x, b.x) - margin)));
    int i1 = std::min(cellsX - 1, int(std::floor(std::max(a.x, b.x) + margin)));
    int j0 = std::max(0, int(std::floor(std::min(a.y, b.y) - margin)));
    int j1 = std::min(cellsY - 1, int(std::floor(std::max(a.y, b.y) + margin)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        if (segmentSquareDistance2(a, b, i, j) <= margin * margin)
          blocked.push_back(uint32_t(i) + uint32_t(cellsX) * uint32_t(j));
  }
  std::sort(blocked.begin(), blocked.end());
  blocked.erase(std::unique(blocked.begin(), blocked.end()), blocked.end());

  // 3. Per row of cell centres, the spans between even-odd crossings of the rim.
  std::vector<std::vector<double>> crossings(size_t(std::max(cellsY, 0)));
  for (size_t r = 0; r < rimCount; ++r) {
    Vec2d a = rimPx[r], b = rimPx[(r + 1) % rimCount];
    double lo = std::min(a.y, b.y), hi = std::max(a.y, b.y);
    int j0 = std::max(0, int(std::ceil(lo - 0.5)));
    int j1 = std::min(cellsY - 1, int(std::ceil(hi - 0.5)) - 1);
    for (int j = j0; j <= j1; ++j) {
      double y = j + 0.5, s = (y - a.y) / (b.y - a.y);
      crossings[size_t(j)].push_back(a.x + s * (b.x - a.x));
    }
  }
  std::vector<uint32_t> spanStart(size_t(cellsY) + 1, 0), spans;
  for (int j = 0; j < cellsY; ++j) {
    std::vector<double>& c = crossings[size_t(j)];
    std::sort(c.begin(), c.end());
    for (size_t k = 0; k + 1 < c.size(); k += 2) {
      int i0 = std::max(0, int(std::floor(c[k] - 0.5)) + 1);
      int i1 = std::min(cellsX - 1, int(std::ceil(c[k + 1] - 0.5)) - 1);
      if (i0 <= i1)
        spans.insert(spans.end(), {uint32_t(i0), uint32_t(i1)});
    }
    spanStart[size_t(j) + 1] = uint32_t(spans.size() / 2);
  }

  // UVs from the rim's (or the given) bounding box, as buildPanelMesh.
  UvRect uvRect = options.uv ? *options.uv : defaultUvRect(options.side);
  glm::vec2 boxMin(std::numeric_limits<float>::max()), boxMax(-std::numeric_limits<float>::max());
  if (options.uvBounds) {
    boxMin = {options.uvBounds->x, options.uvBounds->y};
    boxMax = {options.uvBounds->z, options.uvBounds->w};
  } else {
    for (glm::vec2 p : rim.points) {
      boxMin = glm::min(boxMin, p);
      boxMax = glm::max(boxMax, p);
    }
  }
  glm::vec2 boxSize = glm::max(boxMax - boxMin, glm::vec2(1e-12f));
  t.hostMs = msSince(start);

  start = Clock::now();
  const uint64_t pixels = grid.pixelCount(), cells = uint64_t(cellsX) * uint64_t(cellsY);
  ensureDeviceBuffer(ctx_, spanStart_, 4 * spanStart.size(), "outline mesh span starts");
  ensureDeviceBuffer(ctx_, spans_, 4 * spans.size(), "outline mesh spans");
  ensureDeviceBuffer(ctx_, blocked_, 4 * blocked.size(), "outline mesh blocked cells");
  ensureDeviceBuffer(ctx_, keep_, 4 * cells, "outline mesh keep");
  ensureDeviceBuffer(ctx_, next_, 4 * pixels, "outline mesh next");
  ensureDeviceBuffer(ctx_, seen_, 4 * pixels, "outline mesh seen");
  ensureDeviceBuffer(ctx_, reached_, 4 * cells, "outline mesh reached");
  ensureDeviceBuffer(ctx_, stack_, 4 * cells, "outline mesh stack");
  ensureDeviceBuffer(ctx_, rowFlags_, 4 * uint64_t(cellsY), "outline mesh row flags");
  ensureDeviceBuffer(ctx_, info_, 4 * kOutlineMeshInfoWords, "outline mesh info");
  ensureDeviceBuffer(ctx_, rowVertices_, 4 * (uint64_t(height) + 1), "outline mesh row vertices");
  ensureDeviceBuffer(ctx_, rowCells_, 4 * (uint64_t(cellsY) + 1), "outline mesh row cells");
  ensureDeviceBuffer(ctx_, vertexIndex_, 4 * pixels, "outline mesh vertex numbers");
  ensureDeviceBuffer(ctx_, positions_, 12 * pixels, "outline mesh positions");
  ensureDeviceBuffer(ctx_, uvs_, 8 * pixels, "outline mesh uvs");
  ensureDeviceBuffer(ctx_, indices_, 24 * cells, "outline mesh indices");
  ensureDeviceBuffer(ctx_, rowBoundary_, 4 * (uint64_t(height) + 1), "outline mesh row boundary");
  ensureDeviceBuffer(ctx_, boundaryList_, 4 * pixels, "outline mesh boundary pixels");
  ctx_.upload(spanStart_, spanStart.data(), 4 * spanStart.size());
  if (!spans.empty())
    ctx_.upload(spans_, spans.data(), 4 * spans.size());
  if (!blocked.empty())
    ctx_.upload(blocked_, blocked.data(), 4 * blocked.size());
  t.transferMs = msSince(start);

  OutlineMeshPush push{};
  push.size = glm::uvec4(uint32_t(width), uint32_t(height), uint32_t(cellsX), uint32_t(cellsY));
  push.grid = glm::vec4(grid.origin, grid.pixel, 0.0f);
  push.uvBox = glm::vec4(boxMin, boxSize);
  push.uvRect = glm::vec4(uvRect.min, uvRect.max);
  push.flags = glm::uvec4(uvRect.mirrorU ? 1u : 0u, options.side == PanelSide::Back ? 1u : 0u,
                          uint32_t(blocked.size()), 0u);
  OutlineMeshPush second = push;
  second.flags.w = 1u;
  const Bindings b = {{spanStart_},   {spans_},    {blocked_},     {keep_},        {next_},
                      {seen_},        {reached_},  {stack_},       {rowFlags_},    {info_},
                      {rowVertices_}, {rowCells_}, {depth},        {vertexIndex_}, {positions_},
                      {uvs_},         {indices_},  {rowBoundary_}, {boundaryList_}};
  const glm::uvec3 perCell(uint32_t(cellsX), uint32_t(cellsY), 1), one(1, 1, 1);
  CommandBatch batch(ctx_, 2);
  batch.fill(next_, kOutlineMeshNone);
  batch.fill(seen_, 0u);
  batch.fill(reached_, 0u);
  batch.fill(info_, 0u);
  batch.barrier();
  batch.beginStage("mesh cells");
  auto dispatch = [&](uint32_t mode, const OutlineMeshPush& p, glm::uvec3 threads) {
    batch.dispatch(programs_[mode], b, p, threads);
    batch.barrier();
  };
  dispatch(kOutlineMeshCells, push, perCell);
  dispatch(kOutlineMeshBlock, push, glm::uvec3(uint32_t(blocked.size()), 1, 1));
  dispatch(kOutlineMeshRowPattern, push, glm::uvec3(uint32_t(cellsY), 1, 1));
  dispatch(kOutlineMeshSeparate, push, one);
  dispatch(kOutlineMeshTrace, push, perCell);
  // The loop tracing runs in one thread: it visits only the boundary pixels, listed in order.
  dispatch(kOutlineMeshRowBoundary, push, glm::uvec3(uint32_t(height), 1, 1));
  dispatch(kOutlineMeshBoundaryScan, push, one);
  dispatch(kOutlineMeshBoundaryList, push, glm::uvec3(uint32_t(height), 1, 1));
  dispatch(kOutlineMeshLoops, push, one);
  dispatch(kOutlineMeshFlood, push, one);
  // After a flood, the loops of what is left (both dispatches return at once otherwise).
  batch.fill(next_, kOutlineMeshNone);
  batch.fill(seen_, 0u);
  batch.barrier();
  dispatch(kOutlineMeshTrace, second, perCell);
  dispatch(kOutlineMeshRowBoundary, second, glm::uvec3(uint32_t(height), 1, 1));
  dispatch(kOutlineMeshBoundaryScan, second, one);
  dispatch(kOutlineMeshBoundaryList, second, glm::uvec3(uint32_t(height), 1, 1));
  dispatch(kOutlineMeshLoops, second, one);
  batch.endStage();
  batch.beginStage("mesh emit");
  dispatch(kOutlineMeshRowCounts, push, glm::uvec3(uint32_t(height), 1, 1));
  dispatch(kOutlineMeshScan, push, one);
  dispatch(kOutlineMeshVertices, push, glm::uvec3(uint32_t(height), 1, 1));
  dispatch(kOutlineMeshTriangles, push, glm::uvec3(uint32_t(cellsY), 1, 1));
  batch.endStage();
  batch.submit();
  t.stages = batch.stageTimes();

  start = Clock::now();
  uint32_t info[kOutlineMeshInfoWords];
  ctx_.readback(info_, info, sizeof info);
  if (info[kOutlineMeshInfoOuter] == 0)
    throw InputError("panel mesh: no grid cell lies inside the rim at " +
                     std::to_string(options.rimMargin) + " pixels from it (pixel " +
                     std::to_string(grid.pixel) + " m); the outline is too small or thin");
  PanelGridMesh out;
  const size_t vertices = info[kOutlineMeshInfoVertices];
  out.gridCells = info[kOutlineMeshInfoCells];
  out.droppedComponents = info[kOutlineMeshInfoOuter] - 1;
  out.droppedCells = info[kOutlineMeshInfoDropped];
  out.holes = info[kOutlineMeshInfoHoles];
  out.separatedCells = info[kOutlineMeshInfoSeparated];
  out.innerStart = info[kOutlineMeshInfoInnerStart];
  out.positions.resize(vertices);
  out.uvs.resize(vertices);
  out.indices.resize(6 * out.gridCells);
  if (vertices) {
    ctx_.readback(positions_, out.positions.data(), 12 * vertices);
    ctx_.readback(uvs_, out.uvs.data(), 8 * vertices);
  }
  if (out.gridCells)
    ctx_.readback(indices_, out.indices.data(), 24 * out.gridCells);
  t.transferMs += msSince(start);
  return out;
}

} // namespace gs::gpu
