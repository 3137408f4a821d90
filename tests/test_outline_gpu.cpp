// The GPU outline garment (compute/outline_gpu.h) against the CPU reference
// (engine/outline_garment.h) on every shipped example over the mannequin, with the same field:
// the same pixels inside each panel, depths within a small fraction of a voxel, and the same mesh
// (vertex for vertex) within a small fraction of a pixel. Validation on; no message allowed.
#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "gpu_test_util.h"
#include "mannequin.h"
#include "outline_garment.h"
#include "outline_gpu.h"

using namespace gs;

namespace {

// Pixels where the depth solve found no root and minimised |field - d| along the ray instead (a
// garment looser than the ray's closest approach to the body: the poncho between arm and torso).
// That minimum is flat, so its argmin moves by millimetres under float rounding of d or of the
// march: there the paths are held to the same minimum value, not to the same z. Bridged pixels
// are left out (tension sets their z, and d from it).
std::vector<uint8_t> closestPixels(const ScalarField& field, const Panel& panel) {
  std::vector<uint8_t> closest(panel.inside.size(), 0);
  for (int j = 0; j < panel.grid.height; ++j)
    for (int i = 0; i < panel.grid.width; ++i) {
      const size_t k = panel.grid.index(i, j);
      if (panel.classes[k] != uint8_t(PixelClass::Free) || panel.bridged[k])
        continue;
      const float g = field.sample(glm::vec3(panel.grid.centre(i, j), panel.depth.values[k])) -
                      panel.distance.values[k];
      closest[k] = std::abs(g) > 0.01f * field.grid.voxel;
    }
  return closest;
}

struct DepthDifference {
  float roots = 0.0f;        // largest |gpu - cpu| z on the other inside pixels, metres
  float closest = 0.0f;      // largest |gpu - cpu| z on the closest-depth pixels, metres
  float closestValue = 0.0f; // largest difference of |field - d| there, metres
};

// After checking both panels have the same inside pixels.
DepthDifference depthDifference(const ScalarField& field, const Panel& cpu, const Panel& gpu,
                                const std::vector<uint8_t>& closest) {
  REQUIRE(gpu.grid.width == cpu.grid.width);
  REQUIRE(gpu.grid.height == cpu.grid.height);
  REQUIRE(gpu.inside == cpu.inside);
  DepthDifference out;
  for (int j = 0; j < cpu.grid.height; ++j)
    for (int i = 0; i < cpu.grid.width; ++i) {
      const size_t k = cpu.grid.index(i, j);
      if (!cpu.inside[k])
        continue;
      CAPTURE(i, j, cpu.depth.values[k], gpu.depth.values[k]);
      REQUIRE(std::isfinite(gpu.depth.values[k]));
      const float dz = std::abs(gpu.depth.values[k] - cpu.depth.values[k]);
      if (!closest[k]) {
        out.roots = std::max(out.roots, dz);
        continue;
      }
      out.closest = std::max(out.closest, dz);
      const glm::vec2 c = cpu.grid.centre(i, j);
      const float a = field.sample(glm::vec3(c, cpu.depth.values[k])) - cpu.distance.values[k];
      const float b = field.sample(glm::vec3(c, gpu.depth.values[k])) - gpu.distance.values[k];
      out.closestValue = std::max(out.closestValue, std::abs(std::abs(a) - std::abs(b)));
    }
  return out;
}

// Whether a closest-depth pixel of `closest` lies within one pixel of p.
bool nearClosest(const PixelGrid& grid, const std::vector<uint8_t>& closest, glm::vec2 p) {
  const glm::vec2 q = grid.toPixel(p);
  const int i0 = int(std::lround(q.x)), j0 = int(std::lround(q.y));
  for (int j = j0 - 1; j <= j0 + 1; ++j)
    for (int i = i0 - 1; i <= i0 + 1; ++i)
      if (i >= 0 && j >= 0 && i < grid.width && j < grid.height && closest[grid.index(i, j)])
        return true;
  return false;
}

} // namespace

