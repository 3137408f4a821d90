#pragma once
// The 2D sketch front end of outline sketching (Turquin, Cani, Hughes, SBIM 2004, section 3):
// the strokes the user drew, read from and written to JSON (docs/sketch-format.md), and the
// Outline they build: breakpoints joined by segments, forming chains, edited by strokes
// (gestures.h) or by direct calls from the viewer.
//
// Frame and units: metres, in the plane of an orthographic view of the body. The front view's
// camera is on +Z looking toward -Z: x to the right of the image is the character's left (+X of
// the body), y is up (+Y). Back-view strokes are stored in the same body coordinates, NOT in the
// back image's own mirrored coordinates: a point on the character's left has positive x in both
// views. The viewer mirrors x of its back-view screen points before handing them over.
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "corners.h"
#include "gestures.h"

namespace gs {

// ---------------------------------------------------------------------------------------------
// The sketch file.

// Settings that a sketch file may carry (its "settings" object).
struct SketchSettings {
  float joinDistance = 0.01f;       // stroke ends this close to a free chain end join it, metres
  float cornerAngleDegrees = 45.0f; // corner detector threshold on the turning angle
};

struct SketchView {
  std::vector<Polyline2> strokes; // in drawing order; each has >= 2 points and nonzero length
};

struct Sketch {
  std::string name;
  SketchView front;
  std::optional<SketchView> back; // body coordinates (x not mirrored), see above
  SketchSettings settings;
};

// Limits that the reader and writer enforce so that no input can exhaust memory or time.
struct SketchLimits {
  static constexpr double kMaxCoordinate = 100.0; // |x|, |y| in metres
  static constexpr size_t kMaxStrokes = 10000;    // per view
  static constexpr size_t kMaxPointsPerStroke = 100000;
  static constexpr size_t kMaxPoints = 2000000; // all strokes of both views
  static constexpr size_t kMaxFileBytes = 256u << 20;
  static constexpr int kMaxNesting = 16; // depth of JSON arrays and objects
};

// Throws InputError naming the first fault: "<source>: front stroke 3, point 17: x = nan",
// "<source>: back stroke 0 has a single point; a stroke needs at least 2", a setting out of its
// range, or a limit exceeded. Indices count from 0, as in the JSON arrays.
void validateSketch(const Sketch& sketch, const std::string& source = "sketch");

// Parses the JSON text of a sketch; `source` (usually the file name) starts every message.
// Throws InputError for malformed JSON, a wrong "format" or "version", a missing or unknown
// field, a value of the wrong type, and everything validateSketch refuses.
Sketch parseSketch(const std::string& text, const std::string& source = "sketch");

// Reads a file with parseSketch; messages start with the path.
Sketch readSketch(const std::string& path);

// JSON text that parseSketch reads back to an equal Sketch (floats round trip exactly).
// Throws InputError (from validateSketch) for a sketch the reader would refuse.
std::string formatSketch(const Sketch& sketch);

// Writes formatSketch's text atomically (file_util.h). Throws InputError.
void writeSketch(const Sketch& sketch, const std::string& path);

// ---------------------------------------------------------------------------------------------
// The outline.

struct OutlineOptions {
  float joinDistance = 0.01f;       // metres; see Outline::addSegment
  float sampleSpacing = 0.002f;     // stored segments are resampled to this spacing, metres
  float segmentSmoothing = 0.0015f; // Gaussian sigma applied to stored segments, metres (0: none)
  float minSegmentLength = 0.004f;  // addBreakpoint refuses pieces shorter than this, metres
  size_t maxSegmentSamples = 20000; // bound on one stored segment
  CornerOptions corners;
  GestureOptions gestures;
};

// Options for a sketch file's settings: joinDistance for joining and for the gestures' join
// overlap and breakpoint clearance, cornerAngleDegrees for the corner detector.
OutlineOptions outlineOptions(const SketchSettings& settings);

struct Breakpoint {
  BreakpointId id = 0;
  glm::vec2 position{0.0f};
  // The segment ends at this breakpoint: one for a free chain end, two inside a chain. A segment
  // that starts and ends here (a closed loop of one segment) appears twice.
  std::vector<SegmentId> segments;

