// Panel meshes and their stitching: Turquin, Cani, Hughes, "Sketching garments for virtual
// characters", SBIM 2004, the mesh generation from the pixel grid (figure 8). The paper splits the
// pixel grid along diagonals, removes the vertices outside the outline and moves the grid's
// boundary vertices onto the outline; front and back panels are then sewn along the silhouettes.
//
// We keep the paper's grid inside the outline but build the rim differently: the rim vertices are
// arc-length samples of each outline piece (sampleRimPiece), independent of the grid, so that a
// silhouette shared by the front and back panels gets the same vertices in both and the panels
// weld without T-junctions even when their grids differ. The grid's boundary is then joined to
// that rim by a band of triangles zipped between the two loops, in place of moving grid vertices
// (the zip is the least-total-rung-length path of optimal contour tiling, Fuchs, Kedem and
// Uselton 1977, restricted to a corridor and to unflipped triangles).
#include "outline_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_map>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "avx2_clone.h"
#include "error.h"
#include "huge_pages.h"
#include "parallel.h"

namespace gs {

namespace {

constexpr uint32_t kNone = ~0u;
// Twice the smallest triangle area the band accepts, in pixels^2 (1e-12 m^2 at 1 mm pixels is
// 1e-6 pixels^2, so this leaves a wide margin for float positions).
constexpr double kMinDoubleArea = 2e-3;

struct Vec2d {
  double x = 0.0, y = 0.0;
};

double cross(Vec2d a, Vec2d b, Vec2d c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

bool lexLess(glm::vec2 a, glm::vec2 b) {
  return a.x < b.x || (a.x == b.x && a.y < b.y);
}

double pointSegmentDistance2(Vec2d p, Vec2d a, Vec2d b) {
  double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  double ex = a.x + t * dx - p.x, ey = a.y + t * dy - p.y;
  return ex * ex + ey * ey;
}

// Distance^2 from a point to the axis-aligned square [x0, x0 + 1] x [y0, y0 + 1].
double pointSquareDistance2(Vec2d p, double x0, double y0) {
  double dx = std::max({x0 - p.x, 0.0, p.x - (x0 + 1.0)});
  double dy = std::max({y0 - p.y, 0.0, p.y - (y0 + 1.0)});
  return dx * dx + dy * dy;
}

// True when segment ab meets the unit square at (x0, y0) (Liang-Barsky clipping).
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
  // Disjoint convex sets: the closest pair has a vertex of one of them.
  double best = std::min(pointSquareDistance2(a, x0, y0), pointSquareDistance2(b, x0, y0));
  for (int c = 0; c < 4; ++c)
    best = std::min(best, pointSegmentDistance2({x0 + (c & 1), y0 + (c >> 1)}, a, b));
  return best;
}

// Douglas-Peucker style refinement between two rim vertices: inserts, in order, the points of
// `pts` with index in (lo, hi) needed so that each lies within `tolerance` of the chord through
// its neighbours. The chord runs from `a` to `b`.
void refineChord(const std::vector<glm::vec2>& pts, const std::vector<float>& z, size_t lo,
                 size_t hi, glm::vec2 a, glm::vec2 b, float tolerance,
                 std::vector<glm::vec3>& out) {
  if (hi <= lo + 1)
    return;
  Vec2d ad{a.x, a.y}, bd{b.x, b.y};
  double best = double(tolerance) * double(tolerance);
  size_t pick = lo;
  for (size_t k = lo + 1; k < hi; ++k) {
    double d2 = pointSegmentDistance2({pts[k].x, pts[k].y}, ad, bd);
    if (d2 > best) {
      best = d2;
      pick = k;
    }
  }
  if (pick == lo)
    return;
  refineChord(pts, z, lo, pick, a, pts[pick], tolerance, out);
  out.push_back(glm::vec3(pts[pick], z[pick]));
  refineChord(pts, z, pick, hi, pts[pick], b, tolerance, out);
}

void validateRim(const PixelGrid& grid, const Image& depth, const PanelRim& rim,
                 const PanelMeshOptions& options) {
  if (grid.width < 3 || grid.height < 3 || !(grid.pixel > 0.0f) || !std::isfinite(grid.pixel))
    throw InputError("panel mesh: grid " + std::to_string(grid.width) + " x " +
                     std::to_string(grid.height) + " with pixel " + std::to_string(grid.pixel) +
                     " m; need at least 3 x 3 pixels of positive size");
  if (depth.grid.width != grid.width || depth.grid.height != grid.height ||
      depth.values.size() != grid.pixelCount())
    throw InputError("panel mesh: depth image is " + std::to_string(depth.grid.width) + " x " +
                     std::to_string(depth.grid.height) + " with " +
                     std::to_string(depth.values.size()) + " values, grid is " +
                     std::to_string(grid.width) + " x " + std::to_string(grid.height));
  size_t n = rim.points.size();
  if (n < 3)
    throw InputError("panel mesh: rim has " + std::to_string(n) + " points; need at least 3");
  if (rim.z.size() != n)
    throw InputError("panel mesh: rim has " + std::to_string(n) + " points but " +
                     std::to_string(rim.z.size()) + " z values");
  glm::vec2 lo = grid.origin + grid.pixel, hi = grid.centre(grid.width - 2, grid.height - 2);
  for (size_t k = 0; k < n; ++k) {
    glm::vec2 p = rim.points[k];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(rim.z[k]))
      throw InputError("panel mesh: rim point " + std::to_string(k) + " is not finite");
    if (p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y)
      throw InputError("panel mesh: rim point " + std::to_string(k) + " (" + std::to_string(p.x) +
                       ", " + std::to_string(p.y) +
                       ") is outside the grid less one pixel on each side");
  }
  double area = 0.0;
  for (size_t k = 0; k < n; ++k) {
    glm::dvec2 a(rim.points[k]), b(rim.points[(k + 1) % n]);
    area += a.x * b.y - b.x * a.y;
  }
  if (!(area > 0.0))
    throw InputError("panel mesh: rim encloses a signed area of " + std::to_string(0.5 * area) +
                     " m^2; it must be counter-clockwise in body (x, y)");
  for (size_t k = 0; k < rim.pieces.size(); ++k) {
    size_t start = rim.pieces[k].start;
    if (start >= n || (k > 0 && start <= rim.pieces[k - 1].start))
      throw InputError("panel mesh: rim piece " + std::to_string(k) + " starts at point " +
                       std::to_string(start) + "; starts must increase and be below " +
                       std::to_string(n));
  }
  if (!(options.rimSpacing >= 0.0f) || !(options.rimTolerance > 0.0f) ||
      !(options.rimMargin >= 0.0f) || options.rimMargin > 4.0f)
    throw InputError("panel mesh: options rimSpacing " + std::to_string(options.rimSpacing) +
                     ", rimTolerance " + std::to_string(options.rimTolerance) + ", rimMargin " +
                     std::to_string(options.rimMargin) +
                     "; need spacing >= 0, tolerance > 0, margin in [0, 4] pixels");
}

// Closest-point queries against the rim loop, bucketed on a coarse grid (pixel coordinates).
struct RimLocator {
  const std::vector<Vec2d>* loop = nullptr;
  std::vector<double> arc; // arc length at each loop vertex, arc[n] = total
  int bucketsX = 0, bucketsY = 0;
  double bucketSize = 4.0;
  std::vector<uint32_t> offsets, edges;

