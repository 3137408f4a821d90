// Gestures of the paper's figure 4 (engine/gestures.h), each drawn as a stroke over a known
// outline and applied through Outline::addStroke: scribbles delete, forty crossings clear, an
// alpha deletes a breakpoint, a tick adds one, and ordinary strokes stay ordinary.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "sketch.h"
#include "test_util.h"

using namespace gs;

using gs::test::pen;

namespace {

constexpr float kPi = 3.14159265358979f;

// Adds uniform jitter in [-amount, amount] to every coordinate.
Polyline2 jitter(Polyline2 points, float amount, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> noise(-amount, amount);
  for (glm::vec2& p : points)
    p += glm::vec2(noise(rng), noise(rng));
  return points;
}

// A zig-zag that crosses the horizontal line y = lineY `crossings` times, centred on x, between
// y = lineY - depth and y = lineY + depth, moving right by `step` per stroke.
Polyline2 scribbleAcross(float x, float lineY, int crossings, float depth = 0.02f,
                         float step = 0.006f) {
  Polyline2 corners;
  float left = x - 0.5f * step * float(crossings);
  for (int i = 0; i <= crossings; ++i)
    corners.push_back({left + step * float(i), lineY + (i % 2 ? depth : -depth)});
  return pen(corners);
}

// The 30 cm square outline drawn as one closed stroke counter-clockwise from (0, 0): four
// segments, breakpoints at the corners.
Outline squareOutline() {
  Outline outline;
  EditResult r = outline.addStroke(
      jitter(pen({{0, 0}, {0.3f, 0}, {0.3f, 0.3f}, {0, 0.3f}, {0, 0.004f}}), 0.001f, 3));
  REQUIRE(r.gesture.kind == GestureKind::AddSegment);
  REQUIRE(outline.segments().size() == 4);
  REQUIRE(outline.isClosed());
  return outline;
}

// The segment with a point nearest p.
SegmentId segmentNear(const Outline& outline, glm::vec2 p) {
  SegmentId best = 0;
  float distance = 1e9f;
  for (const auto& [id, s] : outline.segments())
    for (glm::vec2 q : s.points)
      if (glm::distance(p, q) < distance) {
        distance = glm::distance(p, q);
        best = id;
      }
  return best;
}

BreakpointId breakpointNear(const Outline& outline, glm::vec2 p) {
  BreakpointId best = 0;
  float distance = 1e9f;
  for (const auto& [id, b] : outline.breakpoints())
    if (glm::distance(p, b.position) < distance) {
      distance = glm::distance(p, b.position);
      best = id;
    }
  return best;
}

// An alpha whose loop surrounds `centre`, its tails leaving in direction `out`: the curve
// (t^2, t^3 - t) for t in [-1.4, 1.4] crosses itself at t = +-1; its loop spans `size` metres.
Polyline2 alphaAround(glm::vec2 centre, glm::vec2 out, float size) {
  glm::vec2 along = glm::normalize(out), across(-along.y, along.x);
  glm::vec2 origin = centre - 0.5f * size * along;
  Polyline2 points;
  for (int i = 0; i <= 80; ++i) {
    float t = -1.4f + 2.8f * float(i) / 80.0f;
    points.push_back(origin + size * (t * t * along + (t * t * t - t) * across));
  }
  return points;
}

} // namespace

TEST_CASE("gestures: a scribble crossing a segment five times deletes exactly that segment") {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    CAPTURE(seed);
    Outline outline = squareOutline();
    SegmentId bottom = segmentNear(outline, {0.15f, 0});
    EditResult r = outline.addStroke(jitter(scribbleAcross(0.15f, 0, 5), 0.001f, seed));
    CHECK(r.gesture.kind == GestureKind::DeleteSegments);
    CHECK(r.gesture.crossings == 5);
    REQUIRE(r.segmentsRemoved == std::vector<SegmentId>{bottom});
    CHECK(r.breakpointsRemoved.empty()); // both ends still have a segment
    CHECK(outline.segments().size() == 3);
    CHECK(!outline.isClosed());
  }
}

