// Garment depth from the propagated distances: Turquin, Cani, Hughes, "Sketching garments for
// virtual characters" (SBIM 2004), section 5. Each inside pixel's garment point is where its view
// ray reaches the distance d the propagation gave it; the paper finds that z by stepping along
// the ray through the body's distance field.
//
// Departure from the paper's sweep: the paper starts each pixel's search from an already solved
// neighbour's z. A neighbour start cannot guarantee the front-most root (a body part can rise in
// front between two pixels), so every ray here marches from a bound above which no root exists,
// independently: rows run in parallel, the result does not depend on the order, and the GPU stage
// can run one invocation per ray. The march is cheap where it matters: steps are |field - d|, so
// far from the d-surface they are long. Along a ray (x, y fixed) the trilinear field is
// piecewise linear in z, so regula falsi lands on the root in a step or two once bracketed.
#include "solve_depth.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "error.h"
#include "parallel.h"
#include "shared/gs_shared.h"

namespace gs {
namespace {

struct RayResult {
  float z;
  bool solved;
};

// Samples the field along one view ray, with the same arithmetic as ScalarField::sample
// (gs_shared.h trilinearSetup / trilinearBlend), so results match it bit for bit; the x and y
// part of the set-up is done once per ray.
struct Ray {
  const ScalarField& field;
  float x, y, d;
  glm::ivec3 cell{0};
  glm::vec2 txy{0.0f};
  size_t columns[4] = {0, 0, 0, 0}; // flat index of (x, y) corners 00, 10, 01, 11 at k = 0
  size_t layer = 0;                 // dims.x * dims.y

  Ray(const ScalarField& f, float rx, float ry, float rd) : field(f), x(rx), y(ry), d(rd) {
    const GridSpec& g = f.grid;
    glm::ivec3 c;
    glm::vec3 t;
    shared::trilinearSetup(glm::vec3(x, y, g.origin.z), g.origin, g.voxel, g.dims, c, t);
    cell = c;
    txy = {t.x, t.y};
    auto corner = [&](int dx, int dy) {
      glm::ivec3 q = glm::min(c + glm::ivec3(dx, dy, 0), g.dims - 1);
      return g.index(q.x, q.y, 0);
    };
    columns[0] = corner(0, 0);
    columns[1] = corner(1, 0);
    columns[2] = corner(0, 1);
    columns[3] = corner(1, 1);
    layer = size_t(g.dims.x) * size_t(g.dims.y);
  }

