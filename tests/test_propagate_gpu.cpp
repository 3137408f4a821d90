// GPU propagation against the CPU reference (engine/propagate.h) on the same problems: a disk and
// a holed annulus with smooth boundary data, converged results within 1e-3 of the fixed values'
// range, at most ~100 fine-sweep equivalents; the coarse levels' one-dispatch V-cycles against
// the passes, bit for bit; cut-off pixels, the buffer-level entry point.
// Validation on; no message allowed.
#include <cmath>
#include <cstring>
#include <functional>

#include <catch2/catch.hpp>

#include "error.h"
#include "gpu_test_util.h"
#include "propagate.h"
#include "propagate_gpu.h"

using namespace gs;

namespace {

using Region = std::function<bool(float x, float y)>;
using Field = std::function<double(double x, double y)>;

struct Problem {
  Image image;
  std::vector<uint8_t> classes;
};

// As tests/test_propagate.cpp: pixels of [-1, 1]^2 inside `region`, Fixed (value `boundary`) where
// a neighbour is outside it or past the border, else Free (NaN); outside pixels hold -7.
Problem makeProblem(int width, int height, const Region& region, const Field& boundary) {
  Problem p;
  PixelGrid& g = p.image.grid;
  g.width = width;
  g.height = height;
  g.pixel = 2.0f / float(std::max(width, height));
  g.origin = {-1.0f + 0.5f * g.pixel, -1.0f + 0.5f * g.pixel};
  p.image.values.assign(g.pixelCount(), -7.0f);
  p.classes.assign(g.pixelCount(), uint8_t(PixelClass::Outside));
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i) {
      glm::vec2 c = g.centre(i, j);
      if (!region(c.x, c.y))
        continue;
      bool border = false;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          glm::vec2 q = g.centre(i + di, j + dj);
          bool inImage = i + di >= 0 && i + di < width && j + dj >= 0 && j + dj < height;
          border = border || !inImage || !region(q.x, q.y);
        }
      size_t k = g.index(i, j);
      p.classes[k] = uint8_t(border ? PixelClass::Fixed : PixelClass::Free);
      p.image.values[k] = border ? float(boundary(c.x, c.y)) : NAN;
    }
  return p;
}

bool disk(float x, float y) {
  return x * x + y * y < 0.9f * 0.9f;
}

bool holedAnnulus(float x, float y) {
  float r = std::hypot(x, y);
  return r < 0.95f && r > 0.2f && std::hypot(x - 0.55f, y) > 0.13f &&
         std::hypot(x + 0.3f, y + 0.45f) > 0.1f && !(x > -0.2f && x < 0.1f && y > 0.5f);
}

// Largest |gpu - cpu| over all pixels (Outside ones must be untouched: equal), over the range.
double relativeDifference(const Problem& cpu, const Problem& gpu) {
  float lo = INFINITY, hi = -INFINITY;
  for (size_t k = 0; k < cpu.classes.size(); ++k)
    if (cpu.classes[k] == uint8_t(PixelClass::Fixed)) {
      lo = std::min(lo, cpu.image.values[k]);
      hi = std::max(hi, cpu.image.values[k]);
    }
  double worst = 0.0;
  for (size_t k = 0; k < cpu.classes.size(); ++k) {
    CAPTURE(k, cpu.image.values[k], gpu.image.values[k]);
    if (cpu.classes[k] != uint8_t(PixelClass::Free)) {
      REQUIRE(gpu.image.values[k] == cpu.image.values[k]);
      continue;
    }
    double e = std::abs(double(gpu.image.values[k]) - double(cpu.image.values[k]));
    REQUIRE(std::isfinite(e));
    worst = std::max(worst, e);
  }
  return worst / double(hi > lo ? hi - lo : 1.0f);
}

} // namespace

TEST_CASE("propagate gpu: disk and holed annulus match the CPU multigrid within 1e-3 of range") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  gpu::PropagateGpuSolver solver(*gpu);
  const Field boundary = [](double x, double y) {
    return 0.05 + 0.02 * std::exp(x) * std::cos(3 * y);
  };
  struct Case {
    int w, h;
    Region region;
  };
  for (const Case& c : {Case{131, 117, disk}, Case{250, 253, holedAnnulus}, Case{61, 203, disk}}) {
    CAPTURE(c.w, c.h);
    Problem cpu = makeProblem(c.w, c.h, c.region, boundary), onGpu = cpu;
    PropagateStats cpuStats = propagate(cpu.image, cpu.classes);
    gpu::PropagateGpuTimings timings;
    PropagateStats gpuStats = solver.solve(onGpu.image, onGpu.classes, {}, &timings);
    CAPTURE(gpuStats.cycles, gpuStats.sweepEquivalents, gpuStats.lastChange, cpuStats.cycles,
            cpuStats.sweepEquivalents, timings.levels);
    CHECK(relativeDifference(cpu, onGpu) < 1e-3);
    CHECK(gpuStats.converged);
    CHECK(gpuStats.sweepEquivalents <= 100.0);
    CHECK(gpuStats.fineSweeps == 4 * gpuStats.cycles);
    CHECK(gpuStats.freePixels == cpuStats.freePixels);
    CHECK(gpuStats.residual < 1e-4f * 0.06f);
  }
}

