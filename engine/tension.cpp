// Turquin, Cani, Hughes, "Sketching garments for virtual characters", SBIM 2004, section 5,
// figure 7 (tension): the body mask is eroded in proportion to the garment's distance, the gaps
// between body parts are bridged row by row with Bezier curves, the distances re-derived and
// propagated again, and z is finally smoothed with weights growing with the distance. tension.h
// states the exact rules; here is why they are what they are.
#include "tension.h"

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "error.h"
#include "field_sample.h"
#include "shared/gs_shared.h"
#include "thread_team.h"

namespace gs {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

constexpr uint8_t kOutside = uint8_t(PixelClass::Outside);
constexpr uint8_t kFixed = uint8_t(PixelClass::Fixed);
constexpr uint8_t kFree = uint8_t(PixelClass::Free);

// Row j of step 3: each bridged pixel's distance re-derived from the field at its bridge z (at
// least 0); the row's first and last bridged column and count. Sampling is most of the work, so
// the row is a kernel of its own with the sample inlined (engine/field_sample.h).
// Columns i0 .. width - 1 (rederiveRow passes 0; its AVX2 kernel its last columns).
GS_AVX2_CLONE void rederiveRowScalar(const ScalarField& field, const PixelGrid& grid,
                                     const std::vector<uint8_t>& bridged, const Image& depth,
                                     Image& distance, int j, int i0, int& first, int& last,
                                     size_t& count) {
  for (int i = i0; i < grid.width; ++i) {
    size_t idx = grid.index(i, j);
    if (!bridged[idx])
      continue;
    first = std::min(first, i), last = std::max(last, i);
    ++count;
    glm::vec2 p = grid.centre(i, j);
    distance.values[idx] = std::max(0.0f, sampleFieldInline(field, {p.x, p.y, depth.values[idx]}));
  }
}

// Row j of step 4's end, columns i0 .. i1 (smoothed[i - i0]: the smoothed z): each Free pixel
// whose smoothed z moved takes it unless that puts it inside the body. Returns the pixels undone.
GS_AVX2_CLONE size_t commitRowScalar(const ScalarField& field, const PixelGrid& grid,
                                     const std::vector<uint8_t>& classes, Image& depth, int j,
                                     int i0, int i1, const float* smoothed) {
  size_t undone = 0;
  for (int i = i0; i <= i1; ++i) {
    size_t idx = grid.index(i, j);
    const float z = smoothed[i - i0];
    if (classes[idx] != kFree || z == depth.values[idx])
      continue;
    glm::vec2 p = grid.centre(i, j);
    if (sampleFieldInline(field, {p.x, p.y, z}) < 0.0f) {
      ++undone;
      continue;
    }
    depth.values[idx] = z;
  }
  return undone;
}

#if GS_FIELD_SAMPLE_AVX2
// The two row kernels above with the field sampled 8 pixels at a time (sampleField8: the same
// bits; results written with masked stores, so each pixel gets what the scalar kernel gives it).
// Lanes that are not sampled for real sample z = 0 (a finite point: the set-up clamps it into the
// grid).

// Bits q of the result: byte q of the 8 at p is not zero.
inline int nonZeroBytes8(const uint8_t* p) {
  uint64_t word;
  std::memcpy(&word, p, 8);
  int bits = 0;
  for (int q = 0; q < 8; ++q)
    bits |= int((word >> (8 * q)) & 0xff ? 1 : 0) << q;
  return bits;
}
inline int equalBytes8(const uint8_t* p, uint8_t value) {
  int bits = 0;
  for (int q = 0; q < 8; ++q)
    bits |= int(p[q] == value) << q;
  return bits;
}

__attribute__((target("avx2"))) void rederiveRowAvx2(const ScalarField& field,
                                                     const PixelGrid& grid,
                                                     const std::vector<uint8_t>& bridged,
                                                     const Image& depth, Image& distance, int j,
                                                     int& first, int& last, size_t& count) {
  const size_t row = grid.index(0, j);
  const __m256 y = _mm256_set1_ps(grid.centre(0, j).y);
  int i = 0;
  for (; i + 8 <= grid.width; i += 8) {
    const int bits = nonZeroBytes8(bridged.data() + row + size_t(i));
    if (!bits)
      continue;
    first = std::min(first, i + __builtin_ctz(unsigned(bits)));
    last = std::max(last, i + 31 - __builtin_clz(unsigned(bits)));
    count += size_t(__builtin_popcount(unsigned(bits)));
    const __m256i mask = laneMask(bits);
    const __m256 z = _mm256_and_ps(_mm256_loadu_ps(depth.values.data() + row + size_t(i)),
                                   _mm256_castsi256_ps(mask));
    const __m256 d = maxOf(_mm256_setzero_ps(), sampleField8(field, centresX(grid, i), y, z));
    _mm256_maskstore_ps(distance.values.data() + row + size_t(i), mask, d);
  }
  rederiveRowScalar(field, grid, bridged, depth, distance, j, i, first, last, count);
}

__attribute__((target("avx2"))) size_t
commitRowAvx2(const ScalarField& field, const PixelGrid& grid, const std::vector<uint8_t>& classes,
              Image& depth, int j, int i0, int i1, const float* smoothed) {
  const size_t row = grid.index(0, j);
  const __m256 y = _mm256_set1_ps(grid.centre(0, j).y);
  size_t undone = 0;
  int i = i0;
  for (; i + 8 <= i1 + 1; i += 8) {
    const int free = equalBytes8(classes.data() + row + size_t(i), kFree);
    if (!free)
      continue;
    float* out = depth.values.data() + row + size_t(i);
    const __m256 z = _mm256_loadu_ps(smoothed + (i - i0));
    const int moved =
        free & _mm256_movemask_ps(_mm256_cmp_ps(z, _mm256_loadu_ps(out), _CMP_NEQ_UQ));
    if (!moved)
      continue;
    const __m256i mask = laneMask(moved);
    const __m256 at =
        sampleField8(field, centresX(grid, i), y, _mm256_and_ps(z, _mm256_castsi256_ps(mask)));
    const int inside =
        moved & _mm256_movemask_ps(_mm256_cmp_ps(at, _mm256_setzero_ps(), _CMP_LT_OQ));
    undone += size_t(__builtin_popcount(unsigned(inside)));
    _mm256_maskstore_ps(out, laneMask(moved & ~inside), z);
  }
  if (i <= i1)
    undone += commitRowScalar(field, grid, classes, depth, j, i, i1, smoothed + (i - i0));
  return undone;
}
#endif

void rederiveRow(const ScalarField& field, const PixelGrid& grid,
                 const std::vector<uint8_t>& bridged, const Image& depth, Image& distance, int j,
                 int& first, int& last, size_t& count) {
#if GS_FIELD_SAMPLE_AVX2
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2 && field.values.size() < (size_t(1) << 31))
    return rederiveRowAvx2(field, grid, bridged, depth, distance, j, first, last, count);
#endif
  rederiveRowScalar(field, grid, bridged, depth, distance, j, 0, first, last, count);
}

