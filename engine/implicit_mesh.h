#pragma once
// Closed manifold triangle meshes of implicit surfaces: the zero set of a field that is negative
// inside, sampled on a node grid (engine/grid.h: sample (i, j, k) at origin + voxel * (i, j, k)
// metres, Y up).
//
// Marching cubes without a case table (after Lorensen & Cline 1987, with the asymptotic decider of
// Nielson & Hamann 1991 on faces): on each cube face the sign changes are paired into segments
// oriented so that the outside lies to their left seen from outside the cube; a face whose two
// diagonal corner pairs disagree is split by the sign of its bilinear saddle. A face is decided
// from its own four samples only, so both cubes that share it draw the same segments and the mesh
// is watertight with every edge used by exactly two triangles. Each cube's segments chain into
// closed loops that are triangulated inside the cube. There is one vertex per sign-changing grid
// edge (welded by edge key), placed by linear interpolation and then moved onto the zero set by
// Newton steps along the gradient.
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "grid.h"
#include "mesh.h"

namespace gs {

// The field the mesher samples. The grid is split into blocks, and the field is asked once per
// block which of its parts (ids of its own choosing, e.g. primitives) can matter there, so that
// each sample only evaluates nearby parts.
class ImplicitField {
public:
  virtual ~ImplicitField() = default;
  // Writes into `parts` the parts needed to evaluate points inside `box` (cleared first). Returns
  // false when the field is certainly positive everywhere in `box`; then nothing is evaluated.
  virtual bool gatherParts(const Bounds& box, std::vector<uint32_t>& parts) const = 0;
  // The field at p, a point inside the box that `parts` was gathered for. Negative inside, and
  // close to a signed distance in metres near the zero set (the blend of cells and the Newton steps
  // assume so).
  virtual float evaluate(glm::vec3 p, const std::vector<uint32_t>& parts) const = 0;
};

struct ImplicitMeshOptions {
  int newtonSteps = 2;  // projections onto the zero set per vertex
  unsigned threads = 0; // 0 = all hardware threads
  // When > 0, a bound L on the field's slope (|f(p) - f(q)| <= L |p - q|, metres per metre). A
  // block whose centre value shows the surface to be farther than its corners then takes that
  // value at all its samples instead of being evaluated; with 0 every gathered block is sampled.
  float lipschitz = 0.0f;
};

// Meshes the zero set of `field` over `grid` (dims >= 2 on every axis). Samples on the grid's
// border count as outside, so the mesh is closed even where the surface leaves the grid. Triangles
// wind counter-clockwise seen from outside (the positive side). Output order is deterministic.
TriangleMesh meshImplicit(const ImplicitField& field, const GridSpec& grid,
                          const ImplicitMeshOptions& options = {});

} // namespace gs
