// Corner detection on sketched strokes: Turquin, Cani, Hughes, "Sketching garments for virtual
// characters", SBIM 2004, section 3 (breakpoints split the outline into segments). The paper
// asks for breakpoints at high-curvature points; the measure below is the turning angle over a
// fixed arc-length window on a resampled, lightly smoothed copy of the stroke.
#include "corners.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

namespace gs {

namespace {

constexpr float kPi = 3.14159265358979f;

// Cumulative arc length at each vertex; when closed, one more entry for the closing edge.
std::vector<double> cumulativeLength(const Polyline2& points, bool closed) {
  std::vector<double> s(points.size() + (closed && !points.empty() ? 1 : 0), 0.0);
  for (size_t i = 1; i < s.size(); ++i)
    s[i] = s[i - 1] + double(glm::distance(points[i - 1], points[i % points.size()]));
  return s;
}

// Point at arc length t along the polyline with cumulative lengths s (clamped to [0, s.back()]).
glm::vec2 pointAt(const Polyline2& points, const std::vector<double>& s, double t) {
  if (t <= 0.0)
    return points.front();
  if (t >= s.back())
    return points[(s.size() - 1) % points.size()];
  size_t i = size_t(std::upper_bound(s.begin(), s.end(), t) - s.begin()) - 1;
  double length = s[i + 1] - s[i];
  float f = length > 0.0 ? float((t - s[i]) / length) : 0.0f;
  return glm::mix(points[i], points[(i + 1) % points.size()], f);
}

// Absolute angle in radians between directions a and b (0 when either is degenerate).
float angleBetween(glm::vec2 a, glm::vec2 b) {
  float cross = a.x * b.y - a.y * b.x, dot = glm::dot(a, b);
  if (cross == 0.0f && dot == 0.0f)
    return 0.0f;
  return std::abs(std::atan2(cross, dot));
}

float distanceToLine(glm::vec2 p, glm::vec2 a, glm::vec2 b) {
  glm::vec2 d = b - a;
  float length = glm::length(d);
  if (length <= 0.0f)
    return glm::distance(p, a);
  return std::abs(d.x * (p.y - a.y) - d.y * (p.x - a.x)) / length;
}

} // namespace

float polylineLength(const Polyline2& points, bool closed) {
  if (points.size() < 2)
    return 0.0f;
  return float(cumulativeLength(points, closed).back());
}

Polyline2 removeDuplicatePoints(const Polyline2& points, bool closed, float minDistance) {
  Polyline2 out;
  out.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    bool last = i + 1 == points.size();
    if (out.empty() || glm::distance(out.back(), points[i]) >= minDistance)
      out.push_back(points[i]);
    else if (last && !closed && out.size() > 1)
      out.back() = points[i]; // an open polyline keeps its true end point
  }
  if (closed)
    while (out.size() > 1 && glm::distance(out.back(), out.front()) < minDistance)
      out.pop_back();
  return out;
}

Polyline2 resamplePolyline(const Polyline2& points, float spacing, bool closed, size_t maxSamples) {
  if (points.size() < 2)
    return points;
  std::vector<double> s = cumulativeLength(points, closed);
  double length = s.back();
  if (!(length > 0.0))
    return points;
  size_t cap = std::max<size_t>(maxSamples, 3);
  double wanted = spacing > 0.0f ? std::round(length / double(spacing)) : 1.0;
  size_t n = size_t(std::clamp(wanted, 1.0, double(cap - 1)));
  if (closed)
    n = std::max<size_t>(n, 3);
  Polyline2 out;
  out.reserve(n + 1);
  size_t edge = 0;
  for (size_t k = 0; k < n + (closed ? 0 : 1); ++k) {
    double t = length * double(k) / double(n);
    while (edge + 2 < s.size() && s[edge + 1] < t)
      ++edge;
    double edgeLength = s[edge + 1] - s[edge];
    float f = edgeLength > 0.0 ? float(std::clamp((t - s[edge]) / edgeLength, 0.0, 1.0)) : 0.0f;
    out.push_back(glm::mix(points[edge], points[(edge + 1) % points.size()], f));
  }
  if (!closed)
    out.back() = points.back();
  return out;
}

Polyline2 smoothPolyline(const Polyline2& points, float sigmaSamples, bool closed) {
  size_t n = points.size();
  if (!(sigmaSamples > 0.0f) || n < 3)
    return points;
  // Truncated at 3 sigma; never wider than the curve itself so that reflection stays defined.
  long radius = long(std::ceil(3.0f * sigmaSamples));
  radius = std::min(radius, long(n) - 1);
  std::vector<float> weights(size_t(radius) + 1);
  for (long k = 0; k <= radius; ++k)
    weights[size_t(k)] = std::exp(-0.5f * float(k * k) / (sigmaSamples * sigmaSamples));
  float total = weights[0];
  for (long k = 1; k <= radius; ++k)
    total += 2.0f * weights[size_t(k)];

  long count = long(n);
  auto sample = [&](long i) -> glm::vec2 {
    if (closed)
      return points[size_t(((i % count) + count) % count)];
    // Point reflection through the end points keeps straight lines straight and the ends fixed.
    if (i < 0)
      return 2.0f * points.front() - points[size_t(std::min(-i, count - 1))];
    if (i >= count)
      return 2.0f * points.back() - points[size_t(std::max(2 * (count - 1) - i, 0L))];
    return points[size_t(i)];
  };
  Polyline2 out(n);
  for (long i = 0; i < count; ++i) {
    glm::vec2 sum = weights[0] * sample(i);
    for (long k = 1; k <= radius; ++k)
      sum += weights[size_t(k)] * (sample(i - k) + sample(i + k));
    out[size_t(i)] = sum / total;
  }
  if (!closed) {
    out.front() = points.front();
    out.back() = points.back();
  }
  return out;
}

