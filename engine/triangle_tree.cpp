// Nearest-triangle queries over an implicit bounding-box hierarchy (see triangle_tree.h).
#include "triangle_tree.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "huge_pages.h"
#include "parallel.h"
#include "triangle_distance.h"

namespace gs {

namespace {

constexpr int kFanout = 4;
constexpr float kInfinity = std::numeric_limits<float>::infinity();

// Squared distances from p to four sibling boxes (zero inside a box, +inf for a missing one).
template <typename Siblings>
inline void boxDistances4(const Siblings& s, glm::vec3 p, float* out) {
#if defined(__SSE2__)
  const __m128 zero = _mm_setzero_ps();
  __m128 sum = zero;
  for (int a = 0; a < 3; ++a) {
    __m128 q = _mm_set1_ps(p[a]);
    __m128 below = _mm_sub_ps(_mm_load_ps(s.lo[a]), q);
    __m128 above = _mm_sub_ps(q, _mm_load_ps(s.hi[a]));
    __m128 d = _mm_max_ps(_mm_max_ps(below, above), zero);
    sum = _mm_add_ps(sum, _mm_mul_ps(d, d));
  }
  _mm_store_ps(out, sum);
#else
  for (int l = 0; l < kFanout; ++l) {
    float sum = 0.0f;
    for (int a = 0; a < 3; ++a) {
      float d = std::max(std::max(s.lo[a][l] - p[a], p[a] - s.hi[a][l]), 0.0f);
      sum += d * d;
    }
    out[l] = sum;
  }
#endif
}

// order = the lanes of d sorted by decreasing distance (a sorting network).
inline void farthestFirst(const float* d, int* order) {
  auto swapIf = [&](int a, int b) {
    if (d[order[a]] < d[order[b]])
      std::swap(order[a], order[b]);
  };
  swapIf(0, 1);
  swapIf(2, 3);
  swapIf(0, 2);
  swapIf(1, 3);
  swapIf(1, 2);
}

} // namespace

TriangleTree::TriangleTree(std::span<const PreparedTriangle> triangles, unsigned threads)
    : triangles_(triangles) {
  if (triangles.empty())
    return;
  auto allocate = [](Level& level, size_t count) {
    level.count = count;
    Siblings empty;
    for (int a = 0; a < 3; ++a)
      for (int l = 0; l < kFanout; ++l) {
        empty.lo[a][l] = kInfinity;
        empty.hi[a][l] = -kInfinity;
      }
    size_t groups = (count + kFanout - 1) / kFanout;
    level.groups.reserve(groups);
    adviseHugePages(level.groups.data(), groups * sizeof(Siblings));
    level.groups.assign(groups, empty);
  };
  // Leaves from the corners a, a + ab, a + ac, grown by a margin well above the rounding of
  // those sums and of the distance kernel, so that no triangle pokes out of its box.
  Level leaves;
  size_t triangleCount = triangles.size();
  allocate(leaves, (triangleCount + kFanout - 1) / kFanout);
  parallelFor(leaves.count, 4096, threads, [&](size_t box) {
    glm::vec3 lo(kInfinity), hi(-kInfinity);
    for (size_t t = box * kFanout; t < std::min(triangleCount, (box + 1) * kFanout); ++t) {
      const PreparedTriangle& tri = triangles[t];
      for (glm::vec3 corner : {tri.a, tri.a + tri.ab, tri.a + tri.ac}) {
        lo = glm::min(lo, corner);
        hi = glm::max(hi, corner);
      }
    }
    Siblings& group = leaves.groups[box / kFanout];
    for (int a = 0; a < 3; ++a) {
      float margin = 1e-6f * (1.0f + std::max(std::abs(lo[a]), std::abs(hi[a])));
      group.lo[a][box % kFanout] = lo[a] - margin;
      group.hi[a][box % kFanout] = hi[a] + margin;
    }
  });
  levels_.push_back(std::move(leaves));
  while (levels_.back().count > size_t(kFanout)) {
    const Level& below = levels_.back();
    Level level;
    allocate(level, (below.count + kFanout - 1) / kFanout);
    for (size_t box = 0; box < level.count; ++box) {
      const Siblings& children = below.groups[box];
      Siblings& group = level.groups[box / kFanout];
      for (int a = 0; a < 3; ++a) {
        const float* lo = children.lo[a];
        const float* hi = children.hi[a];
        group.lo[a][box % kFanout] = std::min({lo[0], lo[1], lo[2], lo[3]});
        group.hi[a][box % kFanout] = std::max({hi[0], hi[1], hi[2], hi[3]});
      }
    }
    levels_.push_back(std::move(level));
  }
}

glm::vec3 TriangleTree::boxMin(int level, size_t box) const {
  const Siblings& g = levels_[size_t(level)].groups[box / kFanout];
  return {g.lo[0][box % kFanout], g.lo[1][box % kFanout], g.lo[2][box % kFanout]};
}

glm::vec3 TriangleTree::boxMax(int level, size_t box) const {
  const Siblings& g = levels_[size_t(level)].groups[box / kFanout];
  return {g.hi[0][box % kFanout], g.hi[1][box % kFanout], g.hi[2][box % kFanout]};
}

uint32_t TriangleTree::nearest(glm::vec3 p, float bound2, float& distance2) const {
  distance2 = bound2;
  uint32_t best = kNone;
  if (levels_.empty())
    return best;
  // Each level pushes at most three boxes beyond the one it pops, so this never overflows for
  // the at most 16 levels of 2^32 triangles.
  struct Entry {
    int level;
    uint32_t first; // the first of four siblings
    float distance2;
  };
  Entry stack[64];
  int top = 0;
  stack[top++] = {levelCount() - 1, 0, 0.0f};
  Points4 points;
  for (int l = 0; l < kFanout; ++l) {
    points.x[l] = p.x;
    points.y[l] = p.y;
    points.z[l] = p.z;
  }
  const size_t last = triangles_.size() - 1;
  while (top > 0) {
    Entry e = stack[--top];
    if (e.distance2 >= distance2)
      continue;
    alignas(16) float d2[kFanout];
    boxDistances4(levels_[size_t(e.level)].groups[e.first / kFanout], p, d2);
    if (e.level == 0) {
      // Four leaves of four triangles each: evaluate the leaves that can still win.
      for (int c = 0; c < kFanout; ++c) {
        if (!(d2[c] < distance2))
          continue;
        size_t leaf = e.first + size_t(c);
        const PreparedTriangle* tris[kFanout];
        for (int l = 0; l < kFanout; ++l)
          tris[l] = &triangles_[std::min(last, leaf * kFanout + size_t(l))];
        alignas(16) float t2[kFanout];
        triangleDistanceSquared4(points, tris, t2);
        for (int l = 0; l < kFanout; ++l)
          if (t2[l] < distance2) {
            distance2 = t2[l];
            best = uint32_t(std::min(last, leaf * kFanout + size_t(l)));
          }
      }
      continue;
    }
    // Push the children that can win, farthest first, so the nearest is searched first.
    int order[kFanout] = {0, 1, 2, 3};
    farthestFirst(d2, order);
    for (int c : order)
      if (d2[c] < distance2)
        stack[top++] = {e.level - 1, uint32_t((e.first + size_t(c)) * kFanout), d2[c]};
  }
  return best;
}

} // namespace gs