TEST_CASE("gestures: four crossings are not enough and change nothing") {
  Outline outline = squareOutline();
  EditResult r = outline.addStroke(scribbleAcross(0.15f, 0, 4));
  CHECK(r.gesture.kind == GestureKind::Ignored);
  CHECK(r.gesture.crossings == 4);
  CHECK(!r.changed());
  CHECK(outline.segments().size() == 4);
  CHECK(outline.isClosed());
}

TEST_CASE("gestures: a scribble over several segments deletes them, whole chains included") {
  Outline outline;
  // Two parallel chains 2 cm apart, the lower one of two segments (a corner at (0.1, 0.0)).
  outline.addStroke(pen({{0, 0.05f}, {0.1f, 0}, {0.2f, 0.05f}}));
  outline.addStroke(pen({{0, 0.2f}, {0.2f, 0.2f}}));
  REQUIRE(outline.segments().size() == 3);
  // Scribble over the lower chain's two segments near their joint, six times each.
  Polyline2 scribble = pen({{0.04f, -0.01f},
                            {0.05f, 0.06f},
                            {0.06f, -0.01f},
                            {0.07f, 0.06f},
                            {0.08f, -0.01f},
                            {0.09f, 0.06f},
                            {0.11f, -0.01f},
                            {0.12f, 0.06f},
                            {0.13f, -0.01f},
                            {0.14f, 0.06f},
                            {0.15f, -0.01f},
                            {0.16f, 0.06f},
                            {0.17f, -0.01f}});
  EditResult r = outline.addStroke(scribble);
  CHECK(r.gesture.kind == GestureKind::DeleteSegments);
  CHECK(r.segmentsRemoved.size() == 2);
  CHECK(r.breakpointsRemoved.size() == 3); // the whole lower chain is gone
  REQUIRE(outline.segments().size() == 1);
  CHECK(outline.segments().begin()->second.points.front().y == Approx(0.2f));
  // One tall scribble across both remaining and a new chain deletes both.
  outline.addStroke(pen({{0, 0.23f}, {0.2f, 0.23f}}));
  Polyline2 tall;
  for (int i = 0; i <= 5; ++i)
    tall.push_back({0.05f + 0.01f * float(i), i % 2 ? 0.25f : 0.18f});
  r = outline.addStroke(pen(tall));
  CHECK(r.gesture.kind == GestureKind::DeleteSegments);
  CHECK(r.segmentsRemoved.size() == 2);
  CHECK(outline.empty());
  CHECK(outline.breakpoints().empty());
}

TEST_CASE("gestures: forty crossings clear everything, thirty-nine do not") {
  // A tall zig-zag across the square's bottom and top: two crossings per stroke.
  auto tallScribble = [](int strokes) {
    Polyline2 corners;
    for (int i = 0; i <= strokes; ++i)
      corners.push_back({0.05f + 0.005f * float(i), i % 2 ? 0.32f : -0.02f});
    return pen(corners);
  };
  Outline outline = squareOutline();
  EditResult r = outline.addStroke(tallScribble(20));
  CHECK(r.gesture.kind == GestureKind::ClearAll);
  CHECK(r.gesture.crossings == 40);
  CHECK(outline.empty());
  CHECK(outline.breakpoints().empty());
  CHECK(r.segmentsRemoved.size() == 4);

  Outline other = squareOutline();
  // 39 crossings: 20 of the bottom, 19 of the top (the last stroke stops inside).
  Polyline2 short39 = tallScribble(20);
  short39.resize(short39.size() - 10);
  r = other.addStroke(short39);
  CHECK(r.gesture.crossings == 39);
  CHECK(r.gesture.kind == GestureKind::DeleteSegments);
  CHECK(other.segments().size() == 2);
}

