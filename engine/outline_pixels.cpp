// Turquin, Cani, Hughes, "Sketching garments for virtual characters", SBIM 2004, section 5 and
// figure 5: the outline is rasterised on a pixel grid; pixels on the outline keep its distance
// to the body (and its depth), pixels inside are the unknowns of the propagation.
#include "outline_pixels.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <glm/geometric.hpp>

#include "error.h"
#include "parallel.h"
#include "shared/gs_shared.h"

namespace gs {

PixelGrid outlinePixelGrid(std::span<const glm::vec4> points, const OutlinePixelsOptions& options) {
  if (!(options.pixel > 0.0f) || !std::isfinite(options.pixel))
    throw InputError("outline pixels: pixel = " + std::to_string(options.pixel) +
                     " m; it must be positive and finite");
  if (options.marginPixels < 0)
    throw InputError("outline pixels: marginPixels = " + std::to_string(options.marginPixels) +
                     "; it must be at least 0");
  if (points.empty())
    throw InputError("outline pixels: the outline has no points");
  glm::vec2 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (size_t k = 0; k < points.size(); ++k) {
    glm::vec4 p = points[k];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.w))
      throw InputError("outline pixels: point " + std::to_string(k) +
                       " has a non-finite x, y, z or d");
    lo = glm::min(lo, glm::vec2(p));
    hi = glm::max(hi, glm::vec2(p));
  }
  const double pixel = options.pixel, margin = options.marginPixels;
  double i0 = std::floor(double(lo.x) / pixel) - margin,
         i1 = std::ceil(double(hi.x) / pixel) + margin;
  double j0 = std::floor(double(lo.y) / pixel) - margin,
         j1 = std::ceil(double(hi.y) / pixel) + margin;
  double width = i1 - i0 + 1.0, height = j1 - j0 + 1.0;
  if (width * height > double(options.maxPixels))
    throw InputError("outline pixels: the outline spans " + std::to_string(int64_t(width)) + " x " +
                     std::to_string(int64_t(height)) + " pixels of " + std::to_string(pixel) +
                     " m, more than the limit of " + std::to_string(options.maxPixels));
  PixelGrid grid;
  grid.width = int(width);
  grid.height = int(height);
  grid.pixel = options.pixel;
  grid.origin = glm::vec2(float(i0 * pixel), float(j0 * pixel));
  return grid;
}

