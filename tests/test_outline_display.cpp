// The display mesh of an outline garment (engine/outline_display.h): fewer triangles by about the
// square of the stride, still one manifold mesh with the garment's open ends, its boundary on the
// drawn outline, and its inside on the full garment's surface.
#include <algorithm>
#include <cmath>
#include <map>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "mannequin.h"
#include "outline_display.h"

using namespace gs;

namespace {

OutlineSolver& mannequinSolver() {
  static Body body = buildMannequin();
  static OutlineSolver solver = [] {
    OutlineSolverOptions options;
    options.field.voxel = 0.015f;
    return OutlineSolver(body.mesh, options);
  }();
  return solver;
}

size_t repeatedDirectedEdges(const TriangleMesh& mesh) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
    for (int k = 0; k < 3; ++k)
      directed[{mesh.indices[t + k], mesh.indices[t + (k + 1) % 3]}]++;
  size_t repeated = 0;
  for (const auto& [edge, count] : directed)
    repeated += count > 1;
  return repeated;
}

} // namespace

TEST_CASE("outline display: strides for a triangle budget") {
  CHECK(displayStride(1000, 0) == 1);
  CHECK(displayStride(1000, 1000) == 1);
  CHECK(displayStride(1001, 1000) == 2);
  CHECK(displayStride(4000, 1000) == 2);
  CHECK(displayStride(4001, 1000) == 3);
  CHECK(displayStride(1129804, 200000) == 3);
}

TEST_CASE("outline display: a coarser garment with the same open ends and rim") {
  for (const char* name : {"skirt", "pullover"}) {
    CAPTURE(name);
    Sketch sketch = readSketch(std::string(GS_SOURCE_DIR) + "/examples/" + name + ".json");
    OutlineGarmentOptions options;
    options.panel.pixel = 0.003f;
    OutlineGarment garment = buildOutlineGarment(mannequinSolver(), sketch, nullptr, options, name);
    // The estimate before meshing: two triangles per inside pixel, the rim band aside.
    size_t estimate = estimatedTriangles(garment.panels);
    CAPTURE(estimate, garment.mesh.triangleCount());
    CHECK(estimate >= garment.mesh.triangleCount() * 95 / 100);
    CHECK(estimate <= garment.mesh.triangleCount() * 105 / 100);
    for (int stride : {2, 3}) {
      CAPTURE(stride);
      DisplayMesh display =
          buildDisplayMesh(garment.panels, stride, mannequinSolver().field(), options.minGap);
      size_t full = garment.mesh.triangleCount(), coarse = display.mesh.triangleCount();
      CAPTURE(full, coarse);
      // The grid part shrinks by stride^2; the rim band by stride.
      CHECK(coarse * size_t(stride * stride) <= full * 13 / 10);
      CHECK(coarse * size_t(stride * stride) >= full * 7 / 10);
      CHECK(repeatedDirectedEdges(display.mesh) == 0);
      CHECK(countBoundaryLoops(display.mesh) == garment.stats.boundaryLoops);
      CHECK(display.normals.size() == display.mesh.positions.size());
      // Same extent in x and y (the rim is the strokes'), and every vertex near the garment's:
      // within a coarse pixel in (x, y) of some full vertex with z within two coarse pixels.
      Bounds a = computeBounds(garment.mesh), b = computeBounds(display.mesh);
      float coarsePixel = options.panel.pixel * float(stride);
      CHECK(std::abs(a.min.x - b.min.x) <= coarsePixel);
      CHECK(std::abs(a.max.x - b.max.x) <= coarsePixel);
      CHECK(std::abs(a.min.y - b.min.y) <= coarsePixel);
      CHECK(std::abs(a.max.y - b.max.y) <= coarsePixel);
      std::map<std::pair<int, int>, std::vector<float>> zByCell;
      auto cell = [&](glm::vec3 p) {
        return std::pair<int, int>(int(std::floor(p.x / coarsePixel)),
                                   int(std::floor(p.y / coarsePixel)));
      };
      for (glm::vec3 p : garment.mesh.positions)
        zByCell[cell(p)].push_back(p.z);
      size_t far = 0;
      for (glm::vec3 p : display.mesh.positions) {
        auto [ci, cj] = cell(p);
        float best = std::numeric_limits<float>::max();
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            auto it = zByCell.find({ci + di, cj + dj});
            if (it != zByCell.end())
              for (float z : it->second)
                best = std::min(best, std::abs(z - p.z));
          }
        far += best > 2.0f * coarsePixel;
      }
      CHECK(far == 0);
    }
  }
}
