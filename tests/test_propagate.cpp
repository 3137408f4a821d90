// Contour-value propagation (section 5 of Turquin et al. 2004): the multigrid solver against
// closed-form harmonic functions, against plain Jacobi run to convergence, and its work bound.
#include <bit>
#include <cmath>
#include <functional>

#include <catch2/catch.hpp>

#include "error.h"
#include "propagate.h"

using namespace gs;

namespace {

using Region = std::function<bool(float x, float y)>;
using Field = std::function<double(double x, double y)>;

struct Problem {
  Image image;
  std::vector<uint8_t> classes;
};

// Pixels of a width x height grid over [-1, 1] (the longer side) inside `region`: those with a
// neighbour outside it or past the image border are Fixed with value `boundary`, the rest Free
// (value NaN, so a missed write shows). Pixels outside hold -7 to check they are left alone.
Problem makeProblem(int width, int height, const Region& region, const Field& boundary) {
  Problem p;
  PixelGrid& g = p.image.grid;
  g.width = width;
  g.height = height;
  g.pixel = 2.0f / float(std::max(width, height));
  g.origin = {-1.0f + 0.5f * g.pixel, -1.0f + 0.5f * g.pixel};
  p.image.values.assign(g.pixelCount(), -7.0f);
  p.classes.assign(g.pixelCount(), uint8_t(PixelClass::Outside));
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i) {
      glm::vec2 c = g.centre(i, j);
      if (!region(c.x, c.y))
        continue;
      bool border = false;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          glm::vec2 q = g.centre(i + di, j + dj);
          bool inImage = i + di >= 0 && i + di < width && j + dj >= 0 && j + dj < height;
          border = border || !inImage || !region(q.x, q.y);
        }
      size_t k = g.index(i, j);
      p.classes[k] = uint8_t(border ? PixelClass::Fixed : PixelClass::Free);
      p.image.values[k] = border ? float(boundary(c.x, c.y)) : NAN;
    }
  return p;
}

// Largest |value - exact| over the Free pixels.
double maxError(const Problem& p, const Field& exact) {
  double worst = 0.0;
  for (int j = 0; j < p.image.grid.height; ++j)
    for (int i = 0; i < p.image.grid.width; ++i) {
      size_t k = p.image.grid.index(i, j);
      if (p.classes[k] != uint8_t(PixelClass::Free))
        continue;
      glm::vec2 c = p.image.grid.centre(i, j);
      double e = std::abs(double(p.image.values[k]) - exact(c.x, c.y));
      worst = std::isnan(e) ? INFINITY : std::max(worst, e);
    }
  return worst;
}

bool disk(float x, float y) {
  return x * x + y * y < 0.9f * 0.9f;
}

// An annulus with two round holes and a square notch: several boundary pieces, thin necks.
bool holedAnnulus(float x, float y) {
  float r = std::hypot(x, y);
  return r < 0.95f && r > 0.2f && std::hypot(x - 0.55f, y) > 0.13f &&
         std::hypot(x + 0.3f, y + 0.45f) > 0.1f && !(x > -0.2f && x < 0.1f && y > 0.5f);
}

} // namespace

TEST_CASE("propagate: x^2 - y^2 is a fixed point of the 4:1 stencil, so it is reproduced") {
  // The 9-point average of x^2 - y^2 (and of every harmonic cubic) equals its centre value, so
  // the discrete solution is the continuous one: only the solver's error remains. At a
  // tolerance of 1e-5 it is under 3e-5 (of a range of 1.8), at the default 1e-4 under 3e-4
  // (measured: 1.2e-4 at n = 203).
  Field f = [](double x, double y) { return x * x - y * y; };
  for (float tolerance : {1e-5f, PropagateOptions().tolerance})
    for (int n : {37, 101, 203}) {
      Problem p = makeProblem(n, n - 6, holedAnnulus, f);
      PropagateOptions options;
      options.tolerance = tolerance;
      PropagateStats stats = propagate(p.image, p.classes, options);
      CAPTURE(tolerance, n, stats.sweepEquivalents, stats.cycles);
      CHECK(stats.converged);
      CHECK(maxError(p, f) < 1.7 * 1.8 * double(tolerance));
    }
}