std::vector<Corner> detectCorners(const Polyline2& input, bool closed,
                                  const CornerOptions& options) {
  std::vector<Corner> corners;
  Polyline2 points = removeDuplicatePoints(input, closed);
  if (points.size() < 3 || !(options.window > 0.0f) || !(options.spacing > 0.0f))
    return corners;
  std::vector<double> s = cumulativeLength(points, closed);
  double length = s.back();
  if (!(length > 0.0))
    return corners;

  Polyline2 curve = resamplePolyline(points, options.spacing, closed, options.maxSamples);
  long n = long(curve.size());
  // The true spacing after resampling (it grows past options.spacing for very long strokes).
  double step = length / double(closed ? n : n - 1);
  curve = smoothPolyline(curve, float(double(options.smoothing) / step), closed);
  long k = std::max(1L, long(std::lround(double(options.window) / step)));
  long half = std::max(1L, k / 2);
  if (closed ? n < 2 * k + 2 : n < 2 * k + 1)
    return corners;

  auto at = [&](long i) { return curve[size_t(closed ? ((i % n) + n) % n : i)]; };
  auto turning = [&](long i, long w) { return angleBetween(at(i) - at(i - w), at(i + w) - at(i)); };
  float threshold = options.minAngleDegrees * kPi / 180.0f;
  long first = closed ? 0 : k, last = closed ? n - 1 : n - 1 - k;
  std::vector<long> candidates;
  std::vector<float> angle(size_t(n), 0.0f);
  for (long i = first; i <= last; ++i) {
    float full = turning(i, k);
    if (full < threshold)
      continue;
    // Sharpness: a corner turns as much over twice the window as over the window, an arc of
    // constant curvature twice as much. Near the ends of an open stroke the larger window is cut
    // to what fits on each side (before, after); an arc then turns (before + after) / (2 k) times
    // as much, and the ratio asked of a corner is moved from `sharpness` toward 1 to match.
    // Where even 1.5 times the window does not fit in all, the same ratio is taken between the
    // window and half of it instead.
    long before = closed ? std::min(2 * k, (n - 1) / 2) : std::min(2 * k, i);
    long after = closed ? before : std::min(2 * k, n - 1 - i);
    bool sharp;
    if (before + after >= 3 * k) {
      float wideTurn = angleBetween(at(i) - at(i - before), at(i + after) - at(i));
      float growth = float(before + after) / float(2 * k); // in [1.5, 2]
      float wanted = 1.0f - (1.0f - options.sharpness) * (growth - 1.0f);
      sharp = full >= wanted * wideTurn;
    } else {
      sharp = turning(i, half) >= options.sharpness * full;
    }
    if (!sharp)
      continue;
    angle[size_t(i)] = full;
    candidates.push_back(i);
  }
  // Strongest first; ties by position so that the result is deterministic.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](long a, long b) { return angle[size_t(a)] > angle[size_t(b)]; });
  std::vector<long> kept;
  for (long c : candidates) {
    bool suppressed = false;
    for (long other : kept) {
      long gap = std::abs(c - other);
      if (closed)
        gap = std::min(gap, n - gap);
      if (gap <= k)
        suppressed = true;
    }
    if (!suppressed)
      kept.push_back(c);
  }

  // Refine onto the sharpest input vertex within half a window.
  double reach = double(half) * step;
  for (long c : kept) {
    double t = double(c) * step;
    Corner corner;
    corner.angleDegrees = angle[size_t(c)] * 180.0f / kPi;
    corner.arcLength = float(t);
    corner.position = pointAt(points, s, t);
    auto wrap = [&](double u) { return closed ? u - length * std::floor(u / length) : u; };
    glm::vec2 before = pointAt(points, s, wrap(t - reach));
    glm::vec2 after = pointAt(points, s, wrap(t + reach));
    float best = -1.0f;
    // Vertices within reach of t, found by bisection of the cumulative lengths; a closed curve
    // also looks one turn before and after.
    for (double shift :
         closed ? std::vector<double>{-length, 0.0, length} : std::vector<double>{0.0}) {
      auto from = std::lower_bound(s.begin(), s.begin() + long(points.size()), t - reach + shift);
      for (size_t v = size_t(from - s.begin()); v < points.size() && s[v] <= t + reach + shift;
           ++v) {
        float distance = distanceToLine(points[v], before, after);
        if (distance > best) {
          best = distance;
          corner.vertex = v;
          corner.position = points[v];
          corner.arcLength = float(s[v]);
        }
      }
    }
    corners.push_back(corner);
  }
  // Vertex indices refer to the de-duplicated copy; map them back to the caller's points.
  if (points.size() != input.size())
    for (Corner& corner : corners) {
      if (corner.vertex == Corner::kNoVertex)
        continue;
      auto it = std::find(input.begin(), input.end(), corner.position);
      corner.vertex = it == input.end() ? Corner::kNoVertex : size_t(it - input.begin());
    }
  std::sort(corners.begin(), corners.end(),
            [](const Corner& a, const Corner& b) { return a.arcLength < b.arcLength; });
  return corners;
}

} // namespace gs
