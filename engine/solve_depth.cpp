// Garment depth from the propagated distances: Turquin, Cani, Hughes, "Sketching garments for
// virtual characters" (SBIM 2004), section 5. Each inside pixel's garment point is where its view
// ray reaches the distance d the propagation gave it; the paper finds that z by stepping along
// the ray through the body's distance field.
//
// Departure from the paper's sweep: the paper starts each pixel's search from an already solved
// neighbour's z. A neighbour start cannot guarantee the front-most root (a body part can rise in
// front between two pixels), so every ray here walks down from a bound above which no root exists,
// independently: rows run in parallel, the result does not depend on the order, and the GPU stage
// can run one invocation per ray.
//
// The walk uses the structure of the trilinear field: along a view ray (x, y fixed) it is the
// bilinear blend of four node columns, so it is linear in z between two node layers. The ray is
// therefore known exactly from its values at the node layers (4 samples each, not 8), and the
// front-most root is the linear root in the first cell whose lower layer is <= d. Layers are
// skipped as a sphere tracer skips space: node values of a distance field change by at most one
// voxel per layer, so below a point with field - d = g > 0 the next g / voxel layers cannot reach
// d. Far from the d-surface this jumps many layers at once; near it, it costs one layer per
// voxel. Unlike a march with a minimum step, no root is ever stepped over, and no refinement
// iterations are needed.
//
// On x86-64 CPUs with AVX2 the rays of 8 neighbouring pixels are walked in lockstep in one
// register (solveRowAvx2: set-up, the four node values of each lane gathered and blended, and the
// root, 8 at a time), with each lane's IEEE operations those of the one-ray walk: the same bits.
#include "solve_depth.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define GS_SOLVE_DEPTH_AVX2 1
#endif

#include "error.h"
#include "field_sample.h"
#include "parallel.h"
#include "shared/gs_shared.h"

namespace gs {
namespace {

struct RayResult {
  float z;     // in layer units (see solveRay)
  bool solved; // a root was found (else the closest depth)
};

// The y half of the set-up of the rays of one row (y fixed): shared::trilinearSetup's
// operations on the y component alone (the components do not mix), so that each ray of the row
// sets up only its x half, with the same bits.
struct RowSetup {
  float ty = 0.0f;
  size_t rows[2] = {0, 0}; // dims.x * (the y corners' rows 0 and 1)

  RowSetup(const GridSpec& g, float y) {
    const float gy = glm::clamp((y - g.origin.y) / g.voxel, 0.0f, float(g.dims.y - 1));
    const int cy = glm::min(int(glm::floor(gy)), glm::max(g.dims.y - 2, 0));
    ty = gy - float(cy);
    rows[0] = size_t(g.dims.x) * size_t(glm::min(cy, g.dims.y - 1));
    rows[1] = size_t(g.dims.x) * size_t(glm::min(cy + 1, g.dims.y - 1));
  }
};

// The field along one view ray as its four node columns, blended in x then y with the same
// arithmetic as ScalarField::sample (gs_shared.h trilinearSetup / trilinearBlend): at a node layer
// the blend equals the field's sample there bit for bit, and between layers the sample is the
// linear blend of the two layers (trilinearBlend's last mix).
struct Column {
  const float* values = nullptr;
  size_t corners[4] = {0, 0, 0, 0}; // flat index of the (x, y) corners 00, 10, 01, 11 at k = 0
  size_t layer = 0;                 // dims.x * dims.y
  float tx = 0.0f, ty = 0.0f;

  // The ray at x on the row of `row`: trilinearSetup's x half (see RowSetup).
  Column(const ScalarField& field, const RowSetup& row, float x) : values(field.values.data()) {
    const GridSpec& g = field.grid;
    const float gx = glm::clamp((x - g.origin.x) / g.voxel, 0.0f, float(g.dims.x - 1));
    const int cx = glm::min(int(glm::floor(gx)), glm::max(g.dims.x - 2, 0));
    tx = gx - float(cx);
    ty = row.ty;
    const size_t x0 = size_t(glm::min(cx, g.dims.x - 1)),
                 x1 = size_t(glm::min(cx + 1, g.dims.x - 1));
    corners[0] = x0 + row.rows[0];
    corners[1] = x1 + row.rows[0];
    corners[2] = x0 + row.rows[1];
    corners[3] = x1 + row.rows[1];
    layer = size_t(g.dims.x) * size_t(g.dims.y);
  }