TEST_CASE("outline gpu: every example gives the CPU's garment within 0.05 pixel") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  OutlineSolver& cpu = test::outlineCpuSolver();
  gpu::OutlineGpuSolver solver(*gpu, test::mannequin().mesh, cpu.field(),
                               test::outlineSolverOptions());
  const float voxel = cpu.field().grid.voxel;
  const std::vector<std::string> names = test::exampleNames();
  REQUIRE(names.size() >= 8);
  for (float pixel : {0.004f, 0.0025f}) { // 2.5 mm: a size that divides no panel evenly
    for (const std::string& name : names) {
      CAPTURE(name, pixel);
      Sketch sketch = readSketch(std::string(GS_SOURCE_DIR) + "/examples/" + name + ".json");
      OutlineGarmentOptions options;
      options.panel.pixel = pixel;
      OutlineGarment reference = buildOutlineGarment(cpu, sketch, nullptr, options, name);
      OutlineGarment garment = gpu::buildOutlineGarmentGpu(solver, sketch, nullptr, options, name);

      // Panels: same pixels; the depth solve agrees to float rounding of the march where it
      // finds a root, reaches the same minimum where it finds none, and tension's decisions (which
      // read d and z) come out the same.
      const ScalarField& field = cpu.field();
      const Panel& cpuFront = reference.panels.front;
      const Panel& cpuBack = reference.panels.back;
      const std::vector<uint8_t> closestFront = closestPixels(field, cpuFront);
      const std::vector<uint8_t> closestBack = closestPixels(field, cpuBack);
      const DepthDifference front =
          depthDifference(field, cpuFront, garment.panels.front, closestFront);
      const DepthDifference back =
          depthDifference(field, cpuBack, garment.panels.back, closestBack);
      CAPTURE(front.roots / voxel, back.roots / voxel, front.closest / voxel, back.closest / voxel);
      CHECK(front.roots <= 0.02f * voxel);
      CHECK(back.roots <= 0.02f * voxel);
      CHECK(front.closestValue <= 1e-3f * voxel);
      CHECK(back.closestValue <= 1e-3f * voxel);
      CHECK(garment.panels.front.bridged == cpuFront.bridged);
      CHECK(garment.panels.back.bridged == cpuBack.bridged);
      CHECK(garment.panels.back.stats.propagateReused == cpuBack.stats.propagateReused);

      // The mesh: same topology, every vertex within 0.05 pixel of the CPU's; vertices next to a
      // closest-depth pixel within that pixel's depth difference more.
      REQUIRE(garment.mesh.indices == reference.mesh.indices);
      REQUIRE(garment.mesh.positions.size() == reference.mesh.positions.size());
      const float closestSlack = std::max(front.closest, back.closest);
      float worst = 0.0f, worstNearClosest = 0.0f;
      size_t worstVertex = 0, nearClosestVertices = 0;
      for (size_t v = 0; v < reference.mesh.positions.size(); ++v) {
        const glm::vec3 p = reference.mesh.positions[v];
        const float d = glm::distance(garment.mesh.positions[v], p);
        if (nearClosest(cpuFront.grid, closestFront, p) ||
            nearClosest(cpuBack.grid, closestBack, p)) {
          worstNearClosest = std::max(worstNearClosest, d);
          ++nearClosestVertices;
        } else if (d > worst) {
          worst = d, worstVertex = v;
        }
      }
      CAPTURE(worst / pixel, worstVertex, worstNearClosest / pixel, nearClosestVertices);
      CHECK(worst <= 0.05f * pixel);
      CHECK(worstNearClosest <= 0.05f * pixel + closestSlack);
      CHECK(garment.stats.boundaryLoops == reference.stats.boundaryLoops);
      CHECK(garment.stats.unmatchedSeamVertices == reference.stats.unmatchedSeamVertices);
    }
  }
}

TEST_CASE("outline gpu: a back sketch, front-only panels and regeneration on the same solver") {
  // The pullover's back view as a separate back sketch (the second back-outline rule), the paper's
  // single front panel, and the same garment solved twice: buffers and the cached hierarchy are
  // reused without changing the result, and a forgotten propagation gives it again.
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  OutlineSolver& cpu = test::outlineCpuSolver();
  gpu::OutlineGpuSolver solver(*gpu, test::mannequin().mesh, cpu.field(),
                               test::outlineSolverOptions());
  const float pixel = 0.004f;
  Sketch pullover = readSketch(std::string(GS_SOURCE_DIR) + "/examples/pullover.json");
  Sketch frontOnlySketch = pullover;
  frontOnlySketch.back.reset();
  OutlineGarmentOptions options;
  options.panel.pixel = pixel;
  auto largestVertexDistance = [](const OutlineGarment& a, const OutlineGarment& b) {
    REQUIRE(a.mesh.indices == b.mesh.indices);
    float worst = 0.0f;
    for (size_t v = 0; v < a.mesh.positions.size(); ++v)
      worst = std::max(worst, glm::distance(a.mesh.positions[v], b.mesh.positions[v]));
    return worst;
  };
  {
    OutlineGarment reference =
        buildOutlineGarment(cpu, frontOnlySketch, &pullover, options, "pullover back sketch");
    OutlineGarment garment = gpu::buildOutlineGarmentGpu(solver, frontOnlySketch, &pullover,
                                                         options, "pullover back sketch");
    CHECK(largestVertexDistance(reference, garment) <= 0.05f * pixel);
  }
  {
    OutlineGarmentOptions frontOnly = options;
    frontOnly.frontOnly = true;
    OutlineGarment reference = buildOutlineGarment(cpu, pullover, nullptr, frontOnly, "front");
    OutlineGarment garment =
        gpu::buildOutlineGarmentGpu(solver, pullover, nullptr, frontOnly, "front");
    CHECK(garment.panels.back.grid.pixelCount() == 0);
    CHECK(largestVertexDistance(reference, garment) <= 0.05f * pixel);
  }
  Sketch skirt = readSketch(std::string(GS_SOURCE_DIR) + "/examples/skirt.json");
  OutlineGarment first = gpu::buildOutlineGarmentGpu(solver, skirt, nullptr, options, "skirt");
  OutlineGarment again = gpu::buildOutlineGarmentGpu(solver, skirt, nullptr, options, "skirt");
  // The last propagation is the back panel's, which is the front's when the back reused it.
  CHECK(again.panels.front.stats.propagateReused == first.panels.back.stats.propagateReused);
  solver.forgetPropagation();
  OutlineGarment fresh = gpu::buildOutlineGarmentGpu(solver, skirt, nullptr, options, "skirt");
  CHECK_FALSE(fresh.panels.front.stats.propagateReused);
  CHECK(first.mesh.positions == again.mesh.positions);
  CHECK(first.mesh.positions == fresh.mesh.positions);
}

