// GPU depth solve against the CPU reference (engine/solve_depth.h) and the analytic offset sphere,
// on a sampled sphere distance field; the z-slab split; the device-side chain body view -> depth.
// Validation on; no message allowed.
#include <cmath>
#include <functional>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "body_view_gpu.h"
#include "error.h"
#include "gpu_test_util.h"
#include "primitives.h"
#include "propagate.h"
#include "propagate_gpu.h"
#include "solve_depth.h"
#include "solve_depth_gpu.h"

using namespace gs;

namespace {

const glm::vec3 kCentre{0.004f, 0.011f, -0.02f};
const float kRadius = 0.2f, kVoxel = 0.01f;

ScalarField sphereField() {
  ScalarField field;
  field.grid.dims = {53, 51, 57};
  field.grid.origin = {-0.26f, -0.25f, -0.3f};
  field.grid.voxel = kVoxel;
  field.values.resize(field.grid.sampleCount());
  for (int k = 0; k < field.grid.dims.z; ++k)
    for (int j = 0; j < field.grid.dims.y; ++j)
      for (int i = 0; i < field.grid.dims.x; ++i)
        field.values[field.grid.index(i, j, k)] =
            glm::length(field.grid.position(i, j, k) - kCentre) - kRadius;
  return field;
}

PixelGrid viewGrid() {
  PixelGrid grid;
  grid.width = 61; // not a multiple of the 8x8 workgroup
  grid.height = 58;
  grid.pixel = 0.0081f;
  grid.origin = {-0.245f, -0.23f};
  return grid;
}

// d per pixel: a smooth variation around `base`, NaN outside a disk (skipped pixels).
Image distanceImage(const PixelGrid& grid, float base) {
  Image d;
  d.grid = grid;
  d.values.assign(grid.pixelCount(), NAN);
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      glm::vec2 p = grid.centre(i, j);
      float rho = std::hypot(p.x - kCentre.x, p.y - kCentre.y);
      if (rho < 0.23f)
        d.values[grid.index(i, j)] = base + 0.01f * std::sin(9.0f * p.x) * std::cos(7.0f * p.y);
    }
  return d;
}

void compare(const Image& cpu, const Image& gpu, float tolerance) {
  REQUIRE(gpu.values.size() == cpu.values.size());
  for (size_t k = 0; k < cpu.values.size(); ++k) {
    CAPTURE(k, cpu.values[k], gpu.values[k]);
    REQUIRE(std::isnan(gpu.values[k]) == std::isnan(cpu.values[k]));
    if (!std::isnan(cpu.values[k]))
      REQUIRE(std::abs(gpu.values[k] - cpu.values[k]) <= tolerance);
  }
}

} // namespace

TEST_CASE("solve depth gpu: matches the CPU within 0.01 voxel, roots and closest depths") {
  // base 0.03: roots everywhere (garment 3 cm off the sphere); base -0.25: below the deepest field
  // value, so no root: the closest-depth search.
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  ScalarField field = sphereField();
  PixelGrid grid = viewGrid();
  BodyView view = renderBodyView(makeIcosphere(kCentre, kRadius, 4), grid);
  gpu::SolveDepthGpuSolver solver(*gpu);
  for (float base : {0.03f, -0.25f}) {
    CAPTURE(base);
    Image d = distanceImage(grid, base);
    SolveDepthStats cpuStats, gpuStats;
    Image cpu = solveDepth(field, view, d, {}, &cpuStats);
    Image z = solver.solve(field, view, d, {}, &gpuStats);
    compare(cpu, z, 0.01f * kVoxel);
    CHECK(gpuStats.solved == cpuStats.solved);
    CHECK(gpuStats.closest == cpuStats.closest);
    CHECK(gpuStats.skipped == cpuStats.skipped);
    CHECK((base > 0.0f ? gpuStats.solved : gpuStats.closest) > 2000);
  }
}

