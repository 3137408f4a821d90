#pragma once
// Classification of the segments of a closed outline (Turquin, Cani, Hughes, "Sketching garments
// for virtual characters", SBIM 2004, section 3): a segment whose projection lies over the body
// is a border line (the garment ends there, on the body: a waistband, a hem across the legs); one
// that does not is a silhouette line (the garment folds from front to back there: front and back
// panels are sewn along it).
//
// Frames: the outline is in body (x, y) metres of the front view (engine/sketch.h); the mask is
// the body's orthographic front view (engine/body_view.h) on any PixelGrid
// (engine/pixel_grid.h: pixel (i, j) centred at origin + pixel * (i, j), index i + width * j).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "body_view.h"
#include "sketch.h"

namespace gs {

enum class SegmentClass : uint8_t {
  Silhouette = 0, // off the body: a seam between the front and back panels
  Border = 1,     // over the body: an open edge of the garment
};

// The points of segment i of a ClosedOutline: `count` consecutive points of outline.points
// starting at `begin` and wrapping past the end; the first is breakpoint i, the last breakpoint
// i + 1 (breakpoint 0 again after the last segment; for a loop of one segment, the whole loop).
struct SegmentSpan {
  size_t begin = 0;
  size_t count = 0; // >= 2, both end points included
};

// One span per segment of `outline`. Throws InputError unless the outline has at least 3 points,
// as many breakpoints as segments (at least 1), and strictly increasing breakpoint indices below
// the point count; the message names the outline by `name`.
std::vector<SegmentSpan> segmentSpans(const ClosedOutline& outline,
                                      const std::string& name = "outline");

struct ClassifyOptions {
  // A segment is a border when at least borderFraction of its length lies over the body mask
  // (a waistband, whose ends are on the body too), or when its length over the body, not counting
  // the first endAllowance metres of the over-body runs that start at either of its ends, is at
  // least interiorFraction of its length (a hem crossing the legs, a cuff crossing the arm, a
  // poncho's hem running onto the torso). The allowance lets a silhouette start at a breakpoint
  // on the body and leave it (a sleeve's top at the neck, a skirt's side at the waist).
  float borderFraction = 0.5f;
  float interiorFraction = 0.1f;
  float endAllowance = 0.1f; // metres
};

// The class of each segment of `outline`, in outline.segments order. An edge of the segment's
// polyline counts as over the body, with its whole length, when the mask pixel nearest its
// midpoint is set; points outside view.grid are off the body. Throws InputError as segmentSpans
// does, or when view.mask does not hold view.grid.pixelCount() bytes.
std::vector<SegmentClass> classifySegments(const ClosedOutline& outline, const BodyView& view,
                                           const ClassifyOptions& options = {});

// True when the mask pixel nearest the point p (body x, y metres) is set; false outside the grid.
bool overBody(const BodyView& view, glm::vec2 p);

} // namespace gs
