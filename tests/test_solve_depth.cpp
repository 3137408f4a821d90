// Garment depth along view rays: a sampled sphere distance field against the exact offset
// sphere, the closest-value fallback, the front-most choice, rays independent of their row's
// other rays, and the input checks.
#include <algorithm>
#include <bit>
#include <cmath>
#include <functional>
#include <vector>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "primitives.h"
#include "propagate.h"
#include "solve_depth.h"

using namespace gs;

namespace {

using Distance = std::function<float(glm::vec3)>;

// A field of dims samples, voxel `voxel`, with node (0, 0, 0) at `origin`, sampling `f`.
ScalarField sampleField(glm::ivec3 dims, glm::vec3 origin, float voxel, const Distance& f) {
  ScalarField field;
  field.grid.dims = dims;
  field.grid.origin = origin;
  field.grid.voxel = voxel;
  field.values.resize(field.grid.sampleCount());
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i)
        field.values[field.grid.index(i, j, k)] = f(field.grid.position(i, j, k));
  return field;
}

// The front view of a sphere, analytically: no mesh needed.
BodyView sphereView(const PixelGrid& grid, glm::vec3 c, float r) {
  BodyView view;
  view.grid = grid;
  view.mask.assign(grid.pixelCount(), 0);
  view.crossings.assign(grid.pixelCount(), 0);
  view.front.grid = view.back.grid = grid;
  view.front.values.assign(grid.pixelCount(), NAN);
  view.back.values.assign(grid.pixelCount(), NAN);
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      glm::vec2 p = grid.centre(i, j);
      float rho2 = (p.x - c.x) * (p.x - c.x) + (p.y - c.y) * (p.y - c.y);
      if (rho2 >= r * r)
        continue;
      size_t k = grid.index(i, j);
      view.mask[k] = 1;
      view.crossings[k] = 2;
      view.front.values[k] = c.z + std::sqrt(r * r - rho2);
      view.back.values[k] = c.z - std::sqrt(r * r - rho2);
    }
  return view;
}

// The fields of the row tests, on 31 x 31 x 41 nodes 2 cm apart: two spheres on the view axis
// (front-most roots; rays past their sides find none) and three times the sphere behind
// (kRowBack, radius 0.2 m)'s distance, not a distance: the layer skipping overshoots it and the
// walk falls back to its layer scan.
const glm::vec3 kRowBack{0.0f, 0.0f, -0.1f};
std::vector<ScalarField> rowTestFields() {
  const glm::vec3 front{0.05f, 0.02f, 0.15f};
  auto twoSpheres = [&](glm::vec3 p) {
    return std::min(glm::length(p - kRowBack) - 0.2f, glm::length(p - front) - 0.06f);
  };
  auto steep = [&](glm::vec3 p) { return 3.0f * (glm::length(p - kRowBack) - 0.2f); };
  std::vector<ScalarField> fields;
  for (const Distance& f : {Distance(twoSpheres), Distance(steep)})
    fields.push_back(sampleField({31, 31, 41}, {-0.3f, -0.3f, -0.4f}, 0.02f, f));
  return fields;
}

Image constantImage(const PixelGrid& grid, float value) {
  Image image;
  image.grid = grid;
  image.values.assign(grid.pixelCount(), value);
  return image;
}

// A width x height grid of rays (pixel metres, pixel (0, 0) at origin) over kRowBack's sphere,
// with the distance distanceAt(i, j) at pixel (i, j).
struct RowCase {
  PixelGrid grid;
  BodyView view;
  Image distance;
};
RowCase rowCase(int width, int height, float pixel, glm::vec2 origin,
                const std::function<float(int, int)>& distanceAt) {
  RowCase c;
  c.grid.width = width;
  c.grid.height = height;
  c.grid.pixel = pixel;
  c.grid.origin = origin;
  c.view = sphereView(c.grid, kRowBack, 0.2f);
  c.distance = constantImage(c.grid, 0.0f);
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i)
      c.distance.values[c.grid.index(i, j)] = distanceAt(i, j);
  return c;
}

} // namespace

