// Grid layout, trilinear sampling and NRRD round trips.
#include <cmath>
#include <fstream>

#include <catch2/catch.hpp>

#include "error.h"
#include "grid.h"
#include "test_util.h"

using namespace gs;

namespace {

Bounds unitBounds() {
  Bounds b;
  b.extend({0, 0, 0});
  b.extend({1, 2, 0.5f});
  return b;
}

} // namespace

TEST_CASE("grid: resolution counts samples along the longest side and centres the margin") {
  GridOptions options;
  options.resolution = 65;
  options.margin = 0.25f;
  GridSpec g = makeGridSpec(unitBounds(), options);
  CHECK(g.dims.y == 65);
  CHECK(g.voxel == Approx(2.5f / 64.0f));
  // Every axis covers bounds + margin, with equal slack on both sides.
  for (int a = 0; a < 3; ++a) {
    float lo = g.origin[a], hi = g.origin[a] + g.voxel * float(g.dims[a] - 1);
    float bmin = unitBounds().min[a] - 0.25f, bmax = unitBounds().max[a] + 0.25f;
    CHECK(lo <= bmin + 1e-5f);
    CHECK(hi >= bmax - 1e-5f);
    CHECK((bmin - lo) == Approx(hi - bmax).margin(1e-5));
  }
}

TEST_CASE("grid: an explicit voxel overrides the resolution") {
  GridOptions options;
  options.voxel = 0.1f;
  options.margin = 0.0f;
  GridSpec g = makeGridSpec(unitBounds(), options);
  CHECK(g.voxel == 0.1f);
  CHECK(g.dims == glm::ivec3(11, 21, 6));
}

TEST_CASE("grid: bad options are refused with what is wrong") {
  GridOptions options;
  options.resolution = 1;
  CHECK_THROWS_WITH(makeGridSpec(unitBounds(), options), Catch::Contains("resolution 1"));
  options = {};
  options.voxel = -1.0f;
  CHECK_THROWS_WITH(makeGridSpec(unitBounds(), options), Catch::Contains("must be positive"));
  options = {};
  options.voxel = 1e-5f;
  CHECK_THROWS_WITH(makeGridSpec(unitBounds(), options), Catch::Contains("use a larger voxel"));
  CHECK_THROWS_WITH(makeGridSpec(Bounds{}, GridOptions{}), Catch::Contains("no geometry"));
}

TEST_CASE("grid: trilinear sampling reproduces a linear function exactly") {
  // A linear field is reproduced exactly by trilinear interpolation, including at the border.
  ScalarField f;
  f.grid.dims = {5, 7, 3};
  f.grid.origin = {-1.0f, 0.5f, 2.0f};
  f.grid.voxel = 0.25f;
  auto linear = [](glm::vec3 p) { return 2.0f * p.x - 3.0f * p.y + 0.5f * p.z + 1.0f; };
  f.values.resize(f.grid.sampleCount());
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 5; ++i)
        f.values[f.grid.index(i, j, k)] = linear(f.grid.position(i, j, k));
  for (glm::vec3 p : {glm::vec3(-0.9f, 0.6f, 2.1f), glm::vec3(-0.37f, 1.9f, 2.49f),
                      glm::vec3(0.0f, 2.0f, 2.5f), glm::vec3(-1.0f, 0.5f, 2.0f)}) {
    CAPTURE(p.x, p.y, p.z);
    CHECK(f.sample(p) == Approx(linear(p)).margin(1e-5));
  }
  // Outside the grid it clamps to the border.
  CHECK(f.sample({-5.0f, 0.5f, 2.0f}) == Approx(linear({-1.0f, 0.5f, 2.0f})).margin(1e-5));
}

TEST_CASE("grid: NRRD round trip keeps values, origin and spacing") {
  test::TempFolder folder;
  ScalarField f;
  f.grid.dims = {3, 4, 5};
  f.grid.origin = {-0.3f, 0.1f, 0.7f};
  f.grid.voxel = 0.02f;
  for (size_t i = 0; i < f.grid.sampleCount(); ++i)
    f.values.push_back(float(i) * 0.5f - 7.0f);
  std::string path = folder.file("field.nrrd");
  writeNrrd(f, path);
  ScalarField g = readNrrd(path);
  CHECK(g.grid.dims == f.grid.dims);
  CHECK(g.grid.voxel == Approx(f.grid.voxel));
  CHECK(g.grid.origin.x == Approx(f.grid.origin.x));
  CHECK(g.grid.origin.z == Approx(f.grid.origin.z));
  CHECK(g.values == f.values);

  // The header is what ParaView and Slicer need to place the field.
  std::ifstream in(path);
  std::string header((std::istreambuf_iterator<char>(in)), {});
  CHECK_THAT(header, Catch::Contains("space origin: (-0.3"));
  CHECK_THAT(header, Catch::Contains("space directions: (0.0199999996,0,0)") ||
                         Catch::Contains("space directions: (0.02,0,0)"));
  CHECK_THAT(header, Catch::Contains("encoding: raw"));
  CHECK_THAT(header, Catch::Contains("endian: little"));
}

TEST_CASE("grid: a truncated NRRD is refused and names the shortfall") {
  test::TempFolder folder;
  ScalarField f;
  f.grid.dims = {4, 4, 4};
  f.grid.voxel = 1.0f;
  f.values.assign(64, 1.0f);
  std::string path = folder.file("short.nrrd");
  writeNrrd(f, path);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 10);
  CHECK_THROWS_WITH(readNrrd(path), Catch::Contains("truncated"));
  CHECK_THROWS_WITH(readNrrd(folder.file("missing.nrrd")), Catch::Contains("cannot open"));
}

TEST_CASE("grid: writing into a missing folder fails without leaving files") {
  test::TempFolder folder;
  ScalarField f;
  f.grid.dims = {2, 2, 2};
  f.grid.voxel = 1.0f;
  f.values.assign(8, 0.0f);
  CHECK_THROWS_WITH(writeNrrd(f, folder.file("nope/field.nrrd")), Catch::Contains("does not exist"));
  CHECK(std::filesystem::is_empty(folder.path));
}
