// GPU marching cubes against the CPU reference: the same triangles index for index, vertices
// within 1e-5 m, normals within 1e-4, on random fields with undefined samples, a smooth surface
// cut into several z-slabs, grid sizes off the workgroup size, and a field with no surface.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "gpu_test_util.h"
#include "marching_cubes.h"
#include "marching_cubes_gpu.h"

using namespace gs;

namespace {

ScalarField makeField(glm::ivec3 dims, float voxel, glm::vec3 origin) {
  ScalarField field;
  field.grid.dims = dims;
  field.grid.voxel = voxel;
  field.grid.origin = origin;
  field.values.resize(field.grid.sampleCount());
  return field;
}

void requireSame(const IsoSurface& cpu, const IsoSurface& gpu) {
  REQUIRE(gpu.mesh.positions.size() == cpu.mesh.positions.size());
  REQUIRE(gpu.mesh.indices.size() == cpu.mesh.indices.size());
  REQUIRE(gpu.normals.size() == cpu.normals.size());
  CHECK(gpu.mesh.indices == cpu.mesh.indices);
  float worst = 0.0f, worstNormal = 0.0f;
  for (size_t v = 0; v < cpu.mesh.positions.size(); ++v)
    worst = std::max(worst, glm::length(gpu.mesh.positions[v] - cpu.mesh.positions[v]));
  for (size_t v = 0; v < cpu.normals.size(); ++v)
    worstNormal = std::max(worstNormal, glm::length(gpu.normals[v] - cpu.normals[v]));
  CHECK(worst < 1e-5f);
  CHECK(worstNormal < 1e-4f);
}

} // namespace

TEST_CASE("GPU marching cubes matches the CPU on random fields with holes",
          "[marching_cubes_gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  std::mt19937 random(11);
  std::uniform_real_distribution<float> value(-1.0f, 1.0f);
  ScalarField field = makeField(glm::ivec3(37, 29, 23), 0.05f, glm::vec3(-1.0f, 0.2f, 0.3f));
  for (float& v : field.values)
    v = value(random) < -0.9f ? NAN : value(random);
  gpu::MarchingCubesGpu mesher(*gpu);
  for (bool normals : {false, true}) {
    MarchingCubesOptions options{.isoValue = 0.1f, .normals = normals};
    IsoSurface cpu = marchingCubes(field, options);
    REQUIRE(cpu.mesh.triangleCount() > 1000);
    requireSame(cpu, mesher.extract(field, options));
  }
}

TEST_CASE("GPU marching cubes matches the CPU across z-slabs", "[marching_cubes_gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  ScalarField field = makeField(glm::ivec3(70, 66, 41), 0.01f, glm::vec3(-0.35f, -0.33f, -0.2f));
  for (int k = 0; k < 41; ++k)
    for (int j = 0; j < 66; ++j)
      for (int i = 0; i < 70; ++i) {
        glm::vec3 p = field.grid.position(i, j, k);
        field.values[field.grid.index(i, j, k)] =
            glm::length(p * glm::vec3(1.0f, 1.2f, 1.7f)) - 0.25f + 0.02f * std::sin(30.0f * p.x);
      }
  gpu::MarchingCubesGpu mesher(*gpu);
  // Six layers a slab: the 41 layers take seven slabs.
  mesher.setField(field, 6ull * 4 * 70 * 66);
  gpu::MarchingCubesGpuTimings timings;
  IsoSurface result = mesher.extract({}, &timings);
  CHECK(timings.slabs == 7);
  IsoSurface cpu = marchingCubes(field);
  REQUIRE(cpu.mesh.triangleCount() > 1000);
  requireSame(cpu, result);
}

TEST_CASE("GPU marching cubes of a field with no surface is empty", "[marching_cubes_gpu]") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  ScalarField field = makeField(glm::ivec3(5, 3, 2), 0.1f, glm::vec3(0.0f));
  for (float& v : field.values)
    v = 1.0f;
  gpu::MarchingCubesGpu mesher(*gpu);
  IsoSurface result = mesher.extract(field);
  CHECK(result.mesh.positions.empty());
  CHECK(result.mesh.indices.empty());
}

TEST_CASE("GPU marching cubes over a node box matches the CPU's box", "[marching_cubes_gpu]") {
  // A box that cuts through a random surface (so the box matters), off the word and workgroup
  // sizes, in one slab and in several.
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  std::mt19937 random(5);
  std::uniform_real_distribution<float> value(-1.0f, 1.0f);
  ScalarField field = makeField(glm::ivec3(71, 29, 23), 0.05f, glm::vec3(-1.0f, 0.2f, 0.3f));
  for (float& v : field.values)
    v = value(random) < -0.9f ? NAN : value(random);
  MarchingCubesOptions options{.isoValue = 0.1f};
  options.boxMin = glm::ivec3(3, 5, 2);
  options.boxMax = glm::ivec3(66, 27, 21);
  IsoSurface cpu = marchingCubes(field, options);
  REQUIRE(cpu.mesh.triangleCount() > 1000);
  REQUIRE(cpu.mesh.triangleCount() < marchingCubes(field).mesh.triangleCount());
  for (uint64_t maxBytes : {uint64_t(0), uint64_t(4 * 71 * 29 * 5)}) {
    CAPTURE(maxBytes);
    gpu::MarchingCubesGpu mesher(*gpu);
    mesher.setField(field, maxBytes);
    requireSame(cpu, mesher.extract(options));
  }
}
