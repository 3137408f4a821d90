// The grid part of the panel mesh on the GPU (compute/outline_mesh_gpu.h) against
// buildPanelMesh (engine/outline_mesh.h), whose PanelMesh puts the grid part first: on both
// panels of every shipped example over the mannequin at 4 and 2.5 mm (a size that divides no
// panel evenly), the same kept cells and stats, the same triangles index for index, vertex
// positions within 1e-5 m and uvs within 1e-6. Validation on; no message allowed.
#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "gpu_test_util.h"
#include "mannequin.h"
#include "outline.h"
#include "outline_garment.h"
#include "outline_mesh.h"
#include "outline_mesh_gpu.h"
#include "sketch.h"

using namespace gs;

namespace {

gpu::PanelGridMesh compare(gpu::Context& ctx, gpu::OutlineMeshGpu& mesher, const Panel& panel,
                           PanelSide side) {
  PanelMeshOptions options;
  options.side = side;
  const PanelRim rim = panelRim(panel);
  const PanelMesh cpu = buildPanelMesh(panel.grid, panel.depth, rim, options);
  const size_t count = panel.grid.pixelCount();
  gpu::Buffer depth = ctx.createBuffer(4 * count, gpu::MemoryKind::DeviceLocal, "depth");
  ctx.upload(depth, panel.depth.values.data(), 4 * count);
  const gpu::PanelGridMesh gpu = mesher.extract(panel.grid, depth, rim, options);

  CHECK(gpu.gridCells == cpu.stats.gridCells);
  CHECK(gpu.droppedComponents == cpu.stats.droppedComponents);
  CHECK(gpu.droppedCells == cpu.stats.droppedCells);
  CHECK(gpu.holes == cpu.stats.holes);
  REQUIRE(!cpu.rimVertices.empty());
  const size_t gridVertices = cpu.rimVertices.front(); // rim vertices follow the grid's
  REQUIRE(gpu.positions.size() == gridVertices);
  REQUIRE(gpu.uvs.size() == gridVertices);
  REQUIRE(gpu.indices.size() == 6 * cpu.stats.gridCells);
  REQUIRE(std::equal(gpu.indices.begin(), gpu.indices.end(), cpu.mesh.indices.begin()));
  float worst = 0.0f, worstUv = 0.0f;
  for (size_t v = 0; v < gridVertices; ++v) {
    CAPTURE(v);
    REQUIRE(std::isfinite(gpu.positions[v].z) == std::isfinite(cpu.mesh.positions[v].z));
    worst = std::max(worst, glm::distance(gpu.positions[v], cpu.mesh.positions[v]));
    worstUv = std::max(worstUv, glm::distance(gpu.uvs[v], cpu.uvs[v]));
  }
  CAPTURE(worst, worstUv);
  CHECK(worst <= 1e-5f);
  CHECK(worstUv <= 1e-6f);
  return gpu;
}

} // namespace

TEST_CASE("outline mesh gpu: the grid part of every example's panels is the CPU's") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  gpu::OutlineMeshGpu mesher(*gpu);
  const std::vector<std::string> names = test::exampleNames();
  REQUIRE(names.size() >= 8);
  for (float pixel : {0.004f, 0.0025f})
    for (const std::string& name : names) {
      CAPTURE(name, pixel);
      Sketch sketch = readSketch(std::string(GS_SOURCE_DIR) + "/examples/" + name + ".json");
      Garment garment;
      {
        ClosedOutline outline =
            closedOutlineOrThrow(replayView(sketch.front, sketch.settings), name);
        PanelOptions options;
        options.pixel = pixel;
        garment = test::outlineCpuSolver().solve(outline, nullptr, options);
      }
      compare(*gpu, mesher, garment.front, PanelSide::Front);
      compare(*gpu, mesher, garment.back, PanelSide::Back);
    }
}

TEST_CASE("outline mesh gpu: cells touching at a corner only, and a part left out") {
  // Hand-made rims on a small grid: two squares joined by a 45-degree neck a few pixels wide,
  // swept over widths so that the neck's kept cells sometimes touch at corners only (the corner
  // separation must drop the same ones as the CPU's passes) and sometimes vanish (the smaller
  // square is a second part: dropped, as on the CPU).
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  gpu::OutlineMeshGpu mesher(*gpu);
  Panel panel;
  panel.grid.width = 48;
  panel.grid.height = 40;
  panel.grid.pixel = 0.01f;
  panel.grid.origin = {0.0f, 0.0f};
  panel.depth.grid = panel.grid;
  panel.depth.values.resize(panel.grid.pixelCount());
  for (int j = 0; j < panel.grid.height; ++j)
    for (int i = 0; i < panel.grid.width; ++i)
      panel.depth.values[panel.grid.index(i, j)] = 0.001f * float(i) - 0.0005f * float(j);
  size_t separated = 0, dropped = 0;
  for (int step = 0; step <= 20; ++step) {
    const float width = 0.022f + 0.0005f * float(step); // neck width, metres
    CAPTURE(width);
    const float o = width / std::sqrt(2.0f);
    // Counter-clockwise: the big square, the neck's lower side, the small square, the neck's
    // upper side (slope 1 through (0.26 - o, 0.22 + o), so it meets y = 0.17 at 0.21 - 2o) back
    // down to the big square's top.
    const std::vector<glm::vec2> points = {{0.02f, 0.02f},
                                           {0.20f, 0.02f},
                                           {0.20f, 0.16f},
                                           {0.26f, 0.22f},
                                           {0.26f, 0.20f},
                                           {0.40f, 0.20f},
                                           {0.40f, 0.34f},
                                           {0.26f, 0.34f},
                                           {0.26f, 0.22f + o},
                                           {0.26f - o, 0.22f + o},
                                           {0.21f - 2.0f * o, 0.17f},
                                           {0.02f, 0.17f}};
    panel.rim.clear();
    for (glm::vec2 p : points)
      panel.rim.push_back(glm::vec3(p, 0.0f));
    OutlineRimPiece piece;
    piece.begin = 0;
    piece.count = panel.rim.size();
    piece.kind = SegmentClass::Border;
    piece.open = true;
    panel.pieces = {piece};
    for (PanelSide side : {PanelSide::Front, PanelSide::Back}) {
      const gpu::PanelGridMesh mesh = compare(*gpu, mesher, panel, side);
      separated += mesh.separatedCells;
      dropped += mesh.droppedComponents;
    }
  }
  CHECK(separated > 0);
  CHECK(dropped > 0);
}
