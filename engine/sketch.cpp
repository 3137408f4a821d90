// The outline-sketching front end: Turquin, Cani, Hughes, "Sketching garments for virtual
// characters", SBIM 2004, section 3. Strokes are joined at nearby chain ends, split into
// segments at corners (corners.h), and edited by gestures (gestures.h, figure 4); the outline is
// complete when its segments close into a simple closed curve. Also the sketch file's JSON I/O
// (docs/sketch-format.md).
#include "sketch.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "error.h"
#include "file_util.h"
#include "json_input.h"

namespace gs {

using json = json_input::Json;
using json_input::checkFields;
using json_input::readNumber;
using json_input::requireField;
using json_input::showNumber;
using json_input::typeOf;

namespace {

constexpr const char* kFormat = "garmentsketch-sketch";
constexpr int kVersion = 1;
constexpr double kMaxJoinDistance = 0.1;
constexpr double kMinCornerAngle = 5.0, kMaxCornerAngle = 175.0;

// The shortest text that reads back to exactly this float.
std::string formatFloat(float v) {
  if (v == 0.0f && std::signbit(v))
    return "-0.0"; // "-0" would read back as the integer 0
  char buffer[32];
  auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, v);
  if (error != std::errc())
    return showNumber(double(v));
  return std::string(buffer, end);
}

// A float setting as messages show it: as short as it reads back ("0.02", not "0.0199999996").
std::string showFloat(float v) {
  return std::isfinite(v) ? formatFloat(v) : showNumber(v);
}

// Metres as millimetres for messages, to 3 significant digits: "4", "0.5", "12.5".
std::string showMillimetres(double metres) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", metres * 1000.0);
  return buffer;
}

std::string strokeLabel(const std::string& view, size_t stroke) {
  return view + " stroke " + std::to_string(stroke);
}

std::string pointLabel(const std::string& view, size_t stroke, size_t point) {
  return strokeLabel(view, stroke) + ", point " + std::to_string(point);
}

// Faults of one coordinate value, or empty.
std::string coordinateFault(const char* axis, double v) {
  if (!std::isfinite(v))
    return std::string(axis) + " = " + showNumber(v);
  if (std::abs(v) > SketchLimits::kMaxCoordinate)
    return std::string(axis) + " = " + showNumber(v) + " is outside +-" +
           showNumber(SketchLimits::kMaxCoordinate) + " m";
  return {};
}

void validateView(const SketchView& view, const std::string& name, const std::string& source,
                  size_t& totalPoints) {
  if (view.strokes.size() > SketchLimits::kMaxStrokes)
    throw InputError(source + ": " + name + " view has " + std::to_string(view.strokes.size()) +
                     " strokes; the limit is " + std::to_string(SketchLimits::kMaxStrokes));
  for (size_t s = 0; s < view.strokes.size(); ++s) {
    const Polyline2& stroke = view.strokes[s];
    std::string label = strokeLabel(name, s);
    if (stroke.empty())
      throw InputError(source + ": " + label + " is empty");
    if (stroke.size() == 1)
      throw InputError(source + ": " + label + " has a single point; a stroke needs at least 2");
    if (stroke.size() > SketchLimits::kMaxPointsPerStroke)
      throw InputError(source + ": " + label + " has " + std::to_string(stroke.size()) +
                       " points; the limit is " +
                       std::to_string(SketchLimits::kMaxPointsPerStroke));
    totalPoints += stroke.size();
    if (totalPoints > SketchLimits::kMaxPoints)
      throw InputError(source + ": the sketch has more than " +
                       std::to_string(SketchLimits::kMaxPoints) + " points");
    for (size_t p = 0; p < stroke.size(); ++p)
      for (int axis = 0; axis < 2; ++axis) {
        std::string fault = coordinateFault(axis == 0 ? "x" : "y", double(stroke[p][axis]));
        if (!fault.empty())
          throw InputError(source + ": " + pointLabel(name, s, p) + ": " + fault);
      }
    bool moves = false;
    for (size_t p = 1; p < stroke.size() && !moves; ++p)
      moves = stroke[p] != stroke[0];
    if (!moves)
      throw InputError(source + ": " + label + " has zero length (all " +
                       std::to_string(stroke.size()) + " points coincide)");
  }
}