TEST_CASE("gestures: an alpha around a breakpoint deletes it and merges its segments") {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    CAPTURE(seed);
    Outline outline = squareOutline();
    BreakpointId corner = breakpointNear(outline, {0.3f, 0});
    SegmentId bottom = segmentNear(outline, {0.15f, 0}),
              right = segmentNear(outline, {0.3f, 0.15f});
    Polyline2 alpha = jitter(alphaAround({0.3f, 0}, {1, -1}, 0.05f), 0.001f, seed);
    EditResult r = outline.addStroke(alpha);
    CHECK(r.gesture.kind == GestureKind::DeleteBreakpoint);
    CHECK(r.gesture.selfCrossings == 1);
    CHECK(r.gesture.breakpoint == corner);
    CHECK(r.breakpointsRemoved == std::vector<BreakpointId>{corner});
    std::vector<SegmentId> removed = r.segmentsRemoved;
    std::sort(removed.begin(), removed.end());
    CHECK(removed == std::vector<SegmentId>{std::min(bottom, right), std::max(bottom, right)});
    REQUIRE(r.segmentsAdded.size() == 1);
    CHECK(outline.segments().size() == 3);
    CHECK(outline.isClosed());
    // The merged segment runs through the old corner.
    const Segment* merged = outline.segment(r.segmentsAdded.front());
    REQUIRE(merged);
    float nearest = 1e9f;
    for (glm::vec2 p : merged->points)
      nearest = std::min(nearest, glm::distance(p, glm::vec2(0.3f, 0)));
    CHECK(nearest < 0.003f);
  }
}

TEST_CASE("gestures: an alpha around no breakpoint, or around two, is ignored") {
  Outline outline = squareOutline();
  // Around the middle of the bottom side: the loop crosses one segment twice, encloses nothing.
  EditResult r = outline.addStroke(alphaAround({0.15f, 0}, {0, -1}, 0.05f));
  CHECK(r.gesture.kind == GestureKind::Ignored);
  CHECK(!r.changed());
  // A loop big enough to hold two corners.
  r = outline.addStroke(alphaAround({0.3f, 0.15f}, {1, 0}, 0.5f));
  CHECK(r.gesture.kind != GestureKind::DeleteBreakpoint);
  CHECK(outline.breakpoints().size() == 4);
}

TEST_CASE("gestures: a short stroke crossing a segment once adds a breakpoint there") {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    CAPTURE(seed);
    Outline outline = squareOutline();
    SegmentId bottom = segmentNear(outline, {0.15f, 0});
    EditResult r =
        outline.addStroke(jitter(pen({{0.148f, -0.012f}, {0.152f, 0.012f}}), 0.001f, seed));
    CHECK(r.gesture.kind == GestureKind::AddBreakpoint);
    CHECK(r.gesture.segments == std::vector<SegmentId>{bottom});
    REQUIRE(r.breakpointsAdded.size() == 1);
    const Breakpoint* added = outline.breakpoint(r.breakpointsAdded.front());
    REQUIRE(added);
    CHECK(glm::distance(added->position, glm::vec2(0.15f, 0)) < 0.003f);
    CHECK(r.segmentsRemoved == std::vector<SegmentId>{bottom});
    CHECK(r.segmentsAdded.size() == 2);
    CHECK(outline.segments().size() == 5);
    CHECK(outline.isClosed());
  }
}

TEST_CASE("gestures: a tick too near a breakpoint, or too long, adds none") {
  Outline outline = squareOutline();
  // 5 mm from the corner at (0.3, 0): closer than the 1 cm clearance.
  EditResult r = outline.addStroke(pen({{0.295f, -0.01f}, {0.295f, 0.01f}}));
  CHECK(r.gesture.kind == GestureKind::Ignored);
  CHECK(!r.changed());
  // 10 cm long across the bottom: an ordinary stroke that crosses the outline.
  r = outline.addStroke(pen({{0.15f, -0.05f}, {0.15f, 0.05f}}));
  CHECK(r.gesture.kind == GestureKind::AddSegment);
  CHECK(!outline.crossings().empty());
  CHECK(!outline.isClosed());
}

TEST_CASE("gestures: ordinary strokes are not mistaken for gestures") {
  Outline outline;
  // A zig-zag in empty space is a segment (split at its corners), not a scribble.
  Polyline2 zigzag;
  for (int i = 0; i <= 8; ++i)
    zigzag.push_back({0.05f * float(i), i % 2 ? 0.55f : 0.5f});
  EditResult r = outline.addStroke(pen(zigzag));
  CHECK(r.gesture.kind == GestureKind::AddSegment);
  CHECK(r.segmentsAdded.size() == 8);
  // A loop that crosses itself, in empty space, is a segment.
  Polyline2 eight;
  for (int i = 0; i <= 120; ++i) {
    float t = 2.0f * kPi * float(i) / 120.0f;
    eight.push_back(glm::vec2(1.0f, 0.0f) +
                    0.1f * glm::vec2(std::sin(t), std::sin(t) * std::cos(t)));
  }
  r = outline.addStroke(eight);
  CHECK(r.gesture.kind == GestureKind::AddSegment);
  // A short stroke crossing nothing is a segment.
  r = outline.addStroke(pen({{2, 0}, {2.02f, 0}}));
  CHECK(r.gesture.kind == GestureKind::AddSegment);
  // A wavy stroke running beside a segment without touching it.
  Outline square = squareOutline();
  Polyline2 wave;
  for (int i = 0; i <= 100; ++i)
    wave.push_back({0.3f * float(i) / 100.0f, -0.01f + 0.005f * std::sin(float(i) * 0.5f)});
  r = square.addStroke(wave);
  CHECK(r.gesture.kind == GestureKind::AddSegment);
  CHECK(square.segments().size() > 4);
}