  float g(float z) const {
    const GridSpec& grid = field.grid;
    // trilinearSetup's z part.
    float gz = glm::clamp((z - grid.origin.z) / grid.voxel, 0.0f, float(grid.dims.z - 1));
    int k = glm::min(int(glm::floor(gz)), glm::max(grid.dims.z - 2, 0));
    float tz = gz - float(k);
    size_t k0 = size_t(k) * layer, k1 = size_t(glm::min(k + 1, grid.dims.z - 1)) * layer;
    const float* v = field.values.data();
    float value =
        shared::trilinearBlend(v[columns[0] + k0], v[columns[1] + k0], v[columns[2] + k0],
                               v[columns[3] + k0], v[columns[0] + k1], v[columns[1] + k1],
                               v[columns[2] + k1], v[columns[3] + k1], glm::vec3(txy.x, txy.y, tz));
    return value - d;
  }
};

// Illinois regula falsi on [lo, hi] with g(lo) <= 0 < g(hi).
float refineRoot(const Ray& ray, float lo, float glo, float hi, float ghi, float width) {
  int side = 0;
  float z = lo;
  for (int iteration = 0; iteration < 100 && hi - lo > width; ++iteration) {
    z = (glo * hi - ghi * lo) / (glo - ghi);
    if (!(z > lo && z < hi))
      z = 0.5f * (lo + hi);
    float gz = ray.g(z);
    if (gz == 0.0f)
      return z;
    if (gz < 0.0f) {
      lo = z;
      glo = gz;
      if (side == -1)
        ghi *= 0.5f;
      side = -1;
    } else {
      hi = z;
      ghi = gz;
      if (side == 1)
        glo *= 0.5f;
      side = 1;
    }
  }
  // The secant estimate inside the final bracket.
  z = (glo * hi - ghi * lo) / (glo - ghi);
  return (z >= lo && z <= hi) ? z : 0.5f * (lo + hi);
}

// Golden-section search for the minimum of |g| on [lo, hi].
float refineClosest(const Ray& ray, float lo, float hi, float width) {
  const float invPhi = 0.6180339887f;
  float a = lo, b = hi;
  float c = b - invPhi * (b - a), e = a + invPhi * (b - a);
  float gc = std::abs(ray.g(c)), ge = std::abs(ray.g(e));
  for (int iteration = 0; iteration < 100 && b - a > width; ++iteration) {
    if (gc <= ge) {
      b = e;
      e = c;
      ge = gc;
      c = b - invPhi * (b - a);
      gc = std::abs(ray.g(c));
    } else {
      a = c;
      c = e;
      gc = ge;
      e = a + invPhi * (b - a);
      ge = std::abs(ray.g(e));
    }
  }
  return gc <= ge ? c : e;
}

RayResult solveRay(const Ray& ray, float zStart, float zBottom, float voxel,
                   const SolveDepthOptions& options) {
  const float minStep = std::max(options.minStep, 1e-4f) * voxel;
  const float width = std::max(options.tolerance, 1e-7f) * voxel;
  float z = zStart, g = ray.g(z);
  if (g <= 0.0f) // the d-surface reaches past the top of the grid: nothing nearer is known
    return {z, g == 0.0f};
  // Best (smallest |g|) sample and the samples either side of it, for the closest search.
  float bestG = g, bestZ = z, aboveBest = z, belowBest = z;
  bool bestIsLast = true;
  for (int step = 0; step < options.maxSteps && z > zBottom; ++step) {
    float zn = std::max(zBottom, z - std::max(g, minStep));
    float gn = ray.g(zn);
    if (bestIsLast)
      belowBest = zn;
    bestIsLast = false;
    if (gn <= 0.0f)
      return {refineRoot(ray, zn, gn, z, g, width), true};
    if (gn < bestG) {
      bestG = gn;
      aboveBest = z;
      bestZ = belowBest = zn;
      bestIsLast = true;
    }
    z = zn;
    g = gn;
  }
  if (belowBest >= aboveBest)
    return {bestZ, false};
  return {refineClosest(ray, belowBest, aboveBest, width), false};
}

} // namespace

Image solveDepth(const ScalarField& field, const BodyView& view, const Image& distance,
                 const SolveDepthOptions& options, SolveDepthStats* stats) {
  const PixelGrid& grid = distance.grid;
  if (grid.width != view.grid.width || grid.height != view.grid.height ||
      distance.values.size() != grid.pixelCount() ||
      view.front.values.size() != view.grid.pixelCount())
    throw InputError("solve depth: distance image is " + std::to_string(grid.width) + "x" +
                     std::to_string(grid.height) + " with " +
                     std::to_string(distance.values.size()) + " values, body view is " +
                     std::to_string(view.grid.width) + "x" + std::to_string(view.grid.height));
  const GridSpec& spec = field.grid;
  if (field.values.size() != spec.sampleCount() || spec.sampleCount() == 0 || spec.dims.z < 2 ||
      !(spec.voxel > 0.0f))
    throw InputError("solve depth: field of " + std::to_string(spec.dims.x) + "x" +
                     std::to_string(spec.dims.y) + "x" + std::to_string(spec.dims.z) +
                     " samples (" + std::to_string(field.values.size()) +
                     " stored) needs at least 2 along z and a positive voxel");

  const float zBottom = spec.origin.z;
  const float zTop = spec.origin.z + spec.voxel * float(spec.dims.z - 1);
  float bodyTop = -INFINITY;
  for (size_t k = 0; k < view.front.values.size(); ++k)
    if (!view.mask.empty() && view.mask[k])
      bodyTop = std::max(bodyTop, view.front.values[k]);

  Image z;
  z.grid = grid;
  z.values.assign(grid.pixelCount(), NAN);
  std::vector<size_t> solvedRows(size_t(grid.height), 0), closestRows(size_t(grid.height), 0);
  parallelFor(size_t(grid.height), 1, options.threads, [&](size_t jj) {
    int j = int(jj);
    for (int i = 0; i < grid.width; ++i) {
      size_t k = grid.index(i, j);
      float d = distance.values[k];
      if (std::isnan(d))
        continue;
      glm::vec2 c = grid.centre(i, j);
      float start = zTop;
      if (bodyTop > -INFINITY)
        start = std::min(zTop, bodyTop + std::max(d, 0.0f) + 2.0f * spec.voxel + grid.pixel);
      start = std::max(start, zBottom);
      RayResult r = solveRay(Ray{field, c.x, c.y, d}, start, zBottom, spec.voxel, options);
      z.values[k] = r.z;
      ++(r.solved ? solvedRows : closestRows)[jj];
    }
  });
  if (stats) {
    *stats = {};
    for (int j = 0; j < grid.height; ++j) {
      stats->solved += solvedRows[size_t(j)];
      stats->closest += closestRows[size_t(j)];
    }
    stats->skipped = grid.pixelCount() - stats->solved - stats->closest;
  }
  return z;
}

} // namespace gs