TEST_CASE("solve depth: constant offset of a sphere matches the offset sphere") {
  // Field |p - c| - r on an 83 x 77 x 71 grid (voxel 1 cm). With constant d, the garment is the
  // sphere of radius r + d: z = cz + sqrt((r + d)^2 - rho^2). Trilinear sampling of the distance
  // errs by about voxel^2 / (8 |p - c|) (0.004 voxel here), divided along the ray by the slope
  // dz-component of the normal; away from grazing (rho < 0.9 (r + d)) 0.03 voxel holds.
  // Beyond r + d no depth reaches d: the closest value is on the sphere's central plane, where
  // cz sits on a node layer.
  const float voxel = 0.01f;
  const glm::vec3 c{0.013f, -0.021f, 0.05f};
  const float r = 0.22f;
  const glm::vec3 origin{-0.4f, -0.37f, c.z - 35.0f * voxel};
  ScalarField field =
      sampleField({83, 77, 71}, origin, voxel, [&](glm::vec3 p) { return glm::length(p - c) - r; });
  for (glm::ivec2 size : {glm::ivec2(53, 61), glm::ivec2(101, 97)}) {
    PixelGrid grid;
    grid.width = size.x;
    grid.height = size.y;
    grid.pixel = 0.7f / float(size.x);
    grid.origin = {-0.33f, -0.36f};
    BodyView view = sphereView(grid, c, r);
    for (float d : {0.0f, 0.04f, 0.07f}) {
      Image distance = constantImage(grid, d);
      SolveDepthStats stats;
      Image z = solveDepth(field, view, distance, {}, &stats);
      REQUIRE(z.values.size() == grid.pixelCount());
      size_t solved = 0, closest = 0;
      for (int j = 0; j < grid.height; ++j)
        for (int i = 0; i < grid.width; ++i) {
          glm::vec2 p = grid.centre(i, j);
          float rho = std::hypot(p.x - c.x, p.y - c.y);
          float zi = z.at(i, j);
          CAPTURE(size.x, d, i, j, rho, zi);
          REQUIRE(std::isfinite(zi));
          if (rho < 0.9f * (r + d)) {
            float exact = c.z + std::sqrt((r + d) * (r + d) - rho * rho);
            CHECK(std::abs(zi - exact) < 0.03f * voxel);
            ++solved;
          } else if (rho > r + d + voxel) {
            CHECK(std::abs(zi - c.z) < 0.05f * voxel);
            ++closest;
          }
        }
      CHECK(solved > 0);
      CHECK(closest > 0);
      CHECK(stats.skipped == 0);
      CHECK(stats.solved + stats.closest == grid.pixelCount());
    }
  }
}

TEST_CASE("solve depth: the closest depth minimises |field - d| along the ray") {
  // A ray that misses the offset sphere: compare the value reached with a dense scan.
  const float voxel = 0.02f;
  const glm::vec3 c{0.0f, 0.0f, 0.0f};
  ScalarField field = sampleField({45, 45, 45}, {-0.44f, -0.44f, -0.44f}, voxel,
                                  [&](glm::vec3 p) { return glm::length(p - c) - 0.2f; });
  PixelGrid grid;
  grid.width = 13;
  grid.height = 11;
  grid.pixel = 0.031f;
  grid.origin = {0.05f, -0.17f};
  BodyView view = sphereView(grid, c, 0.2f);
  Image distance = constantImage(grid, 0.01f);
  Image z = solveDepth(field, view, distance);
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      glm::vec2 p = grid.centre(i, j);
      float best = INFINITY;
      for (float s = -0.44f; s <= 0.44f; s += 0.0002f)
        best = std::min(best, std::abs(field.sample({p.x, p.y, s}) - 0.01f));
      float reached = std::abs(field.sample({p.x, p.y, z.at(i, j)}) - 0.01f);
      CAPTURE(i, j, best, reached);
      CHECK(reached <= best + 1e-5f);
    }
}