TEST_CASE("solve depth gpu: constant d gives the offset sphere; z-slabs change nothing") {
  // Field |p - c| - r, constant d: the garment is the sphere of radius r + d. Trilinear sampling
  // of the distance overestimates it by at most voxel^2 / (8 (r + d)) ~ 0.03 voxel, so the
  // analytic check allows 0.05 voxel. Slabs of 8 layers must give the same depths.
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  ScalarField field = sphereField();
  PixelGrid grid = viewGrid();
  BodyView view = renderBodyView(makeIcosphere(kCentre, kRadius, 4), grid);
  const float d = 0.025f;
  Image distance;
  distance.grid = grid;
  distance.values.assign(grid.pixelCount(), d);
  gpu::SolveDepthGpuSolver solver(*gpu);
  Image whole = solver.solve(field, view, distance);
  CHECK(solver.slabs() == 1);
  gpu::SolveDepthGpuOptions options;
  options.maxBindingBytes = 8 * 4 * 53 * 51;
  Image sliced = solver.solve(field, view, distance, options);
  CHECK(solver.slabs() == 8);
  compare(whole, sliced, 0.0f);
  compare(solveDepth(field, view, distance), whole, 0.01f * kVoxel);
  int checked = 0;
  const float R = kRadius + d;
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      glm::vec2 p = grid.centre(i, j);
      float rho = std::hypot(p.x - kCentre.x, p.y - kCentre.y);
      if (rho > 0.9f * R)
        continue;
      CAPTURE(i, j);
      CHECK(std::abs(whole.at(i, j) - (kCentre.z + std::sqrt(R * R - rho * rho))) < 0.05f * kVoxel);
      ++checked;
    }
  CHECK(checked > 1000);
  options.maxBindingBytes = 4 * 53 * 51 - 4; // not one layer per binding
  CHECK_THROWS_AS(solver.solve(field, view, distance, options), gpu::VulkanError);
}

TEST_CASE("solve depth gpu: body view, propagation and depth chained on the device") {
  // The three stages in one command buffer, as test_solve_depth.cpp composes them on the CPU: the
  // body view's info buffer (top front depth) bounds the rays, propagation fills the outline's
  // inside in place on the distance buffer (Outside pixels stay NaN: skipped), the depth solve
  // reads it; one readback. Against the CPU chain and the garment sphere of radius R.
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  ScalarField field = sphereField();
  PixelGrid grid = viewGrid();
  TriangleMesh body = makeIcosphere(kCentre, kRadius, 4);
  const float R = 0.23f;
  Image d;
  d.grid = grid;
  d.values.assign(grid.pixelCount(), NAN);
  std::vector<uint8_t> classes(grid.pixelCount(), uint8_t(PixelClass::Outside));
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      glm::vec2 p = grid.centre(i, j);
      float rho = std::hypot(p.x - kCentre.x, p.y - kCentre.y);
      if (rho > R)
        continue;
      bool contour = rho > R - 1.5f * grid.pixel;
      classes[grid.index(i, j)] = uint8_t(contour ? PixelClass::Fixed : PixelClass::Free);
      if (contour) // the distance varies along the contour, so the inside is not constant
        d.values[grid.index(i, j)] = R - kRadius + 0.01f * std::cos(3.0f * std::atan2(p.y, p.x));
    }
  gpu::BodyViewGpuSolver viewSolver(*gpu);
  gpu::PropagateGpuSolver propagateSolver(*gpu);
  gpu::SolveDepthGpuSolver depthSolver(*gpu);
  depthSolver.setField(field);
  propagateSolver.prepare(classes, grid);
  gpu::Buffer distance = gpu->createTexelBuffer(4 * grid.pixelCount(), gpu::MemoryKind::DeviceLocal,
                                                "test distance", VK_FORMAT_R32_SFLOAT);
  gpu->upload(distance, d.values.data(), distance.size());
  gpu::CommandBatch batch(*gpu, 4);
  viewSolver.record(batch, body, grid);
  propagateSolver.record(batch, distance, R - kRadius, 0.02f);
  depthSolver.record(batch, distance, grid, viewSolver.buffers().info);
  batch.submit();
  CHECK(propagateSolver.stats().converged);
  Image chained;
  chained.grid = grid;
  chained.values.resize(grid.pixelCount());
  gpu->readback(depthSolver.depth(), chained.values.data(), distance.size());

  Image cpuDistance = d;
  propagate(cpuDistance, classes);
  BodyView view = renderBodyView(body, grid);
  compare(solveDepth(field, view, cpuDistance), chained, 0.01f * kVoxel);
  // The host-level solve on the loaded field (no re-upload) gives the same.
  compare(depthSolver.solve(view, cpuDistance), chained, 0.01f * kVoxel);

  Image wrong = d;
  wrong.grid.width = 5;
  CHECK_THROWS_AS(depthSolver.solve(field, view, wrong), InputError);
}
