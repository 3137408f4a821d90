// GPU signed distance field against analytic distances and brute force, validation layer on.
// Tolerances are in voxels; "exact" means the brute-force minimum over all triangles of
// gs::shared::pointTriangleDistanceSquared.
#include <algorithm>
#include <bit>
#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "error.h"
#include "gpu_test_util.h"
#include "mannequin.h"
#include "primitives.h"
#include "sdf_gpu.h"
#include "shared/gs_shared.h"

using namespace gs;
using namespace gs::gpu;

namespace {

float exactDistance(const TriangleMesh& mesh, glm::vec3 p) {
  float best = 3.0e38f;
  for (size_t t = 0; t < mesh.triangleCount(); ++t)
    best = std::min(best,
                    shared::pointTriangleDistanceSquared(p, mesh.positions[mesh.indices[3 * t]],
                                                         mesh.positions[mesh.indices[3 * t + 1]],
                                                         mesh.positions[mesh.indices[3 * t + 2]]));
  return std::sqrt(best);
}

float windingNumberAt(const TriangleMesh& mesh, glm::vec3 p) {
  double total = 0.0;
  for (size_t t = 0; t < mesh.triangleCount(); ++t)
    total += shared::triangleSolidAngle(p, mesh.positions[mesh.indices[3 * t]],
                                        mesh.positions[mesh.indices[3 * t + 1]],
                                        mesh.positions[mesh.indices[3 * t + 2]]);
  return float(total / (4.0 * M_PI));
}

// A grid of `dims` nodes whose box is the mesh bounds grown by `margin` (metres) on every side,
// voxel set by the longest side.
GridSpec gridAround(const TriangleMesh& mesh, glm::ivec3 dims, float margin) {
  Bounds b = computeBounds(mesh);
  glm::vec3 extent = b.extent() + 2.0f * margin;
  GridSpec grid;
  grid.dims = dims;
  grid.voxel = std::max(
      {extent.x / float(dims.x - 1), extent.y / float(dims.y - 1), extent.z / float(dims.z - 1)});
  grid.origin = b.centre() - 0.5f * grid.voxel * glm::vec3(dims - 1);
  return grid;
}

// Compares |field| with brute force at `samples` random nodes (or every node when the grid has
// fewer): 99.9% within 0.1 voxel, all within 0.5 voxel, never below the exact distance by more
// than float rounding; and the sign with the generalized winding number wherever the node is
// more than `signMargin` voxels from the surface.
void checkAgainstBruteForce(const TriangleMesh& mesh, const ScalarField& field, size_t samples,
                            float signMargin, double allowedOver01 = 0.001) {
  const GridSpec& g = field.grid;
  std::mt19937 rng(1234);
  std::uniform_int_distribution<size_t> pick(0, g.sampleCount() - 1);
  size_t n = std::min(samples, g.sampleCount()), over01 = 0, signChecked = 0;
  float worst = 0.0f;
  for (size_t s = 0; s < n; ++s) {
    size_t index = n == g.sampleCount() ? s : pick(rng);
    int i = int(index % size_t(g.dims.x)), j = int(index / size_t(g.dims.x) % size_t(g.dims.y)),
        k = int(index / (size_t(g.dims.x) * size_t(g.dims.y)));
    glm::vec3 p = g.position(i, j, k);
    float exact = exactDistance(mesh, p), got = field.values[index];
    float error = (std::abs(got) - exact) / g.voxel;
    CAPTURE(i, j, k, exact / g.voxel, got / g.voxel);
    REQUIRE(error > -1e-3f);
    REQUIRE(error <= 0.5f);
    worst = std::max(worst, error);
    over01 += error > 0.1f;
    if (exact > signMargin * g.voxel) {
      bool inside = windingNumberAt(mesh, p) > 0.5f;
      REQUIRE((got < 0.0f) == inside);
      ++signChecked;
    }
  }
  INFO("worst error " << worst << " voxel, " << over01 << " of " << n << " over 0.1 voxel");
  CHECK(double(over01) <= allowedOver01 * double(n));
  CHECK(signChecked > n / 2);
}

} // namespace