  // The field at node layer k (0 <= k < dims.z).
  float at(int k) const {
    const float* v = values + size_t(k) * layer;
    float x0 = glm::mix(v[corners[0]], v[corners[1]], tx);
    float x1 = glm::mix(v[corners[2]], v[corners[3]], tx);
    return glm::mix(x0, x1, ty);
  }
};

// The z (in layer units, from the grid's first layer) of the root of the linear function with
// values a at layer k and b at layer k + 1, where a <= 0 < b after subtracting d.
float cellRoot(int k, float a, float b) {
  float t = a / (a - b); // a - b < 0 <= a: t in [0, 1] up to rounding
  return float(k) + glm::clamp(t, 0.0f, 1.0f);
}

// The front-most layer minimising |field - d| on layers top .. 0, when the field stays above d
// there: the ray is linear between layers, so the minimum is at a layer.
float closestLayer(const Column& column, float d, int top) {
  float best = INFINITY;
  int bestLayer = top;
  for (int k = top; k >= 0; --k) {
    float g = std::abs(column.at(k) - d);
    if (g < best) {
      best = g;
      bestLayer = k;
    }
  }
  return float(bestLayer);
}

// The walk down one ray from node layer `top` (0 <= top < layers) to the front-most root of
// field = d, in layer units ((z - origin.z) / voxel), split into single steps so that several
// rays can be walked side by side: each step waits on a load and the previous step's value, and
// independent rays fill those waits (the result of each ray is the same as walking it alone).
struct RayWalk {
  Column column;
  float d = 0.0f;
  int top = 0, k = 0, step = 0;
  float gk = 0.0f; // field - d at layer k

  RayWalk(const Column& c, float distance, int topLayer)
      : column(c), d(distance), top(topLayer), k(topLayer) {}

  // The first sample; true when that already decides the ray (into `result`).
  bool start(RayResult& result) {
    gk = column.at(k) - d;
    if (gk <= 0.0f) { // the d-surface reaches past the start: nothing nearer is known
      result = {float(k), gk == 0.0f};
      return true;
    }
    return false;
  }

  // One step of the walk; true when the ray is done (into `result`). Invariant: layer k is above
  // d (by gk), and so is the whole ray from layer k to the start. skipScale is slightly less than
  // one layer per voxel of g, so that rounding never skips the root's layer.
  bool advance(float skipScale, int maxSteps, RayResult& result) {
    if (!(step < maxSteps && k > 0)) {
      result = {closestLayer(column, d, top), false};
      return true;
    }
    int m = k - std::max(1, int(gk * skipScale));
    m = std::max(m, 0);
    float gm = column.at(m) - d;
    if (gm > 0.0f) {
      k = m;
      gk = gm;
      ++step;
      return false;
    }
    result = {rootBelow(m, gm), true};
    return true;
  }