SketchView readView(const json& value, const std::string& name, const std::string& source) {
  std::string where = source + ": " + name;
  if (!value.is_object())
    throw InputError(where + " is " + typeOf(value) + ", expected an object with \"strokes\"");
  checkFields(value, {"strokes"}, where + ": ");
  const json& strokes = requireField(value, "strokes", where + ": ");
  if (!strokes.is_array())
    throw InputError(where + ": strokes is " + typeOf(strokes) + ", expected an array");
  if (strokes.size() > SketchLimits::kMaxStrokes)
    throw InputError(where + " view has " + std::to_string(strokes.size()) +
                     " strokes; the limit is " + std::to_string(SketchLimits::kMaxStrokes));
  SketchView view;
  view.strokes.reserve(strokes.size());
  for (size_t s = 0; s < strokes.size(); ++s) {
    const json& stroke = strokes[s];
    std::string label = source + ": " + strokeLabel(name, s);
    if (!stroke.is_array())
      throw InputError(label + " is " + typeOf(stroke) + ", expected an array of [x, y] points");
    if (stroke.size() > SketchLimits::kMaxPointsPerStroke)
      throw InputError(label + " has " + std::to_string(stroke.size()) + " points; the limit is " +
                       std::to_string(SketchLimits::kMaxPointsPerStroke));
    if (stroke.empty())
      throw InputError(label + " is empty");
    if (stroke.size() == 1)
      throw InputError(label + " has a single point; a stroke needs at least 2");
    Polyline2 points;
    points.reserve(stroke.size());
    for (size_t p = 0; p < stroke.size(); ++p) {
      const json& point = stroke[p];
      std::string at = source + ": " + pointLabel(name, s, p);
      if (!point.is_array())
        throw InputError(at + " is " + typeOf(point) + ", expected [x, y]");
      if (point.size() != 2)
        throw InputError(at + " has " + std::to_string(point.size()) +
                         " values, expected 2 (x, y)");
      double x = readNumber(point[0], at + ": x");
      double y = readNumber(point[1], at + ": y");
      for (auto [axis, v] : {std::pair{"x", x}, std::pair{"y", y}}) {
        std::string fault = coordinateFault(axis, v);
        if (!fault.empty())
          throw InputError(at + ": " + fault);
      }
      points.emplace_back(float(x), float(y));
    }
    view.strokes.push_back(std::move(points));
  }
  return view;
}

void writeView(std::ostream& out, const SketchView& view) {
  out << "{\n    \"strokes\": [";
  for (size_t s = 0; s < view.strokes.size(); ++s) {
    out << (s ? ",\n      [" : "\n      [");
    for (size_t p = 0; p < view.strokes[s].size(); ++p) {
      glm::vec2 q = view.strokes[s][p];
      out << (p ? ", [" : "[") << formatFloat(q.x) << ", " << formatFloat(q.y) << "]";
    }
    out << "]";
  }
  out << (view.strokes.empty() ? "]\n  }" : "\n    ]\n  }");
}

void checkStrokePoints(const Polyline2& stroke) {
  for (size_t p = 0; p < stroke.size(); ++p)
    for (int axis = 0; axis < 2; ++axis) {
      std::string fault = coordinateFault(axis == 0 ? "x" : "y", double(stroke[p][axis]));
      if (!fault.empty())
        throw InputError("stroke point " + std::to_string(p) + ": " + fault);
    }
}

std::vector<double> cumulative(const Polyline2& p) {
  std::vector<double> s(p.size(), 0.0);
  for (size_t i = 1; i < p.size(); ++i)
    s[i] = s[i - 1] + double(glm::distance(p[i - 1], p[i]));
  return s;
}

// The part of an open polyline between arc lengths a < b, from pa (the point at a) to pb.
Polyline2 pieceBetween(const Polyline2& path, const std::vector<double>& s, double a, double b,
                       glm::vec2 pa, glm::vec2 pb) {
  constexpr double kEps = 1e-7;
  Polyline2 piece{pa};
  for (size_t i = 0; i < path.size(); ++i)
    if (s[i] > a + kEps && s[i] < b - kEps)
      piece.push_back(path[i]);
  piece.push_back(pb);
  return removeDuplicatePoints(piece);
}

double signedArea(const Polyline2& polygon) {
  double twice = 0.0;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++)
    twice += double(polygon[j].x) * polygon[i].y - double(polygon[i].x) * polygon[j].y;
  return 0.5 * twice;
}