TEST_CASE("GPU SDF of an icosphere matches the sphere and brute force", "[sdf][gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  const glm::vec3 centre(0.1f, 1.0f, -0.2f);
  const float radius = 0.5f;
  TriangleMesh mesh = makeIcosphere(centre, radius, 3);
  // Facets lie inside the sphere by at most radius * (1 - cos(half the edge angle)); 3 rounds of
  // splitting shrink the icosahedron's 63.4 degree edges 8 times.
  const float facet = radius * (1.0f - std::cos(0.5f * 63.44f / 8.0f * float(M_PI) / 180.0f));
  for (glm::ivec3 dims : {glm::ivec3(64), glm::ivec3(37, 41, 29)}) {
    CAPTURE(dims.x, dims.y, dims.z);
    GridSpec grid = gridAround(mesh, dims, 0.3f);
    SdfGpuTimings timings;
    ScalarField field = computeSdfGpu(*gpu, mesh, grid, &timings);
    REQUIRE(field.values.size() == grid.sampleCount());
    CHECK(field.grid.dims == grid.dims);
    // clear, band (both on the x-major copy), crossings, +x, -x, copy back, +y, -y, +z, -z,
    // winding, finalize (the propagation's own stage holds no line rounds by default, and an empty
    // stage is not reported)
    CHECK(timings.stages.size() == 12);
    CHECK(timings.xMajorSlabs == 1);
    // Analytic: the polyhedron is within `facet` of the sphere, so its distance is too.
    size_t over = 0;
    for (int k = 0; k < dims.z; ++k)
      for (int j = 0; j < dims.y; ++j)
        for (int i = 0; i < dims.x; ++i) {
          glm::vec3 p = grid.position(i, j, k);
          float sphere = glm::length(p - centre) - radius;
          float error = std::abs(field.at(i, j, k) - sphere) - facet;
          CAPTURE(i, j, k, sphere / grid.voxel, field.at(i, j, k) / grid.voxel);
          REQUIRE(error <= 0.5f * grid.voxel);
          over += error > 0.1f * grid.voxel;
        }
    CHECK(double(over) <= 0.001 * double(grid.sampleCount()));
    checkAgainstBruteForce(mesh, field, 20000, 0.01f);
  }
}

TEST_CASE("GPU SDF of a box matches its analytic signed distance", "[sdf][gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  const glm::vec3 lo(-0.4f, 0.1f, -0.25f), hi(0.35f, 1.3f, 0.3f);
  TriangleMesh mesh = makeBox(lo, hi);
  for (glm::ivec3 dims : {glm::ivec3(64), glm::ivec3(37, 41, 29)}) {
    CAPTURE(dims.x, dims.y, dims.z);
    GridSpec grid = gridAround(mesh, dims, 0.2f);
    ScalarField field = computeSdfGpu(*gpu, mesh, grid);
    size_t over = 0;
    for (int k = 0; k < dims.z; ++k)
      for (int j = 0; j < dims.y; ++j)
        for (int i = 0; i < dims.x; ++i) {
          float exact = boxSignedDistance(grid.position(i, j, k), lo, hi);
          float got = field.at(i, j, k);
          CAPTURE(i, j, k, exact / grid.voxel, got / grid.voxel);
          REQUIRE(std::abs(got - exact) <= 0.5f * grid.voxel);
          if (std::abs(exact) > 1e-3f * grid.voxel)
            REQUIRE((got < 0.0f) == (exact < 0.0f));
          over += std::abs(got - exact) > 0.1f * grid.voxel;
        }
    CHECK(double(over) <= 0.001 * double(grid.sampleCount()));
  }
}