  // The root once layer m (below k) is at or below d.
  float rootBelow(int m, float gm) const {
    // The root is in cell [m, m + 1]: the layers skipped above m are above d by the bound.
    float gUpper = m + 1 == k ? gk : column.at(m + 1) - d;
    if (gUpper > 0.0f)
      return cellRoot(m, gm, gUpper);
    // The bound failed (a field that is not a distance): find the first layer at or below d.
    for (int l = k - 1; l > m; --l) {
      float gl = column.at(l) - d;
      if (gl <= 0.0f)
        return cellRoot(l, gl, column.at(l + 1) - d);
    }
    return cellRoot(m, gm, gk); // not reached for a consistent field
  }
};

// Rays walked side by side per thread (see RayWalk).
constexpr int kRayLanes = 4;

// The row kernel is also compiled for AVX2 (engine/field_sample.h, GS_AVX2_CLONE): the baseline
// build's float floor in each ray's set-up costs dozens of instructions.
// What every row of one solveDepth call shares.
struct RowJob {
  const ScalarField* field = nullptr;
  const Image* distance = nullptr;
  Image* z = nullptr;
  float bodyTop = -INFINITY, zTop = 0.0f, zBottom = 0.0f, invVoxel = 0.0f, skipScale = 0.0f;
  int maxSteps = 0;
  float pixel = 0.0f;
};

// The node layer a ray with distance d starts from (see solveDepth.h): the start rounded up to a
// layer (a higher start is as safe), so that the walk samples layers only.
inline int topLayer(const RowJob& job, float d) {
  const GridSpec& spec = job.field->grid;
  float start = job.zTop;
  if (job.bodyTop > -INFINITY)
    start = std::min(job.zTop, job.bodyTop + std::max(d, 0.0f) + 2.0f * spec.voxel + job.pixel);
  start = std::max(start, job.zBottom);
  const float layer = std::ceil((start - job.zBottom) * job.invVoxel);
  return int(glm::clamp(layer, 0.0f, float(spec.dims.z - 1)));
}

// A ray's result into z and the counts.
inline void finishRay(const RowJob& job, size_t k, const RayResult& r, size_t& solvedCount,
                      size_t& closestCount) {
  job.z->values[k] = job.zBottom + job.field->grid.voxel * r.z;
  ++(r.solved ? solvedCount : closestCount);
}

// Starts the ray of pixel (i, j) of the row of `row` in `walk` when its d is finite: true when it
// is then to be walked; a ray decided by its first sample is finished at once (walk left empty).
inline bool startRay(const RowJob& job, const RowSetup& row, int i, int j,
                     std::optional<RayWalk>& walk, size_t& solvedCount, size_t& closestCount) {
  const PixelGrid& grid = job.distance->grid;
  const size_t k = grid.index(i, j);
  const float d = job.distance->values[k];
  if (std::isnan(d))
    return false;
  RayResult r;
  if (!walk.emplace(Column(*job.field, row, grid.centre(i, j).x), d, topLayer(job, d)).start(r))
    return true;
  finishRay(job, k, r, solvedCount, closestCount);
  walk.reset();
  return false;
}

// Row j of solveDepth: each ray with a finite d walked down to its root (or closest depth).
// Adds the row's solved and closest pixels to the counts.
GS_AVX2_CLONE void solveRow(const RowJob& job, int j, size_t& solvedCount, size_t& closestCount) {
  const PixelGrid& grid = job.distance->grid;
  // Lanes of rays in flight on this row; a finished lane takes the row's next ray.
  std::optional<RayWalk> lanes[kRayLanes];
  size_t lanePixel[kRayLanes] = {};
  int i = 0, busy = 0;
  const RowSetup row(job.field->grid, grid.centre(0, j).y);
  for (;;) {
    for (int lane = 0; lane < kRayLanes; ++lane)
      for (; !lanes[lane] && i < grid.width; ++i)
        if (startRay(job, row, i, j, lanes[lane], solvedCount, closestCount)) {
          lanePixel[lane] = grid.index(i, j);
          ++busy;
        }
    if (busy == 0)
      break;
    for (int lane = 0; lane < kRayLanes; ++lane) {
      RayResult r;
      if (lanes[lane] && lanes[lane]->advance(job.skipScale, job.maxSteps, r)) {
        finishRay(job, lanePixel[lane], r, solvedCount, closestCount);
        lanes[lane].reset();
        --busy;
      }
    }
  }
}

#if GS_SOLVE_DEPTH_AVX2
// The AVX2 row kernel: the rays of 8 neighbouring pixels of a row set up, walked and finished in
// lockstep in one register each. Neighbouring rays share node columns and take about as many
// steps, so lockstep wastes little, and every ray's set-up, first sample and root are computed 8
// at a time instead of one by one (which had cost four times the walk itself). Per lane these
// are Column's, topLayer's, RayWalk::start's, advance's and rootBelow's IEEE operations in the
// same order (AVX2 without FMA: nothing is contracted; min and max are field_sample.h's minOf and
// maxOf, which match std::min / glm::min for -0 and NaN too), so the results are
// solveRow's bit for bit. The rare endings that scan layers (a walk cut short, a root below a
// failed skip bound) are finished by RayWalk's own scalar code. Needs fewer than 2^31 field
// samples (32-bit gather offsets).
constexpr int kVectorLanes = 8;

// The rays of one group of 8 pixels: their four node columns and x weight (Column), as lanes.
struct ColumnLanes {
  __m256i corner[4];
  __m256 tx;

