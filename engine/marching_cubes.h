#pragma once
// Marching cubes over a node-sampled scalar field (Lorensen & Cline 1987) with the compile-time
// case table of engine/marching_cubes_table.h, the CPU reference of compute/marching_cubes_gpu.
//
// Grid: engine/grid.h (sample (i, j, k) at origin + voxel * (i, j, k) metres, index
// i + nx * (j + ny * k)). The surface is where the field equals options.isoValue; a sample below it
// is inside. Cube (i, j, k) is the cell whose lowest node is (i, j, k).
//
// Undefined samples: a NaN sample has no value, so no edge that touches it makes a vertex and no
// cube that has it as a corner makes triangles. This is how callers say "no surface here".
//
// Output contract, shared with the GPU path so both produce the same mesh:
// - one vertex per grid edge whose two ends are defined and on opposite sides of the iso value,
//   placed by linear interpolation; vertices ordered by the edge's lower node index, then by axis
//   (x, y, z);
// - triangles ordered by cube index, then as the case table lists them; counter-clockwise seen
//   from the side above the iso value;
// - normals (when asked) from the field's gradient (central differences at the edge's two nodes,
//   one-sided at the grid's border or next to an undefined sample, interpolated like the
//   position), unit length, pointing to values above the iso value; zero where the gradient is.
// The mesh is watertight wherever all samples are defined and the surface stays off the border.
//
// Box (options.boxMin, boxMax): only the edges and cubes whose nodes all lie in the node box
// [boxMin, boxMax) (clamped to the grid) are meshed, in the same order, numbered as in the whole
// grid's mesh; gradients still read the whole field (one-sided only at the grid's own border).
// So the mesh is the whole grid's, bit for bit, whenever no edge with a node outside the box
// crosses the iso value: callers that know where the surface can be (engine/profile.cpp) skip
// the empty rest of the grid.
#include <climits>
#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

#include "grid.h"
#include "mesh.h"

namespace gs {

struct MarchingCubesOptions {
  float isoValue = 0.0f;
  bool normals = true;
  unsigned threads = 0;       // 0 = all hardware threads
  glm::ivec3 boxMin{0};       // node box [boxMin, boxMax), clamped to the grid (see above)
  glm::ivec3 boxMax{INT_MAX}; // default: the whole grid
};

struct IsoSurface {
  TriangleMesh mesh;
  std::vector<glm::vec3> normals; // one per vertex, or empty when options.normals is false
};

// Throws InputError when the field's value count does not match its grid or a dimension is below
// 2, or when the mesh would have 2^32 vertices or more.
IsoSurface marchingCubes(const ScalarField& field, const MarchingCubesOptions& options = {});

} // namespace gs