size_t commitRow(const ScalarField& field, const PixelGrid& grid,
                 const std::vector<uint8_t>& classes, Image& depth, int j, int i0, int i1,
                 const float* smoothed) {
#if GS_FIELD_SAMPLE_AVX2
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2 && field.values.size() < (size_t(1) << 31))
    return commitRowAvx2(field, grid, classes, depth, j, i0, i1, smoothed);
#endif
  return commitRowScalar(field, grid, classes, depth, j, i0, i1, smoothed);
}

// Step 1 on the body run [s, e] of one row (its edges half a pixel past the end pixels): a pixel
// stays (eroded 1) when its horizontal distance to the nearer edge exceeds erosion * d, d taken
// as 0 off the garment or where not finite. Written with selects so that it vectorises; the
// finiteness test |d| <= FLT_MAX is std::isfinite's.
GS_AVX2_CLONE void erodeRun(const uint8_t* __restrict classes, const float* __restrict distance,
                            float pixel, float erosion, int s, int e, uint8_t* __restrict eroded) {
  for (int k = s; k <= e; ++k) {
    const float reach = (float(std::min(k - s, e - k)) + 0.5f) * pixel;
    const float d = distance[k];
    const bool valid = (classes[k] != kOutside) & (std::abs(d) <= FLT_MAX);
    eroded[k] = reach > erosion * selectBits(valid, d, 0.0f);
  }
}

