#pragma once
// The body seen from the front: an exact orthographic rasterisation of the body mesh on the
// sketch plane's PixelGrid (engine/pixel_grid.h), the view the user sketches the outline over.
//
// Frame: the view looks along -Z from +Z; pixel (i, j) is the ray x = origin.x + pixel * i,
// y = origin.y + pixel * j (metres, the body's frame), stored at index i + width * j.
#include <cstdint>
#include <vector>

#include "mesh.h"
#include "pixel_grid.h"

namespace gs {

struct BodyViewOptions {
  unsigned threads = 0; // 0 = all hardware threads
};

struct BodyView {
  PixelGrid grid;
  // 1 where some triangle covers the pixel centre, else 0.
  std::vector<uint8_t> mask;
  // z (metres) where the view ray through the pixel centre meets the surface: front is the
  // largest z (the surface nearest the viewer), back the smallest. NaN where mask is 0.
  Image front, back;
  // Triangles covering the pixel centre, i.e. surface crossings of the view ray (saturating at
  // 65535). Each centre on a shared edge or vertex is counted once, so for a closed mesh every
  // pixel holds an even count; an odd one marks a hole or a non-manifold spot.
  std::vector<uint16_t> crossings;
};

// Vertex positions on the view's fixed-point lattice: 1/2^kBodyViewSnapBits pixel, relative to
// the grid's pixel (0, 0). The GPU body view (compute/body_view_gpu.cpp) snaps the same way.
constexpr int kBodyViewSnapBits = 8;
struct SnappedVertex {
  int64_t x = 0, y = 0;
};

// Throws InputError for a grid with a negative size or a non-positive or non-finite pixel or
// origin (the faults renderBodyView refuses).
void validateBodyViewGrid(const PixelGrid& grid);

// Every vertex of `mesh` snapped once (so triangles sharing it see the same point). Throws
// InputError for a non-finite vertex or one projecting more than 2^21 pixels from the origin.
std::vector<SnappedVertex> snapBodyVertices(const TriangleMesh& mesh, const PixelGrid& grid);

// Renders `mesh` on `grid`. All arrays are allocated here with grid.pixelCount() entries.
//
// Coverage is decided at pixel centres by exact integer edge functions on vertex positions
// snapped to 1/256 pixel (as GPU rasterisers do), with a top-left fill rule on the triangle wound
// counter-clockwise in the image: a centre exactly on an edge belongs to the triangle on its
// left/top side only. Triangles of either winding count (the back faces give the back depth);
// triangles with zero projected area (seen edge-on) cover nothing. Depth is the barycentric
// interpolation of the vertex z at the centre.
//
// Throws InputError for a grid with a negative size or a non-positive or non-finite pixel, an
// index past the vertex count, a non-finite vertex, or a vertex projecting more than 2^21 pixels
// from the grid origin.
BodyView renderBodyView(const TriangleMesh& mesh, const PixelGrid& grid,
                        const BodyViewOptions& options = {});

} // namespace gs
