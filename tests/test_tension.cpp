// Tension on analytic bodies: two vertical cylinders (legs) under a wide outline get a smooth,
// concave bridge between them instead of the dip of the plain d-offset; a garment over a single
// sphere is barely changed.
#include <cmath>
#include <functional>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "classify.h"
#include "infer.h"
#include "outline_pixels.h"
#include "propagate.h"
#include "solve_depth.h"
#include "tension.h"

using namespace gs;

namespace {

using Distance = std::function<float(glm::vec3)>;
const float kVoxel = 0.01f;

// Field on x, y in [-0.4, 0.4] x [-0.3, 0.3], z in [-0.4, 0.4], voxel 1 cm.
ScalarField sampleField(const Distance& f) {
  ScalarField field;
  field.grid.dims = {81, 61, 81};
  field.grid.origin = {-0.4f, -0.3f, -0.4f};
  field.grid.voxel = kVoxel;
  field.values.resize(field.grid.sampleCount());
  for (int k = 0; k < 81; ++k)
    for (int j = 0; j < 61; ++j)
      for (int i = 0; i < 81; ++i)
        field.values[field.grid.index(i, j, k)] = f(field.grid.position(i, j, k));
  return field;
}

// The view of a body given its front half-thickness h(x, y) (NaN off the body), z symmetric.
BodyView analyticView(const PixelGrid& grid, const std::function<float(glm::vec2)>& h) {
  BodyView view;
  view.grid = grid;
  const size_t n = grid.pixelCount();
  view.mask.assign(n, 0);
  view.crossings.assign(n, 0);
  view.front.grid = view.back.grid = grid;
  view.front.values.assign(n, NAN);
  view.back.values.assign(n, NAN);
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      float t = h(grid.centre(i, j));
      if (!std::isfinite(t))
        continue;
      size_t k = grid.index(i, j);
      view.mask[k] = 1;
      view.crossings[k] = 2;
      view.front.values[k] = t;
      view.back.values[k] = -t;
    }
  return view;
}

ClosedOutline rectangleOutline(glm::vec2 lo, glm::vec2 hi, float spacing) {
  std::vector<glm::vec2> corners = {lo, {hi.x, lo.y}, hi, {lo.x, hi.y}};
  ClosedOutline outline;
  for (size_t c = 0; c < 4; ++c) {
    glm::vec2 a = corners[c], b = corners[(c + 1) % 4];
    int steps = std::max(1, int(std::ceil(glm::distance(a, b) / spacing)));
    outline.breakpointIndices.push_back(outline.points.size());
    outline.breakpoints.push_back(BreakpointId(c));
    outline.segments.push_back({SegmentId(c), false});
    for (int k = 0; k < steps; ++k)
      outline.points.push_back(a + (b - a) * (float(k) / float(steps)));
  }
  return outline;
}

struct Solved {
  OutlinePixels pixels;
  BodyView view;
  Image depth;
};

// The panel before tension: classify, infer, pixels, propagate, solve (as OutlineSolver does).
Solved solvePanel(const ScalarField& field, const std::function<float(glm::vec2)>& h,
                  const ClosedOutline& outline, float pixel) {
  Solved s;
  PixelGrid big;
  big.width = 201;
  big.height = 151;
  big.pixel = 0.004f;
  big.origin = {-0.4f, -0.3f};
  BodyView bigView = analyticView(big, h);
  std::vector<SegmentClass> classes = classifySegments(outline, bigView);
  InferredOutline inferred = inferOutline(outline, classes, field, bigView);
  s.pixels = outlinePixels(inferred.points, {pixel, 2});
  s.view = analyticView(s.pixels.grid, h);
  propagate(s.pixels.distance, s.pixels.classes);
  Image unknown = s.pixels.distance;
  for (size_t k = 0; k < unknown.values.size(); ++k)
    if (s.pixels.classes[k] != uint8_t(PixelClass::Free))
      unknown.values[k] = NAN;
  s.depth = solveDepth(field, s.view, unknown);
  for (size_t k = 0; k < unknown.values.size(); ++k)
    if (s.pixels.classes[k] == uint8_t(PixelClass::Fixed))
      s.depth.values[k] = s.pixels.depth.values[k];
  return s;
}

} // namespace