  bool freeEnd() const { return segments.size() == 1; }
};

struct Segment {
  SegmentId id = 0;
  BreakpointId start = 0, end = 0; // points.front() is start's position, points.back() end's
  Polyline2 points;                // >= 2 points, in the direction the stroke was drawn
};

// A segment traversed in a chain; reversed means from `end` to `start`.
struct OrientedSegment {
  SegmentId id = 0;
  bool reversed = false;
};

// A connected run of segments. Open: breakpoints.size() == segments.size() + 1, from one free
// end to the other. Closed: breakpoints.size() == segments.size(), breakpoints[i] starts
// segments[i].
struct Chain {
  std::vector<OrientedSegment> segments;
  std::vector<BreakpointId> breakpoints;
  bool closed = false;
};

// Two segments (or one, a == b) that cross away from a shared breakpoint.
struct SegmentCrossing {
  SegmentId a = 0, b = 0; // a <= b
  glm::vec2 point{0.0f};
};

// The finished outline: a simple closed curve, counter-clockwise in body (x, y) coordinates,
// i.e. as seen from the front (+Z). For the back view this appears clockwise on the back image.
struct ClosedOutline {
  std::vector<OrientedSegment> segments; // in order around the curve
  std::vector<BreakpointId> breakpoints; // breakpoints[i] is where segments[i] starts
  Polyline2 points;                      // the whole curve, first point not repeated at the end
  std::vector<size_t> breakpointIndices; // points[breakpointIndices[i]] is breakpoints[i]
  float area = 0.0f;                     // enclosed area, m^2, positive
};

// What an edit changed, so that the viewer can update what it shows.
struct EditResult {
  Gesture gesture; // for addStroke, what the stroke was recognised as; for direct calls, the edit
  std::vector<SegmentId> segmentsAdded, segmentsRemoved;
  std::vector<SegmentId> segmentsModified; // kept their id, but their points changed
  std::vector<BreakpointId> breakpointsAdded, breakpointsRemoved;

  bool changed() const {
    return !segmentsAdded.empty() || !segmentsRemoved.empty() || !segmentsModified.empty() ||
           !breakpointsAdded.empty() || !breakpointsRemoved.empty();
  }
};

// The outline of one view. Every breakpoint has one or two segment ends (chains never branch),
// and a breakpoint with none is removed. Ids are never reused by one Outline, even after
// clearAll, so a stale id is an error, not another part.
//
// Direct edits are commands: each either applies fully or throws InputError naming the fault
// (an unknown id, a breakpoint that cannot be removed, a split too near an end) and leaves the
// outline unchanged. addStroke never throws for geometric reasons; it reports an ignored stroke
// in its result. Points must be finite and within SketchLimits::kMaxCoordinate, or InputError.
class Outline {
public:
  explicit Outline(const OutlineOptions& options = {});

  const OutlineOptions& options() const { return options_; }

  // Recognises the stroke against the current outline (gestures.h) and applies the gesture.
  EditResult addStroke(const Polyline2& stroke);
  // The gesture addStroke would recognise, without applying it.
  Gesture recognize(const Polyline2& stroke) const;
  // addStroke for each stroke in order; the sketch file's strokes go through the same path as
  // live ones.
  std::vector<EditResult> replay(const std::vector<Polyline2>& strokes);