// A grid split into z-slabs (forced by a tiny binding limit) gives the same field as one slab:
// every stage is deterministic (atomicMin, integer sums, sequential lines), so only the slab
// addressing differs.
TEST_CASE("GPU SDF split into z-slabs equals the unsplit field", "[sdf][gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  TriangleMesh mesh = makeIcosphere(glm::vec3(0.0f), 0.4f, 2);
  GridSpec grid = gridAround(mesh, glm::ivec3(37, 41, 29), 0.15f);
  SdfGpuTimings whole, split;
  ScalarField reference = computeSdfGpu(*gpu, mesh, grid, &whole);
  SdfGpuOptions options;
  options.maxBindingBytes = 37 * 41 * 8 * 3 + 16; // 3 layers (+ padding) per slab: 10 slabs
  ScalarField sliced = computeSdfGpu(*gpu, mesh, grid, options, &split);
  CHECK(whole.slabs == 1);
  CHECK(split.slabs == 10);
  CHECK(split.layersPerSlab == 3);
  for (size_t i = 0; i < reference.values.size(); ++i) {
    CAPTURE(i);
    REQUIRE(std::abs(sliced.values[i] - reference.values[i]) <= 1e-6f * grid.voxel);
  }
  checkAgainstBruteForce(mesh, sliced, 5000, 0.01f);
  // Over the stage's slab count the call refuses with the limits named.
  options.maxBindingBytes = 37 * 41 * 8 * 2 + 16; // 15 slabs > 12
  CHECK_THROWS_AS(computeSdfGpu(*gpu, mesh, grid, options), VulkanError);
}

// The x plane sweeps on the x-major copy (the default) read, offer and evaluate exactly what they
// do in the z-slab layout, and the band written into the copy holds what it holds in the z-slab
// layout, so the field is the same bit for bit: with one slab of each layout, with ten of each
// (a tiny binding limit), over two plane rounds (the copy is refreshed each round), after a
// line round (then the band stays in the z-slab layout and is copied), and at a limit where the
// copy would need 13 x-slabs, more than the stage binds, so the sweeps stay in the z-slab layout.
// On the mannequin, at a size that is a multiple of neither the workgroup, nor the sweeps' run, nor
// the copy's run.
TEST_CASE("GPU SDF x sweeps give the same field on the x-major copy", "[sdf][gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  Body body = buildMannequin();
  const glm::ivec3 dims(37, 41, 29);
  GridSpec grid = gridAround(body.mesh, dims, 0.3f);
  const uint64_t planeBytes = uint64_t(dims.y) * dims.z * 8,
                 layerBytes = uint64_t(dims.x) * dims.y * 8;
  struct Case {
    uint64_t maxBindingBytes;
    int lineRounds, planeRounds;
    uint32_t slabs, xMajorSlabs;
  };
  for (const Case& c : {Case{0, 0, 1, 1, 1}, Case{planeBytes * 4 + 16, 0, 1, 10, 10},
                        Case{planeBytes * 4 + 16, 0, 2, 10, 10}, Case{0, 1, 1, 1, 1},
                        Case{layerBytes * 3 + 16, 0, 1, 10, 0}}) {
    CAPTURE(c.maxBindingBytes, c.lineRounds, c.planeRounds);
    SdfGpuOptions zLayout;
    zLayout.xMajorSweeps = false;
    zLayout.lineRounds = c.lineRounds;
    zLayout.planeRounds = c.planeRounds;
    SdfGpuTimings zTimings, timings;
    ScalarField reference = computeSdfGpu(*gpu, body.mesh, grid, zLayout, &zTimings);
    CHECK(zTimings.xMajorSlabs == 0);
    SdfGpuOptions options;
    options.lineRounds = c.lineRounds;
    options.planeRounds = c.planeRounds;
    options.maxBindingBytes = c.maxBindingBytes;
    ScalarField field = computeSdfGpu(*gpu, body.mesh, grid, options, &timings);
    CHECK(timings.slabs == c.slabs);
    CHECK(timings.xMajorSlabs == c.xMajorSlabs);
    REQUIRE(field.values.size() == reference.values.size());
    for (size_t i = 0; i < reference.values.size(); ++i) {
      CAPTURE(i, field.values[i], reference.values[i]);
      REQUIRE(std::bit_cast<uint32_t>(field.values[i]) ==
              std::bit_cast<uint32_t>(reference.values[i]));
    }
  }
}

