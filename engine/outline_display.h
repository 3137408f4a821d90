#pragma once
// A lighter mesh of an outline garment for drawing. At fine pixel sizes a garment has far more
// triangles than the window has pixels (the skirt at 1 mm: 1.1M), and a software rasteriser
// such as lavapipe spends most of a frame on them. The display mesh is the same garment meshed
// again from every k-th pixel of its solved panels, with the same rim (its vertices spaced at k
// pixels) and the same stitching (engine/outline_mesh.h), so its outline is still exactly the
// strokes and it is closed where the garment is; only the inside is coarser. Export always uses
// the full garment.
#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

#include "mesh.h"
#include "outline_garment.h"

namespace gs {

struct DisplayMesh {
  TriangleMesh mesh;
  std::vector<glm::vec3> normals; // per vertex
  int stride = 1;                 // panel pixels per display pixel
};

// The smallest whole stride k >= 1 for which a grid of `triangles` triangles has at most
// `maxTriangles` after keeping every k-th pixel in both directions.
int displayStride(size_t triangles, size_t maxTriangles);

// An estimate of the triangles a garment of these solved panels has before it is meshed (two per
// pixel of each panel's inside), for choosing a display stride without the full mesh.
size_t estimatedTriangles(const Garment& panels);

// The garment meshed from every `stride`-th pixel of its panels (stride >= 2), its vertices
// pushed out of the body as the garment's are (pushOutOfBody with the solver's field and
// options.minGap). Throws InputError when the outline is too small for that pixel
// (buildPanelMesh's message).
DisplayMesh buildDisplayMesh(const Garment& panels, int stride, const ScalarField& field,
                             float minGap);

} // namespace gs