TEST_CASE("solve depth: the front-most solution wins") {
  // Two spheres on the view axis, the small one in front. A pixel over both must land on the
  // front sphere's offset surface, not the back one's; a pixel over the back sphere only lands on
  // the back one's.
  const float voxel = 0.01f;
  const glm::vec3 back{0.0f, 0.0f, -0.15f}, front{0.0f, 0.0f, 0.2f};
  auto f = [&](glm::vec3 p) {
    return std::min(glm::length(p - back) - 0.2f, glm::length(p - front) - 0.06f);
  };
  ScalarField field = sampleField({61, 61, 91}, {-0.3f, -0.3f, -0.45f}, voxel, f);
  PixelGrid grid;
  grid.width = 29;
  grid.height = 27;
  grid.pixel = 0.017f;
  grid.origin = {-0.238f, -0.221f};
  BodyView view = sphereView(grid, back, 0.2f);
  BodyView small = sphereView(grid, front, 0.06f);
  for (size_t k = 0; k < grid.pixelCount(); ++k)
    if (small.mask[k])
      view.front.values[k] = small.front.values[k];
  const float d = 0.03f;
  Image z = solveDepth(field, view, constantImage(grid, d));
  int overBoth = 0;
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      glm::vec2 p = grid.centre(i, j);
      float rho = std::hypot(p.x, p.y);
      CAPTURE(i, j, rho);
      if (rho < 0.8f * (0.06f + d)) {
        float exact = front.z + std::sqrt((0.06f + d) * (0.06f + d) - rho * rho);
        CHECK(std::abs(z.at(i, j) - exact) < 0.05f * voxel);
        ++overBoth;
      } else if (rho > 0.06f + d + 0.02f && rho < 0.8f * (0.2f + d)) {
        float exact = back.z + std::sqrt((0.2f + d) * (0.2f + d) - rho * rho);
        CHECK(std::abs(z.at(i, j) - exact) < 0.05f * voxel);
      }
    }
  CHECK(overBoth > 4);
}

TEST_CASE("solve depth: NaN distances are skipped; mismatched inputs are refused") {
  ScalarField field = sampleField({9, 9, 9}, {-0.4f, -0.4f, -0.4f}, 0.1f,
                                  [](glm::vec3 p) { return glm::length(p) - 0.2f; });
  PixelGrid grid;
  grid.width = 5;
  grid.height = 3;
  grid.pixel = 0.1f;
  grid.origin = {-0.2f, -0.1f};
  BodyView view = sphereView(grid, {0, 0, 0}, 0.2f);
  Image distance = constantImage(grid, 0.05f);
  distance.values[4] = NAN;
  SolveDepthStats stats;
  Image z = solveDepth(field, view, distance, {}, &stats);
  CHECK(std::isnan(z.values[4]));
  CHECK(stats.skipped == 1);
  distance.grid.width = 4;
  CHECK_THROWS_AS(solveDepth(field, view, distance), InputError);
  distance.grid.width = 5;
  field.grid.dims.z = 1;
  CHECK_THROWS_AS(solveDepth(field, view, distance), InputError);
}

TEST_CASE("solve depth: body view, propagation and depth compose on a sphere") {
  // The three stages end to end: an icosphere body seen from the front, an outline circle of
  // radius R around it whose pixels carry the distance R - r, propagation inside (a constant
  // stays constant), and the depth solve: the garment is the sphere of radius R.
  const glm::vec3 c{0.004f, 0.011f, -0.02f};
  const float r = 0.2f, R = 0.26f, voxel = 0.01f;
  ScalarField field = sampleField({71, 67, 73}, {-0.35f, -0.33f, -0.38f}, voxel,
                                  [&](glm::vec3 p) { return glm::length(p - c) - r; });
  PixelGrid grid;
  grid.width = 75;
  grid.height = 69;
  grid.pixel = 0.0081f;
  grid.origin = {-0.3f, -0.27f};
  BodyView view = renderBodyView(makeIcosphere(c, r, 4), grid);
  Image distance;
  distance.grid = grid;
  distance.values.assign(grid.pixelCount(), NAN);
  std::vector<uint8_t> classes(grid.pixelCount(), uint8_t(PixelClass::Outside));
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      glm::vec2 p = grid.centre(i, j);
      float rho = std::hypot(p.x - c.x, p.y - c.y);
      if (rho > R)
        continue;
      size_t k = grid.index(i, j);
      bool contour = rho > R - 1.5f * grid.pixel;
      classes[k] = uint8_t(contour ? PixelClass::Fixed : PixelClass::Free);
      distance.values[k] = contour ? R - r : 0.0f;
    }
  PropagateStats propagated = propagate(distance, classes);
  CHECK(propagated.converged);
  SolveDepthStats stats;
  Image z = solveDepth(field, view, distance, {}, &stats);
  CHECK(stats.skipped == size_t(std::count(classes.begin(), classes.end(), 0)));
  int checked = 0;
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      glm::vec2 p = grid.centre(i, j);
      float rho = std::hypot(p.x - c.x, p.y - c.y);
      size_t k = grid.index(i, j);
      CAPTURE(i, j, rho);
      if (classes[k] == 0) {
        REQUIRE(std::isnan(z.values[k]));
      } else if (rho < 0.9f * R) {
        CHECK(distance.values[k] == Approx(R - r).margin(1e-5));
        float exact = c.z + std::sqrt(R * R - rho * rho);
        CHECK(std::abs(z.values[k] - exact) < 0.03f * voxel);
        if (view.mask[k]) // in front of the body where over it
          CHECK(z.values[k] > view.front.values[k]);
        ++checked;
      }
    }
  CHECK(checked > 1000);
}