// A sphere with one facet missing: the rays through the hole see one crossing too few, their
// axis votes "outside", and the generalized winding number settles those nodes.
TEST_CASE("GPU SDF sign survives a small hole", "[sdf][gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  TriangleMesh mesh = makeIcosphere(glm::vec3(0.0f, 0.5f, 0.0f), 0.45f, 2);
  mesh.indices.erase(mesh.indices.begin() + 30, mesh.indices.begin() + 33);
  GridSpec grid = gridAround(mesh, glm::ivec3(40, 40, 40), 0.2f);
  SdfGpuTimings timings;
  ScalarField field = computeSdfGpu(*gpu, mesh, grid, &timings);
  CHECK(timings.fallbackNodes > 0); // the hole splits some votes
  checkAgainstBruteForce(mesh, field, 4000, 1.0f);
}

// 81920 triangles: more than llvmpipe's 65535 loop iterations per invocation, so the winding-
// number fallback must split its sum over threads (a single loop was silently cut short there).
TEST_CASE("GPU SDF of a finely tessellated sphere", "[sdf][gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  TriangleMesh mesh = makeIcosphere(glm::vec3(0.0f, 1.0f, 0.0f), 0.5f, 6);
  GridSpec grid = gridAround(mesh, glm::ivec3(33, 34, 35), 0.1f);
  ScalarField field = computeSdfGpu(*gpu, mesh, grid);
  checkAgainstBruteForce(mesh, field, 300, 0.01f);
  for (int k = 0; k < grid.dims.z; ++k)
    for (int j = 0; j < grid.dims.y; ++j)
      for (int i = 0; i < grid.dims.x; ++i) {
        float sphere = glm::length(grid.position(i, j, k) - glm::vec3(0.0f, 1.0f, 0.0f)) - 0.5f;
        CAPTURE(i, j, k);
        REQUIRE(std::abs(field.at(i, j, k) - sphere) <= 0.5f * grid.voxel);
      }
}

TEST_CASE("GPU SDF refuses bad input like the CPU reference", "[sdf][gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  GridSpec grid;
  grid.dims = glm::ivec3(8);
  grid.voxel = 0.1f;
  TriangleMesh empty;
  CHECK_THROWS_AS(computeSdfGpu(*gpu, empty, grid), InputError);
  TriangleMesh bad = makeBox(glm::vec3(0.0f), glm::vec3(0.5f));
  bad.indices[4] = 99;
  CHECK_THROWS_AS(computeSdfGpu(*gpu, bad, grid), InputError);
  TriangleMesh nan = makeBox(glm::vec3(0.0f), glm::vec3(0.5f));
  nan.positions[2].y = std::nanf("");
  CHECK_THROWS_AS(computeSdfGpu(*gpu, nan, grid), InputError);
}

// A mesh entirely outside the grid still gives distances (seeded from one node), all positive.
TEST_CASE("GPU SDF of a mesh outside the grid is positive everywhere", "[sdf][gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  TriangleMesh mesh = makeBox(glm::vec3(5.0f), glm::vec3(5.5f));
  GridSpec grid;
  grid.dims = glm::ivec3(9, 10, 11);
  grid.voxel = 0.1f;
  ScalarField field = computeSdfGpu(*gpu, mesh, grid);
  for (size_t i = 0; i < field.values.size(); ++i) {
    CAPTURE(i);
    REQUIRE(field.values[i] > 0.0f);
  }
  checkAgainstBruteForce(mesh, field, 990, 0.01f);
}

// The faster schedules: line sweeps only, and coarse to fine forced at a small grid. They keep the
// bound (never below the exact distance, never more than 0.5 voxel above) with more nodes over 0.1
// voxel than the default, so this checks 99% rather than 99.9%.
TEST_CASE("GPU SDF line-sweep schedules stay within half a voxel", "[sdf][gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  TriangleMesh mesh = makeIcosphere(glm::vec3(0.1f, 1.0f, -0.2f), 0.5f, 3);
  GridSpec grid = gridAround(mesh, glm::ivec3(48, 50, 47), 0.3f);
  SdfGpuOptions lines;
  lines.lineRounds = 4;
  lines.planeRounds = 0;
  lines.coarseLevels = 0;
  SdfGpuOptions coarse;
  coarse.coarseLevels = 1;
  for (const SdfGpuOptions& options : {lines, coarse}) {
    CAPTURE(options.lineRounds, options.planeRounds, options.coarseLevels);
    ScalarField field = computeSdfGpu(*gpu, mesh, grid, options);
    checkAgainstBruteForce(mesh, field, 5000, 0.01f, 0.01);
  }
}

