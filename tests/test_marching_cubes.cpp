// Marching cubes against analytic surfaces and against its own contract: watertight and
// consistently wound on random fields (where any inconsistency of the case table shows), vertices
// on the iso surface, the documented vertex order, undefined samples, and thread-count
// independence.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <utility>

#include <glm/geometric.hpp>

#include "error.h"
#include "marching_cubes.h"
#include "marching_cubes_table.h"

using namespace gs;

namespace {

ScalarField makeField(glm::ivec3 dims, float voxel, glm::vec3 origin,
                      const std::function<float(glm::vec3)>& f) {
  ScalarField field;
  field.grid.dims = dims;
  field.grid.voxel = voxel;
  field.grid.origin = origin;
  field.values.resize(field.grid.sampleCount());
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i)
        field.values[field.grid.index(i, j, k)] = f(field.grid.position(i, j, k));
  return field;
}

// Directed edge counts by vertex index: a closed, consistently wound surface uses each directed
// edge once and its reverse once.
struct EdgeCheck {
  size_t boundary = 0, nonManifold = 0, misoriented = 0;
};

EdgeCheck checkEdges(const TriangleMesh& mesh) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (size_t t = 0; t < mesh.triangleCount(); ++t)
    for (int e = 0; e < 3; ++e)
      ++directed[{mesh.indices[3 * t + e], mesh.indices[3 * t + (e + 1) % 3]}];
  EdgeCheck check;
  for (const auto& [edge, count] : directed) {
    auto reverse = directed.find({edge.second, edge.first});
    int back = reverse == directed.end() ? 0 : reverse->second;
    if (count > 1)
      ++check.nonManifold;
    else if (back == 0)
      ++check.boundary;
    else if (back != 1)
      ++check.misoriented;
  }
  return check;
}

long eulerCharacteristic(const TriangleMesh& mesh) {
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  for (size_t t = 0; t < mesh.triangleCount(); ++t)
    for (int e = 0; e < 3; ++e) {
      uint32_t a = mesh.indices[3 * t + e], b = mesh.indices[3 * t + (e + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}] = 1;
    }
  return long(mesh.positions.size()) - long(edges.size()) + long(mesh.triangleCount());
}

} // namespace

TEST_CASE("the case table closes every case into loops", "[marching_cubes]") {
  CHECK(mc::kCaseTable.triangleCount[0] == 0);
  CHECK(mc::kCaseTable.triangleCount[255] == 0);
  CHECK(mc::kMaxTriangles == 5);
  for (int c = 1; c < 255; ++c) {
    INFO("case " << c);
    // Every crossing edge of the case, and only those, appears in its triangles.
    uint32_t expected = 0;
    for (int e = 0; e < mc::kEdges; ++e) {
      int a = mc::kEdgeLowerCorner[e], b = a | (1 << mc::edgeAxis(e));
      if (((c >> a) & 1) != ((c >> b) & 1))
        expected |= 1u << e;
    }
    CHECK(mc::kCaseTable.edgeMask[c] == expected);
    uint32_t used = 0;
    for (int s = 0; s < 3 * mc::kCaseTable.triangleCount[c]; ++s)
      used |= 1u << mc::kCaseTable.triangles[c][s];
    CHECK(used == expected);
    CHECK(mc::kCaseTable.triangleCount[c] >= 1);
  }
}

TEST_CASE("random fields give watertight, consistently wound meshes", "[marching_cubes]") {
  // Random signs everywhere exercise every case and every pair of neighbouring cases; the border
  // is held above the iso value so the surface is closed.
  std::mt19937 random(7);
  std::uniform_real_distribution<float> value(-1.0f, 1.0f);
  const glm::ivec3 dims(17, 13, 11);
  ScalarField field =
      makeField(dims, 0.1f, glm::vec3(0.0f), [&](glm::vec3) { return value(random); });
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i)
        if (i == 0 || j == 0 || k == 0 || i == dims.x - 1 || j == dims.y - 1 || k == dims.z - 1)
          field.values[field.grid.index(i, j, k)] = 0.5f;
  IsoSurface surface = marchingCubes(field, {.isoValue = 0.0f, .normals = false, .threads = 2});
  REQUIRE(surface.mesh.triangleCount() > 1000);
  EdgeCheck check = checkEdges(surface.mesh);
  CHECK(check.boundary == 0);
  CHECK(check.nonManifold == 0);
  CHECK(check.misoriented == 0);

  // One vertex per sign-changing edge, in (lower node, axis) order.
  std::vector<glm::vec3> expected;
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i)
        for (int axis = 0; axis < 3; ++axis) {
          glm::ivec3 next(i, j, k);
          next[axis] += 1;
          if (next[axis] >= dims[axis])
            continue;
          float a = field.at(i, j, k), b = field.at(next.x, next.y, next.z);
          if ((a < 0.0f) != (b < 0.0f)) {
            glm::vec3 p = field.grid.position(i, j, k);
            p[axis] += (0.0f - a) / (b - a) * field.grid.voxel;
            expected.push_back(p);
          }
        }
  REQUIRE(surface.mesh.positions.size() == expected.size());
  for (size_t v = 0; v < expected.size(); ++v)
    REQUIRE(glm::length(surface.mesh.positions[v] - expected[v]) < 1e-6f);
}