// The window's per-pixel copies, one row of `count` pixels at a time from panel row pointers to
// window row pointers, written as selects so that they vectorise (the panel-indexed loops they
// replace cost more than the window's depth solve).
// Step 3's classes and distances: a Free pixel becomes Fixed where bridged or on the window's
// edge (rowEdge: the whole row is; the first and last column are set by the caller).
GS_AVX2_CLONE void windowRowIn(const uint8_t* __restrict classes, const uint8_t* __restrict bridged,
                               const float* __restrict distance, bool rowEdge,
                               uint8_t* __restrict windowClasses, float* __restrict windowDistance,
                               int count) {
  for (int i = 0; i < count; ++i) {
    const uint8_t c = classes[i];
    windowClasses[i] = (c == kFree) & ((bridged[i] != 0) | rowEdge) ? kFixed : c;
    windowDistance[i] = distance[i];
  }
}

// The pixels to re-solve: Free ones whose d moved by more than `threshold` get their new d,
// the others NaN (the depth solver skips them).
GS_AVX2_CLONE void windowRowUnknown(const uint8_t* __restrict windowClasses,
                                    const float* __restrict windowDistance,
                                    const float* __restrict distance, float threshold,
                                    float* __restrict unknown, int count) {
  for (int i = 0; i < count; ++i) {
    const float d = windowDistance[i];
    unknown[i] =
        selectBits((windowClasses[i] == kFree) & (std::abs(d - distance[i]) > threshold), d, NAN);
  }
}

// Back to the panel: Free pixels take the window's d, and the re-solved ones its z.
GS_AVX2_CLONE void windowRowOut(const uint8_t* __restrict windowClasses,
                                const float* __restrict windowDistance,
                                const float* __restrict unknown, const float* __restrict solved,
                                float* __restrict distance, float* __restrict depth, int count) {
  for (int i = 0; i < count; ++i) {
    const bool isFree = windowClasses[i] == kFree;
    distance[i] = isFree ? windowDistance[i] : distance[i];
    depth[i] = isFree && std::isfinite(unknown[i]) ? solved[i] : depth[i];
  }
}

} // namespace

TensionWindow tensionWindow(const PixelGrid& grid, int bi0, int bi1, int bj0, int bj1,
                            float windowMargin) {
  const int width = grid.width, height = grid.height;
  const int margin =
      windowMargin > 0.0f ? int(std::ceil(windowMargin / grid.pixel)) : width + height;
  TensionWindow w;
  w.i0 = std::max(0, bi0 - margin), w.i1 = std::min(width - 1, bi1 + margin);
  w.j0 = std::max(0, bj0 - margin), w.j1 = std::min(height - 1, bj1 + margin);
  w.grid.width = w.i1 - w.i0 + 1;
  w.grid.height = w.j1 - w.j0 + 1;
  w.grid.pixel = grid.pixel;
  w.grid.origin = grid.centre(w.i0, w.j0);
  return w;
}