  void build(const std::vector<Vec2d>& points, int width, int height) {
    loop = &points;
    size_t n = points.size();
    arc.assign(n + 1, 0.0);
    for (size_t r = 0; r < n; ++r) {
      Vec2d a = points[r], b = points[(r + 1) % n];
      arc[r + 1] = arc[r] + std::hypot(b.x - a.x, b.y - a.y);
    }
    bucketsX = int(std::ceil(width / bucketSize)) + 1;
    bucketsY = int(std::ceil(height / bucketSize)) + 1;
    offsets.assign(size_t(bucketsX) * bucketsY + 1, 0);
    auto forBuckets = [&](size_t r, auto&& visit) {
      Vec2d a = points[r], b = points[(r + 1) % n];
      int x0 = std::clamp(int(std::min(a.x, b.x) / bucketSize), 0, bucketsX - 1);
      int x1 = std::clamp(int(std::max(a.x, b.x) / bucketSize), 0, bucketsX - 1);
      int y0 = std::clamp(int(std::min(a.y, b.y) / bucketSize), 0, bucketsY - 1);
      int y1 = std::clamp(int(std::max(a.y, b.y) / bucketSize), 0, bucketsY - 1);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          visit(size_t(x) + size_t(bucketsX) * y);
    };
    for (size_t r = 0; r < n; ++r)
      forBuckets(r, [&](size_t b) { offsets[b + 1]++; });
    std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
    edges.assign(offsets.back(), 0);
    std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (size_t r = 0; r < n; ++r)
      forBuckets(r, [&](size_t b) { edges[fill[b]++] = uint32_t(r); });
  }

  // Arc-length parameter of the rim point closest to p. Searches rings of buckets outward until
  // no closer edge can remain.
  double closestArc(Vec2d p) const {
    const std::vector<Vec2d>& pts = *loop;
    size_t n = pts.size();
    int bx = std::clamp(int(p.x / bucketSize), 0, bucketsX - 1);
    int by = std::clamp(int(p.y / bucketSize), 0, bucketsY - 1);
    double best = 1e300, bestArc = 0.0;
    int maxRing = std::max(bucketsX, bucketsY);
    for (int ring = 0; ring <= maxRing; ++ring) {
      for (int y = by - ring; y <= by + ring; ++y) {
        if (y < 0 || y >= bucketsY)
          continue;
        bool edgeRow = y == by - ring || y == by + ring;
        for (int x = bx - ring; x <= bx + ring; x += edgeRow ? 1 : 2 * ring) {
          if (x >= 0 && x < bucketsX) {
            size_t b = size_t(x) + size_t(bucketsX) * y;
            for (uint32_t e = offsets[b]; e < offsets[b + 1]; ++e) {
              uint32_t r = edges[e];
              Vec2d a = pts[r], c = pts[(r + 1) % n];
              double dx = c.x - a.x, dy = c.y - a.y, len2 = dx * dx + dy * dy;
              double t = len2 > 0.0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
              t = std::clamp(t, 0.0, 1.0);
              double ex = a.x + t * dx - p.x, ey = a.y + t * dy - p.y, d2 = ex * ex + ey * ey;
              if (d2 < best) {
                best = d2;
                bestArc = arc[r] + t * (arc[r + 1] - arc[r]);
              }
            }
          }
          if (ring == 0)
            break;
        }
      }
      // Everything outside this ring is at least ring * bucketSize away.
      double reach = ring * bucketSize;
      if (best <= reach * reach)
        break;
    }
    return bestArc;
  }
};

// The band between the rim loop (n vertices, counter-clockwise, arc lengths rimArc[0..n]) and
// the inner loop (m vertices, counter-clockwise, rotated so that inner[0] faces rim[0], with
// unwrapped arc lengths innerT[0..m] of their closest rim points). A triangulation of the band is
// a monotone path of rungs (r, k) from (0, 0) to (n, m): a step in r adds the triangle over rim
// edge r, a step in k the triangle over inner edge k. We take the path with the least total rung
// length (as in optimal contour tiling) among those whose triangles are all counter-clockwise
// with a non-negligible area, searched only in a corridor of `corridor` rim vertices around the
// order of the arc lengths, so the cost is linear. Returns the steps (1: rim, 0: inner), or
// nothing when the corridor holds no valid path. With foldPenalty > 0, invalid triangles are
// allowed at that cost each instead, so that a path always exists and has the fewest of them.
// With closed false the same zips two open chains
// (both sides of a thin part), from rung (rim[0], inner[0]) to rung (rim[n], inner[m]).
std::vector<uint8_t> zipBand(const std::vector<Vec2d>& rim, const std::vector<double>& rimArc,
                             const std::vector<Vec2d>& inner, const std::vector<double>& innerT,
                             int corridor, bool closed = true, double foldPenalty = 0.0) {
  // Closed: both are loops, rim[n] is rim[0]. Open: two chains of n + 1 and m + 1 points.
  const size_t n = closed ? rim.size() : rim.size() - 1;
  const size_t m = closed ? inner.size() : inner.size() - 1;
  // rank[k]: rim vertices whose arc length comes before inner vertex k's (running maximum, so
  // that the corridor only moves forward).
  std::vector<size_t> rank(m + 2, n);
  double running = -1e300;
  for (size_t k = 0; k <= m; ++k) {
    running = std::max(running, innerT[k]);
    rank[k] = size_t(std::lower_bound(rimArc.begin(), rimArc.end(), running) - rimArc.begin());
    rank[k] = std::min(rank[k], n);
  }
  rank[m + 1] = n;
  std::vector<size_t> lo(m + 1), hi(m + 1), offset(m + 2, 0);
  for (size_t k = 0; k <= m; ++k) {
    lo[k] = k == 0 ? 0 : rank[k] > size_t(corridor) ? rank[k] - size_t(corridor) : 0;
    hi[k] = k == m ? n : std::min(n, rank[k + 1] + size_t(corridor));
    offset[k + 1] = offset[k] + (hi[k] - lo[k] + 1);
  }
  constexpr double kInfinity = 1e300;
  std::vector<double> cost(offset[m + 1], kInfinity);
  std::vector<uint8_t> cameByRim(offset[m + 1], 0);
  auto R = [&](size_t r) { return closed ? rim[r % n] : rim[r]; };
  auto I = [&](size_t k) { return closed ? inner[k % m] : inner[k]; };
  auto rung = [&](size_t r, size_t k) {
    Vec2d a = R(r), b = I(k);
    return std::hypot(a.x - b.x, a.y - b.y);
  };
  for (size_t k = 0; k <= m; ++k)
    for (size_t r = lo[k]; r <= hi[k]; ++r) {
      double best = k == 0 && r == 0 ? 0.0 : kInfinity;
      uint8_t byRim = 0;
      if (r > lo[k]) {
        double before = cost[offset[k] + (r - 1 - lo[k])];
        if (before < kInfinity && !(cross(R(r - 1), R(r), I(k)) > kMinDoubleArea))
          before = foldPenalty > 0.0 ? before + foldPenalty : kInfinity;
        if (before < best) {
          best = before;
          byRim = 1;
        }
      }
      if (k > 0 && r >= lo[k - 1] && r <= hi[k - 1]) {
        double before = cost[offset[k - 1] + (r - lo[k - 1])];
        if (before < kInfinity && !(cross(I(k), I(k - 1), R(r)) > kMinDoubleArea))
          before = foldPenalty > 0.0 ? before + foldPenalty : kInfinity;
        if (before < best) {
          best = before;
          byRim = 0;
        }
      }
      if (best < kInfinity) {
        cost[offset[k] + (r - lo[k])] = best + rung(r, k);
        cameByRim[offset[k] + (r - lo[k])] = byRim;
      }
    }
  std::vector<uint8_t> moves;
  if (cost[offset[m] + (n - lo[m])] >= kInfinity)
    return moves;
  for (size_t r = n, k = m; r > 0 || k > 0;) {
    uint8_t byRim = cameByRim[offset[k] + (r - lo[k])];
    moves.push_back(byRim);
    if (byRim)
      --r;
    else
      --k;
  }
  std::reverse(moves.begin(), moves.end());
  return moves;
}

// The last resort when no corridor holds a valid path: merge in arc-length order, taking the
// other step where the preferred one is invalid, and counting triangles that are invalid either
// way in `folded`.
std::vector<uint8_t> zipBandGreedy(const std::vector<Vec2d>& rim, const std::vector<double>& rimArc,
                                   const std::vector<Vec2d>& inner,
                                   const std::vector<double>& innerT, size_t& folded) {
  const size_t n = rim.size(), m = inner.size();
  std::vector<uint8_t> moves;
  moves.reserve(n + m);
  for (size_t r = 0, k = 0; r < n || k < m;) {
    Vec2d ra = rim[r % n], rb = rim[(r + 1) % n], ia = inner[k % m], ib = inner[(k + 1) % m];
    bool canRim = r < n, canInner = k < m;
    bool okRim = canRim && cross(ra, rb, ia) > kMinDoubleArea;
    bool okInner = canInner && cross(ib, ia, ra) > kMinDoubleArea;
    bool preferRim = canRim && (!canInner || rimArc[r + 1] <= innerT[k + 1]);
    bool takeRim = preferRim ? (okRim || !okInner) : (canRim && okRim && !okInner);
    if (takeRim ? !okRim : !okInner)
      folded++;
    moves.push_back(takeRim);
    if (takeRim)
      ++r;
    else
      ++k;
  }
  return moves;
}

// True when segment ab properly crosses or touches a rim edge other than those ending at rim
// vertices `skipA` and `skipB` (the chord's own ends).
bool chordCrossesRim(const RimLocator& locator, Vec2d a, Vec2d b, uint32_t skipA, uint32_t skipB) {
  const std::vector<Vec2d>& pts = *locator.loop;
  const uint32_t n = uint32_t(pts.size());
  int x0 = std::clamp(int(std::min(a.x, b.x) / locator.bucketSize), 0, locator.bucketsX - 1);
  int x1 = std::clamp(int(std::max(a.x, b.x) / locator.bucketSize), 0, locator.bucketsX - 1);
  int y0 = std::clamp(int(std::min(a.y, b.y) / locator.bucketSize), 0, locator.bucketsY - 1);
  int y1 = std::clamp(int(std::max(a.y, b.y) / locator.bucketSize), 0, locator.bucketsY - 1);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      size_t bucket = size_t(x) + size_t(locator.bucketsX) * size_t(y);
      for (uint32_t e = locator.offsets[bucket]; e < locator.offsets[bucket + 1]; ++e) {
        uint32_t r = locator.edges[e], s = (r + 1) % n;
        if (r == skipA || s == skipA || r == skipB || s == skipB)
          continue;
        Vec2d c = pts[r], d = pts[s];
        double d1 = cross(a, b, c), d2 = cross(a, b, d), d3 = cross(c, d, a), d4 = cross(c, d, b);
        if ((d1 > 0.0) != (d2 > 0.0) && (d3 > 0.0) != (d4 > 0.0))
          return true;
        // Touching counts too: an end of one segment on the other.
        auto within = [](Vec2d p, Vec2d q0, Vec2d q1) {
          return std::min(q0.x, q1.x) <= p.x && p.x <= std::max(q0.x, q1.x) &&
                 std::min(q0.y, q1.y) <= p.y && p.y <= std::max(q0.y, q1.y);
        };
        if ((d1 == 0.0 && within(c, a, b)) || (d2 == 0.0 && within(d, a, b)) ||
            (d3 == 0.0 && within(a, c, d)) || (d4 == 0.0 && within(b, c, d)))
          return true;
      }
    }
  return false;
}

