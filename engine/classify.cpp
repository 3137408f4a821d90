// Turquin, Cani, Hughes, "Sketching garments for virtual characters", SBIM 2004, section 3:
// each segment of the outline is a border line when its projection lies over the body, a
// silhouette line otherwise.
#include "classify.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "error.h"

namespace gs {

std::vector<SegmentSpan> segmentSpans(const ClosedOutline& outline, const std::string& name) {
  const size_t n = outline.points.size();
  if (n < 3)
    throw InputError(name + ": the outline has " + std::to_string(n) +
                     " point(s); a closed outline needs at least 3");
  const size_t segments = outline.breakpointIndices.size();
  if (segments == 0 || outline.segments.size() != segments)
    throw InputError(name + ": the outline has " + std::to_string(outline.segments.size()) +
                     " segments but " + std::to_string(segments) +
                     " breakpoint indices; they must match and be at least 1");
  for (size_t i = 0; i < segments; ++i) {
    size_t index = outline.breakpointIndices[i];
    if (index >= n || (i > 0 && index <= outline.breakpointIndices[i - 1]))
      throw InputError(name + ": breakpoint " + std::to_string(i) + " has point index " +
                       std::to_string(index) + "; indices must increase and stay below " +
                       std::to_string(n));
  }
  for (size_t k = 0; k < n; ++k)
    if (!std::isfinite(outline.points[k].x) || !std::isfinite(outline.points[k].y))
      throw InputError(name + ": point " + std::to_string(k) + " is not finite");
  std::vector<SegmentSpan> spans(segments);
  for (size_t i = 0; i < segments; ++i) {
    size_t begin = outline.breakpointIndices[i];
    size_t end = outline.breakpointIndices[(i + 1) % segments];
    size_t steps = end > begin ? end - begin : end + n - begin; // a single segment wraps fully
    spans[i] = {begin, steps + 1};
  }
  return spans;
}

bool overBody(const BodyView& view, glm::vec2 p) {
  glm::vec2 g = view.grid.toPixel(p);
  float i = std::round(g.x), j = std::round(g.y);
  if (!(i >= 0.0f && j >= 0.0f && i < float(view.grid.width) && j < float(view.grid.height)))
    return false;
  return view.mask[view.grid.index(int(i), int(j))] != 0;
}

std::vector<SegmentClass> classifySegments(const ClosedOutline& outline, const BodyView& view,
                                           const ClassifyOptions& options) {
  std::vector<SegmentSpan> spans = segmentSpans(outline);
  if (view.mask.size() != view.grid.pixelCount())
    throw InputError("body view: mask has " + std::to_string(view.mask.size()) +
                     " pixels, its grid " + std::to_string(view.grid.pixelCount()));
  const size_t n = outline.points.size();
  std::vector<SegmentClass> classes(spans.size(), SegmentClass::Silhouette);
  std::vector<uint8_t> over;
  std::vector<double> length;
  for (size_t s = 0; s < spans.size(); ++s) {
    const size_t edges = spans[s].count - 1;
    over.resize(edges);
    length.resize(edges);
    double total = 0.0, overTotal = 0.0;
    for (size_t k = 0; k < edges; ++k) {
      glm::vec2 a = outline.points[(spans[s].begin + k) % n];
      glm::vec2 b = outline.points[(spans[s].begin + k + 1) % n];
      length[k] = glm::length(b - a);
      over[k] = overBody(view, 0.5f * (a + b));
      total += length[k];
      overTotal += over[k] ? length[k] : 0.0;
    }
    // Over-body runs touching the start and the end of the segment: their first endAllowance
    // metres do not count.
    size_t lead = 0, trail = 0;
    double leadLength = 0.0, trailLength = 0.0;
    while (lead < edges && over[lead])
      leadLength += length[lead++];
    while (trail < edges - lead && over[edges - 1 - trail])
      trailLength += length[edges - 1 - trail++];
    const double allowance = options.endAllowance;
    double interior = overTotal - std::min(leadLength, allowance);
    if (lead < edges) // a segment wholly over the body has one run touching both ends
      interior -= std::min(trailLength, allowance);
    if (total > 0.0 && (overTotal >= double(options.borderFraction) * total ||
                        interior >= double(options.interiorFraction) * total))
      classes[s] = SegmentClass::Border;
  }
  return classes;
}

} // namespace gs