TEST_CASE("a sphere: vertices on it, outward winding and normals, genus 0", "[marching_cubes]") {
  const float radius = 0.37f, voxel = 0.02f;
  const glm::vec3 centre(0.013f, -0.021f, 0.007f);
  ScalarField field = makeField(glm::ivec3(48, 50, 46), voxel, glm::vec3(-0.48f, -0.5f, -0.46f),
                                [&](glm::vec3 p) { return glm::length(p - centre) - radius; });
  IsoSurface surface = marchingCubes(field);
  REQUIRE(surface.mesh.triangleCount() > 5000);
  REQUIRE(surface.normals.size() == surface.mesh.positions.size());
  float worst = 0.0f, worstNormal = 1.0f;
  for (size_t v = 0; v < surface.mesh.positions.size(); ++v) {
    glm::vec3 radial = surface.mesh.positions[v] - centre;
    worst = std::max(worst, std::abs(glm::length(radial) - radius));
    worstNormal = std::min(worstNormal, glm::dot(surface.normals[v], glm::normalize(radial)));
  }
  // Linear interpolation of an exact distance along an edge errs by at most h^2 / (8 r).
  CHECK(worst / voxel < 0.01f);
  CHECK(worstNormal > 0.999f);
  size_t inward = 0;
  for (size_t t = 0; t < surface.mesh.triangleCount(); ++t) {
    glm::vec3 a = surface.mesh.positions[surface.mesh.indices[3 * t]];
    glm::vec3 b = surface.mesh.positions[surface.mesh.indices[3 * t + 1]];
    glm::vec3 c = surface.mesh.positions[surface.mesh.indices[3 * t + 2]];
    if (glm::dot(glm::cross(b - a, c - a), (a + b + c) / 3.0f - centre) <= 0.0f)
      ++inward;
  }
  CHECK(inward == 0);
  EdgeCheck check = checkEdges(surface.mesh);
  CHECK(check.boundary + check.nonManifold + check.misoriented == 0);
  CHECK(eulerCharacteristic(surface.mesh) == 2);
}

TEST_CASE("a torus has genus 1", "[marching_cubes]") {
  const float major = 0.3f, minor = 0.1f;
  ScalarField field = makeField(glm::ivec3(58, 20, 58), 0.015f, glm::vec3(-0.42f, -0.15f, -0.42f),
                                [&](glm::vec3 p) {
                                  float ring = std::sqrt(p.x * p.x + p.z * p.z) - major;
                                  return std::sqrt(ring * ring + p.y * p.y) - minor;
                                });
  IsoSurface surface = marchingCubes(field);
  EdgeCheck check = checkEdges(surface.mesh);
  CHECK(check.boundary + check.nonManifold + check.misoriented == 0);
  CHECK(eulerCharacteristic(surface.mesh) == 0);
}