TEST_CASE("propagate gpu: the coarse levels' one-dispatch V-cycles equal the passes bit for bit") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  gpu::PropagateGpuSolver solver(*gpu);
  const Field boundary = [](double x, double y) { return 0.03 + 0.01 * std::sin(2 * x + y); };
  struct Case {
    int w, h, pre, post;
    Region region;
  };
  // Odd smoothing counts leave a level's values in the other copy: the tail must say which.
  for (const Case& c : {Case{131, 117, 2, 2, disk}, Case{250, 253, 2, 2, holedAnnulus},
                        Case{97, 140, 1, 3, holedAnnulus}, Case{120, 64, 3, 0, disk}}) {
    CAPTURE(c.w, c.h, c.pre, c.post);
    const Problem problem = makeProblem(c.w, c.h, c.region, boundary);
    Problem passes = problem;
    gpu::PropagateGpuOptions options;
    options.solve.preSmooth = c.pre;
    options.solve.postSmooth = c.post;
    options.tailPixels = 0;
    PropagateStats passStats = solver.solve(passes.image, passes.classes, options);
    // From the default size, and from level 1 on (every level below the finest).
    for (int tail : {gpu::PropagateGpuOptions().tailPixels, 1 << 30}) {
      CAPTURE(tail);
      Problem tailed = problem;
      options.tailPixels = tail;
      PropagateStats tailStats = solver.solve(tailed.image, tailed.classes, options);
      CHECK(tailStats.cycles == passStats.cycles);
      CHECK(tailStats.residual == passStats.residual);
      size_t differ = 0;
      for (size_t k = 0; k < problem.image.values.size(); ++k)
        differ += std::memcmp(&tailed.image.values[k], &passes.image.values[k], 4) != 0;
      CHECK(differ == 0);
    }
  }
}

TEST_CASE("propagate gpu: cut-off pixels keep the mean; odd smoothing counts; buffer level") {
  // A ring of Fixed pixels around a Free disk, plus a Free blob far from any Fixed pixel (it must
  // keep the contour mean), solved with 3 + 2 smoothing sweeps (passes of two sweeps and one of
  // one, three per cycle, so the copy holding the result alternates per cycle) and through
  // record() on a device buffer.
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  Problem p = makeProblem(77, 69, disk, [](double x, double y) { return x * x - y * y + 0.3; });
  for (int j = 2; j < 6; ++j)
    for (int i = 2; i < 6; ++i) {
      size_t k = p.image.grid.index(i, j);
      p.classes[k] = uint8_t(PixelClass::Free);
    }
  Problem cpu = p, onGpu = p;
  PropagateOptions options;
  options.preSmooth = 3;
  PropagateStats cpuStats = propagate(cpu.image, cpu.classes, options);
  gpu::PropagateGpuSolver solver(*gpu);
  gpu::PropagateGpuOptions gpuOptions;
  gpuOptions.solve = options;
  PropagateStats gpuStats = solver.solve(onGpu.image, onGpu.classes, gpuOptions);
  CHECK(gpuStats.unconnectedPixels == 16);
  CHECK(gpuStats.unconnectedPixels == cpuStats.unconnectedPixels);
  CHECK(relativeDifference(cpu, onGpu) < 1e-3);
  CHECK(onGpu.image.at(3, 3) == Approx(cpu.image.at(3, 3)).margin(1e-6));

  // Buffer level: the same solve in place on a device image; the caller passes the contour mean
  // (the value cut-off pixels keep) and the range.
  Problem device = p;
  gpu::Buffer image =
      gpu->createTexelBuffer(4 * device.image.values.size(), gpu::MemoryKind::DeviceLocal,
                             "test image", VK_FORMAT_R32_SFLOAT);
  gpu->upload(image, device.image.values.data(), image.size());
  solver.prepare(device.classes, device.image.grid);
  gpu::CommandBatch batch(*gpu, 2);
  double sum = 0.0;
  int fixedCount = 0;
  for (size_t k = 0; k < p.classes.size(); ++k)
    if (p.classes[k] == uint8_t(PixelClass::Fixed)) {
      sum += p.image.values[k];
      ++fixedCount;
    }
  solver.record(batch, image, float(sum / fixedCount), 1.6f, gpuOptions);
  batch.submit();
  gpu->readback(image, device.image.values.data(), image.size());
  CHECK(solver.stats().converged);
  CHECK(relativeDifference(cpu, device) < 1e-3);

  Problem bad = p;
  bad.classes[5] = 3;
  CHECK_THROWS_AS(solver.solve(bad.image, bad.classes), InputError);
  bad.classes.pop_back();
  CHECK_THROWS_AS(solver.solve(bad.image, bad.classes), InputError);
}

TEST_CASE("propagate gpu: tiny and fixed-only images") {
  // A 3x3 image: the coarsest solve is the whole solve. An image with Fixed pixels only.
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  gpu::PropagateGpuSolver solver(*gpu);
  Image tiny;
  tiny.grid.width = tiny.grid.height = 3;
  tiny.grid.pixel = 1.0f;
  tiny.values = {1, 2, 3, 4, NAN, 6, 7, 8, 9};
  std::vector<uint8_t> classes(9, uint8_t(PixelClass::Fixed));
  classes[4] = uint8_t(PixelClass::Free);
  Image cpu = tiny;
  propagate(cpu, classes);
  PropagateStats stats = solver.solve(tiny, classes);
  CHECK(stats.converged);
  CHECK(tiny.values[4] == Approx(cpu.values[4]).margin(1e-6));
  std::vector<uint8_t> fixedOnly(9, uint8_t(PixelClass::Fixed));
  Image same = cpu;
  CHECK(solver.solve(same, fixedOnly).converged);
  CHECK(same.values == cpu.values);
}