TEST_CASE("solve depth: each ray's depth is its own, whatever the rest of its row holds") {
  // The solver walks several rays of a row side by side. Over two spheres (front-most roots,
  // rays that miss: the closest depth) and over a field that is not a distance (three times a
  // sphere's, so that the layer skipping overshoots and the walk falls back to its layer scan),
  // with distances varying per pixel, solving a pixel with its row's other pixels removed (NaN)
  // must give the same bits as solving the whole image.
  auto [grid, view, distance] = rowCase(37, 9, 0.013f, {-0.25f, -0.05f}, [](int i, int j) {
    return 0.005f + 0.004f * float((i * 7 + j * 3) % 11);
  });
  for (const ScalarField& field : rowTestFields()) {
    SolveDepthStats allStats;
    Image all = solveDepth(field, view, distance, {}, &allStats);
    CHECK(allStats.solved > 0);
    CHECK(allStats.closest > 0); // rays past the spheres' sides find no root
    for (int stride : {2, 3, 5, 37}) {
      for (int offset = 0; offset < stride; ++offset) {
        Image sparse = distance;
        for (int j = 0; j < grid.height; ++j)
          for (int i = 0; i < grid.width; ++i)
            if ((i + j) % stride != offset)
              sparse.values[grid.index(i, j)] = NAN;
        Image z = solveDepth(field, view, sparse);
        for (size_t k = 0; k < grid.pixelCount(); ++k) {
          CAPTURE(stride, offset, k);
          if (std::isnan(sparse.values[k]))
            CHECK(std::isnan(z.values[k]));
          else
            CHECK(std::bit_cast<uint32_t>(z.values[k]) == std::bit_cast<uint32_t>(all.values[k]));
        }
      }
    }
  }
}

TEST_CASE("solve depth: the 8-ray vector walk gives the one-ray walk's bits") {
  // Where the CPU has AVX2 the rays of a row are stepped 8 at a time, two groups of 8 side by side
  // (vectorWalk, the default); that must not change a bit. Over two spheres (front-most roots,
  // rays past their sides that take the closest depth), a field that is not a distance (the layer
  // skipping overshoots and the walk falls back to its layer scan) and a step cap of 2 (walks cut
  // off early), with distances varying per pixel, NaN pixels, and rows whose last 16 pixels are
  // two groups, the second partial (61 = 3 * 16 + 13), or a single partial group (53).
  for (int width : {61, 53}) {
    auto [grid, view, distance] = rowCase(width, 23, 0.0081f, {-0.25f, -0.09f}, [](int i, int j) {
      return (i * 5 + j) % 13 == 0 ? NAN : -0.004f + 0.003f * float((i * 7 + j * 3) % 17);
    });
    for (const ScalarField& field : rowTestFields())
      for (int maxSteps : {4096, 2}) {
        SolveDepthOptions vector, scalar;
        vector.maxSteps = scalar.maxSteps = maxSteps;
        scalar.vectorWalk = false;
        SolveDepthStats vectorStats, scalarStats;
        Image a = solveDepth(field, view, distance, vector, &vectorStats);
        Image b = solveDepth(field, view, distance, scalar, &scalarStats);
        CHECK(scalarStats.solved > 0);
        CHECK(scalarStats.closest > 0);
        CHECK(vectorStats.solved == scalarStats.solved);
        CHECK(vectorStats.closest == scalarStats.closest);
        for (size_t k = 0; k < grid.pixelCount(); ++k) {
          CAPTURE(width, maxSteps, k, a.values[k], b.values[k]);
          REQUIRE(std::bit_cast<uint32_t>(a.values[k]) == std::bit_cast<uint32_t>(b.values[k]));
        }
      }
  }
}
