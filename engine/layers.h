#pragma once
// Layering outline garments over earlier garments: the "ground" a new outline layer is fitted
// to. The outline method fits a garment to a body through the body's distance field and its
// front and back views (engine/outline.h); fitting a garment over earlier garments is the same
// method run on a different body: the body together with every earlier garment's solid grown by
// a gap. OutlineSolver (or gpu::OutlineGpuSolver) built on groundMesh and groundField then runs
// unchanged, and buildOutlineGarment's pushOutOfBody keeps every vertex outside the ground,
// hence at least the gap outside every earlier garment, so a new layer never cuts into the
// layers beneath it.
//
// A garment's solid: garments are open (neck, hem, sleeves), so "inside" is the region between
// the garment's sheets along the front view's z lines (SdfSign::ViewAxis, engine/sdf.h): the
// body and the air gap between the body and the garment. Outline garments (two height fields
// over the sketch plane) and profile tubes (along y or x) have such a solid.
//
// Frames and units: metres, the body frame (Y up, facing +Z); fields on the body field's grid
// (engine/grid.h: nodes at origin + voxel * (i, j, k), index i + nx * (j + ny * k)).
#include <vector>

#include "grid.h"
#include "mesh.h"

namespace gs {

struct LayerOptions {
  float gap = 0.003f;   // metres between a new layer and the garments beneath it; [0, 0.05]
  unsigned threads = 0; // 0 = all hardware threads
};

// The signed distance to garment's solid on `grid`: exact unsigned distance to its triangles
// (computeSdfCpu's accuracy), negative between its sheets along z (see the top of this file).
// Throws InputError as computeSdfCpu does (no triangles, bad indices, non-finite positions).
ScalarField garmentSolidField(const TriangleMesh& garment, const GridSpec& grid,
                              unsigned threads = 0);

// ground(p) = min(body(p), solid_j(p) - gap) over the solids, every one on body's grid. Throws
// InputError for a solid on another grid or a gap outside [0, 0.05].
ScalarField groundField(const ScalarField& body, const std::vector<const ScalarField*>& solids,
                        float gap);

// The mesh the ground's views (mask, front and back depth: engine/body_view.h) are rendered
// from: the body's triangles, then each garment's offset outwards by `gap` along its vertex
// normals. Normals are computed from each garment's triangles and turned outwards (away from its
// solid) by `solid` when given (one per garment, the garmentSolidField of that garment):
// garment files need not agree on their winding. Open garments stay open; the views only
// rasterise triangles, so the union needs no welding.
TriangleMesh groundMesh(const TriangleMesh& body, const std::vector<const TriangleMesh*>& garments,
                        const std::vector<const ScalarField*>& solids, float gap);

// The ground of `garments` over `body` (its distance field `bodyField`), both parts.
struct Ground {
  TriangleMesh mesh;
  ScalarField field;
};
// Throws InputError naming the garment ("garment 2: ...") that computeSdfCpu refuses, or as
// groundField does.
Ground buildGround(const TriangleMesh& body, const ScalarField& bodyField,
                   const std::vector<const TriangleMesh*>& garments, const LayerOptions& options);

// The lowest signed distance of `upper`'s vertices to `lower`'s solid, measured by
// garmentSolidField at `voxel` over the two garments' common bounds grown by 1 cm (trilinear
// samples); vertices outside that box are more than 1 cm from lower's bounds, hence outside its
// solid by more than that, and are left out (float max when all are). For tests and tools.
float lowestSolidDistance(const TriangleMesh& lower, const TriangleMesh& upper, float voxel);

// Signed distance from p to a garment's solid by brute force (exactUnsignedDistance, negative
// where the z line through p crosses the garment a positive number of times on each side with
// the solid's winding): the reference tests measure layering with. O(triangles) per call.
float exactGarmentSolidDistance(const TriangleMesh& garment, glm::vec3 p);

} // namespace gs
