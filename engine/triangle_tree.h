#pragma once
// Nearest-triangle queries: an implicit bounding-box hierarchy over a list of triangles.
//
// The triangles keep the order they are given in, and the tree is built over consecutive runs of
// that order: a leaf boxes four consecutive triangles and each level above boxes four
// consecutive boxes of the level below. Given in a space-filling-curve order (computeSdfCpu
// passes them in Morton order of their centroids, engine/sdf.cpp), consecutive triangles are
// near each other, so the boxes are tight without any sorting or splitting: the build is one
// linear pass per level. A query descends nearest box first and skips every box no closer than
// the best triangle so far, so it visits the boxes around the query point only.
//
// Distances are squared, in the triangles' units (metres), from the same kernel as computeSdfCpu
// (engine/triangle_distance.h), so a query returns bit for bit the distance the SDF's band gives
// to the same (point, triangle) pair.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "prepared_triangle.h"

namespace gs {

class TriangleTree {
public:
  static constexpr uint32_t kNone = UINT32_MAX;

  // Keeps a view of `triangles`, which must outlive the tree and not change. threads: 0 = all.
  explicit TriangleTree(std::span<const PreparedTriangle> triangles, unsigned threads = 0);

  // The index of the triangle nearest to p among those closer than sqrt(bound2) (an infinite
  // bound: all of them), or kNone when there is none; distance2 gets its squared distance, or
  // bound2 for kNone. Of equally near triangles, the one found first.
  uint32_t nearest(glm::vec3 p, float bound2, float& distance2) const;

  // The boxes of one level, for callers that visit the space near the mesh: level 0 box i holds
  // triangles 4i to 4i + 3, level l > 0 box i holds level l - 1's boxes 4i to 4i + 3. Each box
  // contains its triangles (grown by a rounding margin).
  int levelCount() const { return int(levels_.size()); }
  size_t boxCount(int level) const { return levels_[size_t(level)].count; }
  glm::vec3 boxMin(int level, size_t box) const;
  glm::vec3 boxMax(int level, size_t box) const;

private:
  // Four sibling boxes as SIMD lanes, one query's loads in two cache lines; a missing sibling
  // is an empty box (min +inf, max -inf), infinitely far.
  struct alignas(32) Siblings {
    float lo[3][4], hi[3][4];
  };
  struct Level {
    size_t count = 0;
    std::vector<Siblings> groups; // box i is lane i % 4 of groups[i / 4]
  };
  std::span<const PreparedTriangle> triangles_;
  std::vector<Level> levels_; // levels_[0]: leaves; levels_.back(): at most four boxes
};

} // namespace gs