// used[i] |= keep[i] and used[i + 1] |= keep[i] for the cellsX cells of one row: the pixels
// that are corners of its kept cells (keep holds 0 / 1). `used` has cellsX + 1 entries and does
// not overlap keep, so both loops vectorise.
GS_AVX2_CLONE void orCellRow(const uint8_t* __restrict keep, int cellsX, uint8_t* __restrict used) {
  for (int i = 0; i < cellsX; ++i)
    used[i] |= keep[i];
  for (int i = 0; i < cellsX; ++i)
    used[i + 1] |= keep[i];
}

// Even-odd point-in-polygon test.
bool insidePolygon(const std::vector<Vec2d>& polygon, Vec2d p) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    Vec2d a = polygon[i], b = polygon[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y))
      inside = !inside;
  }
  return inside;
}

size_t countEdgeLoops(std::vector<std::pair<uint32_t, uint32_t>> boundary);

// dst[i] = src[i] for i in [0, count), from all threads.
template <typename T>
void copyParallel(const T* src, size_t count, T* dst) {
  parallelForChunks(count, size_t(1) << 16, 0, [&](size_t begin, size_t end) {
    std::copy(src + begin, src + end, dst + begin);
  });
}

} // namespace

UvRect defaultUvRect(PanelSide side) {
  UvRect rect;
  if (side == PanelSide::Front) {
    rect.min = {0.0f, 0.0f};
    rect.max = {0.5f, 1.0f};
  } else {
    rect.min = {0.5f, 0.0f};
    rect.max = {1.0f, 1.0f};
    rect.mirrorU = true;
  }
  return rect;
}

std::vector<glm::vec3> sampleRimPiece(const Polyline2& piece, const std::vector<float>& z,
                                      float spacing, float tolerance) {
  size_t m = piece.size();
  std::vector<glm::vec3> out;
  if (m == 0 || z.size() != m)
    return out;
  // Walk from the lexicographically smaller end so that both directions give the same vertices.
  bool reverse = lexLess(piece.back(), piece.front());
  std::vector<glm::vec2> pts(piece.begin(), piece.end());
  std::vector<float> zs(z.begin(), z.end());
  if (reverse) {
    std::reverse(pts.begin(), pts.end());
    std::reverse(zs.begin(), zs.end());
  }
  if (m == 1) {
    out.push_back(glm::vec3(pts[0], zs[0]));
    return out;
  }
  std::vector<double> arc(m, 0.0);
  for (size_t k = 1; k < m; ++k)
    arc[k] = arc[k - 1] + double(glm::distance(pts[k - 1], pts[k]));
  double length = arc[m - 1];
  size_t n = 1;
  if (spacing > 0.0f)
    n = size_t(std::max(1.0, std::min(std::round(length / double(spacing)), 1e7)));

  out.push_back(glm::vec3(pts[0], zs[0]));
  size_t segment = 0; // the segment [segment, segment + 1] holding the current target
  size_t inside = 1;  // first polyline point past the previous sample
  glm::vec2 previous = pts[0];
  for (size_t q = 1; q <= n; ++q) {
    double target = q == n ? length : length * double(q) / double(n);
    glm::vec3 sample;
    if (q == n) {
      sample = glm::vec3(pts[m - 1], zs[m - 1]);
    } else {
      while (segment + 2 < m && arc[segment + 1] <= target)
        ++segment;
      double span = arc[segment + 1] - arc[segment];
      float t = span > 0.0 ? float((target - arc[segment]) / span) : 0.0f;
      sample = glm::vec3(glm::mix(pts[segment], pts[segment + 1], t),
                         zs[segment] + t * (zs[segment + 1] - zs[segment]));
    }
    // Polyline points strictly between the previous sample and this one.
    size_t stop = inside;
    while (stop < m && arc[stop] < target)
      ++stop;
    refineChord(pts, zs, inside - 1, stop, previous, glm::vec2(sample), tolerance, out);
    out.push_back(sample);
    previous = glm::vec2(sample);
    inside = stop;
    while (inside < m && arc[inside] <= target)
      ++inside;
    inside = std::max<size_t>(inside, 1);
  }
  if (reverse)
    std::reverse(out.begin(), out.end());
  return out;
}

