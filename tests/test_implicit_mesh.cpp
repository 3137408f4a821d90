// The implicit-surface mesher on analytic fields: a sphere (area, volume, vertices on the
// surface), a torus (genus 1), two nearly touching spheres and a field of many small blobs (the
// ambiguous faces), a surface cut by the grid's border, and culled blocks.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <map>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "implicit_mesh.h"
#include "mesh.h"
#include "test_util.h"

using gs::test::signedVolume;

namespace {

constexpr double kPi = 3.14159265358979;

// A field from a lambda; `culled` optionally names a box where it reports "outside" to the
// mesher's block culling.
class LambdaField final : public gs::ImplicitField {
public:
  explicit LambdaField(std::function<float(glm::vec3)> f) : f_(std::move(f)) {}
  bool gatherParts(const gs::Bounds&, std::vector<uint32_t>& parts) const override {
    parts.assign(1, 0u);
    return true;
  }
  float evaluate(glm::vec3 p, const std::vector<uint32_t>&) const override { return f_(p); }

private:
  std::function<float(glm::vec3)> f_;
};

gs::GridSpec cubeGrid(float half, float voxel) {
  gs::GridSpec grid;
  grid.voxel = voxel;
  int n = int(std::ceil(2.0f * half / voxel)) + 1;
  grid.dims = {n, n, n};
  // Offset by a fraction of a voxel so no sample sits on a symmetry plane of the test shapes.
  grid.origin = glm::vec3(-half + 0.137f * voxel);
  return grid;
}

double area(const gs::TriangleMesh& mesh) {
  double total = 0.0;
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    glm::dvec3 a = mesh.positions[mesh.indices[3 * t]], b = mesh.positions[mesh.indices[3 * t + 1]],
               c = mesh.positions[mesh.indices[3 * t + 2]];
    total += 0.5 * glm::length(glm::cross(b - a, c - a));
  }
  return total;
}

// Every vertex's triangles form one fan closed around it (a disc), which is stronger than each
// edge having two triangles: it also rules out two sheets pinched at one vertex.
bool vertexManifold(const gs::TriangleMesh& mesh) {
  std::vector<std::map<uint32_t, uint32_t>> ring(mesh.positions.size()); // b -> c per triangle
  for (size_t t = 0; t < mesh.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = mesh.indices[3 * t + k], b = mesh.indices[3 * t + (k + 1) % 3],
               c = mesh.indices[3 * t + (k + 2) % 3];
      if (!ring[a].emplace(b, c).second)
        return false; // two triangles turn the same way about a: not oriented or not manifold
    }
  for (const auto& fan : ring) {
    if (fan.empty())
      continue;
    uint32_t start = fan.begin()->first, at = start;
    size_t steps = 0;
    do {
      auto next = fan.find(at);
      if (next == fan.end())
        return false; // an open fan: boundary
      at = next->second;
      steps++;
    } while (at != start && steps <= fan.size());
    if (steps != fan.size())
      return false; // several fans meet at this vertex
  }
  return true;
}

void requireClosedManifold(const gs::TriangleMesh& mesh, size_t components) {
  gs::MeshTopology topology = gs::analyzeTopology(mesh);
  CHECK(topology.boundaryEdges == 0);
  CHECK(topology.nonManifoldEdges == 0);
  CHECK(topology.degenerateTriangles == 0);
  CHECK(topology.components == components);
  CHECK(vertexManifold(mesh));
}

} // namespace

TEST_CASE("implicit mesh: sphere") {
  const float r = 0.3f, voxel = 0.02f;
  LambdaField sphere([=](glm::vec3 p) { return glm::length(p) - r; });
  gs::TriangleMesh mesh = gs::meshImplicit(sphere, cubeGrid(0.4f, voxel));
  requireClosedManifold(mesh, 1);
  // Vertices are projected onto the surface; facets are chords, so area and volume fall short
  // by about (edge / r)^2 / 8 relative, well under 1% here.
  float worst = 0.0f;
  for (glm::vec3 p : mesh.positions)
    worst = std::max(worst, std::abs(glm::length(p) - r));
  CHECK(worst < 1e-4f);
  CHECK(signedVolume(mesh) == Approx(4.0 / 3.0 * kPi * r * r * r).epsilon(0.01));
  CHECK(area(mesh) == Approx(4.0 * kPi * r * r).epsilon(0.01));
}