TensionStats applyTension(const ScalarField& field, const BodyView& view,
                          const std::vector<uint8_t>& classes, Image& distance, Image& depth,
                          const TensionOptions& options, std::vector<uint8_t>* bridgedOut) {
  const PixelGrid& grid = depth.grid;
  const size_t count = grid.pixelCount();
  if (classes.size() != count || distance.values.size() != count || depth.values.size() != count ||
      view.mask.size() != count || distance.grid.width != grid.width ||
      distance.grid.height != grid.height || view.grid.width != grid.width ||
      view.grid.height != grid.height)
    throw InputError("tension: the classes, distance, depth and view must share one " +
                     std::to_string(grid.width) + "x" + std::to_string(grid.height) + " grid");
  TensionStats stats;
  auto start = Clock::now();
  TensionScratch ownScratch;
  TensionScratch& scratch = options.scratch ? *options.scratch : ownScratch;
  // The stage runs a dozen short parallel loops (smoothing sweeps among them): one team for all.
  ThreadTeam team(options.threads);
  const int width = grid.width, height = grid.height;
  const float pixel = grid.pixel;
  std::vector<uint8_t> bridged(count, 0);
  std::vector<size_t> rowBridges(size_t(height), 0);

  // 1 and 2: per row, erosion then bridges. Erosion is horizontal only because the bridges are:
  // a pixel's vertical neighbours never decide whether its row has a gap.
  team.forChunks(size_t(height), 8, [&](size_t begin, size_t end) {
    std::vector<uint8_t> eroded(static_cast<size_t>(width));
    for (size_t jj = begin; jj < end; ++jj) {
      const int j = int(jj);
      const size_t row = grid.index(0, j);
      std::fill(eroded.begin(), eroded.end(), 0);
      for (int i = 0; i < width;) {
        if (!view.mask[row + size_t(i)]) {
          ++i;
          continue;
        }
        int s = i;
        while (i < width && view.mask[row + size_t(i)])
          ++i;
        erodeRun(classes.data() + row, distance.values.data() + row, pixel, options.erosion, s,
                 i - 1, eroded.data());
      }
      for (int i = 0; i < width;) {
        if (classes[row + size_t(i)] == kOutside) {
          ++i;
          continue;
        }
        int s = i;
        while (i < width && classes[row + size_t(i)] != kOutside)
          ++i;
        int e = i - 1; // garment run [s, e]
        int last = -1; // last eroded-body pixel seen in this run
        for (int k = s; k <= e; ++k) {
          if (!eroded[size_t(k)])
            continue;
          if (last >= 0 && k - last >= 2) {
            const int a = last, b = k;
            const float za = depth.values[row + size_t(a)], zb = depth.values[row + size_t(b)];
            const float length = float(b - a) * pixel;
            const float chord = (zb - za) / length;
            float sa = a > s ? (za - depth.values[row + size_t(a - 1)]) / pixel : chord;
            float sb = b < e ? (depth.values[row + size_t(b + 1)] - zb) / pixel : chord;
            if (!std::isfinite(sa))
              sa = chord;
            if (!std::isfinite(sb))
              sb = chord;
            const glm::vec2 excess = shared::tensionBridgeExcess(sa, sb, chord);
            ++rowBridges[jj];
            for (int m = a + 1; m < b; ++m) {
              size_t idx = row + size_t(m);
              if (classes[idx] != kFree)
                continue;
              float t = float(m - a) / float(b - a);
              float z = shared::tensionBridgeZ(za, chord, length, excess, t);
              float solved = depth.values[idx];
              depth.values[idx] = std::isfinite(solved) ? std::max(z, solved) : z;
              bridged[idx] = 1;
            }
          }
          last = k;
        }
      }
    }
  });
  for (size_t j = 0; j < size_t(height); ++j)
    stats.bridges += rowBridges[j];
  stats.bridgeMs = msSince(start);

  // 3: bridged pixels become fixed with their own distance; the rest is propagated and re-solved,
  // within a window around the bridges (see tension.h: the harmonic correction decays away from
  // them, and the window keeps regeneration cheap).
  // Per row: its bridged pixels' count and column span, and their distances re-derived (each
  // pixel on its own: rows in parallel give the same values).
  int bi0 = width, bi1 = -1, bj0 = height, bj1 = -1; // bounding box of the bridged pixels
  start = Clock::now();
  {
    std::vector<int> rowFirst(size_t(height), width), rowLast(size_t(height), -1);
    std::vector<size_t> rowBridged(size_t(height), 0);
    team.forEach(size_t(height), 8, [&](size_t jj) {
      rederiveRow(field, grid, bridged, depth, distance, int(jj), rowFirst[jj], rowLast[jj],
                  rowBridged[jj]);
    });
    for (int j = 0; j < height; ++j) {
      if (!rowBridged[size_t(j)])
        continue;
      stats.bridgedPixels += rowBridged[size_t(j)];
      bi0 = std::min(bi0, rowFirst[size_t(j)]), bi1 = std::max(bi1, rowLast[size_t(j)]);
      bj0 = std::min(bj0, j), bj1 = std::max(bj1, j);
    }
  }
  if (stats.bridgedPixels > 0) {
    const TensionWindow box = tensionWindow(grid, bi0, bi1, bj0, bj1, options.windowMargin);
    const int wi0 = box.i0, wi1 = box.i1, wj0 = box.j0, wj1 = box.j1;
    const PixelGrid& window = box.grid;
    const size_t windowCount = window.pixelCount();
    // Every pixel of both is written below.
    std::vector<uint8_t>& windowClasses = scratch.windowClasses;
    windowClasses.resize(windowCount);
    Image& windowDistance = scratch.windowDistance;
    windowDistance.grid = window;
    windowDistance.values.resize(windowCount);
    // The window's edge keeps the first propagation's distances, unless it is the image's.
    const bool leftEdge = wi0 > 0, rightEdge = wi1 < width - 1;
    for (int j = 0; j < window.height; ++j) {
      const size_t from = grid.index(wi0, wj0 + j), to = window.index(0, j);
      const bool rowEdge = (j == 0 && wj0 > 0) || (j == window.height - 1 && wj1 < height - 1);
      windowRowIn(classes.data() + from, bridged.data() + from, distance.values.data() + from,
                  rowEdge, windowClasses.data() + to, windowDistance.values.data() + to,
                  window.width);
      for (int i : {0, window.width - 1})
        if (((i == 0 && leftEdge) || (i == window.width - 1 && rightEdge)) &&
            classes[from + size_t(i)] == kFree)
          windowClasses[to + size_t(i)] = kFixed;
    }
    PropagateOptions propagateOptions = options.propagate;
    propagateOptions.threads = options.threads;
    stats.windowPixels = windowCount;
    stats.propagate =
        options.workspace
            ? propagate(windowDistance, windowClasses, propagateOptions, *options.workspace)
            : propagate(windowDistance, windowClasses, propagateOptions);
    stats.propagateMs = msSince(start);

    start = Clock::now();
    BodyView& windowView = scratch.windowView; // mask and front: every pixel written below
    windowView.grid = window;
    windowView.mask.resize(windowCount);
    windowView.front.grid = window;
    windowView.front.values.resize(windowCount);
    Image& unknown = scratch.unknown; // every pixel written below
    unknown.grid = window;
    unknown.values.resize(windowCount);
    const float resolveThreshold = options.solveDepth.tolerance * field.grid.voxel;
    for (int j = 0; j < window.height; ++j) {
      const size_t from = grid.index(wi0, wj0 + j), to = window.index(0, j);
      std::copy_n(view.mask.data() + from, window.width, windowView.mask.data() + to);
      std::copy_n(view.front.values.data() + from, window.width,
                  windowView.front.values.data() + to);
      // Only pixels whose d moved by more than the depth solver's tolerance are re-solved: a
      // smaller change moves z by less than that tolerance (|dz / dd| ~ 1 off grazing rays).
      windowRowUnknown(windowClasses.data() + to, windowDistance.values.data() + to,
                       distance.values.data() + from, resolveThreshold, unknown.values.data() + to,
                       window.width);
    }
    SolveDepthOptions solveOptions = options.solveDepth;
    solveOptions.threads = options.threads;
    Image& solved = scratch.solved;
    solveDepth(field, windowView, unknown, solveOptions, solved);
    for (int j = 0; j < window.height; ++j) {
      const size_t from = grid.index(wi0, wj0 + j), to = window.index(0, j);
      windowRowOut(windowClasses.data() + to, windowDistance.values.data() + to,
                   unknown.values.data() + to, solved.values.data() + to,
                   distance.values.data() + from, depth.values.data() + from, window.width);
    }
    stats.solveMs = msSince(start);
  }

  // 4: distance-weighted Jacobi smoothing of z near the bridges, border fixed.
  if (options.smoothingIterations > 0 && stats.bridgedPixels > 0) {
    start = Clock::now();
    // The smoothed box: the bridged pixels' bounding box grown by the reach, clipped to the image.
    const int reach = std::max(0, options.smoothingReach);
    const int si0 = std::max(0, bi0 - reach), si1 = std::min(width - 1, bi1 + reach);
    const int sj0 = std::max(0, bj0 - reach), sj1 = std::min(height - 1, bj1 + reach);
    const int boxWidth = si1 - si0 + 1, boxHeight = sj1 - sj0 + 1;
    // Box arrays are padded by one pixel on each side (index (i - si0 + 1) + pw * (j - sj0 + 1)),
    // so that the stencil needs no border tests: a neighbour off the image or Outside holds 0 and
    // weighs 0, which sums exactly as leaving it out does.
    const int pw = boxWidth + 2;
    const size_t padded = size_t(pw) * size_t(boxHeight + 2);
    auto boxIndex = [&](int i, int j) {
      return size_t(i - si0 + 1) + size_t(pw) * size_t(j - sj0 + 1);
    };
    // Pixels within smoothingReach (Chebyshev) of a bridged one: separable dilation, rows (only
    // those of the bridged pixels have any) then columns.
    std::vector<uint8_t>& rowNear = scratch.rowNear; // every byte written below
    rowNear.resize(size_t(boxWidth) * size_t(bj1 - bj0 + 1));
    team.forEach(size_t(bj1 - bj0 + 1), 8, [&](size_t jj) {
      const size_t row = grid.index(0, bj0 + int(jj));
      uint8_t* out = rowNear.data() + jj * size_t(boxWidth);
      int lastBridged = -1 - reach;
      for (int i = si0; i <= si1; ++i) {
        if (bridged[row + size_t(i)])
          lastBridged = i;
        out[i - si0] = i - lastBridged <= reach;
      }
      lastBridged = width + reach;
      for (int i = si1; i >= si0; --i) {
        if (bridged[row + size_t(i)])
          lastBridged = i;
        out[i - si0] |= uint8_t(lastBridged - i <= reach);
      }
    });
    // Then per column, the running count of near rows (nearCount row r + 1: rows 0 .. r of
    // rowNear), so that a pixel's test over the rows within reach is one difference.
    const size_t bridgedRows = size_t(bj1 - bj0 + 1), bw = size_t(boxWidth);
    std::vector<uint32_t>& nearCount = scratch.nearCount;
    nearCount.resize((bridgedRows + 1) * bw);
    std::fill_n(nearCount.begin(), bw, 0u);
    for (size_t r = 0; r < bridgedRows; ++r) {
      const uint32_t* below = nearCount.data() + r * bw;
      uint32_t* out = nearCount.data() + (r + 1) * bw;
      const uint8_t* near = rowNear.data() + r * bw;
      for (size_t c = 0; c < bw; ++c)
        out[c] = below[c] + near[c];
    }
    // Per box pixel: the smoothed value (a, b ping-pong), 1 in the garment (mask), and for the
    // pixels smoothed (Free and near a bridge: active) the stencil's inverse weight and the
    // distance weight of the move.
    const float inverseDistance =
        options.smoothingDistance > 0.0f ? 1.0f / options.smoothingDistance : 1e30f;
    std::vector<float>&a = scratch.a, &mask = scratch.mask, &inverseWeight = scratch.inverseWeight,
    &moveWeight = scratch.moveWeight;
    for (std::vector<float>* v : {&a, &mask, &inverseWeight, &moveWeight})
      v->assign(padded, 0.0f);
    std::vector<uint8_t>& active = scratch.active;
    active.assign(padded, 0);
    team.forEach(size_t(boxHeight + 2), 8, [&](size_t row) {
      const int j = sj0 - 1 + int(row);
      if (j < 0 || j >= height)
        return;
      for (int i = std::max(0, si0 - 1); i <= std::min(width - 1, si1 + 1); ++i) {
        size_t idx = grid.index(i, j), q = boxIndex(i, j);
        if (classes[idx] == kOutside)
          continue;
        a[q] = depth.values[idx];
        mask[q] = 1.0f;
      }
    });
    team.forEach(size_t(boxHeight), 8, [&](size_t row) {
      const int j = sj0 + int(row);
      const int r0 = std::max(bj0, j - reach) - bj0, r1 = std::min(bj1, j + reach) - bj0;
      const size_t pwz = size_t(pw);
      for (int i = si0; i <= si1; ++i) {
        size_t idx = grid.index(i, j), q = boxIndex(i, j);
        if (classes[idx] != kFree)
          continue;
        const size_t column = size_t(i - si0);
        const bool isNear = r0 <= r1 && nearCount[size_t(r1 + 1) * bw + column] !=
                                            nearCount[size_t(r0) * bw + column];
        if (!isNear)
          continue;
        const float* m = mask.data();
        float edges = shared::scanOrderEdgeSum(m[q - pwz], m[q - 1], m[q + 1], m[q + pwz]);
        float corners = shared::scanOrderCornerSum(m[q - pwz - 1], m[q - pwz + 1], m[q + pwz - 1],
                                                   m[q + pwz + 1]);
        float inv = shared::propagateInverseWeight(edges, corners);
        if (!(inv > 0.0f))
          continue;
        active[q] = 1;
        inverseWeight[q] = inv;
        moveWeight[q] = std::clamp(distance.values[idx] * inverseDistance, 0.0f, 1.0f);
      }
    });
    // The sums run in the order of the original 3x3 scan (row below first, left to right), so the
    // result is the same to the bit.
    std::vector<float>& b = scratch.b;
    b = a;
    for (int iteration = 0; iteration < options.smoothingIterations; ++iteration) {
      team.forEach(size_t(boxHeight), 8, [&](size_t row) {
        const size_t pwz = size_t(pw);
        const size_t first = size_t(1) + pwz * (row + 1);
        const float* __restrict x = a.data();
        float* __restrict y = b.data();
        const uint8_t* __restrict act = active.data();
        const float* __restrict inv = inverseWeight.data();
        const float* __restrict w = moveWeight.data();
        for (size_t q = first; q < first + size_t(boxWidth); ++q) {
          float edgeSum = shared::scanOrderEdgeSum(x[q - pwz], x[q - 1], x[q + 1], x[q + pwz]);
          float cornerSum = shared::scanOrderCornerSum(x[q - pwz - 1], x[q - pwz + 1],
                                                       x[q + pwz - 1], x[q + pwz + 1]);
          float smoothed = shared::propagateUpdate(x[q], edgeSum, cornerSum, inv[q], 0.0f, w[q]);
          y[q] = selectBits(act[q] != 0, smoothed, x[q]); // vectorises (avx2_clone.h)
        }
      });
      std::swap(a, b);
    }
    std::vector<size_t> undone(size_t(height), 0);
    team.forEach(size_t(boxHeight), 8, [&](size_t row) {
      const int j = sj0 + int(row);
      undone[size_t(j)] = commitRow(field, grid, classes, depth, j, si0, si1, &a[boxIndex(si0, j)]);
    });
    for (size_t u : undone)
      stats.smoothUndone += u;
    stats.smoothMs = msSince(start);
  }
  if (bridgedOut)
    *bridgedOut = std::move(bridged);
  return stats;
}

} // namespace gs
