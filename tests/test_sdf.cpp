// Tests for the CPU signed distance field (engine/sdf.h): analytic shapes, a comparison with the
// brute-force reference on a non-convex mesh, sign robustness (thin plate, hole, overlapping
// shells) and input validation. Tolerances are stated in voxels.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>

#include <glm/geometric.hpp>

#include "error.h"
#include "primitives.h"
#include "sdf.h"

using namespace gs;

namespace {

// A cube grid of n^3 nodes spanning [lo, hi] on every axis.
GridSpec cubeGrid(int n, float lo, float hi) {
  GridSpec grid;
  grid.dims = glm::ivec3(n);
  grid.origin = glm::vec3(lo);
  grid.voxel = (hi - lo) / float(n - 1);
  return grid;
}

// How far the icosphere's facets can lie inside the sphere. Every facet point is within the
// largest edge angle of a vertex (seen from the centre), so r (1 - cos(angle)) bounds the sag
// (primitives.h gives the tighter half-angle figure for edges only).
float icosphereSag(const TriangleMesh& mesh, glm::vec3 centre, float radius) {
  float maxAngle = 0.0f;
  for (size_t t = 0; t < mesh.indices.size(); t += 3)
    for (int e = 0; e < 3; ++e) {
      glm::vec3 a = glm::normalize(mesh.positions[mesh.indices[t + e]] - centre);
      glm::vec3 b = glm::normalize(mesh.positions[mesh.indices[t + (e + 1) % 3]] - centre);
      maxAngle = std::max(maxAngle, std::acos(std::clamp(glm::dot(a, b), -1.0f, 1.0f)));
    }
  return radius * (1.0f - std::cos(maxAngle));
}

// An icosphere with its radius modulated by a smooth bump pattern: concave valleys and saddles
// that a convex shape never exercises.
TriangleMesh makeBumpySphere(int subdivisions) {
  TriangleMesh mesh = makeIcosphere(glm::vec3(0.0f), 1.0f, subdivisions);
  for (glm::vec3& p : mesh.positions) {
    float bump = 1.0f + 0.18f * std::sin(5.0f * p.x + 1.0f) * std::sin(4.0f * p.y) *
                            std::sin(3.0f * p.z + 0.5f);
    p *= 0.3f * bump;
  }
  return mesh;
}

} // namespace

TEST_CASE("sdf: icosphere matches the analytic sphere within the facet sag", "[sdf]") {
  // Shows the full pipeline on a convex shape: band, far-field propagation, interior sign.
  glm::vec3 centre(0.03f, -0.02f, 0.01f);
  float radius = 0.35f;
  TriangleMesh mesh = makeIcosphere(centre, radius, 4);
  GridSpec grid = cubeGrid(48, -0.5f, 0.5f);
  ScalarField field = computeSdfCpu(mesh, grid);
  REQUIRE(field.values.size() == grid.sampleCount());
  float sag = icosphereSag(mesh, centre, radius);
  // The mesh lies between the sphere and the sphere shrunk by the sag, so its distance differs
  // from the sphere's by at most the sag; propagation adds at most 0.25 voxel.
  float tolerance = sag + 0.25f * grid.voxel;
  float worst = 0.0f;
  for (int k = 0; k < grid.dims.z; ++k)
    for (int j = 0; j < grid.dims.y; ++j)
      for (int i = 0; i < grid.dims.x; ++i) {
        float analytic = glm::length(grid.position(i, j, k) - centre) - radius;
        float error = std::abs(field.at(i, j, k) - analytic);
        worst = std::max(worst, error);
        if (error > tolerance) {
          CAPTURE(i, j, k, field.at(i, j, k), analytic, tolerance);
          FAIL("sample differs from the analytic sphere");
        }
      }
  CAPTURE(worst / grid.voxel, sag / grid.voxel);
  SUCCEED();
}

