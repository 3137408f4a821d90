#pragma once
// The pixel grid of a closed outline (Turquin, Cani, Hughes, SBIM 2004, section 5, figure 5):
// each pixel of the sketch's bounding box is outside the garment, on its border, or inside it.
// Border pixels carry the outline's depth z and distance d; inside pixels start at the mean of
// the border distances, to be filled by propagate() (engine/propagate.h) and solveDepth().
//
// The rule (figure 5), exact:
//  - border: every pixel whose closed square [centre - pixel/2, centre + pixel/2]^2 meets the
//    closed outline polyline (its edges, the closing edge included): the pixels the outline
//    passes through. It takes the (z, d) of the point nearest its centre on the outline edges
//    that meet its square, interpolated linearly along that edge;
//  - inside: every other pixel whose centre is inside the polygon (even-odd rule; a centre on
//    the line y = const through a vertex counts the edges with one end strictly above it);
//  - outside: the rest.
// So the border is a closed 4-connected ring of pixels separating inside from outside pixels
// (no inside pixel has an outside 4- or 8-neighbour), as propagate() wants its Fixed pixels.
//
// Frame: PixelGrid of engine/pixel_grid.h (pixel (i, j) centred at origin + pixel * (i, j),
// index i + width * j, row 0 at the bottom). Pixel centres lie on the lattice pixel * (integers)
// of the body's (x, y), so views rendered on any grid of that lattice share their pixels.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec4.hpp>

#include "pixel_grid.h"
#include "propagate.h"

namespace gs {

struct OutlinePixelsOptions {
  float pixel = 0.002f;               // metres
  int marginPixels = 2;               // added around the outline's bounding box, on every side
  size_t maxPixels = size_t(1) << 26; // bound on width * height
  unsigned threads = 0;               // 0 = all hardware threads
};

struct OutlinePixels {
  PixelGrid grid;
  std::vector<uint8_t> classes; // PixelClass per pixel: Fixed = border, Free = inside, Outside
  Image distance;               // d: border the outline's, inside the border mean, outside NaN
  Image depth;                  // z: border the outline's, elsewhere NaN
  size_t borderPixels = 0, insidePixels = 0;
};

// The grid outlinePixels uses for these points: the bounding box of the points, on the lattice,
// grown by marginPixels. Throws InputError for a non-positive or non-finite pixel, a negative
// margin, no points, or a grid of more than maxPixels pixels (naming both sizes).
PixelGrid outlinePixelGrid(std::span<const glm::vec4> points, const OutlinePixelsOptions& options);

// Classifies the pixels of outlinePixelGrid(points) by the rule above. `points` is the closed
// outline with (x, y, z, d) per point (InferredOutline::points), first point not repeated.
// Throws InputError as outlinePixelGrid does, for fewer than 3 points or a non-finite value.
// `scratch`, when given, holds a per-pixel work array between calls (its contents are
// meaningless): a regeneration then faults in no fresh pages for it, at about 10 us a page on the
// VMs this is measured on (a 0.5 mm panel's array is 1600 pages).
OutlinePixels outlinePixels(std::span<const glm::vec4> points,
                            const OutlinePixelsOptions& options = {},
                            std::vector<float>* scratch = nullptr);

} // namespace gs