// Polyline a ends where b starts, at p. Where they cross within `radius` of p (a fishtail that
// jitter leaves at a corner), drops the points of a and b nearest p, a step farther each time,
// until they do not. Each keeps at least its two end points.
void untangle(Polyline2& a, Polyline2& b, float radius, float step) {
  glm::vec2 p = b.front();
  // The parts of a and b within 2 * radius of p, both starting at p.
  auto nearP = [&](const Polyline2& line, bool fromEnd) {
    Polyline2 part;
    for (size_t k = 0; k < line.size(); ++k) {
      glm::vec2 q = line[fromEnd ? line.size() - 1 - k : k];
      part.push_back(q);
      if (glm::distance(q, p) > 2.0f * radius)
        break;
    }
    return part;
  };
  auto tangled = [&] {
    for (const PolylineCrossing& c : polylineCrossings(nearP(a, true), nearP(b, false))) {
      float d = glm::distance(c.point, p);
      if (d > 1e-5f && d <= radius)
        return true;
    }
    return false;
  };
  for (float d = step; d <= radius + step && tangled(); d += step) {
    while (a.size() > 2 && glm::distance(a[a.size() - 2], p) < d)
      a.erase(a.end() - 2);
    while (b.size() > 2 && glm::distance(b[1], p) < d)
      b.erase(b.begin() + 1);
  }
}

Gesture directEdit(GestureKind kind, std::string reason) {
  Gesture g;
  g.kind = kind;
  g.reason = std::move(reason);
  return g;
}

} // namespace

// ---------------------------------------------------------------------------------------------
// Sketch files.

void validateSketch(const Sketch& sketch, const std::string& source) {
  const SketchSettings& settings = sketch.settings;
  if (!(settings.joinDistance > 0.0f && double(settings.joinDistance) <= kMaxJoinDistance))
    throw InputError(source + ": settings: join_distance = " + showFloat(settings.joinDistance) +
                     " m is outside (0, " + showNumber(kMaxJoinDistance) + "] m");
  if (!(double(settings.cornerAngleDegrees) >= kMinCornerAngle &&
        double(settings.cornerAngleDegrees) <= kMaxCornerAngle))
    throw InputError(
        source + ": settings: corner_angle_degrees = " + showFloat(settings.cornerAngleDegrees) +
        " is outside [" + showNumber(kMinCornerAngle) + ", " + showNumber(kMaxCornerAngle) + "]");
  size_t totalPoints = 0;
  validateView(sketch.front, "front", source, totalPoints);
  if (sketch.back)
    validateView(*sketch.back, "back", source, totalPoints);
}

Sketch parseSketch(const std::string& text, const std::string& source) {
  json root =
      json_input::parse(text, source, SketchLimits::kMaxFileBytes, SketchLimits::kMaxNesting);
  std::string where = source + ": ";
  if (!root.is_object())
    throw InputError(where + "the top level is " + typeOf(root) + ", expected an object");
  checkFields(root, {"format", "version", "name", "units", "front", "back", "settings"}, where);

  const json& format = requireField(root, "format", where);
  if (!format.is_string() || format.get<std::string>() != kFormat)
    throw InputError(where + "format " + format.dump() + " is not \"" + kFormat + "\"");
  const json& version = requireField(root, "version", where);
  if (!version.is_number_integer())
    throw InputError(where + "version " + version.dump() + " is not an integer");
  if (version.get<int64_t>() != kVersion)
    throw InputError(where + "version " + version.dump() + " is not supported (this build reads " +
                     std::to_string(kVersion) + ")");

  Sketch sketch;
  if (auto it = root.find("name"); it != root.end()) {
    if (!it->is_string())
      throw InputError(where + "name is " + typeOf(*it) + ", expected a string");
    sketch.name = it->get<std::string>();
  }
  if (auto it = root.find("units"); it != root.end())
    if (!it->is_string() || it->get<std::string>() != "m")
      throw InputError(where + "units " + it->dump() + " are not supported; only \"m\"");
  if (auto it = root.find("settings"); it != root.end()) {
    if (!it->is_object())
      throw InputError(where + "settings is " + typeOf(*it) + ", expected an object");
    checkFields(*it, {"join_distance", "corner_angle_degrees"}, where + "settings: ");
    if (auto j = it->find("join_distance"); j != it->end())
      sketch.settings.joinDistance = float(readNumber(*j, where + "settings: join_distance"));
    if (auto c = it->find("corner_angle_degrees"); c != it->end())
      sketch.settings.cornerAngleDegrees =
          float(readNumber(*c, where + "settings: corner_angle_degrees"));
  }
  sketch.front = readView(requireField(root, "front", where), "front", source);
  if (auto it = root.find("back"); it != root.end())
    sketch.back = readView(*it, "back", source);
  validateSketch(sketch, source);
  return sketch;
}

Sketch readSketch(const std::string& path) {
  return parseSketch(readTextFile(path, SketchLimits::kMaxFileBytes), path);
}

