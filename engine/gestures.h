#pragma once
// Gesture recognition for outline sketching (Turquin, Cani, Hughes, SBIM 2004, section 3 and
// figure 4): every stroke the user draws over the outline is either a new piece of outline or an
// editing gesture, told apart by how it crosses the outline and itself.
//
// The recogniser is pure geometry: it reads the outline through a GestureScene and returns what
// the stroke means; Outline::addStroke (sketch.h) applies it.
//
// The thresholds 5 and 40 and the shapes (scribble, tick, alpha) are the paper's; the exact
// rules below, the order they are tried in and the other limits are this implementation's.
//
// The rules, tried in this order. L is the stroke's length, n(s) the number of times it crosses
// segment s, N the sum of n(s), X the number of times it crosses itself. Crossings are counted on
// a copy of the stroke resampled to `spacing` and smoothed by `smoothing` (pen jitter does not
// add crossings); a self-crossing whose loop is shorter than minLoopLength is jitter and not
// counted; a crossing within the join distance of one of the stroke's ends and of a free chain
// end is the overlap of a stroke that joins that end, and not counted either.
//  1. Tap: L < minStrokeLength. Ignored.
//  2. Clear all: N >= clearCrossings (40). Every segment and breakpoint goes.
//  3. Delete one or several segments: some n(s) >= deleteCrossings (5). Every segment crossed at
//     least that often is deleted; a chain whose segments are all scribbled over goes whole
//     (one scribble may run over a whole chain). Breakpoints left without a segment go too.
//     Outline::deleteChain is the direct call for a whole chain.
//  4. Delete a breakpoint (the alpha): X == 1; the loop that the self-crossing closes
//     contains exactly one breakpoint, that breakpoint joins two different segments, the stroke
//     crosses each of those two at least once and no other segment. The two segments merge.
//  5. Add a breakpoint (a tick): L <= tickMaxLength, X == 0, N == 1, and the crossing
//     is at least breakpointClearance along the crossed segment from both of its ends. The
//     segment is split at the crossing point.
//  6. Add a segment (an ordinary stroke): N == 0, or N <= 2 with X == 0 and L > tickMaxLength
//     (a new piece that runs over the outline; Outline::crossings reports it). Joining and
//     corner splitting are then done by Outline::addSegment.
//  7. Anything else crosses the outline without matching a gesture (a scribble with too few
//     crossings, an alpha around no breakpoint, a tick too near a breakpoint) and is ignored, so
//     that a failed gesture never becomes a zig-zag piece of outline.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "corners.h"

namespace gs {

// Ids of the outline's parts; never reused by one Outline (sketch.h).
using SegmentId = uint32_t;
using BreakpointId = uint32_t;

// One place where polyline a crosses polyline b: edge i of a runs from a[i] to a[i + 1] (to a[0]
// for the closing edge of a closed polyline), ta and tb in [0, 1) along the edges.
struct PolylineCrossing {
  size_t edgeA = 0, edgeB = 0;
  float ta = 0.0f, tb = 0.0f;
  glm::vec2 point{0.0f};
};

// Proper crossings of two open polylines. An edge pair meets at most once; parameters are
// half-open ([0, 1)), so a crossing exactly at a shared vertex is counted once; parallel and
// collinear edges do not cross. Bounding boxes of runs of edges prune the pairs.
std::vector<PolylineCrossing> polylineCrossings(const Polyline2& a, const Polyline2& b);

// Crossings of a polyline with itself, between edges that are not neighbours (edgeA < edgeB).
std::vector<PolylineCrossing> selfCrossings(const Polyline2& points, bool closed = false);

struct GestureOptions {
  float spacing = 0.002f;            // resampling of the stroke before counting, metres
  float smoothing = 0.0015f;         // Gaussian sigma of that copy, metres
  float minStrokeLength = 0.003f;    // shorter strokes are taps, metres
  int deleteCrossings = 5;           // crossings of one segment that delete it
  int clearCrossings = 40;           // crossings in all that clear the outline
  float tickMaxLength = 0.04f;       // the longest stroke that can add a breakpoint, metres
  float breakpointClearance = 0.01f; // a new breakpoint's distance from a segment's ends, metres
  float minLoopLength = 0.015f;      // a self-crossing loop shorter than this is jitter, metres
  size_t maxSamples = 4000;          // bound on the resampled stroke
};

// The outline as the recogniser sees it. Points are borrowed and must outlive the call.
struct GestureScene {
  struct Segment {
    SegmentId id = 0;
    BreakpointId start = 0, end = 0;   // breakpoints at points.front() and points.back()
    const Polyline2* points = nullptr; // at least 2 points
  };
  struct Breakpoint {
    BreakpointId id = 0;
    glm::vec2 position{0.0f};
    int degree = 0; // segment ends at it: 1 for a free chain end, 2 inside a chain
  };
  std::vector<Segment> segments;
  std::vector<Breakpoint> breakpoints;
  float joinDistance = 0.01f; // see OutlineOptions::joinDistance
};

enum class GestureKind {
  AddSegment,       // an ordinary stroke: a new piece of outline
  DeleteSegments,   // scribble: segments lists those to delete
  ClearAll,         // scribble with many crossings
  AddBreakpoint,    // tick: segments[0] is split at position
  DeleteBreakpoint, // alpha: breakpoint is removed and its two segments merged
  Ignored,          // a tap, or a stroke over the outline that is no gesture
};

// "add segment", "delete segments", ...
const char* gestureName(GestureKind kind);

struct Gesture {
  GestureKind kind = GestureKind::Ignored;
  std::vector<SegmentId> segments; // DeleteSegments: ascending ids; AddBreakpoint: one id
  BreakpointId breakpoint = 0;     // DeleteBreakpoint
  glm::vec2 position{0.0f};        // AddBreakpoint: where the stroke crosses the segment
  int crossings = 0;               // N, as counted above
  int selfCrossings = 0;           // X, as counted above
  std::string reason;              // one line for the user, e.g. why a stroke was ignored
};

// Classifies a stroke (finite points, metres, drawing order) against the outline by the rules
// at the top of this file. Never modifies anything; cost is bounded by options.maxSamples
// times the outline's point count.
Gesture recognizeGesture(const Polyline2& stroke, const GestureScene& scene,
                         const GestureOptions& options = {});

} // namespace gs
