// Turquin, Cani, Hughes, "Sketching garments for virtual characters", SBIM 2004, section 4: the
// 3D position of the outline and its distance to the body, inferred from the 2D sketch and the
// body's distance field. Breakpoints first (on the body, or where their ray passes closest to
// it), then silhouettes (depth interpolated, distance read) and borders (distance interpolated,
// depth solved).
#include "infer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "error.h"
#include "huge_pages.h"
#include "parallel.h"
#include "shared/gs_shared.h"

namespace gs {

namespace {

float gridTopZ(const GridSpec& grid) {
  return grid.origin.z + grid.voxel * float(grid.dims.z - 1);
}

} // namespace

float frontDepthAtLevel(const ScalarField& field, glm::vec2 p, float level,
                        const InferOptions& options) {
  const float voxel = field.grid.voxel;
  const float zLow = field.grid.origin.z, zTop = gridTopZ(field.grid);
  auto g = [&](float z) { return field.sample({p.x, p.y, z}) - level; };
  float z = zTop, gz = g(z);
  while (z > zLow) {
    if (gz <= 0.0f) {
      if (z == zTop)
        return z; // already at or under the level at the top of the grid
      break;
    }
    float zNext = std::max(zLow, z - std::max(gz, options.minStep * voxel));
    float gNext = g(zNext);
    if (gNext <= 0.0f) {
      // Sign change in [zNext, z]: bisection (the bracket is at most one march step).
      float hi = z, lo = zNext; // g(hi) > 0 >= g(lo)
      while (hi - lo > options.tolerance * voxel) {
        float mid = 0.5f * (hi + lo);
        (g(mid) > 0.0f ? hi : lo) = mid;
      }
      return 0.5f * (hi + lo);
    }
    z = zNext, gz = gNext;
  }
  // No crossing: field > level all along the ray, so |field - level| is smallest where the
  // field is.
  return closestApproach(field, p, options).x;
}

glm::vec2 closestApproach(const ScalarField& field, glm::vec2 p, const InferOptions& options) {
  // Along a ray parallel to z the trilinear field is piecewise linear between the node layers,
  // so its minimum is on a layer: scan the layers. That minimum is where the sampled field is
  // smallest, but its position snaps to the layers, and where the minimum is flat (a ray grazing
  // between two limbs) the front and back searches could pick different layers. The depth is
  // therefore the vertex of the parabola through the smallest layer and its two neighbours:
  // the smooth distance's minimum, the same from either side.
  (void)options;
  const GridSpec& grid = field.grid;
  auto f = [&](int k) { return field.sample({p.x, p.y, grid.origin.z + grid.voxel * float(k)}); };
  int best = grid.dims.z - 1;
  float bestValue = f(best);
  for (int k = grid.dims.z - 2; k >= 0; --k) {
    float v = f(k);
    if (v < bestValue)
      bestValue = v, best = k;
  }
  float z = grid.origin.z + grid.voxel * float(best);
  if (best > 0 && best < grid.dims.z - 1) {
    z += grid.voxel * shared::parabolaVertexOffset(f(best - 1), bestValue, f(best + 1));
  }
  return {z, bestValue};
}

ScalarField mirrorFieldZ(const ScalarField& field) {
  ScalarField out;
  out.grid = field.grid;
  out.grid.origin.z = -gridTopZ(field.grid);
  out.values.resize(field.values.size());
  const glm::ivec3 n = field.grid.dims;
  const size_t slab = size_t(n.x) * size_t(n.y);
  for (int k = 0; k < n.z; ++k)
    std::copy_n(field.values.begin() + ptrdiff_t(slab * size_t(n.z - 1 - k)), slab,
                out.values.begin() + ptrdiff_t(slab * size_t(k)));
  return out;
}

BodyView mirrorViewZ(const BodyView& view) {
  // Tens of megabytes at fine pixels: fresh storage on huge pages (engine/huge_pages.h).
  BodyView out;
  out.grid = view.grid;
  out.front.grid = view.front.grid;
  out.back.grid = view.back.grid;
  const size_t count = view.front.values.size();
  resizeHuge(out.mask, view.mask.size());
  resizeHuge(out.crossings, view.crossings.size());
  resizeHuge(out.front.values, count);
  resizeHuge(out.back.values, count);
  parallelForChunks(count, size_t(1) << 16, 0, [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) {
      out.front.values[k] = -view.back.values[k];
      out.back.values[k] = -view.front.values[k];
    }
  });
  std::copy(view.mask.begin(), view.mask.end(), out.mask.begin());
  std::copy(view.crossings.begin(), view.crossings.end(), out.crossings.begin());
  return out;
}

InferredOutline inferOutline(const ClosedOutline& outline, std::span<const SegmentClass> classes,
                             const ScalarField& field, const BodyView& view,
                             const InferOptions& options) {
  std::vector<SegmentSpan> spans = segmentSpans(outline);
  if (classes.size() != spans.size())
    throw InputError("inferOutline: " + std::to_string(classes.size()) + " classes for " +
                     std::to_string(spans.size()) + " segments");
  const glm::ivec3 dims = field.grid.dims;
  if (dims.x < 2 || dims.y < 2 || dims.z < 2 || field.values.size() != field.grid.sampleCount())
    throw InputError("inferOutline: the distance field needs at least 2 samples per axis");

  const size_t n = outline.points.size();
  InferredOutline result;
  result.classes.assign(classes.begin(), classes.end());
  result.points.resize(n);
  for (size_t k = 0; k < n; ++k)
    result.points[k] = glm::vec4(outline.points[k], NAN, NAN);

  for (size_t index : outline.breakpointIndices) {
    glm::vec2 p = outline.points[index];
    glm::vec4& out = result.points[index];
    if (overBody(view, p)) {
      out.z = frontDepthAtLevel(field, p, 0.0f, options);
      out.w = 0.0f;
    } else {
      glm::vec2 zd = closestApproach(field, p, options);
      out.z = zd.x;
      out.w = std::max(0.0f, zd.y);
    }
  }

  std::vector<float> arc;
  for (size_t s = 0; s < spans.size(); ++s) {
    const SegmentSpan span = spans[s];
    arc.assign(span.count, 0.0f);
    for (size_t k = 1; k < span.count; ++k)
      arc[k] = arc[k - 1] + glm::distance(outline.points[(span.begin + k - 1) % n],
                                          outline.points[(span.begin + k) % n]);
    const glm::vec4 first = result.points[span.begin];
    const glm::vec4 last = result.points[(span.begin + span.count - 1) % n];
    const float length = arc.back();
    for (size_t k = 1; k + 1 < span.count; ++k) {
      glm::vec4& out = result.points[(span.begin + k) % n];
      float t = length > 0.0f ? arc[k] / length : 0.5f;
      glm::vec2 p(out.x, out.y);
      if (classes[s] == SegmentClass::Silhouette) {
        out.z = first.z + t * (last.z - first.z);
        out.w = std::max(0.0f, field.sample({p.x, p.y, out.z}));
      } else {
        out.w = first.w + t * (last.w - first.w);
        out.z = frontDepthAtLevel(field, p, out.w, options);
      }
    }
  }
  return result;
}

} // namespace gs
