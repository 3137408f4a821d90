// GPU profile garments (compute/profile_gpu.h) against the CPU reference (engine/profile.h) on
// every shipped example on the mannequin at a coarse voxel: the same triangles index for index
// (hence the same topology and openings), vertices within 1e-5 m, normals within 1e-4; one
// solver regenerates all examples in turn (reused buffers), and the body field split into
// several z-slabs gives the same garments, with the work bound (engine/profile.h) and without,
// over a ground of garments beneath the design too.
#include <catch2/catch.hpp>

#include <filesystem>

#include <glm/geometric.hpp>

#include "axes.h"
#include "design.h"
#include "gpu_test_util.h"
#include "mannequin.h"
#include "profile.h"
#include "profile_examples.h"
#include "profile_gpu.h"
#include "sdf.h"

using namespace gs;

namespace {

constexpr float kVoxel = 0.03f;

using Example = test::ProfileExample;

std::vector<Example> examples() {
  return test::profileExamples();
}

// The mannequin's distance field on one grid with room for every example.
ScalarField mannequinField(const Body& body, const std::vector<Example>& list) {
  GridOptions options;
  options.voxel = kVoxel;
  options.margin = 0.0f;
  for (const Example& e : list)
    options.margin = std::max(options.margin, profileGridMargin(e.design, kVoxel));
  return computeSdfCpu(body.mesh, makeGridSpec(computeBounds(body.mesh), options));
}

// The mannequin, its fitted axes, the examples and the field they share (computed once).
struct Mannequin {
  Body body = buildMannequin();
  BodyAxes axes = fitAxes(body, "mannequin");
  std::vector<Example> list = examples();
  ScalarField field = mannequinField(body, list);
};
const Mannequin& mannequin() {
  static const Mannequin m;
  return m;
}

// Five slabs of the field (the last short): the most bytes per binding that gives them.
uint64_t fiveSlabBytes(const ScalarField& field) {
  const glm::ivec3 dims = field.grid.dims;
  return 4ull * uint64_t(dims.x) * uint64_t(dims.y) * uint64_t((dims.z + 4) / 5);
}

void requireSame(const std::string& name, const std::vector<ProfileGarment>& cpu,
                 const std::vector<ProfileGarment>& gpu) {
  REQUIRE(gpu.size() == cpu.size());
  for (size_t g = 0; g < cpu.size(); ++g) {
    CAPTURE(name, g, cpu[g].name);
    CHECK(gpu[g].name == cpu[g].name);
    REQUIRE(gpu[g].mesh.positions.size() == cpu[g].mesh.positions.size());
    REQUIRE(gpu[g].mesh.indices.size() == cpu[g].mesh.indices.size());
    CHECK(gpu[g].mesh.indices == cpu[g].mesh.indices);
    CHECK(gpu[g].openings == cpu[g].openings);
    float worst = 0.0f, worstNormal = 0.0f;
    size_t worstVertex = 0;
    for (size_t v = 0; v < cpu[g].mesh.positions.size(); ++v) {
      float e = glm::length(gpu[g].mesh.positions[v] - cpu[g].mesh.positions[v]);
      if (e > worst) {
        worst = e;
        worstVertex = v;
      }
      worstNormal = std::max(worstNormal, glm::length(gpu[g].normals[v] - cpu[g].normals[v]));
    }
    CAPTURE(worstVertex);
    CHECK(worst < 1e-5f);
    CHECK(worstNormal < 1e-4f);
  }
}

} // namespace

TEST_CASE("GPU profile garments match the CPU on every example", "[profile_gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  const auto& [body, fitted, list, field] = mannequin();
  gpu::ProfileGpuSolver solver(*gpu, field);
  std::vector<ProfileGarment> onGpu;
  for (const Example& e : list) {
    const BodyAxes& axes = e.design.axes ? *e.design.axes : fitted;
    std::vector<ProfileGarment> cpu = buildProfileGarments(field, axes, e.design, e.name);
    gpu::ProfileGpuTimings timings;
    solver.build(axes, e.design, e.name, onGpu, &timings);
    requireSame(e.name, cpu, onGpu);
    CHECK(timings.stages.size() >= 3 * e.design.garments.size());
  }
}

TEST_CASE("GPU profile garments are the same with the body field in several z-slabs",
          "[profile_gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  const auto& [body, axes, list, field] = mannequin();
  const Example& layered = list[7]; // layered_outfit, four layers: the envelope crosses the slabs
  REQUIRE(layered.name == "layered_outfit");
  REQUIRE(layered.design.garments.size() >= 2);
  const uint64_t maxBytes = fiveSlabBytes(field);
  std::vector<ProfileGarment> cpu = buildProfileGarments(field, axes, layered.design, layered.name);
  // Bounded (the default) and unbounded (every node, the whole grid marched) alike.
  for (bool bound : {true, false}) {
    CAPTURE(bound);
    ProfileOptions options;
    options.bound = bound;
    gpu::ProfileGpuSolver solver(*gpu, field, options, maxBytes);
    std::vector<ProfileGarment> onGpu;
    solver.build(axes, layered.design, layered.name, onGpu);
    requireSame(layered.name, cpu, onGpu);
  }
}

