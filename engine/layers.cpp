// The ground of an outline layer (layers.h): the body and every earlier garment's solid grown by
// the gap, as one distance field (a pointwise min) and one mesh for the views (the body and the
// garments offset outwards by the gap).
#include "layers.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include "error.h"
#include "parallel.h"
#include "sdf.h"

namespace gs {

namespace {

void checkGap(float gap) {
  if (!(gap >= 0.0f && gap <= 0.05f))
    throw InputError("layers: gap " + std::to_string(gap) + " m must be in [0, 0.05]");
}

// Turns `normals` outwards from the garment's solid: the solid's distance grows along outward
// normals, so the majority of vertices (weighted by how clearly they say it) decides for the whole
// garment, whose winding is consistent (an export or a marching-cubes surface).
void orientOutwards(const TriangleMesh& garment, const ScalarField& solid,
                    std::vector<glm::vec3>& normals) {
  float step = solid.grid.voxel * 0.5f;
  double vote = 0.0;
  for (size_t v = 0; v < garment.positions.size(); ++v) {
    glm::vec3 p = garment.positions[v];
    vote += double(solid.sample(p + step * normals[v]) - solid.sample(p - step * normals[v]));
  }
  if (vote < 0.0)
    for (glm::vec3& n : normals)
      n = -n;
}

} // namespace

ScalarField garmentSolidField(const TriangleMesh& garment, const GridSpec& grid, unsigned threads) {
  SdfOptions options;
  options.threads = threads;
  options.sign = SdfSign::ViewAxis;
  return computeSdfCpu(garment, grid, options);
}

ScalarField groundField(const ScalarField& body, const std::vector<const ScalarField*>& solids,
                        float gap) {
  checkGap(gap);
  for (size_t s = 0; s < solids.size(); ++s) {
    const GridSpec& g = solids[s]->grid;
    if (g.dims != body.grid.dims || g.origin != body.grid.origin || g.voxel != body.grid.voxel ||
        solids[s]->values.size() != body.values.size())
      throw InputError("layers: garment " + std::to_string(s + 1) +
                       "'s solid is not on the body field's grid");
  }
  ScalarField ground = body;
  for (const ScalarField* solid : solids) {
    const float* in = solid->values.data();
    float* out = ground.values.data();
    parallelForChunks(ground.values.size(), size_t(1) << 18, 0, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i)
        out[i] = std::min(out[i], in[i] - gap);
    });
  }
  return ground;
}

TriangleMesh groundMesh(const TriangleMesh& body, const std::vector<const TriangleMesh*>& garments,
                        const std::vector<const ScalarField*>& solids, float gap) {
  checkGap(gap);
  TriangleMesh mesh = body;
  for (size_t g = 0; g < garments.size(); ++g) {
    const TriangleMesh& garment = *garments[g];
    std::vector<glm::vec3> normals = computeVertexNormals(garment);
    if (g < solids.size() && solids[g])
      orientOutwards(garment, *solids[g], normals);
    uint32_t base = uint32_t(mesh.positions.size());
    for (size_t v = 0; v < garment.positions.size(); ++v)
      mesh.positions.push_back(garment.positions[v] + gap * normals[v]);
    for (uint32_t index : garment.indices)
      mesh.indices.push_back(base + index);
  }
  return mesh;
}

Ground buildGround(const TriangleMesh& body, const ScalarField& bodyField,
                   const std::vector<const TriangleMesh*>& garments, const LayerOptions& options) {
  checkGap(options.gap);
  std::vector<ScalarField> solids(garments.size());
  std::vector<const ScalarField*> pointers;
  for (size_t g = 0; g < garments.size(); ++g) {
    try {
      solids[g] = garmentSolidField(*garments[g], bodyField.grid, options.threads);
    } catch (const InputError& e) {
      throw InputError("garment " + std::to_string(g + 1) + ": " + e.what());
    }
    pointers.push_back(&solids[g]);
  }
  Ground ground;
  ground.field = groundField(bodyField, pointers, options.gap);
  ground.mesh = groundMesh(body, garments, pointers, options.gap);
  return ground;
}

float lowestSolidDistance(const TriangleMesh& lower, const TriangleMesh& upper, float voxel) {
  Bounds bounds = computeBounds(lower), ub = computeBounds(upper);
  bounds.min = glm::max(bounds.min, ub.min);
  bounds.max = glm::min(bounds.max, ub.max);
  float lowest = std::numeric_limits<float>::max();
  if (bounds.empty())
    return lowest;
  GridSpec grid = makeGridSpec(bounds, GridOptions{0, voxel, 0.01f});
  ScalarField solid = garmentSolidField(lower, grid);
  glm::vec3 lo = grid.origin;
  glm::vec3 hi = grid.position(grid.dims.x - 1, grid.dims.y - 1, grid.dims.z - 1);
  for (glm::vec3 p : upper.positions)
    if (glm::all(glm::greaterThanEqual(p, lo)) && glm::all(glm::lessThanEqual(p, hi)))
      lowest = std::min(lowest, solid.sample(p));
  return lowest;
}

float exactGarmentSolidDistance(const TriangleMesh& garment, glm::vec3 p) {
  float distance = exactUnsignedDistance(garment, p);
  // Signed crossings of the z line through p, below and above p (as computeSdfCpu's ViewAxis
  // sign, without its tie-breaking: tests sample points off the triangles' edges).
  int below = 0, above = 0;
  for (size_t t = 0; t + 2 < garment.indices.size(); t += 3) {
    glm::dvec3 a(garment.positions[garment.indices[t]]);
    glm::dvec3 b(garment.positions[garment.indices[t + 1]]);
    glm::dvec3 c(garment.positions[garment.indices[t + 2]]);
    double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (area == 0.0)
      continue;
    double wa = ((b.x - p.x) * (c.y - p.y) - (b.y - p.y) * (c.x - p.x)) / area;
    double wb = ((c.x - p.x) * (a.y - p.y) - (c.y - p.y) * (a.x - p.x)) / area;
    double wc = 1.0 - wa - wb;
    if (wa < 0.0 || wb < 0.0 || wc < 0.0)
      continue;
    double z = wa * a.z + wb * b.z + wc * c.z;
    // Counter-clockwise seen from +z (area > 0): the normal faces +z. A line moving along +z
    // enters through a -z facing triangle; from +infinity it enters through a +z facing one.
    if (z < double(p.z))
      below += area < 0.0 ? 1 : -1;
    else
      above += area > 0.0 ? 1 : -1;
  }
  bool inside = (below > 0 && above > 0) || (below < 0 && above < 0);
  return inside ? -distance : distance;
}

} // namespace gs