TEST_CASE("propagate: on a disk, exp(x) cos(y) is matched within O(pixel^2) plus rounding") {
  // Two error sources: the stencil's discretisation error, O(pixel^2) (boundary values sit on
  // pixel centres; the 4:1 stencil is fourth order on harmonic functions, so this part is tiny),
  // and float rounding of the values. The bound allows 0.05 pixel^2 (in units of the disk
  // radius ~ 1) plus 8 float epsilons of the value range. Measured: about 3e-7 at every size.
  Field f = [](double x, double y) { return std::exp(x) * std::cos(y); };
  PropagateOptions tight;
  tight.tolerance = 5e-6f;
  tight.maxSweepEquivalents = 1000;
  const double range = std::exp(0.9) - std::exp(-0.9) * std::cos(0.0);
  for (int n : {41, 83, 167}) {
    Problem p = makeProblem(n, n, disk, f);
    PropagateStats stats = propagate(p.image, p.classes, tight);
    double err = maxError(p, f);
    double h = p.image.grid.pixel;
    double bound = 0.05 * h * h + 8.0 * 1.19e-7 * range;
    CAPTURE(n, err, bound, stats.sweepEquivalents);
    CHECK(stats.converged);
    CHECK(err < bound);
  }
}

TEST_CASE("propagate: multigrid matches plain Jacobi run to convergence on irregular domains") {
  // Non-smooth boundary data (the angle, with its jump, plus |x|) on a holed annulus and an L with
  // a hole; Jacobi is run until a sweep changes nothing by more than 1e-9 of the range.
  Field angleAbs = [](double x, double y) { return std::atan2(y, x) + 2.0 * std::abs(x); };
  Region lShape = [](float x, float y) {
    bool l = (x > -0.9f && x < 0.9f && y > -0.9f && y < -0.1f) ||
             (x > -0.9f && x < -0.1f && y > -0.9f && y < 0.9f);
    return l && std::hypot(x + 0.5f, y + 0.5f) > 0.15f;
  };
  for (const Region& region : {Region(holedAnnulus), lShape}) {
    Problem fast = makeProblem(77, 69, region, angleAbs);
    Problem slow = fast;
    PropagateStats fastStats = propagate(fast.image, fast.classes);
    PropagateOptions reference;
    reference.tolerance = 1e-9f;
    PropagateStats slowStats = propagatePlainJacobi(slow.image, slow.classes, reference);
    REQUIRE(slowStats.converged);
    float lo = INFINITY, hi = -INFINITY;
    double worst = 0.0;
    for (size_t k = 0; k < fast.classes.size(); ++k) {
      if (fast.classes[k] == uint8_t(PixelClass::Fixed)) {
        lo = std::min(lo, fast.image.values[k]);
        hi = std::max(hi, fast.image.values[k]);
      }
      if (fast.classes[k] == uint8_t(PixelClass::Free))
        worst = std::max(worst, double(std::abs(fast.image.values[k] - slow.image.values[k])));
      else
        REQUIRE(fast.image.values[k] == slow.image.values[k]); // Fixed and Outside untouched
    }
    CAPTURE(fastStats.sweepEquivalents, slowStats.fineSweeps, worst, hi - lo);
    CHECK(fastStats.converged);
    CHECK(worst < 1e-3 * (hi - lo));
    CHECK(fastStats.sweepEquivalents < 100.0);
    CHECK(slowStats.fineSweeps > 20 * fastStats.fineSweeps);
  }
}

TEST_CASE("propagatePlainJacobi: converged means within the tolerance of the fixed point") {
  // x^2 - y^2 is the stencil's exact fixed point, so the error of the reference is measurable.
  // A sweep's change is no bound on it: Jacobi's slowest mode shrinks by 1 - O((pixel / size)^2)
  // per sweep, so at a change of 1e-4 of the range the error left is ~1e3 times that here. The
  // stopping rule must extrapolate the decay: the error must be under 1.5x the tolerance, and the
  // estimate it reports must be within a factor 1.5 of the actual error.
  Field f = [](double x, double y) { return x * x - y * y; };
  for (int n : {41, 90}) {
    Problem p = makeProblem(n, n - 3, disk, f);
    PropagateOptions options;
    options.tolerance = 1e-4f;
    PropagateStats stats = propagatePlainJacobi(p.image, p.classes, options);
    const double range = 2.0 * 0.9 * 0.9; // about: the fixed values span [-0.81, 0.81]
    double err = maxError(p, f);
    CAPTURE(n, stats.fineSweeps, stats.lastChange, stats.errorEstimate, err);
    REQUIRE(stats.converged);
    CHECK(err < 1.5e-4 * range);
    CHECK(stats.errorEstimate < 1e-4 * range);
    CHECK(err > 1e-5 * range); // the tolerance was not met by accident of a far longer run
    CHECK(stats.errorEstimate > err / 1.5);
    CHECK(stats.errorEstimate < err * 1.5);
  }
}