TEST_CASE("GPU profile garments over a ground match the CPU's", "[profile_gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  const auto& [body, axes, list, field] = mannequin();
  // A ground that stands out of the body: a ball at the belly, 8 cm past the skin (as an outline
  // layer beneath the design would), so the garments must reach over it.
  Bounds bounds = computeBounds(body.mesh);
  glm::vec3 centre(0.0f, axes.body.at(0.6f).y, bounds.max.z - 0.02f);
  ScalarField ground = field;
  for (int k = 0; k < field.grid.dims.z; ++k)
    for (int j = 0; j < field.grid.dims.y; ++j)
      for (int i = 0; i < field.grid.dims.x; ++i) {
        size_t n = field.grid.index(i, j, k);
        float ball = glm::length(field.grid.position(i, j, k) - centre) - 0.1f;
        ground.values[n] = std::min(field.values[n], ball);
      }
  const Example& layered = list[7];
  REQUIRE(layered.name == "layered_outfit");
  const uint64_t fiveSlabs = fiveSlabBytes(field);
  for (const Example* e : {&list.front(), &list[7]}) {
    CAPTURE(e->name);
    std::vector<ProfileGarment> cpu =
        buildProfileGarments(field, axes, e->design, e->name, {}, nullptr, &ground);
    std::vector<ProfileGarment> without = buildProfileGarments(field, axes, e->design, e->name);
    std::vector<ProfileGarment> overBody =
        buildProfileGarments(field, axes, e->design, e->name, {}, nullptr, &field);
    // The ground changes the garments (the check below is not of the body's garments again).
    CHECK(cpu[0].mesh.positions.size() != without[0].mesh.positions.size());
    for (bool bound : {true, false})
      for (uint64_t maxBytes : {uint64_t(0), fiveSlabs}) {
        CAPTURE(bound, maxBytes);
        ProfileOptions options;
        options.bound = bound;
        gpu::ProfileGpuSolver solver(*gpu, field, options, maxBytes);
        std::vector<ProfileGarment> onGpu;
        solver.build(axes, e->design, e->name, onGpu, nullptr, &ground);
        requireSame(e->name, cpu, onGpu);
        // The same solver without the ground again: the body's garments.
        solver.build(axes, e->design, e->name, onGpu);
        requireSame(e->name, without, onGpu);
        // A versioned ground is sent once: a build with the version of the last one sent reuses
        // the device copy, and the envelope the build before overwrote starts from it again; a
        // new version is sent.
        if (!bound && maxBytes)
          continue; // the other three set-ups cover the slabs and the bound
        gpu::ProfileGpuTimings timings;
        solver.build(axes, e->design, e->name, onGpu, &timings, &ground, 7);
        CHECK(timings.groundSent);
        requireSame(e->name + " v7", cpu, onGpu);
        solver.build(axes, e->design, e->name, onGpu, &timings, &ground, 7);
        CHECK(!timings.groundSent);
        requireSame(e->name + " v7 again", cpu, onGpu);
        solver.build(axes, e->design, e->name, onGpu, &timings, &field, 8);
        CHECK(timings.groundSent);
        requireSame(e->name + " v8", overBody, onGpu);
      }
  }
}

TEST_CASE("GPU profile: a design that misses the body is refused as on the CPU", "[profile_gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  Body body = buildMannequin();
  BodyAxes axes = fitAxes(body, "mannequin");
  // A grid around the chest only and a stroke at the feet: no surface inside the grid.
  Bounds chest = computeBounds(body.mesh);
  chest.min.y = 1.0f;
  chest.max.y = 1.2f;
  GridOptions options;
  options.voxel = kVoxel;
  options.margin = 0.06f;
  ScalarField field = computeSdfCpu(body.mesh, makeGridSpec(chest, options));
  Design design = examples().front().design;
  for (auto& axis : design.garments[0].strokes)
    axis.clear();
  design.garments[0].strokes[0] = {{{0.05f, 0.02f}, {0.1f, 0.02f}}};
  REQUIRE_THROWS_WITH(buildProfileGarments(field, axes, design, "d.json"),
                      Catch::Contains("makes no surface"));
  gpu::ProfileGpuSolver solver(*gpu, field);
  std::vector<ProfileGarment> onGpu;
  CHECK_THROWS_WITH(solver.build(axes, design, "d.json", onGpu),
                    Catch::Contains("d.json: garment 0") && Catch::Contains("makes no surface"));
}