OutlinePixels outlinePixels(std::span<const glm::vec4> points, const OutlinePixelsOptions& options,
                            std::vector<float>* scratch) {
  if (points.size() < 3)
    throw InputError("outline pixels: the outline has " + std::to_string(points.size()) +
                     " point(s); a closed outline needs at least 3");
  OutlinePixels out;
  out.grid = outlinePixelGrid(points, options);
  const PixelGrid& grid = out.grid;
  const size_t count = grid.pixelCount();
  out.classes.assign(count, uint8_t(PixelClass::Outside));
  out.distance.grid = out.depth.grid = grid;
  out.distance.values.assign(count, NAN);
  out.depth.values.assign(count, NAN);
  const size_t n = points.size();

  std::vector<glm::vec2> inPixels(n);
  for (size_t k = 0; k < n; ++k)
    inPixels[k] = grid.toPixel(glm::vec2(points[k]));

  // Border: walk each edge in pieces of at most one pixel, testing the squares around each piece
  // (at most 3 x 3 of them), and keep per pixel the nearest point of the edges meeting it.
  std::vector<float> ownNearest;
  std::vector<float>& nearest = scratch ? *scratch : ownNearest;
  nearest.assign(count, std::numeric_limits<float>::infinity());
  for (size_t e = 0; e < n; ++e) {
    glm::vec4 A = points[e], B = points[(e + 1) % n];
    glm::vec2 a = inPixels[e], b = inPixels[(e + 1) % n];
    glm::vec2 ab = b - a;
    float length2 = glm::dot(ab, ab);
    int pieces = std::max(1, int(std::ceil(std::sqrt(length2))));
    for (int piece = 0; piece < pieces; ++piece) {
      glm::vec2 p = a + ab * (float(piece) / float(pieces));
      glm::vec2 q = a + ab * (float(piece + 1) / float(pieces));
      int iLo = std::max(0, int(std::floor(std::min(p.x, q.x) - 0.5f)));
      int iHi = std::min(grid.width - 1, int(std::ceil(std::max(p.x, q.x) + 0.5f)));
      int jLo = std::max(0, int(std::floor(std::min(p.y, q.y) - 0.5f)));
      int jHi = std::min(grid.height - 1, int(std::ceil(std::max(p.y, q.y) + 0.5f)));
      for (int j = jLo; j <= jHi; ++j)
        for (int i = iLo; i <= iHi; ++i) {
          glm::vec2 c{float(i), float(j)};
          if (!shared::outlineSegmentMeetsPixel(p, q, c))
            continue;
          float t = length2 > 0.0f ? std::clamp(glm::dot(c - a, ab) / length2, 0.0f, 1.0f) : 0.0f;
          glm::vec2 foot = a + t * ab;
          float dist2 = glm::dot(c - foot, c - foot);
          size_t k = grid.index(i, j);
          if (dist2 < nearest[k]) {
            nearest[k] = dist2;
            out.classes[k] = uint8_t(PixelClass::Fixed);
            out.depth.values[k] = A.z + t * (B.z - A.z);
            out.distance.values[k] = A.w + t * (B.w - A.w);
          }
        }
    }
  }
  double sum = 0.0;
  for (size_t k = 0; k < count; ++k)
    if (out.classes[k] == uint8_t(PixelClass::Fixed)) {
      sum += out.distance.values[k];
      ++out.borderPixels;
    }
  const float mean = out.borderPixels ? float(sum / double(out.borderPixels)) : 0.0f;

  // Inside: even-odd scanlines through the pixel centres, rows in parallel. Each edge is listed
  // on the rows it may cross (its y span, one row wider on each side; the exact test below
  // decides), in edge order, so that a row visits its few edges instead of all of them.
  std::vector<uint32_t> rowEdgeStart(size_t(grid.height) + 1, 0), rowEdges;
  auto edgeRows = [&](size_t e, int& j0, int& j1) {
    glm::vec2 a = inPixels[e], b = inPixels[(e + 1) % n];
    j0 = std::max(0, int(std::floor(std::min(a.y, b.y))) - 1);
    j1 = std::min(grid.height - 1, int(std::ceil(std::max(a.y, b.y))) + 1);
  };
  for (size_t e = 0; e < n; ++e) {
    int j0, j1;
    edgeRows(e, j0, j1);
    for (int j = j0; j <= j1; ++j)
      rowEdgeStart[size_t(j) + 1]++;
  }
  for (size_t j = 0; j < size_t(grid.height); ++j)
    rowEdgeStart[j + 1] += rowEdgeStart[j];
  rowEdges.resize(rowEdgeStart.back());
  {
    std::vector<uint32_t> fill(rowEdgeStart.begin(), rowEdgeStart.end() - 1);
    for (size_t e = 0; e < n; ++e) {
      int j0, j1;
      edgeRows(e, j0, j1);
      for (int j = j0; j <= j1; ++j)
        rowEdges[fill[size_t(j)]++] = uint32_t(e);
    }
  }
  std::vector<size_t> insideCounts(size_t(grid.height), 0);
  parallelForChunks(size_t(grid.height), 16, options.threads, [&](size_t begin, size_t end) {
    std::vector<float> xs;
    for (size_t j = begin; j < end; ++j) {
      const float y = float(j);
      xs.clear();
      for (uint32_t r = rowEdgeStart[j]; r < rowEdgeStart[j + 1]; ++r) {
        const size_t e = rowEdges[r];
        glm::vec2 a = inPixels[e], b = inPixels[(e + 1) % n];
        if ((a.y > y) == (b.y > y))
          continue;
        xs.push_back(a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y));
      }
      std::sort(xs.begin(), xs.end());
      for (size_t r = 0; r + 1 < xs.size(); r += 2) {
        int i0 = std::max(0, int(std::ceil(xs[r])));
        int i1 = std::min(grid.width - 1, int(std::floor(xs[r + 1])));
        for (int i = i0; i <= i1; ++i) {
          size_t k = grid.index(i, int(j));
          if (out.classes[k] != uint8_t(PixelClass::Outside))
            continue;
          out.classes[k] = uint8_t(PixelClass::Free);
          out.distance.values[k] = mean;
          ++insideCounts[j];
        }
      }
    }
  });
  for (size_t c : insideCounts)
    out.insidePixels += c;
  return out;
}

} // namespace gs