PanelMesh buildPanelMesh(const PixelGrid& grid, const Image& depth, const PanelRim& rim,
                         const PanelMeshOptions& options) {
  PanelMesh result;
  buildPanelMesh(grid, depth, rim, options, result);
  return result;
}

void buildPanelMesh(const PixelGrid& grid, const Image& depth, const PanelRim& rim,
                    const PanelMeshOptions& options, PanelMesh& result) {
  validateRim(grid, depth, rim, options);
  const int width = grid.width, height = grid.height;
  const int cellsX = width - 1, cellsY = height - 1;
  const float spacing = options.rimSpacing > 0.0f ? options.rimSpacing : grid.pixel;
  const float tolerance = options.rimTolerance * spacing;
  const unsigned threads = options.threads;

  // 1. The rim-vertex loop, piece by piece; each piece's end breakpoint is the next one's first
  // vertex.
  std::vector<RimPiece> pieces = rim.pieces;
  if (pieces.empty())
    pieces.push_back({0, RimKind::Open});
  std::vector<glm::vec3> rimLoop;
  std::vector<size_t> pieceFirst(pieces.size());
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
    pieceFirst[k] = rimLoop.size();
    rimLoop.insert(rimLoop.end(), samples.begin(), samples.end() - 1);
  }
  const size_t rimCount = rimLoop.size();
  if (rimCount < 3)
    throw InputError("panel mesh: the rim gives " + std::to_string(rimCount) +
                     " rim vertices at spacing " + std::to_string(spacing) + " m; need 3");
  std::vector<uint8_t> rimSeam(rimCount, 0);
  for (size_t k = 0; k < pieces.size(); ++k) {
    if (pieces[k].kind != RimKind::Seam)
      continue;
    size_t last = k + 1 < pieces.size() ? pieceFirst[k + 1] : rimCount;
    for (size_t v = pieceFirst[k]; v <= last; ++v)
      rimSeam[v % rimCount] = 1;
  }
  std::vector<Vec2d> rimPx(rimCount); // pixel coordinates
  for (size_t r = 0; r < rimCount; ++r) {
    glm::vec2 q = grid.toPixel(glm::vec2(rimLoop[r]));
    rimPx[r] = {double(q.x), double(q.y)};
  }

  // 2. Cells near the rim: a cell (the square between pixel centres (i, j) and (i + 1, j + 1))
  // within rimMargin pixels of a rim edge is blocked.
  const size_t cellCount = size_t(cellsX) * size_t(cellsY);
  auto cellIndex = [cellsX](int i, int j) { return size_t(i) + size_t(cellsX) * size_t(j); };
  std::vector<uint8_t> keep(cellCount, 0);
  constexpr uint8_t kBlocked = 2, kKept = 1;
  const double margin = options.rimMargin;
  for (size_t r = 0; r < rimCount; ++r) {
    Vec2d a = rimPx[r], b = rimPx[(r + 1) % rimCount];
    int i0 = std::max(0, int(std::floor(std::min(a.x, b.x) - margin)));
    int i1 = std::min(cellsX - 1, int(std::floor(std::max(a.x, b.x) + margin)));
    int j0 = std::max(0, int(std::floor(std::min(a.y, b.y) - margin)));
    int j1 = std::min(cellsY - 1, int(std::floor(std::max(a.y, b.y) + margin)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        uint8_t& c = keep[cellIndex(i, j)];
        if (c != kBlocked && segmentSquareDistance2(a, b, i, j) <= margin * margin)
          c = kBlocked;
      }
  }

  // 3. Cells whose centre is inside the rim polygon: even-odd spans on each row of centres,
  // from the rim edges' crossings bucketed by row.
  std::vector<uint32_t> rowStart(size_t(cellsY) + 1, 0);
  auto crossingRows = [&](size_t r, int& j0, int& j1) {
    Vec2d a = rimPx[r], b = rimPx[(r + 1) % rimCount];
    double lo = std::min(a.y, b.y), hi = std::max(a.y, b.y);
    // Row j's centres are at y = j + 0.5; an edge covers [lo, hi).
    j0 = std::max(0, int(std::ceil(lo - 0.5)));
    j1 = std::min(cellsY - 1, int(std::ceil(hi - 0.5)) - 1);
  };
  for (size_t r = 0; r < rimCount; ++r) {
    int j0, j1;
    crossingRows(r, j0, j1);
    for (int j = j0; j <= j1; ++j)
      rowStart[size_t(j) + 1]++;
  }
  std::partial_sum(rowStart.begin(), rowStart.end(), rowStart.begin());
  std::vector<double> crossings(rowStart.back());
  {
    std::vector<uint32_t> fill(rowStart.begin(), rowStart.end() - 1);
    for (size_t r = 0; r < rimCount; ++r) {
      int j0, j1;
      crossingRows(r, j0, j1);
      Vec2d a = rimPx[r], b = rimPx[(r + 1) % rimCount];
      for (int j = j0; j <= j1; ++j) {
        double y = j + 0.5, t = (y - a.y) / (b.y - a.y);
        crossings[fill[size_t(j)]++] = a.x + t * (b.x - a.x);
      }
    }
  }
  parallelFor(size_t(cellsY), 16, threads, [&](size_t j) {
    double* begin = crossings.data() + rowStart[j];
    double* end = crossings.data() + rowStart[j + 1];
    std::sort(begin, end);
    for (double* c = begin; c + 1 < end; c += 2) {
      int i0 = std::max(0, int(std::floor(c[0] - 0.5)) + 1);
      int i1 = std::min(cellsX - 1, int(std::ceil(c[1] - 0.5)) - 1);
      for (int i = i0; i <= i1; ++i) {
        uint8_t& cell = keep[cellIndex(i, int(j))];
        if (cell == 0)
          cell = kKept;
      }
    }
  });
  parallelFor(cellCount, 1 << 16, threads, [&](size_t c) { keep[c] = keep[c] == kKept; });

  // 4. Separate cells that touch only at a corner, so that the kept cells' boundary passes each
  // vertex once.
  auto kept = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < cellsX && j < cellsY && keep[cellIndex(i, j)];
  };
  // keep holds 0 / 1 here. Four cells meet at a corner only when c00 != c10, c01 != c11 and
  // c00 != c01 (then c11 = c00): each row of corners is first tested for that without branches,
  // and only a row that has one is scanned in order. The test reads the row's state after the
  // rows before it were scanned, so this is the plain scan's result, change for change.
  for (bool changed = true; changed;) {
    changed = false;
    for (int j = 1; j < cellsY; ++j) {
      uint8_t* r0 = keep.data() + cellIndex(0, j - 1);
      uint8_t* r1 = keep.data() + cellIndex(0, j);
      uint8_t any = 0;
      for (int i = 1; i < cellsX; ++i)
        any |= uint8_t((r0[i - 1] ^ r0[i]) & (r1[i - 1] ^ r1[i]) & (r0[i - 1] ^ r1[i - 1]));
      if (!any)
        continue;
      for (int i = 1; i < cellsX; ++i) {
        bool c00 = r0[i - 1], c10 = r0[i];
        bool c01 = r1[i - 1], c11 = r1[i];
        if (c00 && c11 && !c10 && !c01) {
          r1[i] = 0;
          changed = true;
        } else if (c10 && c01 && !c00 && !c11) {
          r1[i - 1] = 0;
          changed = true;
        }
      }
    }
  }

  // 5. Boundary loops of the kept cells, counter-clockwise around them: next[v] is the end of
  // the boundary edge leaving pixel v (unique once no cells touch at a corner only).
  const size_t pixelCount = grid.pixelCount();
  std::vector<uint32_t> next;
  resizeHuge(next, pixelCount);
  auto vertexId = [width](int i, int j) { return uint32_t(i + width * j); };
  auto traceBoundary = [&] {
    std::fill(next.begin(), next.end(), kNone);
    // Rows of keep (0 / 1) with all-zero rows past the grid, so that only the row's ends need a
    // bounds test; a cell with all four neighbours kept has no boundary edge.
    const std::vector<uint8_t> none(size_t(cellsX), 0);
    parallelFor(size_t(cellsY), 16, threads, [&](size_t jj) {
      int j = int(jj);
      const uint8_t* row = keep.data() + cellIndex(0, j);
      const uint8_t* below = j > 0 ? row - cellsX : none.data();
      const uint8_t* above = j + 1 < cellsY ? row + cellsX : none.data();
      for (int i = 0; i < cellsX; ++i) {
        // Most cells are deep inside: eight in a row whose neighbours are all kept are skipped
        // at once (keep bytes are 0 or 1, so an AND of the five words is all ones only then).
        if (i > 0 && i + 9 <= cellsX) {
          uint64_t w[5];
          std::memcpy(&w[0], row + i - 1, 8);
          std::memcpy(&w[1], row + i, 8);
          std::memcpy(&w[2], row + i + 1, 8);
          std::memcpy(&w[3], below + i, 8);
          std::memcpy(&w[4], above + i, 8);
          if ((w[0] & w[1] & w[2] & w[3] & w[4]) == 0x0101010101010101ull) {
            i += 7;
            continue;
          }
        }
        if (!row[i])
          continue;
        const bool left = i > 0 && row[i - 1], right = i + 1 < cellsX && row[i + 1];
        if (below[i] && above[i] && left && right)
          continue;
        if (!below[i])
          next[vertexId(i, j)] = vertexId(i + 1, j);
        if (!right)
          next[vertexId(i + 1, j)] = vertexId(i + 1, j + 1);
        if (!above[i])
          next[vertexId(i + 1, j + 1)] = vertexId(i, j + 1);
        if (!left)
          next[vertexId(i, j + 1)] = vertexId(i, j);
      }
    });
  };
  struct Loop {
    uint32_t start = 0;
    double area = 0.0; // twice the signed area, pixels^2
  };
  auto findLoops = [&] {
    std::vector<Loop> loops;
    std::vector<uint8_t> seen(pixelCount, 0);
    for (uint32_t v = 0; v < pixelCount; ++v) {
      if (next[v] == kNone || seen[v])
        continue;
      Loop loop{v, 0.0};
      uint32_t u = v;
      do {
        seen[u] = 1;
        uint32_t w = next[u];
        double ux = u % uint32_t(width), uy = u / uint32_t(width);
        double wx = w % uint32_t(width), wy = w / uint32_t(width);
        loop.area += ux * wy - wx * uy;
        u = w;
      } while (u != v);
      loops.push_back(loop);
    }
    return loops;
  };
  traceBoundary();
  std::vector<Loop> loops = findLoops();
  result.side = options.side;
  result.stats = {};
  {
    size_t outer = 0;
    const Loop* largest = nullptr;
    for (const Loop& loop : loops)
      if (loop.area > 0.0) {
        ++outer;
        if (!largest || loop.area > largest->area)
          largest = &loop;
      }
    if (!largest)
      throw InputError("panel mesh: no grid cell lies inside the rim at " +
                       std::to_string(options.rimMargin) + " pixels from it (pixel " +
                       std::to_string(grid.pixel) + " m); the outline is too small or thin");
    if (outer > 1) {
      // Keep only the component of the largest loop: flood the kept cells from the cell on the
      // inner side of its first edge.
      result.stats.droppedComponents = outer - 1;
      uint32_t v = largest->start, w = next[v];
      int vi = int(v % uint32_t(width)), vj = int(v / uint32_t(width));
      int wi = int(w % uint32_t(width)), wj = int(w / uint32_t(width));
      int ci = wi > vi ? vi : wj > vj ? vi - 1 : wi < vi ? vi - 1 : vi;
      int cj = wi > vi ? vj : wj > vj ? vj : wi < vi ? vj - 1 : vj - 1;
      std::vector<uint32_t> stack{uint32_t(cellIndex(ci, cj))};
      std::vector<uint8_t> reached(cellCount, 0);
      reached[stack.back()] = 1;
      while (!stack.empty()) {
        uint32_t c = stack.back();
        stack.pop_back();
        int i = int(c % uint32_t(cellsX)), j = int(c / uint32_t(cellsX));
        const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
        for (int d = 0; d < 4; ++d) {
          int a = i + di[d], b = j + dj[d];
          if (kept(a, b) && !reached[cellIndex(a, b)]) {
            reached[cellIndex(a, b)] = 1;
            stack.push_back(uint32_t(cellIndex(a, b)));
          }
        }
      }
      size_t before = std::count(keep.begin(), keep.end(), uint8_t(1));
      keep.swap(reached);
      result.stats.droppedCells = before - std::count(keep.begin(), keep.end(), uint8_t(1));
      traceBoundary();
      loops = findLoops();
    }
  }
  uint32_t innerStart = kNone;
  for (const Loop& loop : loops) {
    if (loop.area > 0.0)
      innerStart = loop.start;
    else
      result.stats.holes++;
  }

  // 6. Vertex numbering: a pixel centre is a vertex when a kept cell has it as a corner. Counts
  // per row, a prefix sum over rows, then indices in row-major order.
  // Every entry is written below (kNone where unused), row by row.
  std::vector<uint32_t> vertexIndex;
  resizeHuge(vertexIndex, pixelCount);
  std::vector<uint32_t> rowVertices(size_t(height) + 1, 0), rowCells(size_t(cellsY) + 1, 0);
  // used[i] = 1 when pixel (i, j) is a corner of a kept cell: cells (i - 1, i) of rows j - 1 and
  // j, OR-ed as whole rows of keep's 0 / 1 bytes (branch-free, where a per-pixel test of the
  // four cells with bounds checks would cost more than the rest of the numbering).
  auto usedRow = [&](int j, uint8_t* __restrict used) {
    std::fill(used, used + width, uint8_t(0));
    for (int r = j - 1; r <= j; ++r) {
      if (r < 0 || r >= cellsY)
        continue;
      orCellRow(keep.data() + cellIndex(0, r), cellsX, used);
    }
  };
  parallelForChunks(size_t(height), 16, threads, [&](size_t begin, size_t end) {
    std::vector<uint8_t> used(static_cast<size_t>(width));
    for (size_t jj = begin; jj < end; ++jj) {
      int j = int(jj);
      usedRow(j, used.data());
      uint32_t count = 0, cells = 0;
      for (int i = 0; i < width; ++i)
        count += used[size_t(i)];
      rowVertices[jj + 1] = count;
      if (j < cellsY) {
        for (int i = 0; i < cellsX; ++i)
          cells += keep[cellIndex(i, j)];
        rowCells[jj + 1] = cells;
      }
    }
  });
  std::partial_sum(rowVertices.begin(), rowVertices.end(), rowVertices.begin());
  std::partial_sum(rowCells.begin(), rowCells.end(), rowCells.begin());
  const size_t gridVertices = rowVertices.back(), gridCells = rowCells.back();
  result.stats.gridCells = gridCells;

  TriangleMesh& mesh = result.mesh;
  resizeHuge(mesh.positions, gridVertices + rimCount);
  resizeHuge(result.uvs, gridVertices + rimCount);
  // The cut parts' and the band's triangles, in order, are gathered here first, so that the
  // index array is allocated once at its final size (the grid's triangles come first in it).
  std::vector<uint32_t> bandIndices;

  // UVs from the sketch plane, the rim's (or the given) bounding box onto the UV rectangle.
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
  auto uvOf = [&](glm::vec2 p) {
    glm::vec2 t = (p - boxMin) / boxSize;
    if (uvRect.mirrorU)
      t.x = 1.0f - t.x;
    return uvRect.min + t * (uvRect.max - uvRect.min);
  };

  // A pixel centre's x and its uv's u depend on its column only, y and v on its row only (the
  // vec2 operations are per component), so they are computed once per column and per row.
  std::vector<glm::vec2> columnXU(static_cast<size_t>(width));
  for (int i = 0; i < width; ++i) {
    const glm::vec2 p = grid.centre(i, 0);
    columnXU[size_t(i)] = {p.x, uvOf(p).x};
  }
  parallelForChunks(size_t(height), 16, threads, [&](size_t begin, size_t end) {
    std::vector<uint8_t> used(static_cast<size_t>(width));
    for (size_t jj = begin; jj < end; ++jj) {
      int j = int(jj);
      usedRow(j, used.data());
      uint32_t index = rowVertices[jj];
      const glm::vec2 rowCentre = grid.centre(0, j);
      const float y = rowCentre.y, v = uvOf(rowCentre).y;
      const float* rowDepth = depth.values.data() + grid.index(0, j);
      uint32_t* rowIndex = vertexIndex.data() + grid.index(0, j);
      for (int i = 0; i < width; ++i) {
        if (!used[size_t(i)]) {
          rowIndex[i] = kNone;
          continue;
        }
        rowIndex[i] = index;
        const glm::vec2 xu = columnXU[size_t(i)];
        mesh.positions[index] = glm::vec3(xu.x, y, rowDepth[i]);
        result.uvs[index] = glm::vec2(xu.y, v);
        ++index;
      }
    }
  });
  for (size_t r = 0; r < rimCount; ++r) {
    mesh.positions[gridVertices + r] = rimLoop[r];
    result.uvs[gridVertices + r] = uvOf(glm::vec2(rimLoop[r]));
  }

  // 7. The band. The inner loop (kept cells' boundary, counter-clockwise) and the rim loop are
  // merged in the order of arc length along the rim: each inner vertex gets the arc length of its
  // closest rim point. Each step adds the triangle over the next rim edge or over the next inner
  // edge, whichever comes first along the rim; when that triangle would be flipped or degenerate
  // the other one is taken.
  std::vector<uint32_t> inner;
  for (uint32_t v = innerStart;;) {
    inner.push_back(v);
    v = next[v];
    if (v == innerStart)
      break;
  }
  const size_t innerCount = inner.size();
  RimLocator locator;
  locator.build(rimPx, width, height);
  const double rimLength = locator.arc[rimCount];
  auto innerPx = [&](size_t k) {
    uint32_t v = inner[k % innerCount];
    return Vec2d{double(v % uint32_t(width)), double(v / uint32_t(width))};
  };
  std::vector<double> innerArc(innerCount);
  parallelFor(innerCount, 256, threads,
              [&](size_t k) { innerArc[k] = locator.closestArc(innerPx(k)); });
  // Rotate the rim to start at the rim vertex nearest inner vertex 0, and the inner loop to
  // start at the inner vertex nearest that one, so that the start lies on the band and not on a
  // thin part of the outline; then unwrap the inner arc lengths from there.
  size_t rimFirst = 0, first = 0;
  {
    double best = 1e300;
    Vec2d p = innerPx(0);
    for (size_t rr = 0; rr < rimCount; ++rr) {
      double d = std::hypot(p.x - rimPx[rr].x, p.y - rimPx[rr].y);
      if (d < best)
        best = d, rimFirst = rr;
    }
    best = 1e300;
    for (size_t kk = 0; kk < innerCount; ++kk) {
      Vec2d q = innerPx(kk);
      double d = std::hypot(q.x - rimPx[rimFirst].x, q.y - rimPx[rimFirst].y);
      if (d < best)
        best = d, first = kk;
    }
  }
  const double arcFirst = locator.arc[rimFirst];
  auto wrap = [rimLength](double t) {
    while (t > 0.5 * rimLength)
      t -= rimLength;
    while (t <= -0.5 * rimLength)
      t += rimLength;
    return t;
  };
  std::vector<double> innerT(innerCount + 1);
  innerT[0] = wrap(innerArc[first] - arcFirst);
  for (size_t kk = 1; kk <= innerCount; ++kk)
    innerT[kk] = innerT[kk - 1] + wrap(innerArc[(first + kk) % innerCount] -
                                       innerArc[(first + kk - 1) % innerCount]);
  std::vector<Vec2d> innerLoop(innerCount);
  for (size_t kk = 0; kk < innerCount; ++kk)
    innerLoop[kk] = innerPx((first + kk) % innerCount);
  // The rotated rim: rimPx[rimOrder[i]], arc length rimArc[i] from the start (rimArc[n] = L).
  std::vector<uint32_t> rimOrder(rimCount);
  std::vector<double> rimArc(rimCount + 1);
  for (size_t i = 0; i < rimCount; ++i) {
    rimOrder[i] = uint32_t((rimFirst + i) % rimCount);
    double t = locator.arc[rimOrder[i]] - arcFirst;
    rimArc[i] = t < 0.0 ? t + rimLength : t;
  }
  rimArc[0] = 0.0;
  rimArc[rimCount] = rimLength;

  // Thin parts of the outline (straps, tips) that no kept cell reaches show up as a long run of
  // rim vertices between two neighbouring inner vertices. Zipping would fan them all from one
  // inner vertex, which folds where the part bends, so each such run is cut off by a chord
  // across its base and triangulated on its own by zipping its two sides together (the same
  // least-rung-length path); the chord then stands in for the run in the band's zip.
  std::vector<uint8_t> cutAway(rimCount, 0);
  {
    std::vector<size_t> rank(innerCount + 1);
    double running = -1e300;
    for (size_t kk = 0; kk <= innerCount; ++kk) {
      running = std::max(running, innerT[kk]);
      rank[kk] = std::min<size_t>(
          rimCount,
          size_t(std::lower_bound(rimArc.begin(), rimArc.end(), running) - rimArc.begin()));
    }
    auto R = [&](size_t i) { return rimPx[rimOrder[i % rimCount]]; };
    std::vector<Vec2d> piece;
    auto tryCut = [&](size_t kk, size_t ia, size_t ib) {
      // Rim vertices (nearly) on the chord would leave slivers in the cut part: move the chord's
      // ends past them.
      auto nearChord = [&](size_t i) { return pointSegmentDistance2(R(i), R(ia), R(ib)) < 0.0625; };
      while (ib > ia + 3 && nearChord(ia + 1))
        ++ia;
      while (ib > ia + 3 && nearChord(ib - 1))
        --ib;
      Vec2d a = R(ia), b = R(ib);
      double chord = std::hypot(b.x - a.x, b.y - a.y);
      if (rimArc[ib] - rimArc[ia] < 3.0 * chord + 4.0)
        return false;
      if (chordCrossesRim(locator, a, b, rimOrder[ia], rimOrder[ib % rimCount]))
        return false;
      // The cut part must not hold nearby grid vertices.
      piece.clear();
      for (size_t i = ia; i <= ib; ++i)
        piece.push_back(R(i));
      bool clear = true;
      for (size_t d = 0; d < 33 && clear; ++d) {
        Vec2d q = innerLoop[(kk + 2 * innerCount - 16 + d) % innerCount];
        clear = !insidePolygon(piece, q) && pointSegmentDistance2(q, a, b) > 1e-4;
      }
      if (!clear)
        return false;
      // Both sides of the part, from the chord to the point halfway along it, zipped together.
      size_t tip = ia + 1;
      double half = 0.5 * (rimArc[ia] + rimArc[ib]);
      while (tip + 1 < ib && rimArc[tip + 1] <= half)
        ++tip;
      std::vector<Vec2d> sideA(piece.begin(), piece.begin() + (tip - ia) + 1);
      std::vector<Vec2d> sideB(piece.rbegin(), piece.rend() - (tip - ia) - 1);
      std::vector<double> arcA, arcB;
      for (size_t i = ia; i <= tip; ++i)
        arcA.push_back(rimArc[i] - rimArc[ia]);
      for (size_t i = ib; i > tip; --i)
        arcB.push_back(rimArc[ib] - rimArc[i]);
      std::vector<uint8_t> steps;
      for (int corridor : {8, 32})
        if (steps.empty())
          steps = zipBand(sideA, arcA, sideB, arcB, corridor, false);
      if (steps.empty())
        return false;
      size_t ra = 0, kb = 0;
      auto vertexA = [&](size_t i) {
        return uint32_t(gridVertices + rimOrder[(ia + i) % rimCount]);
      };
      auto vertexB = [&](size_t j) {
        return uint32_t(gridVertices + rimOrder[(ib - j) % rimCount]);
      };
      for (uint8_t stepA : steps) {
        if (stepA) {
          bandIndices.insert(bandIndices.end(), {vertexA(ra), vertexA(ra + 1), vertexB(kb)});
          ++ra;
        } else {
          bandIndices.insert(bandIndices.end(), {vertexB(kb + 1), vertexB(kb), vertexA(ra)});
          ++kb;
        }
      }
      result.stats.cutTriangles += steps.size();
      for (size_t i = ia + 1; i < ib; ++i)
        cutAway[i] = 1;
      return true;
    };
    for (size_t kk = 0; kk < innerCount; ++kk) {
      if (rank[kk] == 0 || rank[kk + 1] <= rank[kk] + 2)
        continue;
      // The chord goes across the part's base; where grid vertices poke into the part, it is
      // moved a few rim vertices out along both sides.
      for (size_t shift : {0, 1, 2, 4, 8}) {
        if (rank[kk + 1] < rank[kk] + 2 * shift + 4)
          break;
        if (tryCut(kk, rank[kk] - 1 + shift, rank[kk + 1] - shift))
          break;
      }
    }
  }
  std::vector<Vec2d> zipRim;
  std::vector<double> zipArc;
  std::vector<uint32_t> zipVertex;
  for (size_t i = 0; i < rimCount; ++i)
    if (!cutAway[i]) {
      zipRim.push_back(rimPx[rimOrder[i]]);
      zipArc.push_back(rimArc[i]);
      zipVertex.push_back(uint32_t(gridVertices + rimOrder[i]));
    }
  zipArc.push_back(rimLength);
  const size_t zipCount = zipRim.size();

  std::vector<uint8_t> moves;
  for (int corridor : {8, 32, 128}) {
    moves = zipBand(zipRim, zipArc, innerLoop, innerT, corridor);
    if (!moves.empty())
      break;
  }
  if (moves.empty()) {
    // No valid path: the one with the fewest flipped triangles (each costs more than any path's
    // length), which are counted.
    moves = zipBand(zipRim, zipArc, innerLoop, innerT, 32, true, 1e9);
    size_t rr = 0, kk = 0;
    for (uint8_t rimStep : moves) {
      bool valid = (rimStep ? cross(zipRim[rr % zipCount], zipRim[(rr + 1) % zipCount],
                                    innerLoop[kk % innerCount]) > kMinDoubleArea
                            : cross(innerLoop[(kk + 1) % innerCount], innerLoop[kk % innerCount],
                                    zipRim[rr % zipCount]) > kMinDoubleArea);
      result.stats.foldedTriangles += !valid;
      rimStep ? ++rr : ++kk;
    }
  }
  if (moves.empty())
    moves = zipBandGreedy(zipRim, zipArc, innerLoop, innerT, result.stats.foldedTriangles);
  bandIndices.reserve(bandIndices.size() + 3 * moves.size());
  auto innerMesh = [&](size_t kk) { return vertexIndex[inner[(first + kk) % innerCount]]; };
  size_t r = 0, k = 0;
  for (uint8_t rimStep : moves) {
    uint32_t rimA = zipVertex[r % zipCount];
    if (rimStep) {
      bandIndices.insert(bandIndices.end(), {rimA, zipVertex[(r + 1) % zipCount], innerMesh(k)});
      ++r;
    } else {
      bandIndices.insert(bandIndices.end(), {innerMesh(k + 1), innerMesh(k), rimA});
      ++k;
    }
  }
  result.stats.bandTriangles += moves.size();

  // The grid's triangles, then the band's. Each cell is split along its diagonal from (i, j) to
  // (i + 1, j + 1), counter-clockwise for the front; the back swaps each triangle's last two
  // corners.
  const bool back = options.side == PanelSide::Back;
  resizeHuge(mesh.indices, gridCells * 6 + bandIndices.size());
  parallelFor(size_t(cellsY), 16, threads, [&](size_t jj) {
    int j = int(jj);
    uint32_t* out = mesh.indices.data() + size_t(rowCells[jj]) * 6;
    const uint8_t* keepRow = keep.data() + cellIndex(0, j);
    const uint32_t* below = vertexIndex.data() + grid.index(0, j);
    const uint32_t* above = vertexIndex.data() + grid.index(0, j + 1);
    for (int i = 0; i < cellsX; ++i) {
      if (!keepRow[i])
        continue;
      uint32_t v00 = below[i], v10 = below[i + 1], v01 = above[i], v11 = above[i + 1];
      if (back) {
        out[0] = v00, out[1] = v11, out[2] = v10;
        out[3] = v00, out[4] = v01, out[5] = v11;
      } else {
        out[0] = v00, out[1] = v10, out[2] = v11;
        out[3] = v00, out[4] = v11, out[5] = v01;
      }
      out += 6;
    }
  });
  {
    uint32_t* out = mesh.indices.data() + gridCells * 6;
    for (size_t t = 0; t < bandIndices.size(); t += 3) {
      out[t] = bandIndices[t];
      out[t + 1] = bandIndices[back ? t + 2 : t + 1];
      out[t + 2] = bandIndices[back ? t + 1 : t + 2];
    }
  }
  result.rimVertices.resize(rimCount);
  std::iota(result.rimVertices.begin(), result.rimVertices.end(), uint32_t(gridVertices));
  result.rimSeam.assign(rimSeam.begin(), rimSeam.end());
}

