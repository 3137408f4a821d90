// GPU body view against the CPU reference (engine/body_view.h) on the same meshes: masks and
// crossing counts must be identical (same fixed point, same fill rule), depths within 1e-6 m
// (float against double interpolation). Validation on; no message allowed.
#include <cmath>

#include <catch2/catch.hpp>

#include "body_view.h"
#include "body_view_gpu.h"
#include "error.h"
#include "gpu_test_util.h"
#include "primitives.h"

using namespace gs;

namespace {

void compareViews(const BodyView& cpu, const BodyView& gpu) {
  REQUIRE(gpu.mask.size() == cpu.mask.size());
  REQUIRE(gpu.crossings.size() == cpu.crossings.size());
  REQUIRE(gpu.front.values.size() == cpu.front.values.size());
  size_t covered = 0;
  for (int j = 0; j < cpu.grid.height; ++j)
    for (int i = 0; i < cpu.grid.width; ++i) {
      size_t k = cpu.grid.index(i, j);
      CAPTURE(i, j, cpu.front.values[k], gpu.front.values[k]);
      REQUIRE(gpu.mask[k] == cpu.mask[k]);
      REQUIRE(gpu.crossings[k] == cpu.crossings[k]);
      if (cpu.mask[k]) {
        ++covered;
        REQUIRE(std::abs(gpu.front.values[k] - cpu.front.values[k]) <= 1e-6f);
        REQUIRE(std::abs(gpu.back.values[k] - cpu.back.values[k]) <= 1e-6f);
      } else {
        REQUIRE(std::isnan(gpu.front.values[k]));
        REQUIRE(std::isnan(gpu.back.values[k]));
      }
    }
  CHECK(covered > 0);
}

} // namespace

TEST_CASE("body view gpu: an icosphere matches the CPU exactly in mask and crossings") {
  // Grid sizes that are not multiples of the 8x8 workgroup, pixels off any binary lattice.
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  gpu::BodyViewGpuSolver solver(*gpu);
  TriangleMesh sphere = makeIcosphere({0.013f, -0.021f, 0.05f}, 0.3f, 4);
  for (int width : {37, 129}) {
    PixelGrid g;
    g.width = width;
    g.height = width + 3;
    g.pixel = 0.7f / float(width);
    g.origin = {-0.35f, -0.37f};
    CAPTURE(width);
    compareViews(renderBodyView(sphere, g), solver.render(sphere, g));
  }
}

TEST_CASE("body view gpu: box edges through pixel centres follow the same fill rule") {
  // The box of test_body_view.cpp whose outline runs through pixel centres: the top-left rule
  // decides every outline pixel; the faces' diagonals run through centres too. Then a box whose
  // faces are single triangles much larger than a scatter tile.
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  gpu::BodyViewGpuSolver solver(*gpu);
  PixelGrid g;
  g.width = 61;
  g.height = 67;
  g.pixel = 1.0f / 64.0f;
  g.origin = {-0.5f, -0.5f};
  TriangleMesh box = makeBox({-0.25f, -0.125f, -0.1f}, {0.25f, 0.375f, 0.2f});
  BodyView view = solver.render(box, g);
  compareViews(renderBodyView(box, g), view);
  int inside = 0;
  for (uint8_t m : view.mask)
    inside += m;
  CHECK(inside == 32 * 32);

  PixelGrid big = g;
  big.width = 203;
  big.height = 190;
  big.pixel = 0.0049f;
  big.origin = {-0.47f, -0.41f};
  TriangleMesh offLattice = makeBox({-0.3117f, -0.2009f, 0.05f}, {0.4733f, 0.4871f, 0.31f});
  compareViews(renderBodyView(offLattice, big), solver.render(offLattice, big));
}

TEST_CASE("body view gpu: the device-side view keeps the top depth; bad input is refused") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  gpu::BodyViewGpuSolver solver(*gpu);
  PixelGrid g;
  g.width = 45;
  g.height = 30;
  g.pixel = 0.02f;
  g.origin = {-0.44f, -0.29f};
  TriangleMesh box = makeBox({-0.2f, -0.1f, -0.3f}, {0.1f, 0.2f, 0.25f});
  gpu::CommandBatch batch(*gpu, 4);
  solver.record(batch, box, g);
  batch.submit();
  uint32_t info[4] = {};
  gpu->readback(solver.buffers().info, info, sizeof(info));
  CHECK(gpu::bodyViewTop(info[0]) == Approx(0.25f).margin(1e-7));
  compareViews(renderBodyView(box, g), solver.download());

  TriangleMesh bad = box;
  bad.indices[4] = 1000;
  CHECK_THROWS_AS(solver.render(bad, g), InputError);
  bad = box;
  bad.positions[0].x = NAN;
  CHECK_THROWS_AS(solver.render(bad, g), InputError);
  PixelGrid huge = g;
  huge.width = 70000;
  CHECK_THROWS_AS(solver.render(box, huge), InputError);
}