std::string formatSketch(const Sketch& sketch) {
  validateSketch(sketch, "sketch");
  std::string name;
  try {
    name = json(sketch.name).dump();
  } catch (const json::exception&) {
    throw InputError("sketch: name is not valid UTF-8");
  }
  std::ostringstream out;
  out << "{\n  \"format\": \"" << kFormat << "\",\n  \"version\": " << kVersion
      << ",\n  \"name\": " << name << ",\n  \"units\": \"m\",\n  \"settings\": {\"join_distance\": "
      << formatFloat(sketch.settings.joinDistance)
      << ", \"corner_angle_degrees\": " << formatFloat(sketch.settings.cornerAngleDegrees)
      << "},\n  \"front\": ";
  writeView(out, sketch.front);
  if (sketch.back) {
    out << ",\n  \"back\": ";
    writeView(out, *sketch.back);
  }
  out << "\n}\n";
  return out.str();
}

void writeSketch(const Sketch& sketch, const std::string& path) {
  std::string text = formatSketch(sketch);
  writeFileAtomically(path, [&](std::ostream& out) { out << text; });
}

// ---------------------------------------------------------------------------------------------
// The outline.

OutlineOptions outlineOptions(const SketchSettings& settings) {
  OutlineOptions options;
  options.joinDistance = settings.joinDistance;
  options.gestures.breakpointClearance = settings.joinDistance;
  options.corners.minAngleDegrees = settings.cornerAngleDegrees;
  return options;
}

Outline::Outline(const OutlineOptions& options) : options_(options) {}

const Segment* Outline::segment(SegmentId id) const {
  auto it = segments_.find(id);
  return it == segments_.end() ? nullptr : &it->second;
}

const Breakpoint* Outline::breakpoint(BreakpointId id) const {
  auto it = breakpoints_.find(id);
  return it == breakpoints_.end() ? nullptr : &it->second;
}

GestureScene Outline::gestureScene() const {
  GestureScene scene;
  scene.joinDistance = options_.joinDistance;
  for (const auto& [id, s] : segments_)
    scene.segments.push_back({id, s.start, s.end, &s.points});
  for (const auto& [id, b] : breakpoints_)
    scene.breakpoints.push_back({id, b.position, int(b.segments.size())});
  return scene;
}

Gesture Outline::recognize(const Polyline2& stroke) const {
  checkStrokePoints(stroke);
  return recognizeGesture(stroke, gestureScene(), options_.gestures);
}

EditResult Outline::addStroke(const Polyline2& stroke) {
  Gesture gesture = recognize(stroke);
  EditResult result;
  try {
    switch (gesture.kind) {
    case GestureKind::AddSegment:
      result = addSegment(stroke);
      break;
    case GestureKind::DeleteSegments:
      result = deleteSegments(gesture.segments);
      break;
    case GestureKind::ClearAll:
      result = clearAll();
      break;
    case GestureKind::AddBreakpoint:
      result = addBreakpoint(gesture.segments.front(), gesture.position);
      break;
    case GestureKind::DeleteBreakpoint:
      result = deleteBreakpoint(gesture.breakpoint);
      break;
    case GestureKind::Ignored:
      break;
    }
  } catch (const InputError& e) {
    // The recogniser checks what it proposes; this only happens with unusual options (a
    // clearance below minSegmentLength), and the stroke is then ignored, not an error.
    result = {};
    gesture.reason = std::string(gestureName(gesture.kind)) + " refused: " + e.what();
    gesture.kind = GestureKind::Ignored;
  }
  if (result.gesture.kind == GestureKind::Ignored && gesture.kind == GestureKind::AddSegment)
    gesture = result.gesture; // the stroke vanished when joined; keep addSegment's reason
  result.gesture = gesture;
  return result;
}

std::vector<EditResult> Outline::replay(const std::vector<Polyline2>& strokes) {
  std::vector<EditResult> results;
  results.reserve(strokes.size());
  for (const Polyline2& stroke : strokes)
    results.push_back(addStroke(stroke));
  return results;
}

const Breakpoint* Outline::nearestFreeEnd(glm::vec2 p, BreakpointId exclude) const {
  const Breakpoint* best = nullptr;
  float bestDistance = options_.joinDistance;
  for (const auto& [id, b] : breakpoints_) {
    if (!b.freeEnd() || id == exclude)
      continue;
    float d = glm::distance(p, b.position);
    if (d <= bestDistance) {
      bestDistance = d;
      best = &b;
    }
  }
  return best;
}

BreakpointId Outline::newBreakpoint(glm::vec2 position, EditResult& result) {
  BreakpointId id = nextBreakpoint_++;
  breakpoints_[id] = Breakpoint{id, position, {}};
  result.breakpointsAdded.push_back(id);
  return id;
}