StitchedGarment stitchPanels(const PanelMesh& front, const PanelMesh& back) {
  StitchedGarment garment;
  stitchPanels(front, back, garment);
  return garment;
}

void weldSeams(const PanelMesh& front, const PanelMesh& back, SeamWeld& weld) {
  const size_t frontCount = front.mesh.positions.size(), backCount = back.mesh.positions.size();
  auto key = [](glm::vec3 p) {
    uint32_t x, y;
    std::memcpy(&x, &p.x, 4);
    std::memcpy(&y, &p.y, 4);
    return uint64_t(x) << 32 | y;
  };
  std::unordered_map<uint64_t, uint32_t> frontSeam;
  for (size_t k = 0; k < front.rimVertices.size(); ++k)
    if (front.rimSeam[k])
      frontSeam.emplace(key(front.mesh.positions[front.rimVertices[k]]), front.rimVertices[k]);

  std::vector<uint32_t>& remap = weld.remap;
  resizeHuge(remap, backCount);
  std::fill(remap.begin(), remap.end(), kNone);
  weld.welds.clear();
  weld.unmatchedSeamVertices = 0;
  size_t matched = 0;
  for (size_t k = 0; k < back.rimVertices.size(); ++k) {
    if (!back.rimSeam[k])
      continue;
    uint32_t v = back.rimVertices[k];
    auto it = frontSeam.find(key(back.mesh.positions[v]));
    if (it == frontSeam.end()) {
      weld.unmatchedSeamVertices++;
      continue;
    }
    if (remap[v] != kNone)
      continue;
    remap[v] = it->second;
    weld.welds.push_back({v, it->second});
    ++matched;
  }
  weld.unmatchedSeamVertices += frontSeam.size() - matched;

  // The back's other vertices follow the front's in their order: a prefix sum over parts.
  constexpr size_t kParts = 16;
  const size_t partSize = (backCount + kParts - 1) / kParts;
  std::vector<size_t> partStart(kParts + 1, 0);
  parallelFor(kParts, 1, 0, [&](size_t part) {
    size_t begin = std::min(backCount, part * partSize);
    size_t end = std::min(backCount, begin + partSize);
    partStart[part + 1] = size_t(std::count(remap.begin() + begin, remap.begin() + end, kNone));
  });
  std::partial_sum(partStart.begin(), partStart.end(), partStart.begin());
  parallelFor(kParts, 1, 0, [&](size_t part) {
    size_t begin = std::min(backCount, part * partSize);
    size_t end = std::min(backCount, begin + partSize);
    uint32_t next = uint32_t(frontCount + partStart[part]);
    for (size_t v = begin; v < end; ++v)
      if (remap[v] == kNone)
        remap[v] = next++;
  });
  weld.keptBackVertices = partStart[kParts];
}

