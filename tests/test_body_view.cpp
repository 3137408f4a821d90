// Front view of the body: coverage, fill rule and depths against analytic shapes.
#include <cmath>

#include <catch2/catch.hpp>

#include "body_view.h"
#include "error.h"
#include "primitives.h"

using namespace gs;

namespace {

// A grid whose pixel centres are exact binary fractions: pixel 1/64 m, centre (0, 0) at
// (-0.5, -0.5) m.
PixelGrid binaryGrid(int width, int height) {
  PixelGrid g;
  g.width = width;
  g.height = height;
  g.pixel = 1.0f / 64.0f;
  g.origin = {-0.5f, -0.5f};
  return g;
}

} // namespace

TEST_CASE("body view: a box whose edges run through pixel centres covers each centre once") {
  // Box x in [-0.25, 0.25], y in [-0.125, 0.375]: pixel columns 16..48 and rows 24..56 lie on
  // its outline. The top-left rule keeps the left column and the top row, drops the right
  // column and the bottom row: exactly 32 x 32 pixels, each crossed twice (front and back face),
  // the diagonals of the faces included.
  TriangleMesh box = makeBox({-0.25f, -0.125f, -0.1f}, {0.25f, 0.375f, 0.2f});
  for (unsigned threads : {1u, 2u}) {
    BodyViewOptions options;
    options.threads = threads;
    BodyView view = renderBodyView(box, binaryGrid(61, 67), options);
    REQUIRE(view.mask.size() == 61 * 67);
    size_t covered = 0;
    for (int j = 0; j < 67; ++j)
      for (int i = 0; i < 61; ++i) {
        size_t k = view.grid.index(i, j);
        bool inside = i >= 16 && i < 48 && j > 24 && j <= 56;
        CAPTURE(i, j, threads);
        REQUIRE(bool(view.mask[k]) == inside);
        REQUIRE(view.crossings[k] == (inside ? 2 : 0));
        if (inside) {
          ++covered;
          CHECK(view.front.values[k] == Approx(0.2f).margin(1e-6));
          CHECK(view.back.values[k] == Approx(-0.1f).margin(1e-6));
        } else {
          CHECK(std::isnan(view.front.values[k]));
          CHECK(std::isnan(view.back.values[k]));
        }
      }
    CHECK(covered == 32 * 32);
  }
}

TEST_CASE("body view: a box off the pixel lattice covers the centres strictly inside") {
  glm::vec3 lo{-0.3117f, -0.2009f, 0.05f}, hi{0.1733f, 0.2871f, 0.31f};
  TriangleMesh box = makeBox(lo, hi);
  PixelGrid g;
  g.width = 45;
  g.height = 53;
  g.pixel = 0.0137f;
  g.origin = {-0.33f, -0.35f};
  BodyView view = renderBodyView(box, g);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      glm::vec2 c = g.centre(i, j);
      bool inside = c.x > lo.x && c.x < hi.x && c.y > lo.y && c.y < hi.y;
      CAPTURE(i, j);
      REQUIRE(bool(view.mask[g.index(i, j)]) == inside);
      if (inside) {
        CHECK(view.front.at(i, j) == Approx(hi.z).margin(1e-6));
        CHECK(view.back.at(i, j) == Approx(lo.z).margin(1e-6));
      }
    }
}

TEST_CASE("body view: a flat fan around a pixel centre counts every centre once") {
  // Eight triangles around vertex (0, 0), a pixel centre, with rim vertices on pixel centres:
  // spokes and rim run through centres. Every centre strictly inside the octagon is covered by
  // exactly one triangle; none is covered twice.
  TriangleMesh fan;
  fan.positions.push_back({0.0f, 0.0f, 0.0f});
  const int rim[8][2] = {{8, 0}, {8, 8}, {0, 8}, {-8, 8}, {-8, 0}, {-8, -8}, {0, -8}, {8, -8}};
  for (const auto& r : rim)
    fan.positions.push_back({float(r[0]) / 64.0f, float(r[1]) / 64.0f, 0.01f});
  for (uint32_t k = 0; k < 8; ++k)
    fan.indices.insert(fan.indices.end(), {0u, 1 + k, 1 + (k + 1) % 8});
  PixelGrid g = binaryGrid(29, 31); // centre (0, 0) m is pixel (32, 32): shift the grid
  g.origin = {-14.0f / 64.0f, -15.0f / 64.0f};
  BodyView view = renderBodyView(fan, g);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      int x = i - 14, y = j - 15; // pixel offsets from the fan's centre
      bool interior = std::abs(x) < 8 && std::abs(y) < 8;
      CAPTURE(x, y);
      REQUIRE(view.crossings[g.index(i, j)] <= 1);
      if (interior)
        REQUIRE(view.crossings[g.index(i, j)] == 1);
    }
  // The centre vertex is z 0 and the rim 0.01: depth grows linearly with the square distance.
  CHECK(view.front.at(14, 15) == Approx(0.0f).margin(1e-7));
  CHECK(view.front.at(18, 15) == Approx(0.005f).margin(1e-6));
}

