// Pixel classes of figure 5 on a disk and on an axis-aligned square (exact counts), values
// carried by border pixels, grids whose sizes are not multiples of 8, and a jagged outline with
// vertices on pixel rows against the scanline rule applied to every edge.
#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "outline_pixels.h"

using namespace gs;

namespace {

constexpr uint8_t kOutside = uint8_t(PixelClass::Outside);
constexpr uint8_t kBorder = uint8_t(PixelClass::Fixed);
constexpr uint8_t kInside = uint8_t(PixelClass::Free);

// Circle of radius r around c, n points counter-clockwise, z = 0.5 + x, d = 2 + y.
std::vector<glm::vec4> disk(glm::vec2 c, float r, int n) {
  std::vector<glm::vec4> points;
  for (int k = 0; k < n; ++k) {
    float a = 6.2831853f * float(k) / float(n);
    glm::vec2 p = c + r * glm::vec2(std::cos(a), std::sin(a));
    points.push_back({p.x, p.y, 0.5f + p.x, 2.0f + p.y});
  }
  return points;
}

// Checks that no inside pixel has an outside 8-neighbour (the border separates them).
void requireBorderSeparates(const OutlinePixels& px) {
  const PixelGrid& g = px.grid;
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      if (px.classes[g.index(i, j)] != kInside)
        continue;
      REQUIRE(i > 0);
      REQUIRE(j > 0);
      REQUIRE(i < g.width - 1);
      REQUIRE(j < g.height - 1);
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          CAPTURE(i, j, di, dj);
          REQUIRE(px.classes[g.index(i + di, j + dj)] != kOutside);
        }
    }
}

} // namespace

TEST_CASE("outline pixels: a disk, for pixel sizes giving widths that are not multiples of 8") {
  // Border pixels lie within half a pixel diagonal (0.71 pixel) of the circle, plus the polygon's
  // sagitta; inside pixels' centres are inside it and the area counts bracket pi r^2.
  const glm::vec2 c{0.0137f, -0.0071f};
  const float r = 0.05f;
  std::vector<glm::vec4> points = disk(c, r, 400);
  for (float pixel : {0.002f, 0.0013f, 0.0021f, 0.0047f}) {
    CAPTURE(pixel);
    OutlinePixels px = outlinePixels(points, {pixel, 2});
    const PixelGrid& g = px.grid;
    CHECK(std::abs(g.origin.x / pixel - std::round(g.origin.x / pixel)) < 1e-3f);
    CHECK(std::abs(g.origin.y / pixel - std::round(g.origin.y / pixel)) < 1e-3f);
    // The margin: rows and columns 0, 1 and the last two hold no border pixel.
    size_t border = 0, inside = 0;
    for (int j = 0; j < g.height; ++j)
      for (int i = 0; i < g.width; ++i) {
        size_t k = g.index(i, j);
        glm::vec2 p = g.centre(i, j);
        float rho = glm::distance(p, c);
        CAPTURE(i, j, rho / pixel);
        if (px.classes[k] == kBorder) {
          ++border;
          CHECK(std::abs(rho - r) <= 0.71f * pixel + 1e-4f);
          CHECK((i >= 2 && j >= 2 && i < g.width - 2 && j < g.height - 2));
          // Values interpolated at the nearest point of the edges meeting the pixel's square; the
          // outline's nearest point may lie just past the square, so within half a pixel of it
          // along the curve (z = 0.5 + x, d = 2 + y change by at most 1 per metre).
          glm::vec2 foot = c + (p - c) * (r / rho);
          CHECK(px.depth.values[k] == Approx(0.5f + foot.x).margin(0.5f * pixel));
          CHECK(px.distance.values[k] == Approx(2.0f + foot.y).margin(0.5f * pixel));
        } else if (px.classes[k] == kInside) {
          ++inside;
          CHECK(rho < r);
          CHECK(std::isnan(px.depth.values[k]));
        } else {
          CHECK(px.classes[k] == kOutside);
          CHECK(rho > r - 0.71f * pixel);
          CHECK(std::isnan(px.distance.values[k]));
        }
      }
    CHECK(border == px.borderPixels);
    CHECK(inside == px.insidePixels);
    double area = 3.14159265 * r * r / (double(pixel) * pixel);
    CHECK(double(inside) < area);
    CHECK(double(inside + border) > area);
    requireBorderSeparates(px);
    // Inside pixels start at the mean of the border distances.
    double sum = 0.0;
    float insideValue = NAN;
    for (size_t k = 0; k < g.pixelCount(); ++k) {
      if (px.classes[k] == kBorder)
        sum += px.distance.values[k];
      if (px.classes[k] == kInside)
        insideValue = px.distance.values[k];
    }
    CHECK(insideValue == Approx(sum / double(border)).epsilon(1e-5));
  }
}