size_t stitchedBoundaryLoops(const PanelMesh& front, const PanelMesh& back,
                             const std::vector<uint32_t>& remap) {
  // Only rim edges can stay on the boundary: those whose welded ends are not also a rim edge of
  // the other panel. Each is listed in the direction its triangle uses it (the back's triangles
  // run its counter-clockwise rim backwards).
  std::vector<std::pair<uint32_t, uint32_t>> rimEdges;
  for (const PanelMesh* panel : {&front, &back}) {
    size_t count = panel->rimVertices.size();
    for (size_t k = 0; k < count; ++k) {
      uint32_t a = panel->rimVertices[k], b = panel->rimVertices[(k + 1) % count];
      if (panel == &back)
        rimEdges.push_back({remap[b], remap[a]});
      else
        rimEdges.push_back({a, b});
    }
  }
  std::vector<uint64_t> keys;
  for (auto [a, b] : rimEdges)
    keys.push_back(uint64_t(std::min(a, b)) << 32 | std::max(a, b));
  std::sort(keys.begin(), keys.end());
  std::vector<std::pair<uint32_t, uint32_t>> open;
  for (auto [a, b] : rimEdges) {
    uint64_t k = uint64_t(std::min(a, b)) << 32 | std::max(a, b);
    auto range = std::equal_range(keys.begin(), keys.end(), k);
    if (range.second - range.first == 1)
      open.push_back({a, b});
  }
  return countEdgeLoops(std::move(open));
}