TEST_CASE("implicit mesh: torus has genus 1") {
  const float major = 0.25f, minor = 0.08f;
  LambdaField torus([=](glm::vec3 p) {
    glm::vec2 q(glm::length(glm::vec2(p.x, p.z)) - major, p.y);
    return glm::length(q) - minor;
  });
  gs::TriangleMesh mesh = gs::meshImplicit(torus, cubeGrid(0.4f, 0.015f));
  requireClosedManifold(mesh, 1);
  gs::MeshTopology topology = gs::analyzeTopology(mesh);
  // Euler characteristic V - E + F = 2 - 2g, with E = 3F / 2 for a closed mesh.
  long euler = long(topology.weldedVertices) - long(mesh.triangleCount()) / 2;
  CHECK(euler == 0);
  CHECK(signedVolume(mesh) == Approx(2.0 * kPi * kPi * major * minor * minor).epsilon(0.02));
}

TEST_CASE("implicit mesh: ambiguous faces stay manifold") {
  SECTION("two spheres a fraction of a voxel apart") {
    // Gaps from 0.1 to 0.9 voxels put the saddle of many faces on either side of zero.
    for (float gap : {0.1f, 0.3f, 0.5f, 0.9f}) {
      CAPTURE(gap);
      const float voxel = 0.02f, r = 0.15f, c = r + 0.5f * gap * voxel;
      LambdaField pair([=](glm::vec3 p) {
        return std::min(glm::distance(p, glm::vec3(-c, 0.01f, 0)),
                        glm::distance(p, glm::vec3(c, -0.013f, 0.007f))) -
               r;
      });
      gs::TriangleMesh mesh = gs::meshImplicit(pair, cubeGrid(0.4f, voxel));
      gs::MeshTopology topology = gs::analyzeTopology(mesh);
      CHECK(topology.boundaryEdges == 0);
      CHECK(topology.nonManifoldEdges == 0);
      CHECK(topology.components <= 2);
      CHECK(vertexManifold(mesh));
    }
  }
  SECTION("blobs at the scale of the grid") {
    // A field whose features are about a voxel wide: most ambiguous configurations occur.
    LambdaField noise([](glm::vec3 p) {
      return std::sin(37.0f * p.x + 1.3f) * std::sin(41.0f * p.y + 0.4f) *
                 std::sin(43.0f * p.z + 2.1f) +
             0.3f * std::sin(61.0f * (p.x + p.y - p.z)) - 0.1f;
    });
    gs::TriangleMesh mesh = gs::meshImplicit(noise, cubeGrid(0.2f, 0.02f));
    REQUIRE(mesh.triangleCount() > 1000);
    gs::MeshTopology topology = gs::analyzeTopology(mesh);
    CHECK(topology.boundaryEdges == 0);
    CHECK(topology.nonManifoldEdges == 0);
    CHECK(vertexManifold(mesh));
    CHECK(signedVolume(mesh) > 0.0);
  }
}

TEST_CASE("implicit mesh: a surface leaving the grid is closed at the border") {
  // The half-space y < 0.05 fills most of the grid; its mesh is the grid's box cut at 0.05.
  LambdaField halfSpace([](glm::vec3 p) { return p.y - 0.05f; });
  gs::GridSpec grid = cubeGrid(0.2f, 0.025f);
  gs::TriangleMesh mesh = gs::meshImplicit(halfSpace, grid);
  requireClosedManifold(mesh, 1);
  CHECK(signedVolume(mesh) > 0.0);
}

TEST_CASE("implicit mesh: culled blocks and the Lipschitz skip change nothing") {
  // Reporting empty space as such, and filling blocks far from the surface, must give the same
  // mesh as sampling everything.
  class CulledSphere final : public gs::ImplicitField {
  public:
    bool gatherParts(const gs::Bounds& box, std::vector<uint32_t>& parts) const override {
      parts.assign(1, 0u);
      glm::vec3 nearest = glm::clamp(glm::vec3(0.0f), box.min, box.max);
      return glm::length(nearest) < 0.2f + 1e-3f; // the box may touch the ball
    }
    float evaluate(glm::vec3 p, const std::vector<uint32_t>&) const override {
      return glm::length(p) - 0.2f;
    }
  };
  LambdaField plain([](glm::vec3 p) { return glm::length(p) - 0.2f; });
  gs::GridSpec grid = cubeGrid(0.5f, 0.01f);
  gs::TriangleMesh reference = gs::meshImplicit(plain, grid);
  gs::ImplicitMeshOptions skip;
  skip.lipschitz = 1.0f;
  for (const gs::TriangleMesh& mesh :
       {gs::meshImplicit(CulledSphere(), grid), gs::meshImplicit(plain, grid, skip)}) {
    CHECK(mesh.triangleCount() == reference.triangleCount());
    CHECK(signedVolume(mesh) == Approx(signedVolume(reference)).epsilon(1e-6));
    requireClosedManifold(mesh, 1);
  }
}