TEST_CASE("sdf: box is exact everywhere, including grids that are not multiples of 8", "[sdf]") {
  // A box's nearest-feature regions are large and simple, so every sample should be the exact
  // signed distance up to float rounding; odd sizes check the index arithmetic and the slabs.
  glm::vec3 lo(-0.31f, -0.22f, -0.17f), hi(0.27f, 0.19f, 0.23f);
  TriangleMesh mesh = makeBox(lo, hi);
  glm::ivec3 dimsList[] = {{37, 41, 29}, {33, 33, 33}, {11, 64, 9}};
  for (glm::ivec3 dims : dimsList) {
    GridSpec grid;
    grid.dims = dims;
    grid.voxel = 0.72f / float(std::min(dims.x, std::min(dims.y, dims.z)) - 1);
    glm::vec3 extent = grid.voxel * glm::vec3(dims - 1);
    grid.origin = (lo + hi) * 0.5f - extent * 0.5f + grid.voxel * glm::vec3(0.31f, -0.17f, 0.08f);
    ScalarField field = computeSdfCpu(mesh, grid);
    for (int k = 0; k < dims.z; ++k)
      for (int j = 0; j < dims.y; ++j)
        for (int i = 0; i < dims.x; ++i) {
          float exact = boxSignedDistance(grid.position(i, j, k), lo, hi);
          float value = field.at(i, j, k);
          if (std::abs(value - exact) > 1e-3f * grid.voxel + 1e-6f) {
            CAPTURE(dims.x, dims.y, dims.z, i, j, k, value, exact);
            FAIL("box sample is not exact");
          }
        }
  }
}

TEST_CASE("sdf: degenerate triangles count as their edges and corners", "[sdf]") {
  // A box with a needle (three collinear corners) and a point (three equal corners) outside
  // it: the branch-free distance must fall back to the edges for zero-area triangles and to the
  // corner for zero-length edges. Near the surface the field is exact; everywhere it is never
  // below the brute-force distance and within half a voxel of it.
  TriangleMesh mesh = makeBox(glm::vec3(-0.2f), glm::vec3(0.2f));
  uint32_t base = uint32_t(mesh.positions.size());
  mesh.positions.push_back({0.25f, -0.1f, 0.05f});
  mesh.positions.push_back({0.45f, 0.1f, 0.05f});
  mesh.positions.push_back({0.35f, 0.0f, 0.05f}); // on the segment between the two before
  mesh.positions.push_back({-0.3f, 0.31f, -0.27f});
  for (uint32_t i : {base, base + 1, base + 2, base + 3, base + 3, base + 3})
    mesh.indices.push_back(i);
  GridSpec grid = cubeGrid(31, -0.5f, 0.5f);
  ScalarField field = computeSdfCpu(mesh, grid);
  for (int k = 0; k < 31; ++k)
    for (int j = 0; j < 31; ++j)
      for (int i = 0; i < 31; ++i) {
        float exact = exactUnsignedDistance(mesh, grid.position(i, j, k));
        float value = std::abs(field.at(i, j, k));
        bool nearSurface = exact <= 1.4f * grid.voxel;
        if (value < exact - 1e-3f * grid.voxel - 1e-6f ||
            value - exact > (nearSurface ? 1e-3f : 0.5f) * grid.voxel + 1e-6f) {
          CAPTURE(i, j, k, value, exact, nearSurface);
          FAIL("sample is off the brute-force distance");
        }
      }
}

TEST_CASE("sdf: thin plate keeps its sign and exact distance", "[sdf]") {
  // A 2 mm plate between the nodes of a 64^3 grid over 1 m (voxel 15.9 mm): rays cross both of
  // its faces inside one voxel, so their crossings cancel; a sign method that rounds the faces
  // to nodes would carve a slab of wrong sign.
  glm::vec3 lo(-0.3f, 0.0031f, -0.35f), hi(0.32f, 0.0051f, 0.28f);
  TriangleMesh mesh = makeBox(lo, hi);
  GridSpec grid = cubeGrid(64, -0.5f, 0.5f);
  ScalarField field = computeSdfCpu(mesh, grid);
  size_t wrongSign = 0;
  for (int k = 0; k < grid.dims.z; ++k)
    for (int j = 0; j < grid.dims.y; ++j)
      for (int i = 0; i < grid.dims.x; ++i) {
        float exact = boxSignedDistance(grid.position(i, j, k), lo, hi);
        float value = field.at(i, j, k);
        if (std::abs(exact) > grid.voxel && (exact < 0.0f) != (value < 0.0f))
          ++wrongSign;
        if (std::abs(std::abs(value) - std::abs(exact)) > 1e-3f * grid.voxel + 1e-6f) {
          CAPTURE(i, j, k, value, exact);
          FAIL("plate distance is not exact");
        }
      }
  CHECK(wrongSign == 0);
}