SegmentId Outline::newSegment(BreakpointId start, BreakpointId end, Polyline2 points,
                              EditResult& result) {
  SegmentId id = nextSegment_++;
  points.front() = breakpoints_.at(start).position;
  points.back() = breakpoints_.at(end).position;
  segments_[id] = Segment{id, start, end, std::move(points)};
  breakpoints_.at(start).segments.push_back(id);
  breakpoints_.at(end).segments.push_back(id);
  result.segmentsAdded.push_back(id);
  return id;
}

void Outline::removeSegment(SegmentId id, EditResult& result) {
  auto it = segments_.find(id);
  if (it == segments_.end())
    return;
  for (BreakpointId end : {it->second.start, it->second.end}) {
    Breakpoint& b = breakpoints_.at(end);
    auto at = std::find(b.segments.begin(), b.segments.end(), id);
    if (at != b.segments.end())
      b.segments.erase(at);
    if (b.segments.empty()) {
      breakpoints_.erase(end);
      result.breakpointsRemoved.push_back(end);
    }
  }
  segments_.erase(it);
  result.segmentsRemoved.push_back(id);
}

Polyline2 Outline::finishPiece(const Polyline2& piece) const {
  Polyline2 points =
      resamplePolyline(piece, options_.sampleSpacing, false, options_.maxSegmentSamples);
  if (points.size() > 2 && options_.segmentSmoothing > 0.0f) {
    float step = polylineLength(points) / float(points.size() - 1);
    points = smoothPolyline(points, options_.segmentSmoothing / step, false);
  }
  return points;
}

EditResult Outline::addSegment(const Polyline2& stroke, bool splitAtCorners) {
  checkStrokePoints(stroke);
  EditResult result;
  result.gesture = directEdit(GestureKind::Ignored, "");
  Polyline2 points = removeDuplicatePoints(stroke);
  if (points.size() < 2) {
    result.gesture.reason = "stroke has fewer than 2 distinct points";
    return result;
  }
  float join = options_.joinDistance;
  constexpr BreakpointId kNone = BreakpointId(-1);
  const Breakpoint* startEnd = nearestFreeEnd(points.front(), kNone);
  const Breakpoint* endEnd = nearestFreeEnd(points.back(), startEnd ? startEnd->id : kNone);
  bool closed = !startEnd && !endEnd && glm::distance(points.front(), points.back()) <= join &&
                polylineLength(points) >= 4.0f * join;

  // Joining: drop the stroke's points within the join distance of the end it joins, so that a
  // stroke begun slightly over the old segment does not double back over it.
  if (startEnd) {
    auto first = std::find_if(points.begin(), points.end(), [&](glm::vec2 p) {
      return glm::distance(p, startEnd->position) > join;
    });
    points.erase(points.begin(), first);
    points.insert(points.begin(), startEnd->position);
  }
  if (endEnd) {
    while (points.size() > 1 && glm::distance(points.back(), endEnd->position) <= join)
      points.pop_back();
    points.push_back(endEnd->position);
  }
  if (closed)
    while (points.size() > 1 && glm::distance(points.back(), points.front()) <= join)
      points.pop_back();
  points = removeDuplicatePoints(points, closed);
  float length = polylineLength(points, closed);
  if (points.size() < (closed ? 3u : 2u) || !(length > 0.0f)) {
    result.gesture.reason = "stroke has no length left once joined";
    return result;
  }

  std::vector<Corner> corners;
  if (splitAtCorners)
    corners = detectCorners(points, closed, options_.corners);

  // The pieces between consecutive breakpoints, and those breakpoints (ids[i] starts
  // pieces[i]; for a closed stroke the last piece ends at ids[0]).
  std::vector<Polyline2> pieces;
  std::vector<BreakpointId> ids;
  if (!closed) {
    std::vector<double> s = cumulative(points);
    std::vector<double> cuts{0.0};
    Polyline2 at{points.front()};
    for (const Corner& c : corners) {
      cuts.push_back(double(c.arcLength));
      at.push_back(c.position);
    }
    cuts.push_back(s.back());
    at.push_back(points.back());
    ids.push_back(startEnd ? startEnd->id : newBreakpoint(points.front(), result));
    for (const Corner& c : corners)
      ids.push_back(newBreakpoint(c.position, result));
    ids.push_back(endEnd ? endEnd->id : newBreakpoint(points.back(), result));
    for (size_t i = 0; i + 1 < cuts.size(); ++i)
      pieces.push_back(
          finishPiece(pieceBetween(points, s, cuts[i], cuts[i + 1], at[i], at[i + 1])));
  } else if (corners.empty()) {
    Polyline2 loop = points;
    loop.push_back(points.front());
    ids.push_back(newBreakpoint(points.front(), result));
    pieces.push_back(finishPiece(loop));
  } else {
    // Go round twice so that the piece from the last corner to the first is contiguous.
    Polyline2 path = points;
    path.push_back(points.front());
    path.insert(path.end(), points.begin() + 1, points.end());
    path.push_back(points.front());
    std::vector<double> s = cumulative(path);
    for (const Corner& c : corners)
      ids.push_back(newBreakpoint(c.position, result));
    for (size_t i = 0; i < corners.size(); ++i) {
      size_t next = (i + 1) % corners.size();
      double a = double(corners[i].arcLength), b = double(corners[next].arcLength);
      if (next == 0)
        b += double(length);
      pieces.push_back(
          finishPiece(pieceBetween(path, s, a, b, corners[i].position, corners[next].position)));
    }
  }

  // Fishtails: jitter at a corner, or a hook at the end of the segment joined, can leave the two
  // pieces meeting at a breakpoint crossing each other within a few millimetres of it; drop
  // points next to the breakpoint, of the new pieces and, at a join, of the old segment's end.
  float radius = options_.joinDistance, step = options_.sampleSpacing;
  for (size_t i = 1; i < pieces.size(); ++i)
    untangle(pieces[i - 1], pieces[i], radius, step);
  if (closed && pieces.size() > 1)
    untangle(pieces.back(), pieces.front(), radius, step);
  // The old segment at a join, oriented to end (atStart) or start there, and written back.
  auto untangleJoin = [&](const Breakpoint* end, Polyline2& piece, bool atStart) {
    Segment& old = segments_.at(end->segments.front());
    bool reversed = (old.end == end->id) != atStart;
    size_t before = old.points.size();
    if (reversed)
      std::reverse(old.points.begin(), old.points.end());
    if (atStart)
      untangle(old.points, piece, radius, step);
    else
      untangle(piece, old.points, radius, step);
    if (reversed)
      std::reverse(old.points.begin(), old.points.end());
    if (old.points.size() != before)
      result.segmentsModified.push_back(old.id);
  };
  if (startEnd)
    untangleJoin(startEnd, pieces.front(), true);
  if (endEnd)
    untangleJoin(endEnd, pieces.back(), false);
  for (size_t i = 0; i < pieces.size(); ++i)
    newSegment(ids[i], closed ? ids[(i + 1) % ids.size()] : ids[i + 1], std::move(pieces[i]),
               result);
  result.gesture =
      directEdit(GestureKind::AddSegment,
                 "added " + std::to_string(result.segmentsAdded.size()) + " segment(s)");
  return result;
}

