// Turquin, Cani, Hughes, "Sketching garments for virtual characters", SBIM 2004, section 5,
// figure 7 (tension): the body mask is eroded in proportion to the garment's distance, the gaps
// between body parts are bridged row by row with Bezier curves, the distances re-derived and
// propagated again, and z is finally smoothed with weights growing with the distance. tension.h
// states the exact rules; here is why they are what they are.
#include "tension.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "error.h"
#include "parallel.h"
#include "shared/gs_shared.h"

namespace gs {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

constexpr uint8_t kOutside = uint8_t(PixelClass::Outside);
constexpr uint8_t kFixed = uint8_t(PixelClass::Fixed);
constexpr uint8_t kFree = uint8_t(PixelClass::Free);

} // namespace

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
  const int width = grid.width, height = grid.height;
  const float pixel = grid.pixel;
  std::vector<uint8_t> bridged(count, 0);
  std::vector<size_t> rowBridges(size_t(height), 0);

  // 1 and 2: per row, erosion then bridges. Erosion is horizontal only because the bridges are:
  // a pixel's vertical neighbours never decide whether its row has a gap.
  parallelForChunks(size_t(height), 8, options.threads, [&](size_t begin, size_t end) {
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
        int e = i - 1; // body run [s, e]; its edges half a pixel past the end pixels
        for (int k = s; k <= e; ++k) {
          float reach = (float(std::min(k - s, e - k)) + 0.5f) * pixel;
          float d = distance.values[row + size_t(k)];
          if (!(classes[row + size_t(k)] != kOutside && std::isfinite(d)))
            d = 0.0f;
          eroded[size_t(k)] = reach > options.erosion * d;
        }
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
            float excessA = std::isfinite(sa) ? std::max(0.0f, sa - chord) : 0.0f;
            float excessB = std::isfinite(sb) ? std::max(0.0f, chord - sb) : 0.0f;
            excessA = std::min(excessA, 2.0f * excessB);
            excessB = std::min(excessB, 2.0f * excessA);
            ++rowBridges[jj];
            for (int m = a + 1; m < b; ++m) {
              size_t idx = row + size_t(m);
              if (classes[idx] != kFree)
                continue;
              float t = float(m - a) / float(b - a);
              // Cubic Bezier with x linear in t: z = chord line + L (A t (1-t)^2 + B t^2 (1-t)).
              float bulge =
                  length * (excessA * t * (1.0f - t) * (1.0f - t) + excessB * t * t * (1.0f - t));
              float z = za + chord * (t * length) + bulge;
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
  for (size_t k = 0; k < count; ++k)
    stats.bridgedPixels += bridged[k];
  stats.bridgeMs = msSince(start);

  // 3: bridged pixels become fixed with their own distance; the rest is propagated and re-solved.
  if (stats.bridgedPixels > 0) {
    start = Clock::now();
    std::vector<uint8_t> classes2(classes);
    parallelFor(size_t(height), 8, options.threads, [&](size_t j) {
      for (int i = 0; i < width; ++i) {
        size_t idx = grid.index(i, int(j));
        if (!bridged[idx])
          continue;
        glm::vec2 p = grid.centre(i, int(j));
        distance.values[idx] = std::max(0.0f, field.sample({p.x, p.y, depth.values[idx]}));
        classes2[idx] = kFixed;
      }
    });
    PropagateOptions propagateOptions = options.propagate;
    propagateOptions.threads = options.threads;
    propagate(distance, classes2, propagateOptions);
    stats.propagateMs = msSince(start);

    start = Clock::now();
    Image unknown = distance;
    for (size_t k = 0; k < count; ++k)
      if (classes2[k] != kFree)
        unknown.values[k] = NAN;
    SolveDepthOptions solveOptions = options.solveDepth;
    solveOptions.threads = options.threads;
    Image solved = solveDepth(field, view, unknown, solveOptions);
    for (size_t k = 0; k < count; ++k)
      if (classes2[k] == kFree)
        depth.values[k] = solved.values[k];
    stats.solveMs = msSince(start);
  }

  // 4: distance-weighted Jacobi smoothing of z near the bridges, border fixed.
  if (options.smoothingIterations > 0 && stats.bridgedPixels > 0) {
    start = Clock::now();
    // Pixels within smoothingReach of a bridged one: separable dilation, rows then columns.
    const int reach = std::max(0, options.smoothingReach);
    std::vector<uint8_t> rowNear(count, 0), near(count, 0);
    parallelFor(size_t(height), 8, options.threads, [&](size_t jj) {
      const size_t row = grid.index(0, int(jj));
      int lastBridged = -1 - reach;
      for (int i = 0; i < width; ++i) {
        if (bridged[row + size_t(i)])
          lastBridged = i;
        rowNear[row + size_t(i)] = i - lastBridged <= reach;
      }
      lastBridged = width + reach;
      for (int i = width - 1; i >= 0; --i) {
        if (bridged[row + size_t(i)])
          lastBridged = i;
        rowNear[row + size_t(i)] |= uint8_t(lastBridged - i <= reach);
      }
    });
    parallelFor(size_t(width), 64, options.threads, [&](size_t ii) {
      int last = -1 - reach;
      for (int j = 0; j < height; ++j) {
        if (rowNear[grid.index(int(ii), j)])
          last = j;
        near[grid.index(int(ii), j)] = j - last <= reach;
      }
      last = height + reach;
      for (int j = height - 1; j >= 0; --j) {
        if (rowNear[grid.index(int(ii), j)])
          last = j;
        near[grid.index(int(ii), j)] |= uint8_t(last - j <= reach);
      }
    });
    const float inverseDistance =
        options.smoothingDistance > 0.0f ? 1.0f / options.smoothingDistance : 1e30f;
    std::vector<float> a(depth.values), b(depth.values);
    for (int iteration = 0; iteration < options.smoothingIterations; ++iteration) {
      parallelFor(size_t(height), 8, options.threads, [&](size_t jj) {
        const int j = int(jj);
        for (int i = 0; i < width; ++i) {
          size_t idx = grid.index(i, j);
          if (classes[idx] != kFree || !near[idx]) {
            b[idx] = a[idx];
            continue;
          }
          float edgeSum = 0.0f, cornerSum = 0.0f, edges = 0.0f, corners = 0.0f;
          for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
              if (!di && !dj)
                continue;
              int ni = i + di, nj = j + dj;
              if (ni < 0 || nj < 0 || ni >= width || nj >= height)
                continue;
              size_t n = grid.index(ni, nj);
              if (classes[n] == kOutside)
                continue;
              if (di && dj)
                cornerSum += a[n], corners += 1.0f;
              else
                edgeSum += a[n], edges += 1.0f;
            }
          float inverseWeight = shared::propagateInverseWeight(edges, corners);
          float w = std::clamp(distance.values[idx] * inverseDistance, 0.0f, 1.0f);
          b[idx] = inverseWeight > 0.0f
                       ? shared::propagateUpdate(a[idx], edgeSum, cornerSum, inverseWeight, 0.0f, w)
                       : a[idx];
        }
      });
      std::swap(a, b);
    }
    std::vector<size_t> undone(size_t(height), 0);
    parallelFor(size_t(height), 8, options.threads, [&](size_t jj) {
      for (int i = 0; i < width; ++i) {
        size_t idx = grid.index(i, int(jj));
        if (classes[idx] != kFree || a[idx] == depth.values[idx])
          continue;
        glm::vec2 p = grid.centre(i, int(jj));
        if (field.sample({p.x, p.y, a[idx]}) < 0.0f) {
          ++undone[jj];
          continue;
        }
        depth.values[idx] = a[idx];
      }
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