TEST_CASE("propagate: within 1e-3 of the largest distance of plain Jacobi's limit, <= 100 sweeps") {
  // The goal of the bench's check (garmentsketch-bench outline), on small domains shaped like
  // its panels: a disk and a skirt outline (a trapezoid with a vee hem and a waist notch), with
  // contour values like the distances the outline gives (0 where the rim lies on the body, up
  // to a few centimetres away from it, with a kink). The multigrid runs at its default stopping
  // rule; plain Jacobi (double precision) until its estimated error is 1e-5 of the range.
  Region skirt = [](float x, float y) {
    float halfWidth = 0.45f + 0.4f * (0.8f - y) / 1.6f; // widening downwards
    float hem = -0.8f + 0.25f * (1.0f - std::abs(x) / 0.85f);
    return y < 0.8f && y > hem && std::abs(x) < halfWidth && !(y > 0.6f && std::abs(x) < 0.1f);
  };
  Field distance = [](double x, double y) {
    return 0.06 * std::max(0.0, 0.3 - y) + 0.01 * std::abs(std::sin(4.0 * x));
  };
  for (const Region& region : {Region(disk), skirt})
    for (int n : {64, 131}) {
      Problem fast = makeProblem(n, n + 5, region, distance);
      Problem slow = fast;
      float largest = 0.0f;
      for (size_t k = 0; k < fast.classes.size(); ++k)
        if (fast.classes[k] == uint8_t(PixelClass::Fixed))
          largest = std::max(largest, std::abs(fast.image.values[k]));
      PropagateStats fastStats = propagate(fast.image, fast.classes);
      PropagateOptions reference;
      reference.tolerance = 1e-5f;
      PropagateStats slowStats = propagatePlainJacobi(slow.image, slow.classes, reference);
      double worst = 0.0;
      for (size_t k = 0; k < fast.classes.size(); ++k)
        if (fast.classes[k] == uint8_t(PixelClass::Free))
          worst = std::max(worst, double(std::abs(fast.image.values[k] - slow.image.values[k])));
      CAPTURE(n, fastStats.sweepEquivalents, slowStats.fineSweeps, slowStats.errorEstimate, worst,
              largest);
      REQUIRE(slowStats.converged);
      CHECK(fastStats.converged);
      CHECK(worst < 1e-3 * largest);
      CHECK(fastStats.sweepEquivalents <= 100.0);
    }
}

TEST_CASE("propagate: at most 100 fine-sweep equivalents at 256^2 and 1024^2") {
  // x^2 - y^2 on the holed annulus: the exact answer is known at every size, so the count is
  // checked together with the accuracy it buys (1e-3 of the value range).
  Field f = [](double x, double y) { return x * x - y * y; };
  for (int n : {256, 1024}) {
    Problem p = makeProblem(n + 3, n - 5, holedAnnulus, f);
    PropagateStats stats = propagate(p.image, p.classes);
    CAPTURE(n, stats.sweepEquivalents, stats.cycles, stats.fineSweeps, stats.residual);
    CHECK(stats.converged);
    CHECK(stats.sweepEquivalents <= 100.0);
    CHECK(maxError(p, f) < 1e-3 * 0.95 * 0.95 * 2.0);
  }
}

TEST_CASE("propagate: a tolerance under float rounding stops at the floor, not at the cap") {
  Field f = [](double x, double y) { return x * x - y * y; };
  Problem p = makeProblem(129, 121, holedAnnulus, f);
  PropagateOptions options;
  options.tolerance = 0.0f;
  PropagateStats stats = propagate(p.image, p.classes, options);
  CAPTURE(stats.sweepEquivalents, stats.cycles, stats.lastChange);
  CHECK_FALSE(stats.converged);
  CHECK(stats.sweepEquivalents < 400.0);
  CHECK(maxError(p, f) < 1e-5);
}