  // glm::mix(a, b, s) = a * (1 - s) + b * s, blended as Column::at does: x, then y.
  __attribute__((target("avx2"))) __m256 at(const float* values, __m256i layerBase,
                                            __m256 ty) const {
    const __m256 one = _mm256_set1_ps(1.0f);
    __m256 c[4];
    for (int q = 0; q < 4; ++q)
      c[q] = _mm256_i32gather_ps(values, _mm256_add_epi32(layerBase, corner[q]), 4);
    const __m256 oneMinusX = _mm256_sub_ps(one, tx);
    const __m256 x0 = _mm256_add_ps(_mm256_mul_ps(c[0], oneMinusX), _mm256_mul_ps(c[1], tx));
    const __m256 x1 = _mm256_add_ps(_mm256_mul_ps(c[2], oneMinusX), _mm256_mul_ps(c[3], tx));
    return _mm256_add_ps(_mm256_mul_ps(x0, _mm256_sub_ps(one, ty)), _mm256_mul_ps(x1, ty));
  }
};

// The walk of one group of 8 rays (solveRowAvx2), split into its set-up, single steps and ending,
// so that two groups can be walked side by side: each step waits on its gathers and on the
// previous step's value, and an independent group fills those waits.
struct GroupWalk {
  const RowJob* job = nullptr;
  const RowSetup* row = nullptr;
  int j = 0, i0 = 0, count = 0, liveBits = 0;
  alignas(32) float dLanes[kVectorLanes];
  __m256 d{}, ty{}, gk{}, gm{}, startEnds{};
  __m256i layerSize{}, top{}, k{}, m{}, steps{}, rooted{}, walking{};
  ColumnLanes column{};

