// The corner detector (engine/corners.h): known corners found on jittery, unevenly sampled
// strokes; none on smooth arcs and circles; the polyline helpers it rests on.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "corners.h"

using namespace gs;

namespace {

constexpr float kPi = 3.14159265358979f;

// Walks the polyline through `path` with random steps in [minStep, maxStep] metres (so sample
// points rarely fall on its vertices, as with a real pen) and adds uniform jitter in
// [-jitter, jitter] to each coordinate. The path's own first point is the first sample.
Polyline2 penSample(const Polyline2& path, bool closed, float minStep, float maxStep, float jitter,
                    unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> step(minStep, maxStep), noise(-jitter, jitter);
  Polyline2 route = path;
  if (closed)
    route.push_back(path.front());
  Polyline2 out;
  float carry = 0.0f; // distance still to walk before the next sample
  for (size_t i = 0; i + 1 < route.size(); ++i) {
    glm::vec2 a = route[i], b = route[i + 1];
    float length = glm::distance(a, b), at = carry;
    while (at < length) {
      out.push_back(glm::mix(a, b, at / length));
      at += step(rng);
    }
    carry = at - length;
  }
  if (!closed)
    out.push_back(route.back());
  for (glm::vec2& p : out)
    p += glm::vec2(noise(rng), noise(rng));
  return out;
}

Polyline2 square(float side) {
  return {{0, 0}, {side, 0}, {side, side}, {0, side}};
}

Polyline2 circle(glm::vec2 centre, float radius, float fromDegrees, float toDegrees, int n) {
  Polyline2 out;
  for (int i = 0; i < n; ++i) {
    float a = (fromDegrees + (toDegrees - fromDegrees) * float(i) / float(n - 1)) * kPi / 180.0f;
    out.push_back(centre + radius * glm::vec2(std::cos(a), std::sin(a)));
  }
  return out;
}

// A vee: two legs of `leg` metres meeting at the origin with the given interior angle.
Polyline2 vee(float leg, float interiorDegrees) {
  float half = interiorDegrees * 0.5f * kPi / 180.0f;
  return {leg * glm::vec2(-std::sin(half), std::cos(half)),
          {0, 0},
          leg * glm::vec2(std::sin(half), std::cos(half))};
}

// Each expected corner has exactly one detected corner within `tolerance` metres, and there are
// no others.
void requireCorners(const std::vector<Corner>& found, const Polyline2& expected, float tolerance) {
  CAPTURE(found.size(), expected.size());
  REQUIRE(found.size() == expected.size());
  for (glm::vec2 e : expected) {
    int near = 0;
    float best = 1e9f;
    for (const Corner& c : found) {
      best = std::min(best, glm::distance(c.position, e));
      near += glm::distance(c.position, e) <= tolerance ? 1 : 0;
    }
    CAPTURE(e.x, e.y, best);
    CHECK(near == 1);
  }
}

} // namespace

TEST_CASE("corners: a jittery closed square has its four corners and no others") {
  // 30 cm square, pen steps 2-10 mm, jitter +-1.5 mm, 20 different pens. A corner sits on a pen
  // sample, which can be half a step (5 mm) from the true corner, plus the jitter: 8 mm.
  for (unsigned seed = 1; seed <= 20; ++seed) {
    CAPTURE(seed);
    Polyline2 stroke = penSample(square(0.3f), true, 0.002f, 0.010f, 0.0015f, seed);
    requireCorners(detectCorners(stroke, true), square(0.3f), 0.008f);
  }
}

TEST_CASE("corners: a square drawn open from the middle of a side, with +-2 mm jitter") {
  Polyline2 path{{0.15f, 0}, {0.3f, 0}, {0.3f, 0.3f}, {0, 0.3f}, {0, 0}, {0.14f, 0}};
  for (unsigned seed = 1; seed <= 20; ++seed) {
    CAPTURE(seed);
    Polyline2 stroke = penSample(path, false, 0.003f, 0.012f, 0.002f, seed);
    requireCorners(detectCorners(stroke, false), square(0.3f), 0.009f);
  }
}

TEST_CASE("corners: vees of several angles have one corner at the apex") {
  for (float interior : {20.0f, 60.0f, 100.0f, 120.0f}) {
    for (unsigned seed = 1; seed <= 10; ++seed) {
      CAPTURE(interior, seed);
      Polyline2 stroke = penSample(vee(0.15f, interior), false, 0.002f, 0.009f, 0.0015f, seed);
      std::vector<Corner> corners = detectCorners(stroke, false);
      requireCorners(corners, {{0, 0}}, 0.006f);
      CHECK(corners.front().angleDegrees == Approx(180.0f - interior).margin(15.0));
    }
  }
}

TEST_CASE("corners: an L has one corner; a corner lands on a pen sample") {
  Polyline2 path{{0, 0.2f}, {0, 0}, {0.1f, 0}};
  for (unsigned seed = 1; seed <= 10; ++seed) {
    CAPTURE(seed);
    Polyline2 stroke = penSample(path, false, 0.002f, 0.008f, 0.001f, seed);
    std::vector<Corner> corners = detectCorners(stroke, false);
    requireCorners(corners, {{0, 0}}, 0.005f);
    // The corner is moved onto the sharpest input vertex.
    REQUIRE(corners.front().vertex < stroke.size());
    CHECK(stroke[corners.front().vertex] == corners.front().position);
  }
}

