// Gesture recognition for outline editing: Turquin, Cani, Hughes, "Sketching garments for
// virtual characters", SBIM 2004, section 3 and figure 4 (scribble to delete, scribble to clear,
// tick to add a breakpoint, alpha to delete one). The rules are stated in gestures.h.
#include "gestures.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

namespace gs {

namespace {

struct Box {
  glm::vec2 lo{0.0f}, hi{0.0f};
  bool overlaps(const Box& o) const {
    return lo.x <= o.hi.x && o.lo.x <= hi.x && lo.y <= o.hi.y && o.lo.y <= hi.y;
  }
};

// Edges are grouped in runs of kRun for bounding-box pruning.
constexpr size_t kRun = 16;

size_t edgeCount(const Polyline2& p, bool closed) {
  if (p.size() < 2)
    return 0;
  return closed ? p.size() : p.size() - 1;
}

std::vector<Box> runBoxes(const Polyline2& p, bool closed) {
  size_t edges = edgeCount(p, closed);
  std::vector<Box> boxes((edges + kRun - 1) / kRun);
  for (size_t r = 0; r < boxes.size(); ++r) {
    Box box{p[r * kRun], p[r * kRun]};
    size_t endVertex = std::min((r + 1) * kRun, edges); // last vertex of the run's last edge
    for (size_t v = r * kRun; v <= endVertex; ++v) {
      glm::vec2 q = p[v % p.size()];
      box.lo = glm::min(box.lo, q);
      box.hi = glm::max(box.hi, q);
    }
    boxes[r] = box;
  }
  return boxes;
}

// Proper crossing of edges p0-p1 and q0-q1 with half-open parameters, in double precision.
bool crossEdges(glm::vec2 p0, glm::vec2 p1, glm::vec2 q0, glm::vec2 q1, PolylineCrossing& out) {
  double rx = double(p1.x) - p0.x, ry = double(p1.y) - p0.y;
  double sx = double(q1.x) - q0.x, sy = double(q1.y) - q0.y;
  double denom = rx * sy - ry * sx;
  double scale = std::sqrt((rx * rx + ry * ry) * (sx * sx + sy * sy));
  if (!(scale > 0.0) || std::abs(denom) <= 1e-12 * scale)
    return false; // degenerate or parallel
  double qx = double(q0.x) - p0.x, qy = double(q0.y) - p0.y;
  double t = (qx * sy - qy * sx) / denom;
  double u = (qx * ry - qy * rx) / denom;
  if (t < 0.0 || t >= 1.0 || u < 0.0 || u >= 1.0)
    return false;
  out.ta = float(t);
  out.tb = float(u);
  out.point = glm::vec2(float(p0.x + t * rx), float(p0.y + t * ry));
  return true;
}

glm::vec2 vertex(const Polyline2& p, size_t i) {
  return p[i % p.size()];
}

void crossings(const Polyline2& a, bool aClosed, const Polyline2& b, bool bClosed, bool self,
               std::vector<PolylineCrossing>& out) {
  size_t edgesA = edgeCount(a, aClosed), edgesB = edgeCount(b, bClosed);
  if (edgesA == 0 || edgesB == 0)
    return;
  std::vector<Box> boxesA = runBoxes(a, aClosed);
  std::vector<Box> boxesB = self ? boxesA : runBoxes(b, bClosed);
  for (size_t ra = 0; ra < boxesA.size(); ++ra)
    for (size_t rb = self ? ra : 0; rb < boxesB.size(); ++rb) {
      if (!boxesA[ra].overlaps(boxesB[rb]))
        continue;
      for (size_t i = ra * kRun; i < std::min((ra + 1) * kRun, edgesA); ++i)
        for (size_t j = rb * kRun; j < std::min((rb + 1) * kRun, edgesB); ++j) {
          if (self) {
            if (j < i + 2)
              continue; // the same edge or neighbours share a vertex
            if (aClosed && i == 0 && j == edgesA - 1)
              continue; // the closing edge neighbours the first one
          }
          PolylineCrossing c;
          if (crossEdges(vertex(a, i), vertex(a, i + 1), vertex(b, j), vertex(b, j + 1), c)) {
            c.edgeA = i;
            c.edgeB = j;
            out.push_back(c);
          }
        }
    }
}

std::vector<double> cumulative(const Polyline2& p) {
  std::vector<double> s(p.size(), 0.0);
  for (size_t i = 1; i < p.size(); ++i)
    s[i] = s[i - 1] + double(glm::distance(p[i - 1], p[i]));
  return s;
}

// Even-odd rule.
bool insidePolygon(const Polyline2& polygon, glm::vec2 p) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    glm::vec2 a = polygon[i], b = polygon[j];
    if ((a.y > p.y) != (b.y > p.y)) {
      float x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
      if (p.x < x)
        inside = !inside;
    }
  }
  return inside;
}