EditResult Outline::deleteSegment(SegmentId id) {
  SegmentId ids[1] = {id};
  return deleteSegments(ids);
}

EditResult Outline::deleteSegments(std::span<const SegmentId> ids) {
  for (SegmentId id : ids)
    if (!segment(id))
      throw InputError("segment " + std::to_string(id) + " does not exist");
  EditResult result;
  std::set<SegmentId> unique(ids.begin(), ids.end());
  for (SegmentId id : unique)
    removeSegment(id, result);
  result.gesture = directEdit(GestureKind::DeleteSegments,
                              "deleted " + std::to_string(unique.size()) + " segment(s)");
  result.gesture.segments.assign(unique.begin(), unique.end());
  return result;
}

EditResult Outline::deleteChain(SegmentId id) {
  if (!segment(id))
    throw InputError("segment " + std::to_string(id) + " does not exist");
  for (const Chain& chain : chains())
    for (const OrientedSegment& o : chain.segments)
      if (o.id == id) {
        std::vector<SegmentId> ids;
        for (const OrientedSegment& member : chain.segments)
          ids.push_back(member.id);
        return deleteSegments(ids);
      }
  return {}; // unreachable: every segment is in a chain
}

EditResult Outline::clearAll() {
  EditResult result;
  for (const auto& [id, s] : segments_)
    result.segmentsRemoved.push_back(id);
  for (const auto& [id, b] : breakpoints_)
    result.breakpointsRemoved.push_back(id);
  segments_.clear();
  breakpoints_.clear();
  result.gesture = directEdit(GestureKind::ClearAll, "cleared the outline");
  return result;
}