TEST_CASE("corners: a corner that is not exact (rounded with a 5 mm radius) is found") {
  Polyline2 path{{0, 0.2f}};
  Polyline2 fillet = circle({0.005f, 0.005f}, 0.005f, 180.0f, 270.0f, 8);
  path.insert(path.end(), fillet.begin(), fillet.end());
  path.push_back({0.2f, 0});
  for (unsigned seed = 1; seed <= 10; ++seed) {
    CAPTURE(seed);
    Polyline2 stroke = penSample(path, false, 0.002f, 0.008f, 0.001f, seed);
    requireCorners(detectCorners(stroke, false), {{0.0015f, 0.0015f}}, 0.006f);
  }
}

TEST_CASE("corners: smooth arcs, circles and waves have none") {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    CAPTURE(seed);
    for (float radius : {0.025f, 0.04f, 0.1f, 0.3f}) {
      CAPTURE(radius);
      Polyline2 ring = circle({0, 0}, radius, 0.0f, 360.0f, 200);
      ring.pop_back(); // the last point repeats the first
      CHECK(detectCorners(penSample(ring, true, 0.002f, 0.01f, 0.0015f, seed), true).empty());
      Polyline2 arc = circle({0, 0}, radius, 10.0f, 200.0f, 200);
      CHECK(detectCorners(penSample(arc, false, 0.002f, 0.01f, 0.0015f, seed), false).empty());
    }
    Polyline2 wave;
    for (int i = 0; i <= 300; ++i) {
      float x = 0.6f * float(i) / 300.0f;
      wave.push_back({x, 0.05f * std::sin(2.0f * kPi * x / 0.3f)});
    }
    CHECK(detectCorners(penSample(wave, false, 0.002f, 0.01f, 0.0015f, seed), false).empty());
  }
}

TEST_CASE("corners: the angle threshold decides which bends are corners") {
  // A bend of 30 degrees (interior 150) is no corner by default, but is at a 20 degree threshold.
  Polyline2 shallow = penSample(vee(0.15f, 150.0f), false, 0.002f, 0.006f, 0.0005f, 7);
  CHECK(detectCorners(shallow, false).empty());
  CornerOptions loose;
  loose.minAngleDegrees = 20.0f;
  CHECK(detectCorners(shallow, false, loose).size() == 1);
  // A bend of 60 degrees is a corner by default, and not at a 75 degree threshold.
  Polyline2 bend = penSample(vee(0.15f, 120.0f), false, 0.002f, 0.006f, 0.0005f, 7);
  CHECK(detectCorners(bend, false).size() == 1);
  CornerOptions strict;
  strict.minAngleDegrees = 75.0f;
  CHECK(detectCorners(bend, false, strict).empty());
}

TEST_CASE("corners: no corner near the ends of an open stroke or on short strokes") {
  // A hook 8 mm from the end of a stroke is pen noise, not a corner.
  Polyline2 hook{{0, 0}, {0.2f, 0}, {0.2f, 0.008f}};
  CHECK(detectCorners(resamplePolyline(hook, 0.002f), false).empty());
  // A stroke shorter than twice the window cannot have a corner.
  CHECK(detectCorners(vee(0.015f, 60.0f), false).empty());
}

TEST_CASE("corners: degenerate and huge input does not crash") {
  CHECK(detectCorners({}, false).empty());
  CHECK(detectCorners({{1, 1}}, true).empty());
  CHECK(detectCorners({{1, 1}, {1, 1}, {1, 1}}, false).empty());
  CHECK(detectCorners({{0, 0}, {1, 0}}, true).empty());
  // 100 000 points zig-zagging over 100 m: the resampled curve is bounded by maxSamples.
  Polyline2 huge;
  for (int i = 0; i < 100000; ++i)
    huge.push_back({float(i) * 1e-3f, (i % 2) ? 50.0f : -50.0f});
  CHECK(detectCorners(huge, false).size() < 20000);
}

TEST_CASE("corners: resampling keeps the ends and spaces samples evenly") {
  Polyline2 path{{0, 0}, {0.1f, 0}, {0.1f, 0.05f}};
  Polyline2 r = resamplePolyline(path, 0.01f);
  REQUIRE(r.size() == 16);
  CHECK(r.front() == path.front());
  CHECK(r.back() == path.back());
  for (size_t i = 1; i < r.size(); ++i)
    CHECK(glm::distance(r[i - 1], r[i]) <= 0.01f + 1e-6f);
  CHECK(polylineLength(r) == Approx(0.15f).margin(0.008f)); // only the corner is cut
  // Closed: n samples, the first is the input's first point.
  Polyline2 closed = resamplePolyline(square(1.0f), 0.25f, true);
  CHECK(closed.size() == 16);
  CHECK(closed.front() == glm::vec2(0, 0));
  // The bound holds.
  CHECK(resamplePolyline(path, 1e-9f, false, 100).size() <= 100);
}

TEST_CASE("corners: smoothing keeps straight lines straight and open ends fixed") {
  Polyline2 line;
  for (int i = 0; i < 20; ++i)
    line.push_back({float(i) * 0.01f, 0.5f * float(i) * 0.01f});
  Polyline2 smooth = smoothPolyline(line, 3.0f);
  for (size_t i = 0; i < line.size(); ++i) {
    CHECK(smooth[i].x == Approx(line[i].x).margin(1e-6));
    CHECK(smooth[i].y == Approx(line[i].y).margin(1e-6));
  }
  CHECK(removeDuplicatePoints({{0, 0}, {0, 0}, {1, 0}, {1, 0}}).size() == 2);
  CHECK(removeDuplicatePoints({{0, 0}, {1, 0}, {1, 1}, {0, 0}}, true).size() == 3);
}