  // Column's, topLayer's and RayWalk::start's set-up of pixels first .. first + 7 of row
  // rowIndex, whose y half is rowSetup (lanes past the row's end read as NaN, not part of the
  // garment). False when none of them has a d.
  __attribute__((target("avx2"))) bool begin(const RowJob& rowJob, const RowSetup& rowSetup,
                                             int rowIndex, int first) {
    job = &rowJob;
    row = &rowSetup;
    j = rowIndex;
    i0 = first;
    const ScalarField& field = *job->field;
    const GridSpec& spec = field.grid;
    const PixelGrid& grid = job->distance->grid;
    const float* distance = job->distance->values.data() + grid.index(0, j);
    count = std::min(kVectorLanes, grid.width - i0);
    for (int q = 0; q < kVectorLanes; ++q)
      dLanes[q] = q < count ? distance[i0 + q] : NAN;
    d = _mm256_load_ps(dLanes);
    const __m256 live = _mm256_cmp_ps(d, d, _CMP_ORD_Q); // d is not NaN
    liveBits = _mm256_movemask_ps(live);
    walking = _mm256_setzero_si256();
    if (liveBits == 0)
      return false;
    const __m256 zero = _mm256_setzero_ps();
    const __m256i oneI = _mm256_set1_epi32(1);
    const __m256 x = centresX(grid, i0);
    const __m256 gx = minOf(maxOf(_mm256_div_ps(_mm256_sub_ps(x, _mm256_set1_ps(spec.origin.x)),
                                                _mm256_set1_ps(spec.voxel)),
                                  zero),
                            _mm256_set1_ps(float(spec.dims.x - 1)));
    const __m256i cx = _mm256_min_epi32(_mm256_cvttps_epi32(_mm256_floor_ps(gx)),
                                        _mm256_set1_epi32(std::max(spec.dims.x - 2, 0)));
    column.tx = _mm256_sub_ps(gx, _mm256_cvtepi32_ps(cx));
    const __m256i lastX = _mm256_set1_epi32(spec.dims.x - 1);
    const __m256i x0 = _mm256_min_epi32(cx, lastX);
    const __m256i x1 = _mm256_min_epi32(_mm256_add_epi32(cx, oneI), lastX);
    const __m256i row0 = _mm256_set1_epi32(int32_t(row->rows[0]));
    const __m256i row1 = _mm256_set1_epi32(int32_t(row->rows[1]));
    column.corner[0] = _mm256_add_epi32(x0, row0);
    column.corner[1] = _mm256_add_epi32(x1, row0);
    column.corner[2] = _mm256_add_epi32(x0, row1);
    column.corner[3] = _mm256_add_epi32(x1, row1);
    ty = _mm256_set1_ps(row->ty);
    layerSize = _mm256_set1_epi32(int32_t(spec.dims.x * spec.dims.y));
    // topLayer: dead lanes start at layer 0 (any valid layer: their results are dropped).
    __m256 start = _mm256_set1_ps(job->zTop);
    if (job->bodyTop > -INFINITY)
      start = minOf(start, _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_set1_ps(job->bodyTop),
                                                                     maxOf(d, zero)),
                                                       _mm256_set1_ps(2.0f * spec.voxel)),
                                         _mm256_set1_ps(job->pixel)));
    start = maxOf(start, _mm256_set1_ps(job->zBottom));
    const __m256 startLayer = _mm256_ceil_ps(_mm256_mul_ps(
        _mm256_sub_ps(start, _mm256_set1_ps(job->zBottom)), _mm256_set1_ps(job->invVoxel)));
    const __m256 clamped = minOf(maxOf(startLayer, zero), _mm256_set1_ps(float(spec.dims.z - 1)));
    top = _mm256_and_si256(_mm256_cvttps_epi32(clamped), _mm256_castps_si256(live));
    // RayWalk::start: a ray whose first sample is at or below d ends there.
    k = top;
    gk = _mm256_sub_ps(column.at(field.values.data(), _mm256_mullo_epi32(k, layerSize), ty), d);
    startEnds = _mm256_and_ps(live, _mm256_cmp_ps(gk, zero, _CMP_LE_OQ));
    walking = _mm256_andnot_si256(_mm256_castps_si256(startEnds), _mm256_castps_si256(live));
    steps = m = rooted = _mm256_setzero_si256();
    gm = zero;
    return true;
  }

  __attribute__((target("avx2"))) bool walks() const {
    return !_mm256_testz_si256(walking, walking);
  }

  // One RayWalk::advance of every walking lane: a lane walks on while step < maxSteps, k > 0 and
  // the gap at m = max(k - max(1, int(gk * skipScale)), 0) is > 0.
  __attribute__((target("avx2"))) void step() {
    const __m256 zero = _mm256_setzero_ps();
    const __m256i zeroI = _mm256_setzero_si256(), oneI = _mm256_set1_epi32(1);
    const __m256i skip = _mm256_max_epi32(
        _mm256_cvttps_epi32(_mm256_mul_ps(gk, _mm256_set1_ps(job->skipScale))), oneI);
    const __m256i next = _mm256_max_epi32(_mm256_sub_epi32(k, skip), zeroI);
    const __m256 gNext = _mm256_sub_ps(
        column.at(job->field->values.data(), _mm256_mullo_epi32(next, layerSize), ty), d);
    const __m256i canStep = _mm256_and_si256(
        _mm256_and_si256(walking, _mm256_cmpgt_epi32(_mm256_set1_epi32(job->maxSteps), steps)),
        _mm256_cmpgt_epi32(k, zeroI));
    const __m256i walksOn =
        _mm256_and_si256(canStep, _mm256_castps_si256(_mm256_cmp_ps(gNext, zero, _CMP_GT_OQ)));
    // Lanes that end here: rooted where layer `next` reached d, else cut short.
    const __m256i ends = _mm256_andnot_si256(walksOn, walking);
    const __m256i reached = _mm256_andnot_si256(walksOn, canStep);
    m = _mm256_blendv_epi8(m, next, ends);
    gm = _mm256_blendv_ps(gm, gNext, _mm256_castsi256_ps(ends));
    rooted = _mm256_or_si256(rooted, reached);
    k = _mm256_blendv_epi8(k, next, walksOn);
    gk = _mm256_blendv_ps(gk, gNext, _mm256_castsi256_ps(walksOn));
    steps = _mm256_sub_epi32(steps, walksOn);
    walking = walksOn;
  }

  // RayWalk::rootBelow where layer m reached d (the root is in cell [m, m + 1] when the layer
  // above m is above d: gk when that is layer k); the rare endings by RayWalk's scalar code. The
  // z of each live lane into the row, and the counts.
  __attribute__((target("avx2"))) void finish(size_t& solvedCount, size_t& closestCount) const {
    const ScalarField& field = *job->field;
    const GridSpec& spec = field.grid;
    const PixelGrid& grid = job->distance->grid;
    const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
    const __m256i oneI = _mm256_set1_epi32(1);
    const __m256i above = _mm256_add_epi32(m, oneI);
    const __m256 gAbove = _mm256_blendv_ps(
        _mm256_sub_ps(column.at(field.values.data(),
                                _mm256_mullo_epi32(_mm256_min_epi32(above, top), layerSize), ty),
                      d),
        gk, _mm256_castsi256_ps(_mm256_cmpeq_epi32(above, k)));
    const __m256 t = _mm256_div_ps(gm, _mm256_sub_ps(gm, gAbove));
    const __m256 root = _mm256_add_ps(_mm256_cvtepi32_ps(m), minOf(maxOf(t, zero), one));
    const int rootedBits = _mm256_movemask_ps(_mm256_castsi256_ps(rooted));
    const int cellBits = rootedBits & _mm256_movemask_ps(_mm256_cmp_ps(gAbove, zero, _CMP_GT_OQ));
    alignas(32) float layerZ[kVectorLanes], startZ[kVectorLanes], startGap[kVectorLanes];
    alignas(32) int32_t mLanes[kVectorLanes], kLanes[kVectorLanes], topLanes[kVectorLanes];
    alignas(32) float gmLanes[kVectorLanes], gkLanes[kVectorLanes];
    _mm256_store_ps(layerZ, root);
    _mm256_store_ps(startZ, _mm256_cvtepi32_ps(top));
    _mm256_store_ps(startGap, gk);
    const int startBits = _mm256_movemask_ps(startEnds);
    const bool rare = (liveBits & ~startBits & ~cellBits) != 0;
    if (rare) {
      _mm256_store_si256(reinterpret_cast<__m256i*>(mLanes), m);
      _mm256_store_si256(reinterpret_cast<__m256i*>(kLanes), k);
      _mm256_store_si256(reinterpret_cast<__m256i*>(topLanes), top);
      _mm256_store_ps(gmLanes, gm);
      _mm256_store_ps(gkLanes, gk);
    }
    float* zOut = job->z->values.data() + grid.index(0, j);
    for (int q = 0; q < count; ++q) {
      if (!(liveBits >> q & 1))
        continue;
      RayResult r;
      if (startBits >> q & 1) {
        r = {startZ[q], startGap[q] == 0.0f};
      } else if (cellBits >> q & 1) {
        r = {layerZ[q], true};
      } else {
        RayWalk walk(Column(field, *row, grid.centre(i0 + q, j).x), dLanes[q], topLanes[q]);
        walk.k = kLanes[q];
        walk.gk = gkLanes[q];
        if (rootedBits >> q & 1) // the skip bound failed: RayWalk's layer scan
          r = {walk.rootBelow(mLanes[q], gmLanes[q]), true};
        else // step cap or layer 0 reached
          r = {closestLayer(walk.column, walk.d, walk.top), false};
      }
      zOut[i0 + q] = job->zBottom + spec.voxel * r.z;
      ++(r.solved ? solvedCount : closestCount);
    }
  }
};