TEST_CASE("tension: two legs under a wide outline are bridged without a dip") {
  // Legs: cylinders along y at x = +-0.1, radius 0.07. The outline x in [-0.25, 0.25] is a
  // band whose top and bottom cross the legs (borders) at the corners' distance
  // d = 0.25 - 0.17 = 0.08. Without tension the front follows the union of the two offset
  // cylinders (radius 0.15), dipping to z = sqrt(0.15^2 - 0.1^2) = 0.112 at x = 0 from 0.15 over
  // each leg. With tension, each interior row is a concave bridge in the gap: no interior
  // minimum, second differences <= 0 (up to 1e-4 m of rounding and smoothing), and above the
  // untensioned z.
  const float r = 0.07f;
  auto legs = [&](glm::vec3 p) {
    float a = std::hypot(p.x - 0.1f, p.z) - r, b = std::hypot(p.x + 0.1f, p.z) - r;
    return std::min(a, b);
  };
  auto h = [&](glm::vec2 p) {
    for (float cx : {-0.1f, 0.1f})
      if (std::abs(p.x - cx) < r)
        return std::sqrt(r * r - (p.x - cx) * (p.x - cx));
    return float(NAN);
  };
  ScalarField field = sampleField(legs);
  ClosedOutline outline = rectangleOutline({-0.25f, -0.12f}, {0.25f, 0.12f}, 0.004f);
  for (float pixel : {0.004f, 0.0033f}) {
    CAPTURE(pixel);
    Solved s = solvePanel(field, h, outline, pixel);
    const PixelGrid& g = s.pixels.grid;
    Image before = s.depth;
    std::vector<uint8_t> bridged;
    TensionStats stats =
        applyTension(field, s.view, s.pixels.classes, s.pixels.distance, s.depth, {}, &bridged);
    CHECK(stats.bridges > 0);
    CHECK(stats.bridgedPixels > 0);
    int rowsChecked = 0;
    for (int j = 0; j < g.height; ++j) {
      float y = g.centre(0, j).y;
      if (std::abs(y) > 0.08f)
        continue; // rows near the border rows meet the rim's own depth
      ++rowsChecked;
      // Pixels of the gap between the eroded legs: |x| <= 0.05.
      std::vector<float> z, z0;
      for (int i = 0; i < g.width; ++i) {
        float x = g.centre(i, j).x;
        if (std::abs(x) <= 0.05f) {
          z.push_back(s.depth.at(i, j));
          z0.push_back(before.at(i, j));
          CHECK(bridged[g.index(i, j)] == 1);
        }
      }
      REQUIRE(z.size() >= 20);
      CAPTURE(j, y);
      // Before: the dip (the middle is more than 2 cm behind the gap's ends).
      CHECK(z0[z0.size() / 2] < std::min(z0.front(), z0.back()) - 0.02f);
      float lowestEnd = std::min(z.front(), z.back());
      for (size_t k = 0; k < z.size(); ++k) {
        CAPTURE(k, z[k], z0[k]);
        CHECK(z[k] >= lowestEnd - 1e-4f);
        CHECK(z[k] >= z0[k] - 1e-4f);
        if (k > 0 && k + 1 < z.size())
          CHECK(z[k - 1] - 2.0f * z[k] + z[k + 1] <= 1e-4f);
      }
      // Still in front of the legs and outside them everywhere in the row.
      for (int i = 0; i < g.width; ++i) {
        if (s.pixels.classes[g.index(i, j)] != uint8_t(PixelClass::Free))
          continue;
        glm::vec2 p = g.centre(i, j);
        CHECK(legs({p.x, p.y, s.depth.at(i, j)}) >= -0.5f * kVoxel);
      }
    }
    CHECK(rowsChecked > 30);
  }
}

TEST_CASE("tension: a garment over a single sphere is barely changed") {
  // Sphere of radius 0.2; a disk outline of radius 0.25 off it (a silhouette at d = 0.05). No
  // row has two body runs, so nothing is bridged, and the smoothing, which acts only near
  // bridges, leaves the offset sphere as it was.
  const float r = 0.2f;
  auto sphere = [&](glm::vec3 p) { return glm::length(p) - r; };
  auto h = [&](glm::vec2 p) {
    float rho2 = p.x * p.x + p.y * p.y;
    return rho2 < r * r ? std::sqrt(r * r - rho2) : float(NAN);
  };
  ScalarField field = sampleField(sphere);
  ClosedOutline outline;
  for (int k = 0; k < 400; ++k) {
    float a = 6.2831853f * float(k) / 400.0f;
    outline.points.push_back(0.25f * glm::vec2(std::cos(a), std::sin(a)));
  }
  outline.breakpointIndices = {0};
  outline.breakpoints = {0};
  outline.segments = {{0, false}};
  Solved s = solvePanel(field, h, outline, 0.004f);
  Image before = s.depth;
  TensionStats stats = applyTension(field, s.view, s.pixels.classes, s.pixels.distance, s.depth);
  CHECK(stats.bridges == 0);
  size_t inside = 0, small = 0;
  float worst = 0.0f;
  for (size_t k = 0; k < before.values.size(); ++k) {
    if (s.pixels.classes[k] != uint8_t(PixelClass::Free))
      continue;
    ++inside;
    float change = std::abs(s.depth.values[k] - before.values[k]);
    small += change < 0.001f;
    worst = std::max(worst, change);
  }
  CHECK(inside > 10000);
  CHECK(small == inside);
  CHECK(worst == 0.0f);
}

TEST_CASE("tension: arrays of different sizes are refused") {
  ScalarField field = sampleField([](glm::vec3 p) { return glm::length(p) - 0.1f; });
  PixelGrid grid;
  grid.width = 10;
  grid.height = 7;
  grid.pixel = 0.01f;
  BodyView view = analyticView(grid, [](glm::vec2) { return float(NAN); });
  std::vector<uint8_t> classes(grid.pixelCount(), 0);
  Image distance{grid, std::vector<float>(grid.pixelCount(), 0.0f)};
  Image depth = distance;
  depth.values.pop_back();
  CHECK_THROWS_WITH(applyTension(field, view, classes, distance, depth),
                    Catch::Contains("share one 10x7 grid"));
}