EditResult Outline::addBreakpoint(SegmentId id, glm::vec2 position) {
  const Segment* found = segment(id);
  if (!found)
    throw InputError("segment " + std::to_string(id) + " does not exist");
  if (!std::isfinite(position.x) || !std::isfinite(position.y))
    throw InputError("breakpoint position (" + showNumber(position.x) + ", " +
                     showNumber(position.y) + ") is not finite");
  const Polyline2& points = found->points;
  std::vector<double> s = cumulative(points);
  // The nearest point of the segment.
  size_t bestEdge = 0;
  float bestT = 0.0f, bestDistance = std::numeric_limits<float>::max();
  for (size_t e = 0; e + 1 < points.size(); ++e) {
    glm::vec2 d = points[e + 1] - points[e];
    float lengthSquared = glm::dot(d, d);
    float t = lengthSquared > 0.0f
                  ? std::clamp(glm::dot(position - points[e], d) / lengthSquared, 0.0f, 1.0f)
                  : 0.0f;
    float distance = glm::distance(position, points[e] + t * d);
    if (distance < bestDistance) {
      bestDistance = distance;
      bestEdge = e;
      bestT = t;
    }
  }
  glm::vec2 q = glm::mix(points[bestEdge], points[bestEdge + 1], bestT);
  double at = s[bestEdge] + double(bestT) * (s[bestEdge + 1] - s[bestEdge]);
  double shorter = std::min(at, s.back() - at);
  if (shorter < double(options_.minSegmentLength))
    throw InputError("segment " + std::to_string(id) + ": a breakpoint " +
                     showMillimetres(shorter) + " mm from its end would leave a piece " +
                     "shorter than " + showMillimetres(double(options_.minSegmentLength)) + " mm");
  Polyline2 first(points.begin(), points.begin() + long(bestEdge) + 1);
  first.push_back(q);
  Polyline2 second{q};
  second.insert(second.end(), points.begin() + long(bestEdge) + 1, points.end());
  first = removeDuplicatePoints(first);
  second = removeDuplicatePoints(second);
  BreakpointId start = found->start, end = found->end;

  EditResult result;
  BreakpointId middle = newBreakpoint(q, result);
  // New segments first, so that the old one's ends keep a segment while it goes.
  newSegment(start, middle, std::move(first), result);
  newSegment(middle, end, std::move(second), result);
  removeSegment(id, result);
  result.gesture =
      directEdit(GestureKind::AddBreakpoint, "split segment " + std::to_string(id) +
                                                 " at breakpoint " + std::to_string(middle));
  result.gesture.segments = {id};
  result.gesture.position = q;
  return result;
}

EditResult Outline::deleteBreakpoint(BreakpointId id) {
  const Breakpoint* found = breakpoint(id);
  if (!found)
    throw InputError("breakpoint " + std::to_string(id) + " does not exist");
  if (found->segments.size() != 2)
    throw InputError("breakpoint " + std::to_string(id) +
                     " is a free chain end; only a breakpoint between two segments can be "
                     "deleted");
  if (found->segments[0] == found->segments[1])
    throw InputError("breakpoint " + std::to_string(id) + " is the only breakpoint of closed " +
                     "segment " + std::to_string(found->segments[0]) + "; it cannot be deleted");
  const Segment* a = segment(found->segments[0]);
  const Segment* b = segment(found->segments[1]);
  // Keep the drawing direction where possible: the piece that ends here comes first.
  if (a->end != id && b->end == id)
    std::swap(a, b);
  Polyline2 merged = a->points;
  BreakpointId start = a->start;
  if (a->end != id) { // both start here: run the first one backwards
    std::reverse(merged.begin(), merged.end());
    start = a->end;
  }
  Polyline2 tail = b->points;
  BreakpointId end = b->end;
  if (b->start != id) {
    std::reverse(tail.begin(), tail.end());
    end = b->start;
  }
  merged.insert(merged.end(), tail.begin() + 1, tail.end());
  SegmentId removedA = a->id, removedB = b->id;

  EditResult result;
  SegmentId joined = newSegment(start, end, std::move(merged), result);
  removeSegment(removedA, result);
  removeSegment(removedB, result);
  result.gesture = directEdit(GestureKind::DeleteBreakpoint,
                              "merged segments " + std::to_string(removedA) + " and " +
                                  std::to_string(removedB) + " into " + std::to_string(joined));
  result.gesture.breakpoint = id;
  return result;
}