// Groups of 8 rays walked side by side (GroupWalk): the skirt's solve at 1 mm took 14.8 ms with
// one, 12.7 with two, 12.5 with three and 12.3 with four (both panels, 2 vCPUs).
constexpr int kGroupsInFlight = 2;

// Row j: its groups of 8 rays walked kGroupsInFlight at a time.
__attribute__((target("avx2"))) void solveRowAvx2(const RowJob& job, int j, size_t& solvedCount,
                                                  size_t& closestCount) {
  const PixelGrid& grid = job.distance->grid;
  const RowSetup row(job.field->grid, grid.centre(0, j).y);
  GroupWalk walks[kGroupsInFlight];
  bool started[kGroupsInFlight] = {};
  for (int i0 = 0; i0 < grid.width; i0 += kGroupsInFlight * kVectorLanes) {
    for (int g = 0; g < kGroupsInFlight; ++g) {
      const int first = i0 + g * kVectorLanes;
      started[g] = first < grid.width && walks[g].begin(job, row, j, first);
    }
    for (bool any = true; any;) {
      any = false;
      for (int g = 0; g < kGroupsInFlight; ++g)
        if (walks[g].walks()) {
          walks[g].step();
          any = true;
        }
    }
    for (int g = 0; g < kGroupsInFlight; ++g)
      if (started[g])
        walks[g].finish(solvedCount, closestCount);
  }
}
#endif

} // namespace