TEST_CASE("gestures: a stroke that continues a chain, starting over its end, is a segment") {
  Outline outline;
  outline.addStroke(pen({{0, 0}, {0.2f, 0}}));
  // Starts 6 mm back over the first segment, jittering across it, then goes on up.
  Polyline2 next = jitter(pen({{0.194f, 0.0f}, {0.2f, 0.0f}, {0.2f, 0.2f}}), 0.0015f, 9);
  EditResult r = outline.addStroke(next);
  CHECK(r.gesture.kind == GestureKind::AddSegment);
  CHECK(outline.segments().size() == 2);
  CHECK(outline.chains().size() == 1);
  CHECK(outline.crossings().empty());
}

TEST_CASE("gestures: the recogniser is pure geometry over a scene") {
  Polyline2 line = pen({{0, 0}, {0.3f, 0}});
  GestureScene scene;
  scene.segments.push_back({7, 1, 2, &line});
  scene.breakpoints.push_back({1, {0, 0}, 1});
  scene.breakpoints.push_back({2, {0.3f, 0}, 1});
  Gesture g = recognizeGesture(scribbleAcross(0.15f, 0, 6), scene);
  CHECK(g.kind == GestureKind::DeleteSegments);
  CHECK(g.segments == std::vector<SegmentId>{7});
  CHECK(g.crossings == 6);
  g = recognizeGesture(pen({{0.1f, -0.01f}, {0.1f, 0.01f}}), scene);
  CHECK(g.kind == GestureKind::AddBreakpoint);
  CHECK(g.position.x == Approx(0.1f).margin(1e-4));
  CHECK(recognizeGesture({{0.1f, 0.1f}, {0.1f, 0.1005f}}, scene).kind == GestureKind::Ignored);
  CHECK(std::string(gestureName(GestureKind::DeleteBreakpoint)) == "delete breakpoint");
}