void stitchPanels(const PanelMesh& front, const PanelMesh& back, StitchedGarment& garment) {
  const size_t frontCount = front.mesh.positions.size(), backCount = back.mesh.positions.size();
  // Every array is allocated once at its final size and filled from all threads: at millions of
  // vertices, growing or copying them twice costs more than the welding itself.
  constexpr unsigned kAllThreads = 0;
  SeamWeld weld;
  weldSeams(front, back, weld);
  garment.unmatchedSeamVertices = weld.unmatchedSeamVertices;
  const std::vector<uint32_t>& remap = weld.remap;
  TriangleMesh& mesh = garment.mesh;
  resizeHuge(mesh.positions, frontCount + weld.keptBackVertices);
  copyParallel(front.mesh.positions.data(), frontCount, mesh.positions.data());
  parallelForChunks(backCount, 1 << 16, kAllThreads, [&](size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v)
      if (remap[v] >= frontCount)
        mesh.positions[remap[v]] = back.mesh.positions[v];
  });
  // A welded vertex's z is the mean of both panels' (in rim order, as each weld was found).
  for (auto [v, f] : weld.welds) {
    glm::vec3& p = mesh.positions[f];
    p.z = 0.5f * (p.z + back.mesh.positions[v].z);
  }
  const size_t frontCorners = front.mesh.indices.size(), backCorners = back.mesh.indices.size();
  resizeHuge(mesh.indices, frontCorners + backCorners);
  resizeHuge(garment.uvIndices, frontCorners + backCorners);
  copyParallel(front.mesh.indices.data(), frontCorners, mesh.indices.data());
  copyParallel(front.mesh.indices.data(), frontCorners, garment.uvIndices.data());
  parallelForChunks(backCorners, 1 << 16, kAllThreads, [&](size_t begin, size_t end) {
    for (size_t c = begin; c < end; ++c) {
      uint32_t v = back.mesh.indices[c];
      mesh.indices[frontCorners + c] = remap[v];
      garment.uvIndices[frontCorners + c] = uint32_t(v + frontCount);
    }
  });
  resizeHuge(garment.uvs, front.uvs.size() + back.uvs.size());
  copyParallel(front.uvs.data(), front.uvs.size(), garment.uvs.data());
  copyParallel(back.uvs.data(), back.uvs.size(), garment.uvs.data() + front.uvs.size());
  computeVertexNormals(mesh, garment.normals);
  garment.boundaryLoops = stitchedBoundaryLoops(front, back, remap);
}

