// Tests for the nearest-triangle tree (engine/triangle_tree.h) against brute force over the same
// distance kernel (engine/triangle_distance.h): the distance must be the brute-force minimum bit
// for bit, with and without a bound, for triangle counts that fill no level evenly and for
// triangles in an order the tree was not made for.
#include <catch2/catch.hpp>

#include <limits>
#include <random>
#include <span>
#include <vector>

#include <glm/vector_relational.hpp>

#include "prepared_triangle.h"
#include "primitives.h"
#include "triangle_distance.h"
#include "triangle_tree.h"

using namespace gs;

namespace {

std::vector<PreparedTriangle> prepareMesh(const TriangleMesh& mesh, size_t count) {
  std::vector<PreparedTriangle> out;
  for (size_t t = 0; t < count; ++t) {
    const uint32_t* i = &mesh.indices[3 * t];
    out.push_back(
        prepareTriangle(mesh.positions[i[0]], mesh.positions[i[1]], mesh.positions[i[2]]));
  }
  return out;
}

float bruteForce(const std::vector<PreparedTriangle>& tris, glm::vec3 p) {
  float best = std::numeric_limits<float>::infinity();
  for (const PreparedTriangle& t : tris)
    best = std::min(best, triangleDistanceSquared(p, t));
  return best;
}

} // namespace

TEST_CASE("triangle tree: nearest distance is the brute-force minimum", "[triangle_tree]") {
  // An icosphere's triangles in their generation order (not the Morton order computeSdfCpu
  // gives), cut to counts that leave partial leaves and partial groups on every level.
  TriangleMesh sphere = makeIcosphere(glm::vec3(0.1f, -0.05f, 0.02f), 0.4f, 3);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> coordinate(-0.8f, 0.8f);
  for (size_t count : {size_t(1), size_t(3), size_t(5), size_t(17), size_t(63), size_t(1280)}) {
    std::vector<PreparedTriangle> tris = prepareMesh(sphere, count);
    TriangleTree tree(tris, 2);
    for (int s = 0; s < 200; ++s) {
      glm::vec3 p(coordinate(rng), coordinate(rng), coordinate(rng));
      float expected = bruteForce(tris, p);
      float d2 = -1.0f;
      uint32_t t = tree.nearest(p, std::numeric_limits<float>::infinity(), d2);
      CAPTURE(count, s, p.x, p.y, p.z, expected, d2);
      REQUIRE(t < count);
      CHECK(d2 == expected);
      CHECK(triangleDistanceSquared(p, tris[t]) == d2);
      // A bound just above the distance finds the same; one at it finds nothing closer.
      float bounded = -1.0f;
      CHECK(tree.nearest(p, expected * 1.0001f + 1e-12f, bounded) != TriangleTree::kNone);
      CHECK(bounded == expected);
      CHECK(tree.nearest(p, expected, bounded) == TriangleTree::kNone);
      CHECK(bounded == expected);
    }
  }
}

TEST_CASE("triangle tree: boxes contain their triangles; the empty tree finds nothing",
          "[triangle_tree]") {
  TriangleMesh sphere = makeIcosphere(glm::vec3(0.0f), 1.0f, 2);
  std::vector<PreparedTriangle> tris = prepareMesh(sphere, sphere.triangleCount());
  TriangleTree tree(tris);
  REQUIRE(tree.levelCount() >= 2);
  CHECK(tree.boxCount(0) == (tris.size() + 3) / 4);
  CHECK(tree.boxCount(tree.levelCount() - 1) <= 4);
  for (size_t t = 0; t < tris.size(); ++t) {
    size_t box = t / 4;
    for (int level = 0; level < tree.levelCount(); ++level, box /= 4) {
      glm::vec3 lo = tree.boxMin(level, box), hi = tree.boxMax(level, box);
      for (glm::vec3 corner : {tris[t].a, tris[t].a + tris[t].ab, tris[t].a + tris[t].ac}) {
        CAPTURE(t, level, box);
        CHECK(
            (glm::all(glm::lessThanEqual(lo, corner)) && glm::all(glm::lessThanEqual(corner, hi))));
      }
    }
  }
  TriangleTree empty(std::span<const PreparedTriangle>{});
  float d2 = 0.0f;
  CHECK(empty.nearest(glm::vec3(0.0f), 1.0f, d2) == TriangleTree::kNone);
  CHECK(d2 == 1.0f);
}