TEST_CASE("gestures: crossings of polylines are counted once each") {
  Polyline2 horizontal{{0, 0}, {1, 0}, {2, 0}};
  // Through the shared vertex (1, 0): one crossing, not two.
  CHECK(polylineCrossings({{1, -1}, {1, 1}}, horizontal).size() == 1);
  // Parallel and collinear edges do not cross.
  CHECK(polylineCrossings({{0, 0}, {2, 0}}, horizontal).empty());
  CHECK(polylineCrossings({{0, 1}, {2, 1}}, horizontal).empty());
  // A figure eight crosses itself once; a square does not, open or closed.
  Polyline2 bow{{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  CHECK(selfCrossings(bow, true).size() == 1);
  CHECK(selfCrossings({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, true).empty());
}

TEST_CASE("gestures: a replayed stroke sequence builds, edits and closes the outline") {
  Outline outline;
  std::vector<Polyline2> strokes{
      pen({{0, 0}, {0.3f, 0.003f}}),                           // bottom
      pen({{0.305f, 0.004f}, {0.3f, 0.3f}}),                   // right, joins the bottom
      pen({{0.297f, 0.302f}, {0.0f, 0.3f}, {0.004f, 0.005f}}), // top and left, closes
      pen({{0.15f, 0.29f}, {0.15f, 0.31f}}),                   // tick on the top
      alphaAround({0.3f, 0.3f}, {1, 1}, 0.05f),                // alpha at the top right corner
      scribbleAcross(0.07f, 0.0f, 6),                          // scribble away the bottom
  };
  std::vector<EditResult> results = outline.replay(strokes);
  REQUIRE(results.size() == strokes.size());
  std::vector<GestureKind> kinds;
  for (const EditResult& r : results)
    kinds.push_back(r.gesture.kind);
  CHECK(kinds == std::vector<GestureKind>{GestureKind::AddSegment, GestureKind::AddSegment,
                                          GestureKind::AddSegment, GestureKind::AddBreakpoint,
                                          GestureKind::DeleteBreakpoint,
                                          GestureKind::DeleteSegments});
  CHECK(outline.segments().size() == 3);
  CHECK(outline.chains().size() == 1);
  CHECK(!outline.isClosed());
}

TEST_CASE("gestures: random strokes keep the outline consistent") {
  // Lines, zig-zags, ticks, loops and alphas at random over a small area, many of them crossing:
  // after each stroke every invariant of the data model holds.
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> where(0.0f, 0.3f), unit(0.0f, 1.0f);
  Outline outline;
  std::vector<int> kinds(6, 0);
  for (int stroke = 0; stroke < 300; ++stroke) {
    CAPTURE(stroke);
    glm::vec2 a{where(rng), where(rng)}, b{where(rng), where(rng)};
    Polyline2 points;
    switch (rng() % 5) {
    case 0:
      points = pen({a, b});
      break;
    case 1:
      points = scribbleAcross(a.x, a.y, 3 + int(rng() % 8));
      break;
    case 2: // a tick, across the middle of a segment when there is one
      if (!outline.empty()) {
        auto it = std::next(outline.segments().begin(), long(rng() % outline.segments().size()));
        const Polyline2& on = it->second.points;
        a = on[on.size() / 2];
        glm::vec2 along = on[std::min(on.size() / 2 + 1, on.size() - 1)] - on[on.size() / 2 - 1];
        b = a + glm::vec2(-along.y, along.x);
      }
      points = pen({a - 0.01f * glm::normalize(b - a + glm::vec2(1e-3f)),
                    a + 0.01f * glm::normalize(b - a + glm::vec2(1e-3f))});
      break;
    case 3: // an alpha, around a breakpoint when there is one
      if (!outline.breakpoints().empty())
        a = std::next(outline.breakpoints().begin(), long(rng() % outline.breakpoints().size()))
                ->second.position;
      points = alphaAround(a, b - a + glm::vec2(1e-3f), 0.02f + 0.05f * unit(rng));
      break;
    default:
      points = pen({a, b, {where(rng), where(rng)}, a + glm::vec2(0.003f)});
    }
    EditResult r = outline.addStroke(jitter(points, 0.001f, unsigned(stroke)));
    ++kinds[size_t(r.gesture.kind)];
    for (const auto& [id, s] : outline.segments()) {
      REQUIRE(s.points.size() >= 2);
      REQUIRE(outline.breakpoint(s.start));
      REQUIRE(outline.breakpoint(s.end));
      CHECK(s.points.front() == outline.breakpoint(s.start)->position);
      CHECK(s.points.back() == outline.breakpoint(s.end)->position);
    }
    size_t ends = 0;
    for (const auto& [id, bp] : outline.breakpoints()) {
      REQUIRE(bp.segments.size() >= 1);
      REQUIRE(bp.segments.size() <= 2);
      ends += bp.segments.size();
      for (SegmentId s : bp.segments)
        REQUIRE(outline.segment(s));
    }
    CHECK(ends == 2 * outline.segments().size());
    size_t chained = 0;
    for (const Chain& chain : outline.chains()) {
      chained += chain.segments.size();
      CHECK(chain.breakpoints.size() == chain.segments.size() + (chain.closed ? 0 : 1));
    }
    CHECK(chained == outline.segments().size());
  }
  // The mix exercised every kind of gesture.
  CHECK(kinds[size_t(GestureKind::AddSegment)] > 0);
  CHECK(kinds[size_t(GestureKind::DeleteSegments)] + kinds[size_t(GestureKind::ClearAll)] > 0);
  CHECK(kinds[size_t(GestureKind::Ignored)] > 0);
  CHECK(kinds[size_t(GestureKind::AddBreakpoint)] > 0);
  CHECK(kinds[size_t(GestureKind::DeleteBreakpoint)] > 0);
}
