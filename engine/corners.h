#pragma once
// 2D polylines in the sketch plane and the corner detector that places breakpoints on strokes
// (Turquin, Cani, Hughes, "Sketching garments for virtual characters", SBIM 2004, section 3:
// the outline is split into segments at the stroke's corners).
//
// Points are in metres in the view plane of an orthographic view of the body: x to the right of
// the front image (the character's left, +X in the body frame), y up (+Y). See
// docs/sketch-format.md for the back view's convention (also body x).
#include <cstddef>
#include <vector>

#include <glm/vec2.hpp>

namespace gs {

// A polyline in the sketch plane, metres. "Closed" is never stored in the points: functions that
// accept a closed polyline take a flag and treat the edge from the last point back to the first
// as part of it (the first point is not repeated).
using Polyline2 = std::vector<glm::vec2>;

// Total length, including the closing edge when closed. Points must be finite.
float polylineLength(const Polyline2& points, bool closed = false);

// Copy without consecutive points closer than minDistance metres (and, when closed, without a
// last point that duplicates the first). Keeps the first point, and the last of an open polyline.
Polyline2 removeDuplicatePoints(const Polyline2& points, bool closed = false,
                                float minDistance = 1e-6f);

// Samples at uniform arc length. An open polyline keeps both end points exactly and gets
// n + 1 samples, n = max(1, round(length / spacing)); a closed one gets n samples starting at
// points[0]. When n would exceed maxSamples the spacing grows so that it does not, bounding the
// output for any input. Input with fewer than 2 points, or of zero length, is returned unchanged.
Polyline2 resamplePolyline(const Polyline2& points, float spacing, bool closed = false,
                           size_t maxSamples = 20000);

// Gaussian smoothing of point positions along the (uniformly sampled) polyline with a standard
// deviation of sigmaSamples samples. An open polyline keeps its end points fixed (the curve is
// extended past each end by point reflection, which leaves straight lines straight); a closed one
// is smoothed cyclically. sigmaSamples <= 0 returns the input.
Polyline2 smoothPolyline(const Polyline2& points, float sigmaSamples, bool closed = false);

struct CornerOptions {
  float spacing = 0.002f;   // resampling step before measuring, metres
  float smoothing = 0.003f; // Gaussian sigma along the curve against pen jitter, metres (0: none)
  float window = 0.025f;    // arc length on each side of a point over which turning is measured
  float minAngleDegrees = 45.0f; // a corner turns at least this much (180 minus interior angle)
  float sharpness = 0.7f;    // turning over the window / turning over twice the window, at least
  size_t maxSamples = 20000; // bound on the resampled curve (spacing grows for longer strokes)
};

struct Corner {
  float arcLength = 0.0f;    // position along the input polyline from points[0], metres
  glm::vec2 position{0.0f};  // point of the input polyline at arcLength
  size_t vertex = kNoVertex; // input vertex at the corner, or kNoVertex when it lies on an edge
  float angleDegrees = 0.0f; // turning angle measured over the window

  static constexpr size_t kNoVertex = size_t(-1);
};

// Corners of a stroke, sorted by arcLength. The method (section 3 of the paper asks for
// breakpoints where the stroke turns sharply):
//  1. resample to uniform arc length (options.spacing) and smooth (options.smoothing);
//  2. at each sample, the turning angle is the angle between the chords to the samples
//     options.window before and after it; a smooth arc of radius R turns by window / R radians
//     there, a corner by its full angle;
//  3. a sample is a candidate when its turning angle is at least minAngleDegrees and at least
//     `sharpness` times the turning over twice the window (a corner turns no more over the larger
//     window, an arc of constant curvature twice as much; this rejects tight arcs and circles).
//     Near the ends of an open stroke the larger window is cut to what fits on each side and
//     the ratio asked is raised toward 1 in proportion; where not even 1.5 times the window fits
//     in all, the test compares half the window with the window instead;
//  4. non-maximum suppression: the strongest candidate wins and removes every other candidate
//     within `window` of it along the curve, repeatedly;
//  5. each corner is moved to the input vertex farthest from the chord between the curve points
//     half a window before and after it (the sharpest input point), when there is one.
// An open stroke has no corner within `window` of either end (hooks at the ends are pen noise,
// and the ends become breakpoints anyway), so a stroke shorter than 2 * window has none. A closed
// one is measured cyclically. Points must be finite (the Outline and the sketch reader check).
std::vector<Corner> detectCorners(const Polyline2& points, bool closed,
                                  const CornerOptions& options = {});

} // namespace gs