TEST_CASE("outline pixels: an axis-aligned rectangle with long edges gives exact counts") {
  // Rectangle [x0, x1] x [y0, y1] with 4 points, pixel 3 mm. A pixel is border when its square
  // meets the rectangle's boundary: its square meets the closed rectangle but is not inside the
  // open one. Inside: the others whose centre is inside.
  const float x0 = 0.0101f, x1 = 0.0499f, y0 = 0.0203f, y1 = 0.0397f, pixel = 0.003f;
  std::vector<glm::vec4> points = {{x0, y0, 0, 1}, {x1, y0, 0, 1}, {x1, y1, 0, 1}, {x0, y1, 0, 1}};
  OutlinePixels px = outlinePixels(points, {pixel, 3});
  const PixelGrid& g = px.grid;
  size_t expectedBorder = 0, expectedInside = 0;
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      glm::vec2 p = g.centre(i, j);
      float h = 0.5f * pixel;
      bool meets = p.x + h >= x0 && p.x - h <= x1 && p.y + h >= y0 && p.y - h <= y1;
      bool within = p.x - h > x0 && p.x + h < x1 && p.y - h > y0 && p.y + h < y1;
      bool centreIn = p.x > x0 && p.x < x1 && p.y > y0 && p.y < y1;
      uint8_t expected = meets && !within ? kBorder : (centreIn ? kInside : kOutside);
      expectedBorder += expected == kBorder;
      expectedInside += expected == kInside;
      CAPTURE(i, j);
      CHECK(px.classes[g.index(i, j)] == expected);
    }
  CHECK(px.borderPixels == expectedBorder);
  CHECK(px.insidePixels == expectedInside);
  CHECK(expectedInside > 0);
  requireBorderSeparates(px);
}

TEST_CASE("outline pixels: input checks") {
  std::vector<glm::vec4> points = disk({0.0f, 0.0f}, 1.0f, 64);
  CHECK_THROWS_WITH(outlinePixels(points, {0.0f, 2}), Catch::Contains("pixel = 0"));
  CHECK_THROWS_WITH(outlinePixels(points, {1e-4f, 2}), Catch::Contains("more than the limit"));
  points[5].w = NAN;
  CHECK_THROWS_WITH(outlinePixels(points, {0.01f, 2}), Catch::Contains("point 5"));
  std::vector<glm::vec4> two = {{0, 0, 0, 0}, {1, 0, 0, 0}};
  CHECK_THROWS_WITH(outlinePixels(two), Catch::Contains("2 point(s)"));
}

TEST_CASE("outline pixels: inside pixels follow the even-odd scanline rule over every edge") {
  // A jagged outline whose vertices sit exactly on pixel-centre rows (pixel 0.25 m, y on the
  // lattice) and whose edges span from one row to many, so that rows start and end exactly at
  // vertices: the rule's edge cases at the ends of each edge's row span. Reference: for each row,
  // the crossings of all edges with (a.y > y) != (b.y > y), sorted, pairs [ceil, floor] inside.
  const float pixel = 0.25f;
  std::vector<glm::vec4> points;
  const int teeth = 7;
  for (int k = 0; k <= teeth; ++k) // the bottom: a saw of teeth 1 to 3 rows high
    points.push_back({0.1f + 1.3f * float(k), pixel * float(2 + (k * 5) % 4), 0.0f, 1.0f});
  points.push_back({0.1f + 1.3f * float(teeth) + 0.6f, pixel * 31.0f, 0.0f, 1.0f});
  points.push_back({3.7f, pixel * 18.0f, 0.0f, 1.0f}); // a notch down from the top
  points.push_back({2.3f, pixel * 31.0f, 0.0f, 1.0f});
  points.push_back({-0.4f, pixel * 25.0f, 0.0f, 1.0f});
  OutlinePixels px = outlinePixels(points, {pixel, 2});
  const PixelGrid& g = px.grid;
  std::vector<glm::vec2> inPixels;
  for (const glm::vec4& p : points)
    inPixels.push_back(g.toPixel(glm::vec2(p)));
  size_t inside = 0;
  for (int j = 0; j < g.height; ++j) {
    const float y = float(j);
    std::vector<float> xs;
    for (size_t e = 0; e < inPixels.size(); ++e) {
      glm::vec2 a = inPixels[e], b = inPixels[(e + 1) % inPixels.size()];
      if ((a.y > y) != (b.y > y))
        xs.push_back(a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y));
    }
    std::sort(xs.begin(), xs.end());
    for (int i = 0; i < g.width; ++i) {
      bool centreIn = false;
      for (size_t r = 0; r + 1 < xs.size(); r += 2)
        centreIn |= std::ceil(xs[r]) <= float(i) && float(i) <= std::floor(xs[r + 1]);
      const uint8_t c = px.classes[g.index(i, j)];
      CAPTURE(i, j);
      if (c == kBorder)
        continue; // the border rule comes first
      CHECK(c == (centreIn ? kInside : kOutside));
      inside += centreIn;
    }
  }
  CHECK(inside == px.insidePixels);
  CHECK(inside > 100);
  requireBorderSeparates(px);
}
