// Front view of the body for outline sketching: Turquin, Cani, Hughes, "Sketching garments for
// virtual characters" (SBIM 2004), section 4, where the user draws over the character seen
// orthographically and the outline's distances and depths are read from that view. Here the view
// is an exact rasterisation, so that later stages can tell reliably which pixels lie over the
// body and at what front and back depth.
//
// Why fixed point: with float edge functions, two triangles sharing an edge evaluate it with
// different roundings, and a centre on the edge can be claimed by both or neither. Snapping the
// projected vertices to 1/256 pixel makes every edge function an exact 64-bit integer, so the
// top-left rule (gs_shared.h, edgeOwnsBoundary) hands each such centre to exactly one triangle.
#include "body_view.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "error.h"
#include "huge_pages.h"
#include "parallel.h"
#include "shared/gs_shared.h"

namespace gs {
namespace {

constexpr int64_t kSubpixel = int64_t(1) << kBodyViewSnapBits;
constexpr double kMaxPixels = double(1 << 21);
constexpr int kBandRows = 16;

using Fixed2 = SnappedVertex;

// (b - a) x (p - a), exact: |coordinates| <= 2^29, so every product is below 2^61.
inline int64_t edgeFunction(Fixed2 a, Fixed2 b, Fixed2 p) {
  return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

inline bool owns(Fixed2 a, Fixed2 b) {
  // |coordinates| <= 2^29, so they fit the shader's 32-bit ivec2 exactly.
  return shared::edgeOwnsBoundary(glm::ivec2(int(a.x), int(a.y)), glm::ivec2(int(b.x), int(b.y)));
}

inline bool covers(int64_t e, bool ownsBoundary) {
  return e > 0 || (e == 0 && ownsBoundary);
}

struct Triangle {
  Fixed2 v[3];
  double z[3];
  int64_t area2;      // twice the projected area, > 0 (counter-clockwise)
  bool own[3];        // edge k (v[k] -> v[k+1]) owns centres on it
  int i0, i1, j0, j1; // pixel-centre bounding box, clamped to the grid
};

int floorPixel(int64_t a) {
  return int(a >= 0 ? a / kSubpixel : -((-a + kSubpixel - 1) / kSubpixel));
}
int ceilPixel(int64_t a) {
  return -floorPixel(-a);
}

// Triangle t set up for rasterising, counter-clockwise; false when it is seen edge-on or covers
// no pixel centre of the grid. Indices are checked by the caller.
bool setUpTriangle(const TriangleMesh& mesh, const std::vector<Fixed2>& snapped,
                   const PixelGrid& grid, size_t t, Triangle& tri) {
  for (int k = 0; k < 3; ++k) {
    uint32_t index = mesh.indices[3 * t + size_t(k)];
    tri.v[k] = snapped[index];
    tri.z[k] = double(mesh.positions[index].z);
  }
  tri.area2 = edgeFunction(tri.v[0], tri.v[1], tri.v[2]);
  if (tri.area2 == 0)
    return false; // seen edge-on
  if (tri.area2 < 0) {
    std::swap(tri.v[1], tri.v[2]);
    std::swap(tri.z[1], tri.z[2]);
    tri.area2 = -tri.area2;
  }
  int64_t xmin = std::min({tri.v[0].x, tri.v[1].x, tri.v[2].x});
  int64_t xmax = std::max({tri.v[0].x, tri.v[1].x, tri.v[2].x});
  int64_t ymin = std::min({tri.v[0].y, tri.v[1].y, tri.v[2].y});
  int64_t ymax = std::max({tri.v[0].y, tri.v[1].y, tri.v[2].y});
  tri.i0 = std::max(0, ceilPixel(xmin));
  tri.i1 = std::min(grid.width - 1, floorPixel(xmax));
  tri.j0 = std::max(0, ceilPixel(ymin));
  tri.j1 = std::min(grid.height - 1, floorPixel(ymax));
  if (tri.i0 > tri.i1 || tri.j0 > tri.j1)
    return false;
  for (int k = 0; k < 3; ++k)
    tri.own[k] = owns(tri.v[k], tri.v[(k + 1) % 3]);
  return true;
}

} // namespace

void validateBodyViewGrid(const PixelGrid& grid) {
  if (grid.width < 0 || grid.height < 0)
    throw InputError("body view: grid size " + std::to_string(grid.width) + "x" +
                     std::to_string(grid.height) + " is negative");
  if (!(grid.pixel > 0.0f) || !std::isfinite(grid.pixel))
    throw InputError("body view: pixel size " + std::to_string(grid.pixel) +
                     " m is not a positive number");
  if (!std::isfinite(grid.origin.x) || !std::isfinite(grid.origin.y))
    throw InputError("body view: grid origin is not finite");
}

std::vector<SnappedVertex> snapBodyVertices(const TriangleMesh& mesh, const PixelGrid& grid) {
  std::vector<SnappedVertex> snapped(mesh.positions.size());
  for (size_t k = 0; k < mesh.positions.size(); ++k) {
    glm::vec3 p = mesh.positions[k];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw InputError("body view: vertex " + std::to_string(k) + " is not finite");
    double px = (double(p.x) - double(grid.origin.x)) / double(grid.pixel);
    double py = (double(p.y) - double(grid.origin.y)) / double(grid.pixel);
    if (std::abs(px) > kMaxPixels || std::abs(py) > kMaxPixels)
      throw InputError("body view: vertex " + std::to_string(k) + " projects to pixel (" +
                       std::to_string(px) + ", " + std::to_string(py) +
                       "), beyond the limit of 2^21 pixels from the grid origin");
    snapped[k] = {int64_t(std::llround(px * double(kSubpixel))),
                  int64_t(std::llround(py * double(kSubpixel)))};
  }
  return snapped;
}

BodyView renderBodyView(const TriangleMesh& mesh, const PixelGrid& grid,
                        const BodyViewOptions& options) {
  validateBodyViewGrid(grid);

  // The view's arrays and the triangle lists are tens of megabytes at fine pixels or for dense
  // meshes (a garment beneath a layer: engine/layers.h), so they go on huge pages.
  const unsigned threads = options.threads ? options.threads : defaultThreadCount();
  BodyView view;
  view.grid = grid;
  const size_t count = grid.pixelCount();
  allocateHuge(view.mask, count, uint8_t(0), threads);
  allocateHuge(view.crossings, count, uint16_t(0), threads);
  view.front.grid = view.back.grid = grid;
  allocateHuge(view.front.values, count, -INFINITY, threads);
  allocateHuge(view.back.values, count, INFINITY, threads);

  std::vector<Fixed2> snapped = snapBodyVertices(mesh, grid);

  // Bin the triangles into bands of rows, so each thread owns whole rows (a counting sort over
  // each triangle's first and last band, 0 to -1 for one that covers no pixel centre). Each band
  // sets its triangles up again rather than keep them: a kept triangle takes a hundred bytes.
  const size_t triangleCount = mesh.triangleCount();
  const int bandCount = (grid.height + kBandRows - 1) / kBandRows;
  std::vector<glm::ivec2> bandsOf;
  resizeHuge(bandsOf, triangleCount);
  std::vector<uint32_t> bandStart(size_t(std::max(bandCount, 0)) + 1, 0), listed;
  for (size_t t = 0; t < triangleCount; ++t) {
    for (int k = 0; k < 3; ++k) {
      uint32_t index = mesh.indices[3 * t + size_t(k)];
      if (index >= mesh.positions.size())
        throw InputError("body view: triangle " + std::to_string(t) + " uses vertex " +
                         std::to_string(index) + ", but only " +
                         std::to_string(mesh.positions.size()) + " vertices exist");
    }
    Triangle tri;
    bandsOf[t] = setUpTriangle(mesh, snapped, grid, t, tri)
                     ? glm::ivec2(tri.j0 / kBandRows, tri.j1 / kBandRows)
                     : glm::ivec2(0, -1);
    for (int b = bandsOf[t].x; b <= bandsOf[t].y; ++b)
      ++bandStart[size_t(b) + 1];
  }
  for (size_t b = 1; b < bandStart.size(); ++b)
    bandStart[b] += bandStart[b - 1];
  resizeHuge(listed, bandStart.back());
  std::vector<uint32_t> fill(bandStart.begin(), bandStart.end() - 1);
  for (size_t t = 0; t < triangleCount; ++t)
    for (int b = bandsOf[t].x; b <= bandsOf[t].y; ++b)
      listed[fill[size_t(b)]++] = uint32_t(t);

  parallelFor(size_t(std::max(bandCount, 0)), 1, threads, [&](size_t b) {
    const int rowBegin = int(b) * kBandRows;
    const int rowEnd = std::min(grid.height, rowBegin + kBandRows);
    for (uint32_t l = bandStart[b]; l < bandStart[b + 1]; ++l) {
      Triangle tri;
      setUpTriangle(mesh, snapped, grid, listed[l], tri);
      const double inverseArea = 1.0 / double(tri.area2);
      for (int j = std::max(tri.j0, rowBegin); j <= std::min(tri.j1, rowEnd - 1); ++j)
        for (int i = tri.i0; i <= tri.i1; ++i) {
          Fixed2 p{int64_t(i) * kSubpixel, int64_t(j) * kSubpixel};
          int64_t e0 = edgeFunction(tri.v[1], tri.v[2], p); // weight of v[0]
          int64_t e1 = edgeFunction(tri.v[2], tri.v[0], p); // weight of v[1]
          int64_t e2 = edgeFunction(tri.v[0], tri.v[1], p); // weight of v[2]
          if (!covers(e0, tri.own[1]) || !covers(e1, tri.own[2]) || !covers(e2, tri.own[0]))
            continue;
          double z =
              (double(e0) * tri.z[0] + double(e1) * tri.z[1] + double(e2) * tri.z[2]) * inverseArea;
          size_t k = grid.index(i, j);
          view.mask[k] = 1;
          if (view.crossings[k] < 65535)
            ++view.crossings[k];
          view.front.values[k] = std::max(view.front.values[k], float(z));
          view.back.values[k] = std::min(view.back.values[k], float(z));
        }
    }
  });

  for (size_t k = 0; k < count; ++k)
    if (!view.mask[k])
      view.front.values[k] = view.back.values[k] = NAN;
  return view;
}

} // namespace gs