TEST_CASE("outline gpu: the body view rendered on the device is the CPU's") {
  // classify and infer read the cached view: its mask and crossings must be the CPU's exactly (the
  // same fixed point and fill rule), its depths equal to float rounding. A second pixel size
  // replaces the cached view; asking again for it renders nothing.
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  gpu::OutlineGpuSolver solver(*gpu, test::mannequin().mesh, test::outlineCpuSolver().field(),
                               test::outlineSolverOptions());
  for (float pixel : {0.006f, 0.0045f}) {
    CAPTURE(pixel);
    const BodyView& cpu = test::outlineCpuSolver().bodyView(pixel);
    const BodyView& view = solver.bodyView(pixel);
    REQUIRE(view.grid.width == cpu.grid.width);
    REQUIRE(view.grid.height == cpu.grid.height);
    CHECK(view.grid.origin == cpu.grid.origin);
    CHECK(view.mask == cpu.mask);
    CHECK(view.crossings == cpu.crossings);
    float worst = 0.0f;
    for (size_t k = 0; k < cpu.mask.size(); ++k)
      if (cpu.mask[k])
        worst = std::max(worst, std::abs(view.front.values[k] - cpu.front.values[k]));
    CHECK(worst <= 1e-6f);
    solver.bodyView(pixel);
    CHECK(solver.bodyViewMs() == 0.0);
  }
}

TEST_CASE("outline gpu: bad sketches are refused like the CPU's") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  gpu::OutlineGpuSolver solver(*gpu, test::mannequin().mesh, test::outlineCpuSolver().field(),
                               test::outlineSolverOptions());
  Sketch offBody;
  offBody.front.strokes.push_back(
      {{1.5f, 1.5f}, {1.8f, 1.5f}, {1.8f, 1.8f}, {1.5f, 1.8f}, {1.5f, 1.5f}});
  CHECK_THROWS_WITH(gpu::buildOutlineGarmentGpu(solver, offBody, nullptr, {}, "off.json"),
                    Catch::Contains("off.json") && Catch::Contains("over the body"));
  Sketch open;
  open.front.strokes.push_back({{-0.1f, 1.0f}, {0.1f, 1.0f}, {0.1f, 0.8f}});
  CHECK_THROWS_WITH(gpu::buildOutlineGarmentGpu(solver, open, nullptr, {}, "open.json"),
                    Catch::Contains("open.json") && Catch::Contains("open"));
  ScalarField flat;
  flat.grid.dims = {4, 4, 1};
  flat.grid.voxel = 0.1f;
  flat.values.assign(16, 1.0f);
  CHECK_THROWS_AS(gpu::OutlineGpuSolver(*gpu, test::mannequin().mesh, flat), InputError);
}

TEST_CASE("outline gpu: tension on the GPU or on the CPU gives the same garment") {
  // setTensionOnGpu(false) reads d and z back and runs engine/tension.cpp: the same bridged
  // pixels and the same mesh within 0.05 pixel, on two examples that bridge between the legs.
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  gpu::OutlineGpuSolver solver(*gpu, test::mannequin().mesh, test::outlineCpuSolver().field(),
                               test::outlineSolverOptions());
  REQUIRE(solver.tensionOnGpu());
  const float pixel = 0.004f;
  OutlineGarmentOptions options;
  options.panel.pixel = pixel;
  for (const char* name : {"skirt", "dress"}) {
    CAPTURE(name);
    Sketch sketch =
        readSketch(std::string(GS_SOURCE_DIR) + "/examples/" + std::string(name) + ".json");
    solver.setTensionOnGpu(true);
    OutlineGarment onGpu = gpu::buildOutlineGarmentGpu(solver, sketch, nullptr, options, name);
    solver.setTensionOnGpu(false);
    OutlineGarment onCpu = gpu::buildOutlineGarmentGpu(solver, sketch, nullptr, options, name);
    CHECK(onGpu.panels.front.stats.tension.bridgedPixels > 0);
    CHECK(onGpu.panels.front.bridged == onCpu.panels.front.bridged);
    CHECK(onGpu.panels.back.bridged == onCpu.panels.back.bridged);
    REQUIRE(onGpu.mesh.indices == onCpu.mesh.indices);
    float worst = 0.0f;
    for (size_t v = 0; v < onGpu.mesh.positions.size(); ++v)
      worst = std::max(worst, glm::distance(onGpu.mesh.positions[v], onCpu.mesh.positions[v]));
    CAPTURE(worst / pixel);
    CHECK(worst <= 0.05f * pixel);
  }
}