TEST_CASE("undefined samples make no surface around them", "[marching_cubes]") {
  const float radius = 0.3f, voxel = 0.02f;
  ScalarField field = makeField(glm::ivec3(40, 40, 40), voxel, glm::vec3(-0.4f),
                                [&](glm::vec3 p) { return glm::length(p) - radius; });
  ScalarField cut = field;
  for (int k = 0; k < 40; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i)
        if (field.grid.position(i, j, k).y > 0.1f)
          cut.values[cut.grid.index(i, j, k)] = NAN;
  IsoSurface whole = marchingCubes(field, {.normals = false});
  IsoSurface part = marchingCubes(cut);
  REQUIRE(part.mesh.triangleCount() > 0);
  CHECK(part.mesh.triangleCount() < whole.mesh.triangleCount());
  // Every vertex lies on an edge whose ends are both defined, so at or below the last defined row.
  for (glm::vec3 p : part.mesh.positions)
    REQUIRE(p.y <= 0.1f + 1e-5f);
  for (glm::vec3 n : part.normals)
    REQUIRE(std::abs(glm::length(n) - 1.0f) < 1e-4f);
  // The cut leaves one open rim: boundary edges, but each used once and none twice the same way.
  EdgeCheck check = checkEdges(part.mesh);
  CHECK(check.boundary > 0);
  CHECK(check.nonManifold == 0);
  CHECK(check.misoriented == 0);
  CHECK(eulerCharacteristic(part.mesh) == 1); // a disk
}

TEST_CASE("the output does not depend on the thread count", "[marching_cubes]") {
  ScalarField field =
      makeField(glm::ivec3(61, 47, 33), 0.01f, glm::vec3(-0.3f, -0.23f, -0.16f), [](glm::vec3 p) {
        return std::sin(20.0f * p.x) * std::cos(17.0f * p.y) + std::sin(23.0f * p.z) * 0.7f - 0.1f;
      });
  IsoSurface one = marchingCubes(field, {.threads = 1});
  IsoSurface two = marchingCubes(field, {.threads = 2});
  REQUIRE(one.mesh.triangleCount() > 0);
  CHECK(one.mesh.indices == two.mesh.indices);
  CHECK(one.mesh.positions == two.mesh.positions);
  CHECK(one.normals == two.normals);
}

TEST_CASE("bad fields are refused", "[marching_cubes]") {
  ScalarField flat =
      makeField(glm::ivec3(4, 1, 4), 0.1f, glm::vec3(0.0f), [](glm::vec3) { return 1.0f; });
  CHECK_THROWS_WITH(marchingCubes(flat), Catch::Contains("at least 2 samples"));
  ScalarField short_ =
      makeField(glm::ivec3(4, 4, 4), 0.1f, glm::vec3(0.0f), [](glm::vec3) { return 1.0f; });
  short_.values.pop_back();
  CHECK_THROWS_WITH(marchingCubes(short_), Catch::Contains("63 samples"));
}

TEST_CASE("a node box: the whole grid's mesh when the surface lies inside it, else its part",
          "[marching_cubes]") {
  ScalarField field = makeField(glm::ivec3(40, 37, 35), 0.05f, glm::vec3(-1.0f), [](glm::vec3 p) {
    return glm::length(p - glm::vec3(0.0f, -0.1f, 0.05f)) - 0.5f;
  });
  IsoSurface whole = marchingCubes(field);
  // The sphere spans nodes about 10..30 on each axis: a box around it meshes the same, bit for
  // bit, normals included (they read the whole field).
  MarchingCubesOptions around;
  around.boxMin = glm::ivec3(5, 4, 6);
  around.boxMax = glm::ivec3(34, 33, 32);
  IsoSurface boxed = marchingCubes(field, around);
  CHECK(boxed.mesh.indices == whole.mesh.indices);
  CHECK(boxed.mesh.positions == whole.mesh.positions);
  CHECK(boxed.normals == whole.normals);
  // A box through the sphere keeps exactly the vertices of edges inside it, in the same order.
  MarchingCubesOptions half;
  half.boxMax = glm::ivec3(100, 100, 20); // clamped to the grid on x and y
  IsoSurface part = marchingCubes(field, half);
  std::vector<glm::vec3> expected;
  const float zLimit = field.grid.position(0, 0, 19).z;
  for (const glm::vec3& p : whole.mesh.positions)
    if (p.z <= zLimit)
      expected.push_back(p);
  REQUIRE(part.mesh.triangleCount() > 0);
  CHECK(part.mesh.positions == expected);
  CHECK(part.mesh.triangleCount() < whole.mesh.triangleCount());
  MarchingCubesOptions empty;
  empty.boxMin = glm::ivec3(10, 10, 10);
  empty.boxMax = glm::ivec3(10, 20, 20);
  CHECK(marchingCubes(field, empty).mesh.positions.empty());
}