std::string millimetres(double metres) {
  return std::to_string(long(std::lround(metres * 1000.0))) + " mm";
}

} // namespace

std::vector<PolylineCrossing> polylineCrossings(const Polyline2& a, const Polyline2& b) {
  std::vector<PolylineCrossing> out;
  crossings(a, false, b, false, false, out);
  return out;
}

std::vector<PolylineCrossing> selfCrossings(const Polyline2& points, bool closed) {
  std::vector<PolylineCrossing> out;
  crossings(points, closed, points, closed, true, out);
  return out;
}

const char* gestureName(GestureKind kind) {
  switch (kind) {
  case GestureKind::AddSegment:
    return "add segment";
  case GestureKind::DeleteSegments:
    return "delete segments";
  case GestureKind::ClearAll:
    return "clear all";
  case GestureKind::AddBreakpoint:
    return "add breakpoint";
  case GestureKind::DeleteBreakpoint:
    return "delete breakpoint";
  case GestureKind::Ignored:
    return "ignored";
  }
  return "unknown";
}

Gesture recognizeGesture(const Polyline2& stroke, const GestureScene& scene,
                         const GestureOptions& options) {
  Gesture gesture;
  Polyline2 points = removeDuplicatePoints(stroke);
  float length = polylineLength(points);
  if (points.size() < 2 || !(length >= options.minStrokeLength)) {
    gesture.reason = "stroke is a tap (" + millimetres(length) + " long)";
    return gesture;
  }

  // The counting copy: uniform, lightly smoothed, bounded in size.
  Polyline2 curve = resamplePolyline(points, options.spacing, false, options.maxSamples);
  double step = double(length) / double(curve.size() - 1);
  curve = smoothPolyline(curve, float(double(options.smoothing) / step), false);
  std::vector<double> along = cumulative(curve);

  float join = scene.joinDistance;
  auto joinOverlap = [&](glm::vec2 p) {
    if (glm::distance(p, curve.front()) > join && glm::distance(p, curve.back()) > join)
      return false;
    for (const GestureScene::Breakpoint& b : scene.breakpoints)
      if (b.degree == 1 && glm::distance(p, b.position) <= join)
        return true;
    return false;
  };

  struct Hit {
    size_t segment; // index into scene.segments
    PolylineCrossing crossing;
  };
  std::vector<Hit> hits;
  std::vector<int> perSegment(scene.segments.size(), 0);
  for (size_t s = 0; s < scene.segments.size(); ++s) {
    const Polyline2* segmentPoints = scene.segments[s].points;
    if (!segmentPoints || segmentPoints->size() < 2)
      continue;
    for (const PolylineCrossing& c : polylineCrossings(curve, *segmentPoints)) {
      if (joinOverlap(c.point))
        continue;
      hits.push_back({s, c});
      ++perSegment[s];
    }
  }
  gesture.crossings = int(hits.size());

  std::vector<PolylineCrossing> loops;
  for (const PolylineCrossing& c : selfCrossings(curve)) {
    double from = along[c.edgeA] + double(c.ta) * (along[c.edgeA + 1] - along[c.edgeA]);
    double to = along[c.edgeB] + double(c.tb) * (along[c.edgeB + 1] - along[c.edgeB]);
    if (to - from >= double(options.minLoopLength))
      loops.push_back(c);
  }
  gesture.selfCrossings = int(loops.size());
  int total = gesture.crossings;

  // 2. Clear all.
  if (total >= options.clearCrossings) {
    gesture.kind = GestureKind::ClearAll;
    gesture.reason = "scribble crosses the outline " + std::to_string(total) + " times";
    return gesture;
  }

  // 3. Delete segments.
  for (size_t s = 0; s < scene.segments.size(); ++s)
    if (perSegment[s] >= options.deleteCrossings)
      gesture.segments.push_back(scene.segments[s].id);
  if (!gesture.segments.empty()) {
    std::sort(gesture.segments.begin(), gesture.segments.end());
    gesture.kind = GestureKind::DeleteSegments;
    gesture.reason = "scribble crosses " + std::to_string(gesture.segments.size()) +
                     " segment(s) at least " + std::to_string(options.deleteCrossings) +
                     " times each";
    return gesture;
  }
  int most = 0;
  for (int n : perSegment)
    most = std::max(most, n);

  // 4. Delete a breakpoint: the alpha.
  std::string failedAlpha;
  if (loops.size() == 1 && total > 0) {
    const PolylineCrossing& c = loops.front();
    Polyline2 loop{c.point};
    loop.insert(loop.end(), curve.begin() + long(c.edgeA) + 1, curve.begin() + long(c.edgeB) + 1);
    std::vector<const GestureScene::Breakpoint*> enclosed;
    for (const GestureScene::Breakpoint& b : scene.breakpoints)
      if (insidePolygon(loop, b.position))
        enclosed.push_back(&b);
    if (enclosed.size() != 1) {
      failedAlpha = "loop encloses " + std::to_string(enclosed.size()) +
                    " breakpoints; an alpha must enclose exactly one";
    } else {
      BreakpointId id = enclosed.front()->id;
      std::vector<size_t> incident;
      for (size_t s = 0; s < scene.segments.size(); ++s) {
        if (scene.segments[s].start == id)
          incident.push_back(s);
        if (scene.segments[s].end == id && scene.segments[s].start != id)
          incident.push_back(s);
      }
      bool othersCrossed = false;
      for (size_t s = 0; s < scene.segments.size(); ++s)
        if (perSegment[s] > 0 && std::find(incident.begin(), incident.end(), s) == incident.end())
          othersCrossed = true;
      if (incident.size() != 2)
        failedAlpha = "breakpoint " + std::to_string(id) + " does not join two segments";
      else if (perSegment[incident[0]] == 0 || perSegment[incident[1]] == 0)
        failedAlpha = "alpha must cross both segments at breakpoint " + std::to_string(id);
      else if (othersCrossed)
        failedAlpha = "alpha crosses segments other than those at breakpoint " + std::to_string(id);
      else {
        gesture.kind = GestureKind::DeleteBreakpoint;
        gesture.breakpoint = id;
        gesture.reason = "alpha around breakpoint " + std::to_string(id);
        return gesture;
      }
    }
  }

  // 5. Add a breakpoint: the tick.
  std::string failedTick;
  if (length <= options.tickMaxLength && loops.empty() && total == 1) {
    const Hit& hit = hits.front();
    const GestureScene::Segment& segment = scene.segments[hit.segment];
    std::vector<double> s = cumulative(*segment.points);
    size_t e = hit.crossing.edgeB;
    double at = s[e] + double(hit.crossing.tb) * (s[e + 1] - s[e]);
    double clearance = std::min(at, s.back() - at);
    if (clearance >= double(options.breakpointClearance)) {
      gesture.kind = GestureKind::AddBreakpoint;
      gesture.segments = {segment.id};
      gesture.position = hit.crossing.point;
      gesture.reason = "tick across segment " + std::to_string(segment.id);
      return gesture;
    }
    failedTick = "tick is " + millimetres(clearance) + " from an end of segment " +
                 std::to_string(segment.id) + "; a new breakpoint must be at least " +
                 millimetres(options.breakpointClearance) + " away";
  }

  // 6. Add a segment.
  if (total == 0 || (total <= 2 && loops.empty() && length > options.tickMaxLength)) {
    gesture.kind = GestureKind::AddSegment;
    gesture.reason =
        total == 0 ? "ordinary stroke"
                   : "ordinary stroke crossing the outline " + std::to_string(total) + " time(s)";
    return gesture;
  }

  // 7. Nothing matched.
  gesture.kind = GestureKind::Ignored;
  if (!failedAlpha.empty())
    gesture.reason = "stroke crosses itself once but is no alpha: " + failedAlpha;
  else if (!failedTick.empty())
    gesture.reason = failedTick;
  else if (length <= options.tickMaxLength)
    gesture.reason = "short stroke crosses the outline " + std::to_string(total) +
                     " times; a tick crosses one segment once";
  else
    gesture.reason = "stroke crosses the outline " + std::to_string(total) + " times (at most " +
                     std::to_string(most) + " on one segment); a scribble must cross a segment " +
                     std::to_string(options.deleteCrossings) + " times to delete it";
  return gesture;
}

} // namespace gs
