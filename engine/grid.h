#pragma once
// Dense sample grids and the scalar fields stored on them.
//
// Samples sit at nodes, not cell centres: sample (i, j, k) is at origin + voxel * (i, j, k) metres
// (Y up, the body's frame), stored flat at index i + dims.x * (j + dims.y * k), x fastest.
// This matches NRRD's `space origin` (the position of the first sample) and `space directions`.
#include <cstddef>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mesh.h"

namespace gs {

struct GridSpec {
  glm::ivec3 dims{0};
  glm::vec3 origin{0.0f}; // position of sample (0, 0, 0), metres
  float voxel = 0.0f;     // spacing between samples, metres

  size_t sampleCount() const { return size_t(dims.x) * size_t(dims.y) * size_t(dims.z); }
  size_t index(int i, int j, int k) const {
    return size_t(i) + size_t(dims.x) * (size_t(j) + size_t(dims.y) * size_t(k));
  }
  glm::vec3 position(int i, int j, int k) const { return origin + voxel * glm::vec3(i, j, k); }
};

struct GridOptions {
  int resolution = 128; // samples along the longest side of bounds + 2 * margin
  float voxel = 0.0f;   // when > 0, the spacing in metres, overriding resolution
  float margin = 0.3f;  // metres added on every side of the bounds
};

// The grid covering `bounds` grown by options.margin. Throws InputError for empty bounds, a
// resolution below 2 or above 4096, a non-positive or non-finite voxel or margin, or a grid of
// more than 2^31 samples.
GridSpec makeGridSpec(const Bounds& bounds, const GridOptions& options);

struct ScalarField {
  GridSpec grid;
  std::vector<float> values; // grid.sampleCount() samples, layout as above

  // Trilinear interpolation at world point p (clamped to the grid), from the same definition
  // the shaders use (engine/shared/gs_shared.h).
  float sample(glm::vec3 p) const;
  float at(int i, int j, int k) const { return values[grid.index(i, j, k)]; }
};

// Writes the field as NRRD 0004 (float, raw, little endian) with `space: right-anterior-superior`
// dropped in favour of a plain 3D space: `space dimension: 3`, `space origin` and `space
// directions` in metres, so ParaView and 3D Slicer place it in the body's frame. Writes to a
// temporary file next to `path` and renames it into place. Throws InputError on I/O failure.
void writeNrrd(const ScalarField& field, const std::string& path);

// Reads a field written by writeNrrd (or any 3D float raw little-endian NRRD with space origin
// and axis-aligned, isotropic space directions). Throws InputError naming the fault.
ScalarField readNrrd(const std::string& path);

} // namespace gs
