// The GPU distance field against the CPU reference on real bodies: the built-in mannequin and
// every body in ../shared/bodies (skipped when absent), at 64^3, 128^3 and a size that is not a
// multiple of the workgroup size. Runs on lavapipe with validation on.
#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

#include "body_io.h"
#include "gpu_test_util.h"
#include "mannequin.h"
#include "sdf.h"
#include "sdf_gpu.h"
#include "test_util.h"

using namespace gs;

namespace {

struct Agreement {
  float largestVoxels = 0.0f;    // largest |gpu - cpu| in voxels
  double within01 = 0.0;         // fraction of samples that agree within 0.1 voxel
  size_t farSignDiffer = 0;      // sign disagreements where both say |d| > 1 voxel
  size_t nearSignDiffer = 0;     // sign disagreements within one voxel of the surface
};

Agreement compare(const ScalarField& cpu, const ScalarField& gpu) {
  Agreement a;
  size_t close = 0;
  float voxel = cpu.grid.voxel;
  for (size_t i = 0; i < cpu.values.size(); ++i) {
    float c = cpu.values[i], g = gpu.values[i];
    float difference = std::abs(c - g) / voxel;
    a.largestVoxels = std::max(a.largestVoxels, difference);
    close += difference <= 0.1f;
    if ((c < 0.0f) != (g < 0.0f)) {
      if (std::abs(c) > voxel && std::abs(g) > voxel)
        a.farSignDiffer++;
      else
        a.nearSignDiffer++;
    }
  }
  a.within01 = double(close) / double(cpu.values.size());
  return a;
}

void checkBody(gpu::Context& ctx, const Body& body) {
  gpu::SdfGpuSolver solver(ctx);
  bool closed = analyzeTopology(body.mesh).closed();
  for (int resolution : {64, 128, 75}) {
    GridOptions options;
    options.resolution = resolution;
    GridSpec grid = makeGridSpec(computeBounds(body.mesh), options);
    ScalarField cpu = computeSdfCpu(body.mesh, grid);
    ScalarField gpu = solver.compute(body.mesh, grid);
    REQUIRE(gpu.values.size() == cpu.values.size());
    Agreement a = compare(cpu, gpu);
    CAPTURE(body.name, grid.dims.x, grid.dims.y, grid.dims.z, a.largestVoxels, a.within01,
            a.farSignDiffer, a.nearSignDiffer);
    CHECK(a.largestVoxels <= 0.5f);
    CHECK(a.within01 >= 0.999);
    CHECK(a.farSignDiffer == 0);
    // Within a voxel of the surface either sign is within a voxel of right. On a closed body the
    // two paths must still agree almost everywhere; on an open one with overlapping shells (the
    // Kenney character) inside and outside are ambiguous near the openings, so allow 0.5%.
    size_t allowed = closed ? grid.sampleCount() / 10000 + 8 : grid.sampleCount() / 200;
    CHECK(a.nearSignDiffer <= allowed);
  }
}

} // namespace

TEST_CASE("sdf gpu vs cpu: built-in mannequin") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  Body body = buildMannequin();
  body.name = "mannequin";
  checkBody(*gpu, body);
}

TEST_CASE("sdf gpu vs cpu: shared test bodies") {
  std::vector<std::string> files = test::sharedBodies();
  if (files.empty()) {
    WARN("skipped: ../shared/bodies is absent");
    return;
  }
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  for (const std::string& file : files)
    checkBody(*gpu, loadBody(file));
}