std::vector<Chain> Outline::chains() const {
  std::vector<Chain> chains;
  std::set<SegmentId> visited;
  // The other segment end at breakpoint b, after arriving by segment `from`; kNone at a free end.
  constexpr SegmentId kNone = SegmentId(-1);
  auto next = [&](const Breakpoint& b, SegmentId from) {
    if (b.segments.size() < 2)
      return kNone;
    return b.segments[0] == from ? b.segments[1] : b.segments[0];
  };
  for (const auto& [first, unused] : segments_) {
    if (visited.count(first))
      continue;
    // Find a free end of this component, if any, by walking both ways from `first`.
    std::optional<BreakpointId> freeEnd;
    for (bool forward : {true, false}) {
      SegmentId current = first;
      BreakpointId at = forward ? segments_.at(first).end : segments_.at(first).start;
      for (size_t steps = 0; steps <= segments_.size(); ++steps) {
        const Breakpoint& b = breakpoints_.at(at);
        SegmentId following = next(b, current);
        if (following == kNone) {
          if (!freeEnd || at < *freeEnd)
            freeEnd = at;
          break;
        }
        if (following == first)
          break; // closed
        const Segment& s = segments_.at(following);
        at = s.start == at ? s.end : s.start;
        current = following;
      }
    }
    Chain chain;
    chain.closed = !freeEnd;
    BreakpointId at = freeEnd ? *freeEnd : segments_.at(first).start;
    SegmentId current = freeEnd ? breakpoints_.at(at).segments.front() : first;
    while (current != kNone && !visited.count(current)) {
      const Segment& s = segments_.at(current);
      bool reversed = s.start != at;
      chain.segments.push_back({current, reversed});
      chain.breakpoints.push_back(at);
      visited.insert(current);
      at = reversed ? s.start : s.end;
      current = next(breakpoints_.at(at), current);
    }
    if (!chain.closed)
      chain.breakpoints.push_back(at);
    chains.push_back(std::move(chain));
  }
  return chains;
}

std::vector<SegmentCrossing> Outline::crossings() const {
  std::vector<SegmentCrossing> out;
  constexpr float kAtBreakpoint = 1e-5f;
  struct Entry {
    const Segment* segment;
    glm::vec2 lo, hi;
  };
  std::vector<Entry> entries;
  for (const auto& [id, s] : segments_) {
    Entry e{&s, s.points.front(), s.points.front()};
    for (glm::vec2 p : s.points) {
      e.lo = glm::min(e.lo, p);
      e.hi = glm::max(e.hi, p);
    }
    entries.push_back(e);
  }
  for (size_t i = 0; i < entries.size(); ++i)
    for (size_t j = i; j < entries.size(); ++j) {
      const Entry &a = entries[i], &b = entries[j];
      if (a.lo.x > b.hi.x || b.lo.x > a.hi.x || a.lo.y > b.hi.y || b.lo.y > a.hi.y)
        continue;
      std::vector<glm::vec2> shared;
      for (BreakpointId u : {a.segment->start, a.segment->end})
        for (BreakpointId v : {b.segment->start, b.segment->end})
          if (u == v)
            shared.push_back(breakpoints_.at(u).position);
      std::vector<PolylineCrossing> found =
          i == j ? selfCrossings(a.segment->points)
                 : polylineCrossings(a.segment->points, b.segment->points);
      for (const PolylineCrossing& c : found) {
        bool atShared = std::any_of(shared.begin(), shared.end(), [&](glm::vec2 p) {
          return glm::distance(p, c.point) <= kAtBreakpoint;
        });
        if (!atShared)
          out.push_back({a.segment->id, b.segment->id, c.point});
      }
    }
  return out;
}

Outline replayView(const SketchView& view, const SketchSettings& settings,
                   std::vector<EditResult>* results) {
  Outline outline(outlineOptions(settings));
  std::vector<EditResult> all = outline.replay(view.strokes);
  if (results)
    *results = std::move(all);
  return outline;
}

bool Outline::isClosed() const {
  return closedOutline().has_value();
}

std::optional<ClosedOutline> Outline::closedOutline() const {
  if (segments_.empty())
    return std::nullopt;
  std::vector<Chain> all = chains();
  if (all.size() != 1 || !all.front().closed || !crossings().empty())
    return std::nullopt;
  std::vector<OrientedSegment> order = all.front().segments;
  auto build = [&](const std::vector<OrientedSegment>& segments) {
    ClosedOutline outline;
    outline.segments = segments;
    for (const OrientedSegment& o : segments) {
      const Segment& s = segments_.at(o.id);
      outline.breakpoints.push_back(o.reversed ? s.end : s.start);
      outline.breakpointIndices.push_back(outline.points.size());
      if (o.reversed)
        outline.points.insert(outline.points.end(), s.points.rbegin(), s.points.rend() - 1);
      else
        outline.points.insert(outline.points.end(), s.points.begin(), s.points.end() - 1);
    }
    return outline;
  };
  ClosedOutline outline = build(order);
  double area = outline.points.size() >= 3 ? signedArea(outline.points) : 0.0;
  if (!(std::abs(area) > 1e-8))
    return std::nullopt;
  if (area < 0.0) {
    std::reverse(order.begin(), order.end());
    for (OrientedSegment& o : order)
      o.reversed = !o.reversed;
    outline = build(order);
  }
  outline.area = float(std::abs(area));
  return outline;
}

} // namespace gs
