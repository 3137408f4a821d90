// Segment classification on a synthetic mask: borders cross or lie on the body, silhouettes stay
// off it (their ends may touch it), and the input checks.
#include <cmath>

#include <catch2/catch.hpp>

#include "classify.h"
#include "error.h"

using namespace gs;

namespace {

// A closed outline through `corners` (counter-clockwise), each side sampled every `spacing`
// metres, one breakpoint per corner.
ClosedOutline polygonOutline(const std::vector<glm::vec2>& corners, float spacing) {
  ClosedOutline outline;
  for (size_t c = 0; c < corners.size(); ++c) {
    glm::vec2 a = corners[c], b = corners[(c + 1) % corners.size()];
    int steps = std::max(1, int(std::ceil(std::hypot(b.x - a.x, b.y - a.y) / spacing)));
    outline.breakpointIndices.push_back(outline.points.size());
    outline.breakpoints.push_back(BreakpointId(c));
    outline.segments.push_back({SegmentId(c), false});
    for (int k = 0; k < steps; ++k)
      outline.points.push_back(a + (b - a) * (float(k) / float(steps)));
  }
  return outline;
}

// A view whose mask is the rectangle [lo, hi] (pixel centres inside it).
BodyView rectangleView(glm::vec2 lo, glm::vec2 hi) {
  BodyView view;
  view.grid.width = 61;
  view.grid.height = 53;
  view.grid.pixel = 0.01f;
  view.grid.origin = {-0.3f, -0.05f};
  view.mask.assign(view.grid.pixelCount(), 0);
  for (int j = 0; j < view.grid.height; ++j)
    for (int i = 0; i < view.grid.width; ++i) {
      glm::vec2 p = view.grid.centre(i, j);
      if (p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y)
        view.mask[view.grid.index(i, j)] = 1;
    }
  return view;
}

} // namespace

TEST_CASE("classify: a square across a vertical body has borders across it, silhouettes beside") {
  // Body: x in [-0.1, 0.1], y in [0, 0.5]. The outline's bottom and top cross it (interior over
  // the body, 50% of their length), its sides are off it.
  BodyView view = rectangleView({-0.1f, 0.0f}, {0.1f, 0.5f});
  ClosedOutline outline =
      polygonOutline({{-0.2f, 0.1f}, {0.2f, 0.1f}, {0.2f, 0.4f}, {-0.2f, 0.4f}}, 0.005f);
  std::vector<SegmentClass> classes = classifySegments(outline, view);
  REQUIRE(classes.size() == 4);
  CHECK(classes[0] == SegmentClass::Border);
  CHECK(classes[1] == SegmentClass::Silhouette);
  CHECK(classes[2] == SegmentClass::Border);
  CHECK(classes[3] == SegmentClass::Silhouette);
}

TEST_CASE("classify: a small crossing in the middle still makes a border (a hem between legs)") {
  // The body covers 15% of the bottom side, in its middle: interior fraction 0.15 >= 0.1.
  BodyView view = rectangleView({-0.03f, 0.0f}, {0.03f, 0.5f});
  ClosedOutline outline =
      polygonOutline({{-0.2f, 0.1f}, {0.2f, 0.1f}, {0.2f, 0.4f}, {-0.2f, 0.4f}}, 0.005f);
  std::vector<SegmentClass> classes = classifySegments(outline, view);
  CHECK(classes[0] == SegmentClass::Border);
  CHECK(classes[1] == SegmentClass::Silhouette);
  // Raising the interior fraction over 0.15 turns it into a silhouette.
  ClassifyOptions strict;
  strict.interiorFraction = 0.2f;
  CHECK(classifySegments(outline, view, strict)[0] == SegmentClass::Silhouette);
}

TEST_CASE("classify: a segment over the body only at its end is a silhouette") {
  // The corner (0, 0.2) lies on the body; the sides leaving it are over the body for their first
  // 0.1 / 0.36 of length (the part touching the end does not count), so they are silhouettes.
  BodyView view = rectangleView({-0.1f, 0.0f}, {0.1f, 0.5f});
  ClosedOutline outline = polygonOutline({{0.0f, 0.2f}, {0.3f, 0.0f}, {0.3f, 0.4f}}, 0.005f);
  std::vector<SegmentClass> classes = classifySegments(outline, view);
  CHECK(classes[0] == SegmentClass::Silhouette);
  CHECK(classes[1] == SegmentClass::Silhouette);
  CHECK(classes[2] == SegmentClass::Silhouette);
}

TEST_CASE("classify: an outline wholly over the body is all borders, wholly off it silhouettes") {
  BodyView view = rectangleView({-0.1f, 0.0f}, {0.1f, 0.5f});
  ClosedOutline on =
      polygonOutline({{-0.05f, 0.1f}, {0.05f, 0.1f}, {0.05f, 0.3f}, {-0.05f, 0.3f}}, 0.004f);
  for (SegmentClass c : classifySegments(on, view))
    CHECK(c == SegmentClass::Border);
  ClosedOutline off =
      polygonOutline({{0.15f, 0.1f}, {0.25f, 0.1f}, {0.25f, 0.3f}, {0.15f, 0.3f}}, 0.004f);
  for (SegmentClass c : classifySegments(off, view))
    CHECK(c == SegmentClass::Silhouette);
  // Past the grid is off the body.
  ClosedOutline outside = polygonOutline({{5.0f, 5.0f}, {5.1f, 5.0f}, {5.0f, 5.1f}}, 0.01f);
  for (SegmentClass c : classifySegments(outside, view))
    CHECK(c == SegmentClass::Silhouette);
}

TEST_CASE("classify: segment spans wrap around the closed outline") {
  ClosedOutline outline = polygonOutline({{0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}}, 0.25f);
  std::vector<SegmentSpan> spans = segmentSpans(outline);
  REQUIRE(spans.size() == 3);
  size_t n = outline.points.size();
  CHECK(spans[0].begin == 0);
  CHECK((spans[2].begin + spans[2].count - 1) % n == 0); // the last segment ends at point 0
  size_t total = 0;
  for (const SegmentSpan& s : spans)
    total += s.count - 1;
  CHECK(total == n);
  // A loop of one segment spans the whole loop, back to its breakpoint.
  ClosedOutline loop = outline;
  loop.breakpointIndices = {2};
  loop.breakpoints = {0};
  loop.segments = {{0, false}};
  spans = segmentSpans(loop);
  CHECK(spans[0].begin == 2);
  CHECK(spans[0].count == n + 1);
}

TEST_CASE("classify: bad outlines are refused with what is wrong") {
  BodyView view = rectangleView({-0.1f, 0.0f}, {0.1f, 0.5f});
  ClosedOutline point;
  point.points = {{0.0f, 0.0f}};
  point.breakpointIndices = {0};
  point.breakpoints = {0};
  point.segments = {{0, false}};
  CHECK_THROWS_WITH(classifySegments(point, view),
                    Catch::Contains("1 point(s)") && Catch::Contains("at least 3"));
  ClosedOutline bad = polygonOutline({{0.0f, 0.0f}, {0.1f, 0.0f}, {0.0f, 0.1f}}, 0.05f);
  bad.breakpointIndices = {0, 2, 1};
  CHECK_THROWS_WITH(classifySegments(bad, view), Catch::Contains("breakpoint 2"));
  bad = polygonOutline({{0.0f, 0.0f}, {0.1f, 0.0f}, {0.0f, 0.1f}}, 0.05f);
  bad.points[1].x = NAN;
  CHECK_THROWS_WITH(classifySegments(bad, view), Catch::Contains("point 1 is not finite"));
}