Image solveDepth(const ScalarField& field, const BodyView& view, const Image& distance,
                 const SolveDepthOptions& options, SolveDepthStats* stats) {
  Image z;
  solveDepth(field, view, distance, options, z, stats);
  return z;
}

void solveDepth(const ScalarField& field, const BodyView& view, const Image& distance,
                const SolveDepthOptions& options, Image& z, SolveDepthStats* stats) {
  const PixelGrid& grid = distance.grid;
  if (grid.width != view.grid.width || grid.height != view.grid.height ||
      distance.values.size() != grid.pixelCount() ||
      view.front.values.size() != view.grid.pixelCount())
    throw InputError("solve depth: distance image is " + std::to_string(grid.width) + "x" +
                     std::to_string(grid.height) + " with " +
                     std::to_string(distance.values.size()) + " values, body view is " +
                     std::to_string(view.grid.width) + "x" + std::to_string(view.grid.height));
  if (&z == &distance)
    throw InputError("solve depth: the output image is the distance image");
  const GridSpec& spec = field.grid;
  if (field.values.size() != spec.sampleCount() || spec.sampleCount() == 0 || spec.dims.z < 2 ||
      !(spec.voxel > 0.0f))
    throw InputError("solve depth: field of " + std::to_string(spec.dims.x) + "x" +
                     std::to_string(spec.dims.y) + "x" + std::to_string(spec.dims.z) +
                     " samples (" + std::to_string(field.values.size()) +
                     " stored) needs at least 2 along z and a positive voxel");

  RowJob job;
  job.field = &field;
  job.distance = &distance;
  job.zBottom = spec.origin.z;
  job.zTop = spec.origin.z + spec.voxel * float(spec.dims.z - 1);
  job.invVoxel = 1.0f / spec.voxel;
  // The highest front depth over the mask, in four running maxima (a single one, a chain of
  // dependent maxima over every pixel, cost a tenth of the solve): a max is exact and skips NaN
  // the same way in any order, and the only ties it may break differently, -0 against +0, give
  // the same start (which adds a positive amount to it).
  if (!view.mask.empty()) {
    const uint8_t* mask = view.mask.data();
    const float* front = view.front.values.data();
    const size_t count = view.front.values.size();
    float top[4] = {-INFINITY, -INFINITY, -INFINITY, -INFINITY};
    size_t k = 0;
    for (; k + 4 <= count; k += 4)
      for (size_t q = 0; q < 4; ++q)
        top[q] = std::max(top[q], mask[k + q] ? front[k + q] : -INFINITY);
    for (; k < count; ++k)
      top[0] = std::max(top[0], mask[k] ? front[k] : -INFINITY);
    for (float t : top)
      job.bodyTop = std::max(job.bodyTop, t);
  }
  job.skipScale = 0.999f * job.invVoxel;
  job.maxSteps = options.maxSteps;
  job.pixel = grid.pixel;

  z.grid = grid;
  z.values.assign(grid.pixelCount(), NAN);
  job.z = &z;
  std::vector<size_t> solvedRows(size_t(grid.height), 0), closestRows(size_t(grid.height), 0);
#if GS_SOLVE_DEPTH_AVX2
  const bool useAvx2 = options.vectorWalk && __builtin_cpu_supports("avx2") &&
                       field.values.size() < (size_t(1) << 31);
#endif
  parallelFor(size_t(grid.height), 1, options.threads, [&](size_t jj) {
#if GS_SOLVE_DEPTH_AVX2
    if (useAvx2) {
      solveRowAvx2(job, int(jj), solvedRows[jj], closestRows[jj]);
      return;
    }
#endif
    solveRow(job, int(jj), solvedRows[jj], closestRows[jj]);
  });
  if (stats) {
    *stats = {};
    for (int j = 0; j < grid.height; ++j) {
      stats->solved += solvedRows[size_t(j)];
      stats->closest += closestRows[size_t(j)];
    }
    stats->skipped = grid.pixelCount() - stats->solved - stats->closest;
  }
}

} // namespace gs