// The opt-in refinement: coarse to fine with the coarse-cell upsample instead of refine rounds,
// then the vertex-star walk, everywhere and within a radius. Same bound as the default; the welded
// stars are checked on a mesh whose corners are all split (no shared vertex indices).
TEST_CASE("GPU SDF upsample and vertex-star walk keep the accuracy", "[sdf][gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  TriangleMesh mesh = makeIcosphere(glm::vec3(0.1f, 1.0f, -0.2f), 0.5f, 3);
  TriangleMesh split;
  for (uint32_t index : mesh.indices) {
    split.indices.push_back(uint32_t(split.positions.size()));
    split.positions.push_back(mesh.positions[index]);
  }
  GridSpec grid = gridAround(mesh, glm::ivec3(48, 50, 47), 0.3f);
  SdfGpuOptions walk;
  walk.coarseLevels = 1;
  walk.refineRounds = 0;
  walk.upsample = true;
  walk.walkSteps = 3;
  SdfGpuOptions near = walk;
  near.refineRounds = 1;
  near.walkVoxels = 6.0f;
  for (const TriangleMesh* m : {&mesh, &split})
    for (const SdfGpuOptions& options : {walk, near}) {
      CAPTURE(m->positions.size(), options.refineRounds, options.walkVoxels);
      ScalarField field = computeSdfGpu(*gpu, *m, grid, options);
      checkAgainstBruteForce(*m, field, 5000, 0.01f);
    }
}

// At 128^3 the default schedule goes coarse to fine (one level); it must stay accurate there.
TEST_CASE("GPU SDF default coarse-to-fine schedule at 128^3", "[sdf][gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  TriangleMesh mesh = makeIcosphere(glm::vec3(0.1f, 1.0f, -0.2f), 0.5f, 3);
  GridSpec grid = gridAround(mesh, glm::ivec3(128, 129, 130), 0.3f);
  ScalarField field = computeSdfGpu(*gpu, mesh, grid);
  checkAgainstBruteForce(mesh, field, 3000, 0.01f);
}

// The opt-in jump-flooding schedule: the same bound and accuracy as the default on a sphere and a
// box, and, being a ping-pong of whole passes, the same field whether or not it is split into
// z-slabs.
TEST_CASE("GPU SDF jump flooding keeps the accuracy and is slab-independent", "[sdf][gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  SdfGpuOptions jump;
  jump.jumpFlood = true;
  TriangleMesh sphere = makeIcosphere(glm::vec3(0.1f, 1.0f, -0.2f), 0.5f, 3);
  TriangleMesh box = makeBox(glm::vec3(-0.4f, 0.1f, -0.25f), glm::vec3(0.35f, 1.3f, 0.3f));
  for (const TriangleMesh* mesh : {&sphere, &box})
    for (glm::ivec3 dims : {glm::ivec3(64), glm::ivec3(37, 41, 29)}) {
      CAPTURE(mesh->triangleCount(), dims.x, dims.y, dims.z);
      GridSpec grid = gridAround(*mesh, dims, 0.3f);
      SdfGpuTimings timings;
      ScalarField field = computeSdfGpu(*gpu, *mesh, grid, jump, &timings);
      CHECK(timings.stages.size() == 6);
      checkAgainstBruteForce(*mesh, field, 5000, 0.01f);
    }
  GridSpec grid = gridAround(sphere, glm::ivec3(37, 41, 29), 0.15f);
  ScalarField whole = computeSdfGpu(*gpu, sphere, grid, jump);
  SdfGpuOptions split = jump;
  split.maxBindingBytes = 37 * 41 * 8 * 3 + 16; // 10 slabs
  SdfGpuTimings timings;
  ScalarField sliced = computeSdfGpu(*gpu, sphere, grid, split, &timings);
  CHECK(timings.slabs == 10);
  for (size_t i = 0; i < whole.values.size(); ++i) {
    CAPTURE(i);
    REQUIRE(std::abs(sliced.values[i] - whole.values[i]) <= 1e-6f * grid.voxel);
  }
}
