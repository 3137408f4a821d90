#pragma once
// The 2D pixel grid of outline sketching: the sketch plane of an orthographic view, with pixels
// as squares of `pixel` metres.
//
// Frame: the front view looks along -Z from +Z; image x is body x (the character's left to the
// right), image y is body y (up). Pixel (i, j) has its centre at origin + pixel * (i, j) metres
// in that plane, stored flat at index i + width * j, row j = 0 at the bottom.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

namespace gs {

struct PixelGrid {
  int width = 0, height = 0;
  glm::vec2 origin{0.0f}; // centre of pixel (0, 0), metres
  float pixel = 0.0f;     // side of a pixel, metres

  size_t pixelCount() const { return size_t(width) * size_t(height); }
  size_t index(int i, int j) const { return size_t(i) + size_t(width) * size_t(j); }
  glm::vec2 centre(int i, int j) const { return origin + pixel * glm::vec2(i, j); }
  // Continuous pixel coordinates of a point: centre(i, j) maps to (i, j).
  glm::vec2 toPixel(glm::vec2 p) const { return (p - origin) / pixel; }
};

// A float image on a PixelGrid, layout as above.
struct Image {
  PixelGrid grid;
  std::vector<float> values;
  float at(int i, int j) const { return values[grid.index(i, j)]; }
  float& at(int i, int j) { return values[grid.index(i, j)]; }
};

} // namespace gs