TEST_CASE("sdf: bumpy sphere agrees with the brute-force reference", "[sdf]") {
  // Random samples against exactUnsignedDistance and windingNumber on a 20k-triangle mesh with
  // concave valleys: the accuracy goal is 99.9% of samples within 0.1 voxel and none beyond
  // 0.5 voxel, and the exact sign everywhere farther than one voxel from the surface.
  TriangleMesh mesh = makeBumpySphere(5);
  REQUIRE(mesh.triangleCount() == 20480);
  GridSpec grid = cubeGrid(64, -0.45f, 0.45f);
  ScalarField field = computeSdfCpu(mesh, grid);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, grid.dims.x - 1);
  const int samples = 3000;
  int within = 0, signChecked = 0, wrongSign = 0;
  float worst = 0.0f;
  for (int s = 0; s < samples; ++s) {
    int i = pick(rng), j = pick(rng), k = pick(rng);
    // Half the samples within a few voxels of the surface, where errors concentrate.
    glm::vec3 p = grid.position(i, j, k);
    float exact = exactUnsignedDistance(mesh, p);
    if (s % 2 == 1 && exact > 4.0f * grid.voxel) {
      --s;
      continue;
    }
    float value = field.at(i, j, k);
    float error = std::abs(std::abs(value) - exact) / grid.voxel;
    worst = std::max(worst, error);
    within += error <= 0.1f;
    if (exact > grid.voxel && s % 3 == 0) {
      ++signChecked;
      bool inside = windingNumber(mesh, p) > 0.5f;
      if (inside != (value < 0.0f)) {
        CAPTURE(i, j, k, value, exact);
        ++wrongSign;
      }
    }
  }
  CAPTURE(worst, within, signChecked);
  CHECK(double(within) >= 0.999 * samples);
  CHECK(worst <= 0.5f);
  CHECK(wrongSign == 0);
}

TEST_CASE("sdf: on a mesh much finer than the grid the triangle tree is exact near the surface",
          "[sdf]") {
  // 82k triangles of about 0.13 voxel: Auto picks the triangle tree (the same field as asking
  // for it), whose band and refinement give the nodes near the surface their exact distances;
  // farther out the usual goal holds, and the sign is the boxes' (the same sign stage).
  TriangleMesh mesh = makeBumpySphere(6);
  GridSpec grid = cubeGrid(24, -0.45f, 0.45f);
  SdfOptions tree;
  tree.nearField = SdfNearField::TriangleTree;
  ScalarField field = computeSdfCpu(mesh, grid, tree);
  CHECK(computeSdfCpu(mesh, grid).values == field.values);
  SdfOptions boxes;
  boxes.nearField = SdfNearField::TriangleBoxes;
  ScalarField byBoxes = computeSdfCpu(mesh, grid, boxes);
  for (size_t i = 0; i < field.values.size(); ++i)
    REQUIRE((field.values[i] < 0.0f) == (byBoxes.values[i] < 0.0f));
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> pick(0, grid.dims.x - 1);
  int near = 0, far = 0, farWithin = 0;
  float worstNear = 0.0f, worstFar = 0.0f;
  for (int s = 0; s < 600; ++s) {
    int i = pick(rng), j = pick(rng), k = pick(rng);
    float exact = exactUnsignedDistance(mesh, grid.position(i, j, k));
    float error = std::abs(std::abs(field.at(i, j, k)) - exact) / grid.voxel;
    // Refined are the nodes whose propagated distance is below refineVoxels, which is at most
    // half a voxel above the exact one.
    if (exact < (tree.refineVoxels - 0.5f) * grid.voxel) {
      ++near;
      worstNear = std::max(worstNear, error);
    } else {
      ++far;
      farWithin += error <= 0.1f;
      worstFar = std::max(worstFar, error);
    }
  }
  CAPTURE(near, far, farWithin);
  REQUIRE(near > 100);
  CHECK(worstNear <= 1e-4f);
  CHECK(double(farWithin) >= 0.99 * far);
  CHECK(worstFar <= 0.5f);
  // Nor does the tree's field depend on the thread count.
  tree.threads = 1;
  ScalarField one = computeSdfCpu(mesh, grid, tree);
  tree.threads = 3;
  CHECK(computeSdfCpu(mesh, grid, tree).values == one.values);
  CHECK(one.values == field.values);
}