  // A new piece of outline (the "add segment" gesture, applied directly):
  //  - a stroke whose first (last) point lies within joinDistance of a free chain end joins it:
  //    the stroke's leading (trailing) points within joinDistance of that end are dropped and the
  //    end's position becomes the stroke's first (last) point. The nearest free end wins; both
  //    ends of the stroke cannot join the same breakpoint;
  //  - a stroke that joins nothing at either end, whose ends are within joinDistance of each
  //    other and whose length is at least 4 * joinDistance, closes on itself;
  //  - with splitAtCorners, the stroke is split at its corners (detectCorners); a closed stroke
  //    with corners has its breakpoints at the corners only, one without has one breakpoint at
  //    its first point;
  //  - each piece is resampled to sampleSpacing and smoothed by segmentSmoothing, ends fixed;
  //  - where two pieces meeting at a breakpoint cross within joinDistance of it (a fishtail
  //    left by jitter, or by a hook at the end of the segment joined), their points nearest the
  //    breakpoint are dropped until they do not. This is the only change a new stroke makes to
  //    an existing segment (at most its points within joinDistance of the join; it is then
  //    listed in segmentsModified).
  // A stroke that is shorter than 2 points or of zero length after joining adds nothing (the
  // result's gesture is Ignored, with a reason).
  EditResult addSegment(const Polyline2& stroke, bool splitAtCorners = true);
  EditResult deleteSegment(SegmentId id);
  // Deletes all listed segments (duplicates allowed) and the breakpoints left without one.
  EditResult deleteSegments(std::span<const SegmentId> ids);
  // Deletes the whole chain that segment `id` belongs to.
  EditResult deleteChain(SegmentId id);
  EditResult clearAll();
  // Splits segment `id` at the point of it nearest `position`; both pieces must be at least
  // minSegmentLength long. Returns the new breakpoint in breakpointsAdded.
  EditResult addBreakpoint(SegmentId id, glm::vec2 position);
  // Removes a breakpoint that joins two different segments and merges them into one new
  // segment (running in the first one's direction). A free chain end, or the only breakpoint of
  // a closed loop of one segment, cannot be removed.
  EditResult deleteBreakpoint(BreakpointId id);

  // Queries. Pointers stay valid until the next edit.
  const Segment* segment(SegmentId id) const;
  const Breakpoint* breakpoint(BreakpointId id) const;
  const std::map<SegmentId, Segment>& segments() const { return segments_; }
  const std::map<BreakpointId, Breakpoint>& breakpoints() const { return breakpoints_; }
  bool empty() const { return segments_.empty(); }

  // Chains, ordered by their lowest segment id. An open chain starts at its free end with the
  // lower breakpoint id; a closed one at its lowest segment id, in that segment's direction.
  std::vector<Chain> chains() const;
  // Every place where segments cross each other or themselves, other than at the breakpoints
  // they share, ordered by (a, b).
  std::vector<SegmentCrossing> crossings() const;
  // True when all segments form one closed chain that does not cross itself and encloses a
  // nonzero area: the outline is complete.
  bool isClosed() const;
  // The complete outline, counter-clockwise; nullopt unless isClosed().
  std::optional<ClosedOutline> closedOutline() const;

  // The outline as the gesture recogniser sees it (borrows this outline's points).
  GestureScene gestureScene() const;

private:
  BreakpointId newBreakpoint(glm::vec2 position, EditResult& result);
  SegmentId newSegment(BreakpointId start, BreakpointId end, Polyline2 points, EditResult& result);
  void removeSegment(SegmentId id, EditResult& result);
  Polyline2 finishPiece(const Polyline2& piece) const;
  const Breakpoint* nearestFreeEnd(glm::vec2 p, BreakpointId exclude) const;

  OutlineOptions options_;
  std::map<SegmentId, Segment> segments_;
  std::map<BreakpointId, Breakpoint> breakpoints_;
  SegmentId nextSegment_ = 0;
  BreakpointId nextBreakpoint_ = 0;
};

// The outline of one view of a sketch file, built by replaying its strokes with the file's
// settings (outlineOptions); each stroke's result goes to `results` when given.
Outline replayView(const SketchView& view, const SketchSettings& settings,
                   std::vector<EditResult>* results = nullptr);

} // namespace gs