TEST_CASE("propagate: the result does not depend on the thread count") {
  // Jacobi sweeps and the grid transfers read only the previous iterate, so rows can run in any
  // order: one thread and two must give the same bits.
  Field f = [](double x, double y) { return std::sin(3.0 * x) + y * y; };
  Problem one = makeProblem(213, 187, holedAnnulus, f);
  Problem two = one;
  PropagateOptions options;
  options.threads = 1;
  PropagateStats a = propagate(one.image, one.classes, options);
  options.threads = 2;
  PropagateStats b = propagate(two.image, two.classes, options);
  CHECK(a.cycles == b.cycles);
  CHECK(a.sweepEquivalents == b.sweepEquivalents);
  for (size_t k = 0; k < one.image.values.size(); ++k) {
    CAPTURE(k);
    REQUIRE(std::bit_cast<uint32_t>(one.image.values[k]) ==
            std::bit_cast<uint32_t>(two.image.values[k]));
  }
}

TEST_CASE("propagate: free pixels cut off from the contour keep the contour mean") {
  // A 3x3 free island walled in by Outside pixels, beside a normal region with fixed values 1
  // and 3 (mean 2). The island has no fixed neighbour: it must keep the mean, on every level.
  Problem p;
  p.image.grid.width = 13;
  p.image.grid.height = 7;
  p.image.grid.pixel = 1.0f;
  p.image.values.assign(p.image.grid.pixelCount(), 0.0f);
  p.classes.assign(p.image.grid.pixelCount(), uint8_t(PixelClass::Outside));
  for (int j = 1; j <= 5; ++j)
    for (int i = 1; i <= 5; ++i) {
      bool border = i == 1 || i == 5 || j == 1 || j == 5;
      size_t k = p.image.grid.index(i, j);
      p.classes[k] = uint8_t(border ? PixelClass::Fixed : PixelClass::Free);
      p.image.values[k] = border ? (i == 1 ? 1.0f : 3.0f) : 0.0f;
    }
  for (int j = 2; j <= 4; ++j)
    for (int i = 8; i <= 10; ++i)
      p.classes[p.image.grid.index(i, j)] = uint8_t(PixelClass::Free);
  Problem jacobi = p;
  PropagateStats stats = propagate(p.image, p.classes);
  propagatePlainJacobi(jacobi.image, jacobi.classes);
  CHECK(stats.unconnectedPixels == 9);
  CHECK(stats.freePixels == 18);
  double mean = (5.0 * 1.0 + 11.0 * 3.0) / 16.0; // the ring: 5 pixels at 1, 11 at 3
  for (int j = 2; j <= 4; ++j)
    for (int i = 8; i <= 10; ++i) {
      CHECK(p.image.at(i, j) == Approx(mean));
      CHECK(jacobi.image.at(i, j) == Approx(mean));
    }
  for (int j = 2; j <= 4; ++j)
    for (int i = 2; i <= 4; ++i) {
      CAPTURE(i, j);
      CHECK(p.image.at(i, j) == Approx(jacobi.image.at(i, j)).margin(1e-4));
      CHECK(p.image.at(i, j) > 1.0f);
      CHECK(p.image.at(i, j) < 3.0f);
    }
}

TEST_CASE("propagate: degenerate inputs") {
  Image image;
  image.grid.width = 5;
  image.grid.height = 3;
  image.grid.pixel = 0.01f;
  image.values.assign(15, 0.5f);
  std::vector<uint8_t> classes(15, uint8_t(PixelClass::Free));
  SECTION("no fixed pixel: free pixels become 0") {
    PropagateStats stats = propagate(image, classes);
    CHECK(stats.unconnectedPixels == 15);
    for (float v : image.values)
      CHECK(v == 0.0f);
  }
  SECTION("an empty image") {
    Image empty;
    std::vector<uint8_t> none;
    CHECK(propagate(empty, none).freePixels == 0);
    CHECK(propagatePlainJacobi(empty, none).freePixels == 0);
  }
  SECTION("bad sizes, classes and values are refused") {
    std::vector<uint8_t> shortClasses(14, 0);
    CHECK_THROWS_AS(propagate(image, shortClasses), InputError);
    classes[3] = 7;
    CHECK_THROWS_AS(propagate(image, classes), InputError);
    classes[3] = uint8_t(PixelClass::Fixed);
    image.values[3] = NAN;
    CHECK_THROWS_AS(propagatePlainJacobi(image, classes), InputError);
  }
}