size_t countBoundaryLoops(const TriangleMesh& mesh) {
  // Directed edges bucketed by their first vertex (a counting sort, linear time); an edge is a
  // boundary edge when it and its reverse are used once in all.
  const size_t vertexCount = mesh.positions.size(), edgeCount = mesh.indices.size();
  std::vector<uint32_t> start(vertexCount + 1, 0), target(edgeCount);
  auto edgeFrom = [&](size_t e) { return mesh.indices[e]; };
  auto edgeTo = [&](size_t e) { return mesh.indices[e % 3 == 2 ? e - 2 : e + 1]; };
  for (size_t e = 0; e < edgeCount; ++e)
    start[edgeFrom(e) + 1]++;
  std::partial_sum(start.begin(), start.end(), start.begin());
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t e = 0; e < edgeCount; ++e)
      target[fill[edgeFrom(e)]++] = edgeTo(e);
  }
  auto uses = [&](uint32_t a, uint32_t b) {
    size_t count = 0;
    for (uint32_t k = start[a]; k < start[a + 1]; ++k)
      count += target[k] == b;
    return count;
  };
  std::vector<std::pair<uint32_t, uint32_t>> boundary; // (from, to)
  for (uint32_t a = 0; a < vertexCount; ++a)
    for (uint32_t k = start[a]; k < start[a + 1]; ++k)
      if (uses(a, target[k]) + uses(target[k], a) == 1)
        boundary.push_back({a, target[k]});
  return countEdgeLoops(std::move(boundary));
}

namespace {

// Loops formed by directed edges (from, to), each used once, chained head to tail.
size_t countEdgeLoops(std::vector<std::pair<uint32_t, uint32_t>> boundary) {
  std::sort(boundary.begin(), boundary.end());
  std::vector<uint8_t> visited(boundary.size(), 0);
  size_t loops = 0;
  for (size_t e = 0; e < boundary.size(); ++e) {
    if (visited[e])
      continue;
    ++loops;
    for (size_t at = e; !visited[at];) {
      visited[at] = 1;
      uint32_t to = boundary[at].second;
      auto it = std::lower_bound(boundary.begin(), boundary.end(), std::make_pair(to, 0u));
      size_t found = size_t(-1);
      for (; it != boundary.end() && it->first == to; ++it)
        if (!visited[size_t(it - boundary.begin())]) {
          found = size_t(it - boundary.begin());
          break;
        }
      if (found == size_t(-1))
        break;
      at = found;
    }
  }
  return loops;
}

} // namespace

} // namespace gs