TEST_CASE("sdf: a small hole does not flip the inside", "[sdf]") {
  // Deleting triangles opens the sphere: rays that leave through the hole count the wrong
  // winding along part of their line, and the vote of the six ray directions (with the exact
  // winding number where it is split) must still keep the far inside negative.
  glm::vec3 centre(0.0f);
  float radius = 0.35f;
  TriangleMesh sphere = makeIcosphere(centre, radius, 3);
  TriangleMesh holed;
  holed.positions = sphere.positions;
  glm::vec3 top = centre + glm::vec3(0.0f, radius, 0.0f);
  size_t removed = 0;
  for (size_t t = 0; t < sphere.indices.size(); t += 3) {
    glm::vec3 c = (sphere.positions[sphere.indices[t]] + sphere.positions[sphere.indices[t + 1]] +
                   sphere.positions[sphere.indices[t + 2]]) /
                  3.0f;
    if (glm::length(c - top) < 0.06f) {
      ++removed;
      continue;
    }
    holed.indices.insert(holed.indices.end(), sphere.indices.begin() + long(t),
                         sphere.indices.begin() + long(t) + 3);
  }
  REQUIRE(removed >= 3);
  GridSpec grid = cubeGrid(40, -0.5f, 0.5f);
  ScalarField field = computeSdfCpu(holed, grid);
  size_t wrong = 0;
  for (int k = 0; k < grid.dims.z; ++k)
    for (int j = 0; j < grid.dims.y; ++j)
      for (int i = 0; i < grid.dims.x; ++i) {
        glm::vec3 p = grid.position(i, j, k);
        float r = glm::length(p - centre);
        bool nearHole = glm::length(p - top) < 0.06f + 2.0f * grid.voxel;
        if (nearHole)
          continue;
        if (r < radius - 2.0f * grid.voxel && field.at(i, j, k) >= 0.0f)
          ++wrong;
        if (r > radius + 2.0f * grid.voxel && field.at(i, j, k) <= 0.0f)
          ++wrong;
      }
  CHECK(wrong == 0);
}

TEST_CASE("sdf: a closed mesh with one triangle wound the wrong way keeps its inside", "[sdf]") {
  // A closed, consistently oriented mesh takes its sign from one axis of lines (sdf.cpp, sign
  // stage); one flipped triangle breaks the orientation, and the lines through it would count
  // the wrong winding, so the six-direction vote must decide again.
  glm::vec3 centre(0.0f);
  float radius = 0.35f;
  TriangleMesh sphere = makeIcosphere(centre, radius, 3);
  GridSpec grid = cubeGrid(40, -0.5f, 0.5f);
  // The triangle nearest the +x pole: the x lines through it are the ones the one-axis rule uses.
  size_t flipped = 0;
  float best = 1e9f;
  for (size_t t = 0; t < sphere.indices.size(); t += 3) {
    glm::vec3 c = (sphere.positions[sphere.indices[t]] + sphere.positions[sphere.indices[t + 1]] +
                   sphere.positions[sphere.indices[t + 2]]) /
                  3.0f;
    if (float d = glm::length(c - glm::vec3(radius, 0.0f, 0.0f)); d < best) {
      best = d;
      flipped = t;
    }
  }
  std::swap(sphere.indices[flipped + 1], sphere.indices[flipped + 2]);
  ScalarField field = computeSdfCpu(sphere, grid);
  size_t wrong = 0;
  for (int k = 0; k < grid.dims.z; ++k)
    for (int j = 0; j < grid.dims.y; ++j)
      for (int i = 0; i < grid.dims.x; ++i) {
        float r = glm::length(grid.position(i, j, k) - centre);
        if (r < radius - 2.0f * grid.voxel && field.at(i, j, k) >= 0.0f)
          ++wrong;
        if (r > radius + 2.0f * grid.voxel && field.at(i, j, k) <= 0.0f)
          ++wrong;
      }
  CHECK(wrong == 0);
}

