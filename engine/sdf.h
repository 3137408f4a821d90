#pragma once
// Signed distance field of a body: the CPU reference.
//
// Every sample of the grid (engine/grid.h: nodes at origin + voxel * (i, j, k)) gets the signed
// Euclidean distance in metres from its position to the nearest point of the mesh, negative
// inside. The sign comes from a winding-number-robust inside test, so small holes and
// overlapping shells do not flip large regions (SdfOptions::sign: or from the z lines alone, for
// open garments). Nodes exactly on the surface may be -0.
//
// Accuracy (engine/sdf.cpp has the algorithm): samples within bandVoxels of the surface are
// exact to float rounding (within about refineVoxels where SdfNearField picks the triangle tree),
// and no sample is below the exact distance; elsewhere, measured on the test bodies, 99.9% of
// samples are within 0.1 voxel of it and none beyond 0.5 voxel, for meshes inside the grid.
// Parts of the mesh outside the grid only seed its boundary nodes. The result
// does not depend on the thread count.
#include <cstdint>
#include <functional>

#include "grid.h"
#include "mesh.h"

namespace gs {

// How computeSdfCpu decides inside from outside (the distances are the same either way).
enum class SdfSign {
  // The six axis-ray majority, with the generalized winding number where two to four directions
  // dissent: right for closed meshes and robust to small holes.
  Robust,
  // The z lines only: a node is inside where the signed crossings of its z line with the mesh
  // give a nonzero winding number of the same sign seen from -infinity and from +infinity
  // (positive for an outward-wound mesh, negative for an inward-wound one: garment files need
  // not agree on their winding). For open meshes that
  // every z line crosses an even number of times where it crosses them at all, as this app's
  // garments do (outline garments are two height fields over the sketch plane; profile tubes
  // run along y or x), the solid between their front and back; Robust's directions dissent
  // inside such tubes and would fall back to the exact winding number at every node there. Near
  // an open rim where a line crosses only one sheet the node is outside. Scatters one axis's
  // crossings (Robust: three, or one for a closed, consistently oriented mesh).
  ViewAxis,
};

// How computeSdfCpu finds the exact distances near the surface (engine/sdf.cpp, stages 1 and 3).
// Both are exact to float rounding within bandVoxels; TriangleTree also at the nodes whose
// propagated distance is below refineVoxels.
enum class SdfNearField {
  // TriangleTree where the mesh's mean triangle side is under 0.35 voxel (dense scans, garments
  // meshed at 1 mm over a 10 mm field; the crossover measured in engine/sdf.cpp),
  // TriangleBoxes otherwise.
  Auto,
  // Every triangle visits the nodes of its bounding box grown by the band; the refinement walks
  // from each node's triangle over the triangles around it. Linear in the triangle count times
  // the nodes per box: best when triangles are about a voxel or larger.
  TriangleBoxes,
  // Nodes near the mesh ask a bounding-box hierarchy (engine/triangle_tree.h) for their nearest
  // triangle, in the band and in the refinement: best when many triangles share a voxel.
  TriangleTree,
};

struct SdfOptions {
  unsigned threads = 0; // 0 = all hardware threads
  // Nodes within this many voxels of the surface get the exact distance directly; the rest is
  // propagated from them. At least 1.
  float bandVoxels = 1.5f;
  // Nodes between bandVoxels and refineVoxels from the surface look for a nearer triangle than
  // the propagated one (SdfNearField says how). TriangleBoxes walks the mesh from their
  // propagated triangle to a locally nearest one (fixes near misses in concave regions).
  float refineVoxels = 6.0f;
  // Repetitions of the four propagation passes (1 to 63); more rarely help once refineVoxels
  // covers the near field.
  int propagationRounds = 1;
  // Propagation uses eight-lane AVX2 kernels when the CPU has them; true keeps it to the
  // four-lane SSE2 ones (the same result bit for bit: tests compare the two).
  bool portableKernels = false;
  SdfSign sign = SdfSign::Robust;
  SdfNearField nearField = SdfNearField::Auto;
  // Optional progress report, fraction in [0, 1]; called from the calling thread only.
  std::function<void(float)> progress;
};

// Whether computeSdfCpu's propagation can use its eight-lane AVX2 kernels on this CPU.
bool sdfWideKernelsAvailable();

// Per-stage wall times in milliseconds, filled when non-null. bandMs includes validation and
// allocating the field; propagateMs includes the near-surface refinement.
struct SdfTimings {
  double bandMs = 0.0;
  double propagateMs = 0.0;
  double signMs = 0.0;
  double totalMs = 0.0;
  SdfNearField nearField = SdfNearField::TriangleBoxes; // the one used (Auto's choice)
};

// Throws InputError naming the fault if the mesh has no triangles, an index count that is not a
// multiple of 3, an index past the vertex count or a non-finite position; or if the grid has a
// dimension below 1, a non-positive or non-finite voxel, a non-finite origin or more than 2^31
// samples; or if options.bandVoxels is below 1. Memory: the field plus 5 bytes per sample.
ScalarField computeSdfCpu(const TriangleMesh& mesh, const GridSpec& grid,
                          const SdfOptions& options = {}, SdfTimings* timings = nullptr);

// Exact reference for tests and accuracy reports: unsigned distance from p to the mesh by brute
// force over all triangles (O(triangles) per call).
float exactUnsignedDistance(const TriangleMesh& mesh, glm::vec3 p);

// Generalized winding number of the mesh at p (Jacobson et al. 2013): ~1 inside a closed mesh,
// ~0 outside, fractional near holes. O(triangles) per call.
float windingNumber(const TriangleMesh& mesh, glm::vec3 p);

} // namespace gs
