// Display meshes of outline garments (engine/outline_display.h).
#include "outline_display.h"

#include <cmath>
#include <limits>

#include "outline_mesh.h"

namespace gs {

namespace {

// The panel's grid and depth at every stride-th pixel: coarse pixel (I, J) is the fine pixel
// (stride (I - pad), stride (J - pad)), so its depth is a solved value, not an interpolation;
// `pad` coarse pixels on each side keep the rim at least two coarse pixels inside the grid.
Image coarseDepth(const Panel& panel, int stride) {
  constexpr int pad = 2;
  const PixelGrid& fine = panel.depth.grid;
  Image coarse;
  coarse.grid.pixel = fine.pixel * float(stride);
  coarse.grid.origin = fine.origin - coarse.grid.pixel * float(pad);
  coarse.grid.width = (fine.width - 1) / stride + 1 + 2 * pad;
  coarse.grid.height = (fine.height - 1) / stride + 1 + 2 * pad;
  coarse.values.assign(coarse.grid.pixelCount(), std::numeric_limits<float>::quiet_NaN());
  for (int j = 0; j < coarse.grid.height; ++j) {
    int fj = stride * (j - pad);
    if (fj < 0 || fj >= fine.height)
      continue;
    for (int i = 0; i < coarse.grid.width; ++i) {
      int fi = stride * (i - pad);
      if (fi >= 0 && fi < fine.width)
        coarse.at(i, j) = panel.depth.at(fi, fj);
    }
  }
  return coarse;
}

PanelMesh coarsePanelMesh(const Panel& panel, PanelSide side, int stride) {
  Image depth = coarseDepth(panel, stride);
  PanelMeshOptions options;
  options.side = side;
  options.rimSpacing = depth.grid.pixel; // the same for both panels, so the seams still weld
  return buildPanelMesh(depth.grid, depth, panelRim(panel), options);
}

} // namespace

int displayStride(size_t triangles, size_t maxTriangles) {
  if (maxTriangles == 0 || triangles <= maxTriangles)
    return 1;
  int stride = int(std::ceil(std::sqrt(double(triangles) / double(maxTriangles))));
  while (double(triangles) / (double(stride) * double(stride)) > double(maxTriangles))
    ++stride;
  return stride;
}

size_t estimatedTriangles(const Garment& panels) {
  size_t inside = 0;
  for (const Panel* panel : {&panels.front, &panels.back})
    for (uint8_t in : panel->inside)
      inside += in;
  return 2 * inside;
}

DisplayMesh buildDisplayMesh(const Garment& panels, int stride, const ScalarField& field,
                             float minGap) {
  DisplayMesh display;
  display.stride = stride;
  PanelMesh front = coarsePanelMesh(panels.front, PanelSide::Front, stride);
  if (panels.back.rim.empty()) {
    display.mesh = std::move(front.mesh);
  } else {
    PanelMesh back = coarsePanelMesh(panels.back, PanelSide::Back, stride);
    display.mesh = std::move(stitchPanels(front, back).mesh);
  }
  float lowest = 0.0f;
  pushOutOfBody(field, display.mesh, minGap, lowest);
  computeVertexNormals(display.mesh, display.normals);
  return display;
}

} // namespace gs