TEST_CASE("sdf: overlapping shells are inside where either shell is", "[sdf]") {
  // Two closed boxes that overlap: the winding number is 2 in the overlap, which must still
  // count as inside. Outside both, the distance is the union's; inside, the faces of each box
  // that lie inside the other count too.
  glm::vec3 lo1(-0.3f, -0.2f, -0.2f), hi1(0.1f, 0.2f, 0.2f);
  glm::vec3 lo2(-0.05f, -0.15f, -0.25f), hi2(0.3f, 0.1f, 0.15f);
  TriangleMesh mesh = makeBox(lo1, hi1);
  TriangleMesh second = makeBox(lo2, hi2);
  uint32_t base = uint32_t(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), second.positions.begin(), second.positions.end());
  for (uint32_t index : second.indices)
    mesh.indices.push_back(base + index);
  GridSpec grid = cubeGrid(41, -0.5f, 0.5f);
  ScalarField field = computeSdfCpu(mesh, grid);
  size_t wrong = 0;
  for (int k = 0; k < grid.dims.z; ++k)
    for (int j = 0; j < grid.dims.y; ++j)
      for (int i = 0; i < grid.dims.x; ++i) {
        glm::vec3 p = grid.position(i, j, k);
        float union_ = std::min(boxSignedDistance(p, lo1, hi1), boxSignedDistance(p, lo2, hi2));
        // Nodes on the inner faces have distance 0 but keep the inside sign: -0.
        if (std::abs(union_) > grid.voxel && (union_ < 0.0f) != std::signbit(field.at(i, j, k)))
          ++wrong;
        // Outside both, the unsigned distance is the union's.
        if (union_ > 0.0f)
          REQUIRE(std::abs(field.at(i, j, k) - union_) <= 1e-3f * grid.voxel + 1e-6f);
      }
  CHECK(wrong == 0);
}

TEST_CASE("sdf: result does not depend on the thread count; progress ends at 1", "[sdf]") {
  TriangleMesh mesh = makeBumpySphere(3);
  GridSpec grid;
  grid.dims = {23, 31, 19};
  grid.origin = glm::vec3(-0.45f);
  grid.voxel = 0.9f / 30.0f;
  SdfOptions one;
  one.threads = 1;
  std::vector<float> reports;
  one.progress = [&](float f) { reports.push_back(f); };
  SdfTimings timings;
  ScalarField a = computeSdfCpu(mesh, grid, one, &timings);
  SdfOptions four;
  four.threads = 4;
  ScalarField b = computeSdfCpu(mesh, grid, four);
  CHECK(a.values == b.values);
  REQUIRE(!reports.empty());
  CHECK(reports.front() == 0.0f);
  CHECK(reports.back() == 1.0f);
  CHECK(std::is_sorted(reports.begin(), reports.end()));
  CHECK(timings.totalMs >= timings.bandMs);
}

TEST_CASE("sdf: the eight-lane and four-lane propagation kernels agree bit for bit", "[sdf]") {
  if (!sdfWideKernelsAvailable())
    WARN("this CPU has no AVX2: both runs use the four-lane kernels");
  TriangleMesh mesh = makeBumpySphere(4);
  GridSpec grid;
  grid.dims = {45, 37, 41}; // rows that are not a multiple of eight
  grid.origin = glm::vec3(-0.45f);
  grid.voxel = 0.9f / 36.0f;
  SdfOptions portable;
  portable.portableKernels = true;
  ScalarField a = computeSdfCpu(mesh, grid, portable);
  ScalarField b = computeSdfCpu(mesh, grid);
  CHECK(a.values == b.values);
}

TEST_CASE("sdf: a mesh that crosses the grid boundary", "[sdf]") {
  // The box pokes out of the grid's top in z and its top face lies beyond the last node
  // layer: faces outside the grid seed the boundary nodes they face, by either near field.
  glm::vec3 lo(-0.2f, -0.15f, -0.1f), hi(0.25f, 0.2f, 0.33f);
  TriangleMesh mesh = makeBox(lo, hi);
  GridSpec grid;
  grid.dims = {30, 27, 19};
  grid.voxel = 0.025f;
  grid.origin = glm::vec3(-0.36f, -0.32f, -0.27f); // top node layer at z = 0.18
  SdfOptions options;
  options.nearField = GENERATE(SdfNearField::TriangleBoxes, SdfNearField::TriangleTree);
  CAPTURE(int(options.nearField));
  ScalarField field = computeSdfCpu(mesh, grid, options);
  for (int k = 0; k < grid.dims.z; ++k)
    for (int j = 0; j < grid.dims.y; ++j)
      for (int i = 0; i < grid.dims.x; ++i) {
        float exact = boxSignedDistance(grid.position(i, j, k), lo, hi);
        float value = field.at(i, j, k);
        if (std::abs(value - exact) > 1e-3f * grid.voxel + 1e-6f) {
          CAPTURE(i, j, k, value, exact);
          FAIL("box sample is not exact");
        }
      }
}

