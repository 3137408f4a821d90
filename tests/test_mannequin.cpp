// The built-in mannequin: topology, size, skeleton, symmetry, pose and girths of the default
// body, both presets and the A-pose, and the rejection of each bad parameter.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "error.h"
#include "mannequin.h"
#include "mesh.h"
#include "shared/gs_shared.h"
#include "test_util.h"

using gs::test::signedVolume;

namespace {

using gs::Body;
using gs::MannequinParams;

// Points where the mesh's edges cross the plane y = height (x, z).
std::vector<glm::vec2> sliceAt(const gs::TriangleMesh& mesh, float height) {
  std::vector<glm::vec2> points;
  for (size_t t = 0; t < mesh.triangleCount(); ++t)
    for (int e = 0; e < 3; ++e) {
      glm::vec3 a = mesh.positions[mesh.indices[3 * t + e]];
      glm::vec3 b = mesh.positions[mesh.indices[3 * t + (e + 1) % 3]];
      if ((a.y < height) == (b.y < height))
        continue;
      float s = (height - a.y) / (b.y - a.y);
      points.push_back({a.x + s * (b.x - a.x), a.z + s * (b.z - a.z)});
    }
  return points;
}

// Perimeter of the convex hull, i.e. what a tape measure around the section reads.
float hullPerimeter(std::vector<glm::vec2> p) {
  std::sort(p.begin(), p.end(),
            [](glm::vec2 a, glm::vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  if (p.size() < 3)
    return 0.0f;
  auto cross = [](glm::vec2 o, glm::vec2 a, glm::vec2 b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<glm::vec2> hull;
  for (int pass = 0; pass < 2; ++pass) {
    size_t start = hull.size();
    for (glm::vec2 q : p) {
      while (hull.size() >= start + 2 && cross(hull[hull.size() - 2], hull.back(), q) <= 0.0f)
        hull.pop_back();
      hull.push_back(q);
    }
    hull.pop_back();
    std::reverse(p.begin(), p.end());
  }
  float perimeter = 0.0f;
  for (size_t i = 0; i < hull.size(); ++i)
    perimeter += glm::distance(hull[i], hull[(i + 1) % hull.size()]);
  return perimeter;
}

// Inside test by the parity of a ray's crossings (Moller-Trumbore); the direction is skewed so
// that it meets no edge or vertex of a grid-aligned mesh exactly.
bool inside(const gs::TriangleMesh& mesh, glm::vec3 p) {
  const glm::vec3 dir = glm::normalize(glm::vec3(0.5377f, 0.2831f, 0.7943f));
  int crossings = 0;
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    glm::vec3 a = mesh.positions[mesh.indices[3 * t]], b = mesh.positions[mesh.indices[3 * t + 1]],
              c = mesh.positions[mesh.indices[3 * t + 2]];
    glm::vec3 e1 = b - a, e2 = c - a, h = glm::cross(dir, e2);
    float det = glm::dot(e1, h);
    if (std::abs(det) < 1e-12f)
      continue;
    glm::vec3 s = p - a;
    float u = glm::dot(s, h) / det;
    if (u < 0.0f || u > 1.0f)
      continue;
    glm::vec3 q = glm::cross(s, e1);
    float v = glm::dot(dir, q) / det;
    if (v < 0.0f || u + v > 1.0f)
      continue;
    if (glm::dot(e2, q) / det > 0.0f)
      crossings++;
  }
  return crossings % 2 == 1;
}

float distanceToMesh(const gs::TriangleMesh& mesh, glm::vec3 p) {
  float best = std::numeric_limits<float>::max();
  for (size_t t = 0; t < mesh.triangleCount(); ++t)
    best = std::min(
        best, gs::shared::pointTriangleDistanceSquared(p, mesh.positions[mesh.indices[3 * t]],
                                                       mesh.positions[mesh.indices[3 * t + 1]],
                                                       mesh.positions[mesh.indices[3 * t + 2]]));
  return std::sqrt(best);
}

MannequinParams aPose() {
  MannequinParams params;
  params.pose = gs::MannequinPose::APose;
  return params;
}

// The bodies every invariant is checked on, built once.
const std::map<std::string, std::pair<MannequinParams, Body>>& corpus() {
  static const auto bodies = [] {
    std::map<std::string, std::pair<MannequinParams, Body>> all;
    for (auto [name, params] : {std::pair{std::string("default"), MannequinParams{}},
                                {"female", gs::mannequinPreset("female")},
                                {"male", gs::mannequinPreset("male")},
                                {"a-pose", aPose()}})
      all[name] = {params, gs::buildMannequin(params)};
    return all;
  }();
  return bodies;
}

const gs::Joint& joint(const Body& body, const std::string& name) {
  int index = body.findJoint(name);
  REQUIRE(index >= 0);
  return body.joints[size_t(index)];
}

} // namespace

TEST_CASE("mannequin: closed, manifold, one piece, outward winding") {
  for (const auto& [name, entry] : corpus()) {
    CAPTURE(name);
    const gs::TriangleMesh& mesh = entry.second.mesh;
    gs::MeshTopology topology = gs::analyzeTopology(mesh);
    CHECK(topology.boundaryEdges == 0);
    CHECK(topology.nonManifoldEdges == 0);
    CHECK(topology.components == 1);
    CHECK(topology.degenerateTriangles == 0);
    CHECK(topology.weldedVertices == mesh.positions.size());
    // A person of 1.65-1.78 m and 55-75 kg holds 0.04-0.09 m^3.
    double volume = signedVolume(mesh);
    CHECK(volume > 0.04);
    CHECK(volume < 0.09);
    // The resolution request's triangle budget, loosely.
    CHECK(mesh.triangleCount() > 20000);
    CHECK(mesh.triangleCount() < 100000);
  }
}

TEST_CASE("mannequin: stands on y = 0 and is as tall as asked") {
  for (const auto& [name, entry] : corpus()) {
    CAPTURE(name);
    gs::Bounds bounds = gs::computeBounds(entry.second.mesh);
    CHECK(std::abs(bounds.min.y) < 0.001f);
    CHECK(std::abs(bounds.max.y - entry.first.height) < 0.01f);
    // Feet point +Z: the toes reach further forward than the heels reach back.
    CHECK(bounds.max.z > -bounds.min.z);
  }
}

TEST_CASE("mannequin: skeleton names, parents and joints inside the body") {
  const std::vector<std::string> names = {
      "pelvis",     "spine",   "chest",   "neck",    "head",    "shoulder.L",
      "shoulder.R", "elbow.L", "elbow.R", "wrist.L", "wrist.R", "hip.L",
      "hip.R",      "knee.L",  "knee.R",  "ankle.L", "ankle.R"};
  for (const auto& [name, entry] : corpus()) {
    CAPTURE(name);
    const Body& body = entry.second;
    REQUIRE(body.joints.size() == names.size());
    for (size_t i = 0; i < names.size(); ++i) {
      CAPTURE(names[i]);
      CHECK(body.joints[i].name == names[i]);
      CHECK(body.joints[i].parent < int(i));
      CHECK((i == 0) == (body.joints[i].parent == -1));
      CHECK(inside(body.mesh, body.joints[i].position));
    }
    // L is the character's left, +X, and every .L has its mirror in .R.
    for (const char* side : {"shoulder", "elbow", "wrist", "hip", "knee", "ankle"}) {
      glm::vec3 left = joint(body, std::string(side) + ".L").position;
      glm::vec3 right = joint(body, std::string(side) + ".R").position;
      CHECK(left.x > 0.0f);
      CHECK(glm::distance(left, glm::vec3(-right.x, right.y, right.z)) < 1e-6f);
    }
  }
}

TEST_CASE("mannequin: mirror symmetric in x") {
  for (const auto& [name, entry] : corpus()) {
    CAPTURE(name);
    const gs::TriangleMesh& mesh = entry.second.mesh;
    // Every 97th vertex, mirrored, lies on the surface (the surface, not a vertex, as the
    // grid's samples need not mirror).
    float worst = 0.0f;
    for (size_t i = 0; i < mesh.positions.size(); i += 97) {
      glm::vec3 p = mesh.positions[i];
      worst = std::max(worst, distanceToMesh(mesh, {-p.x, p.y, p.z}));
    }
    CHECK(worst < 0.001f);
  }
}

TEST_CASE("mannequin: T-pose arms are horizontal, A-pose arms 45 degrees down") {
  auto angleBelowHorizontal = [](const Body& body, const char* side) {
    glm::vec3 shoulder = joint(body, std::string("shoulder.") + side).position;
    glm::vec3 wrist = joint(body, std::string("wrist.") + side).position;
    glm::vec3 elbow = joint(body, std::string("elbow.") + side).position;
    // The elbow lies on the straight arm.
    glm::vec3 arm = glm::normalize(wrist - shoulder);
    CHECK(glm::length(glm::cross(arm, elbow - shoulder)) < 1e-4f);
    return std::atan2(shoulder.y - wrist.y, std::abs(wrist.x - shoulder.x)) * 180.0f / 3.14159265f;
  };
  for (const char* side : {"L", "R"}) {
    CHECK(std::abs(angleBelowHorizontal(corpus().at("default").second, side)) < 0.1f);
    CHECK(std::abs(angleBelowHorizontal(corpus().at("male").second, side)) < 0.1f);
    CHECK(std::abs(angleBelowHorizontal(corpus().at("a-pose").second, side) - 45.0f) < 0.1f);
  }
  MannequinParams params = aPose();
  params.armAngleDegrees = 30.0f;
  params.meshResolution = 0.02f; // the skeleton does not depend on it
  CHECK(std::abs(angleBelowHorizontal(gs::buildMannequin(params), "L") - 30.0f) < 0.1f);
}

TEST_CASE("mannequin: arms clear of the torso in T-pose, legs apart below the crotch") {
  for (const char* name : {"default", "female", "male"}) {
    CAPTURE(name);
    const auto& [params, body] = corpus().at(name);
    glm::vec3 shoulder = joint(body, "shoulder.L").position;
    // 8 cm below the shoulder joint the section is the torso alone: nothing reaches out to the
    // shoulder joints' width, where the arms would hang if they were fused to the sides.
    float widest = 0.0f;
    for (glm::vec2 p : sliceAt(body.mesh, shoulder.y - 0.08f))
      widest = std::max(widest, std::abs(p.x));
    CHECK(widest < shoulder.x);
    // 5 cm below the crotch the thighs are two separate sections with a gap between them.
    float crotch = gs::mannequinLandmarks(params).crotchY;
    float innermost = 1.0f;
    for (glm::vec2 p : sliceAt(body.mesh, crotch - 0.05f))
      innermost = std::min(innermost, std::abs(p.x));
    CHECK(innermost > 0.005f);
  }
}

TEST_CASE("mannequin: torso girths match the parameters") {
  for (const char* name : {"default", "female", "male"}) {
    CAPTURE(name);
    const auto& [params, body] = corpus().at(name);
    gs::MannequinLandmarks marks = gs::mannequinLandmarks(params);
    CHECK(marks.crotchY < marks.hipY);
    CHECK(marks.hipY < marks.waistY);
    CHECK(marks.waistY < marks.bustY);
    CHECK(marks.bustY < joint(body, "shoulder.L").position.y);
    CHECK(hullPerimeter(sliceAt(body.mesh, marks.bustY)) == Approx(params.bust).epsilon(0.03));
    CHECK(hullPerimeter(sliceAt(body.mesh, marks.waistY)) == Approx(params.waist).epsilon(0.03));
    CHECK(hullPerimeter(sliceAt(body.mesh, marks.hipY)) == Approx(params.hips).epsilon(0.03));
  }
  // A non-default request is followed too.
  MannequinParams params;
  params.waist = 0.95f;
  params.hips = 1.10f;
  params.meshResolution = 0.012f;
  Body body = gs::buildMannequin(params);
  gs::MannequinLandmarks marks = gs::mannequinLandmarks(params);
  CHECK(hullPerimeter(sliceAt(body.mesh, marks.waistY)) == Approx(0.95f).epsilon(0.03));
  CHECK(hullPerimeter(sliceAt(body.mesh, marks.hipY)) == Approx(1.10f).epsilon(0.03));
}

TEST_CASE("mannequin: presets") {
  MannequinParams female = gs::mannequinPreset("female"), male = gs::mannequinPreset("male");
  CHECK(female.height == Approx(1.65f));
  CHECK(male.height == Approx(1.78f));
  CHECK(male.shoulderWidth > female.shoulderWidth);
  CHECK(female.waist < male.waist);
  CHECK_THROWS_AS(gs::mannequinPreset("child"), gs::InputError);
}

TEST_CASE("mannequin: each bad parameter is rejected by name, value and range") {
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(
      [] {
        MannequinParams p;
        p.waist = 3.5f;
        gs::buildMannequin(p);
      }(),
      "mannequin: waist 3.5 m is outside [0.4, 1.6] m");
  struct Case {
    const char* name;
    void (*set)(MannequinParams&);
    const char* value;
  };
  const Case cases[] = {
      {"height", [](MannequinParams& p) { p.height = 0.5f; }, "0.5"},
      {"height", [](MannequinParams& p) { p.height = std::nanf(""); }, "nan"},
      {"shoulderWidth", [](MannequinParams& p) { p.shoulderWidth = 0.9f; }, "0.9"},
      {"bust", [](MannequinParams& p) { p.bust = 0.1f; }, "0.1"},
      {"waist", [](MannequinParams& p) { p.waist = -1.0f; }, "-1"},
      {"hips", [](MannequinParams& p) { p.hips = 2.5f; }, "2.5"},
      {"armLength", [](MannequinParams& p) { p.armLength = 1.5f; }, "1.5"},
      {"legLength", [](MannequinParams& p) { p.legLength = 0.2f; }, "0.2"},
      {"armAngleDegrees", [](MannequinParams& p) { p.armAngleDegrees = 120.0f; }, "120"},
      {"meshResolution", [](MannequinParams& p) { p.meshResolution = 0.0f; }, "0"},
      {"bustProminence", [](MannequinParams& p) { p.bustProminence = 2.0f; }, "2"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    MannequinParams p;
    c.set(p);
    std::string expected = std::string("mannequin: ") + c.name + " " + c.value;
    CHECK_THROWS_WITH(gs::buildMannequin(p), Contains(expected) && Contains("outside ["));
    CHECK_THROWS_AS(gs::mannequinLandmarks(p), gs::InputError);
  }
}