TEST_CASE("body view: an icosphere against the analytic sphere") {
  // Facets lie inside the sphere by at most sag = r (1 - cos(circumradius angle)), the angle
  // being edge angle / sqrt(3) for the near-equilateral facets (0.6 used); along the view ray
  // that becomes sag / cos(facet tilt), the tilt being at most the sphere normal's angle to z
  // plus an edge angle. Every centre within r - 2 sag of the axis
  // is covered, none beyond r; crossings are 2 on covered pixels (closed mesh).
  const glm::vec3 c{0.031f, -0.017f, 0.12f};
  const float r = 0.4f;
  TriangleMesh sphere = makeIcosphere(c, r, 4);
  // Longest edge angle of the mesh, from the mesh itself.
  float edgeAngle = 0.0f;
  for (size_t t = 0; t < sphere.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      glm::vec3 a = sphere.positions[sphere.indices[3 * t + size_t(k)]] - c;
      glm::vec3 b = sphere.positions[sphere.indices[3 * t + size_t((k + 1) % 3)]] - c;
      float cosine = (a.x * b.x + a.y * b.y + a.z * b.z) / (r * r);
      edgeAngle = std::max(edgeAngle, std::acos(std::min(1.0f, cosine)));
    }
  const float sag = r * (1.0f - std::cos(0.6f * edgeAngle));
  for (int n : {97, 130}) {
    PixelGrid g;
    g.width = n;
    g.height = n + 3;
    g.pixel = 1.0f / float(n);
    g.origin = {-0.5f, -0.5f};
    BodyView view = renderBodyView(sphere, g);
    size_t covered = 0;
    for (int j = 0; j < g.height; ++j)
      for (int i = 0; i < g.width; ++i) {
        glm::vec2 p = g.centre(i, j);
        float rho = std::hypot(p.x - c.x, p.y - c.y);
        size_t k = g.index(i, j);
        CAPTURE(n, i, j, rho);
        if (rho < r - 2.0f * sag)
          REQUIRE(view.mask[k] == 1);
        if (rho > r)
          REQUIRE(view.mask[k] == 0);
        REQUIRE(view.crossings[k] % 2 == 0);
        if (!view.mask[k])
          continue;
        ++covered;
        REQUIRE(view.crossings[k] == 2);
        if (rho < 0.9f * r) {
          float height = std::sqrt(r * r - rho * rho);
          float tilt = std::acos(height / r) + edgeAngle;
          float tolerance = sag / std::cos(tilt) + 1e-5f;
          CHECK(std::abs(view.front.values[k] - (c.z + height)) < tolerance);
          CHECK(std::abs(view.back.values[k] - (c.z - height)) < tolerance);
        }
      }
    // Area: between the disks of radius r - 2 sag and r, in pixels, with one pixel of slack
    // per boundary pixel.
    double area = double(covered) * g.pixel * g.pixel;
    double outer = M_PI * r * r, inner = M_PI * (r - 2 * sag) * (r - 2 * sag);
    double slack = 2.0 * M_PI * r * g.pixel;
    CHECK(area < outer + slack);
    CHECK(area > inner - slack);
  }
}

TEST_CASE("body view: bad input is refused") {
  TriangleMesh box = makeBox({0, 0, 0}, {0.1f, 0.1f, 0.1f});
  PixelGrid g = binaryGrid(9, 9);
  SECTION("pixel size") {
    g.pixel = 0.0f;
    CHECK_THROWS_AS(renderBodyView(box, g), InputError);
  }
  SECTION("index past the vertex count") {
    box.indices[4] = 99;
    CHECK_THROWS_AS(renderBodyView(box, g), InputError);
  }
  SECTION("non-finite vertex") {
    box.positions[2].z = NAN;
    CHECK_THROWS_AS(renderBodyView(box, g), InputError);
  }
  SECTION("an empty grid gives empty images") {
    g.width = 0;
    BodyView view = renderBodyView(box, g);
    CHECK(view.mask.empty());
    CHECK(view.front.values.empty());
  }
}