TEST_CASE("sdf: a grid away from the mesh still gets distances", "[sdf]") {
  // No node is near any triangle: the field is seeded by brute force and propagated.
  glm::vec3 lo(-0.1f), hi(0.1f);
  TriangleMesh mesh = makeBox(lo, hi);
  GridSpec grid;
  grid.dims = {9, 10, 11};
  grid.origin = glm::vec3(0.5f, 0.4f, -0.2f);
  grid.voxel = 0.02f;
  SdfOptions options;
  options.nearField = GENERATE(SdfNearField::TriangleBoxes, SdfNearField::TriangleTree);
  CAPTURE(int(options.nearField));
  ScalarField field = computeSdfCpu(mesh, grid, options);
  for (int k = 0; k < grid.dims.z; ++k)
    for (int j = 0; j < grid.dims.y; ++j)
      for (int i = 0; i < grid.dims.x; ++i) {
        float exact = boxSignedDistance(grid.position(i, j, k), lo, hi);
        REQUIRE(std::abs(field.at(i, j, k) - exact) <= 0.5f * grid.voxel);
      }
}

TEST_CASE("sdf: reference functions", "[sdf]") {
  TriangleMesh mesh = makeBox(glm::vec3(-0.2f), glm::vec3(0.2f));
  CHECK(exactUnsignedDistance(mesh, glm::vec3(0.5f, 0.0f, 0.0f)) == Approx(0.3f));
  CHECK(exactUnsignedDistance(mesh, glm::vec3(0.0f, 0.05f, 0.0f)) == Approx(0.15f));
  CHECK(windingNumber(mesh, glm::vec3(0.01f, 0.02f, -0.03f)) == Approx(1.0f).margin(1e-4));
  CHECK(windingNumber(mesh, glm::vec3(0.5f, 0.1f, 0.0f)) == Approx(0.0f).margin(1e-4));
}

TEST_CASE("sdf: bad input is rejected with a message naming the fault", "[sdf]") {
  GridSpec grid = cubeGrid(8, -1.0f, 1.0f);
  TriangleMesh box = makeBox(glm::vec3(-0.5f), glm::vec3(0.5f));

  TriangleMesh empty;
  empty.positions = box.positions;
  CHECK_THROWS_WITH(computeSdfCpu(empty, grid), Catch::Contains("no triangles"));

  TriangleMesh ragged = box;
  ragged.indices.pop_back();
  CHECK_THROWS_WITH(computeSdfCpu(ragged, grid), Catch::Contains("not a multiple of 3"));

  TriangleMesh pastEnd = box;
  pastEnd.indices[7] = 8;
  CHECK_THROWS_WITH(computeSdfCpu(pastEnd, grid), Catch::Contains("triangle 2") &&
                                                      Catch::Contains("index 8") &&
                                                      Catch::Contains("vertex count 8"));

  TriangleMesh notFinite = box;
  notFinite.positions[3].y = std::nanf("");
  CHECK_THROWS_WITH(computeSdfCpu(notFinite, grid),
                    Catch::Contains("vertex 3") && Catch::Contains("non-finite"));
  notFinite.positions[3].y = INFINITY;
  CHECK_THROWS_AS(computeSdfCpu(notFinite, grid), InputError);

  GridSpec flat = grid;
  flat.dims.z = 0;
  CHECK_THROWS_WITH(computeSdfCpu(box, flat), Catch::Contains("grid dims"));
  GridSpec noVoxel = grid;
  noVoxel.voxel = 0.0f;
  CHECK_THROWS_WITH(computeSdfCpu(box, noVoxel), Catch::Contains("voxel"));
}
