// Profile garments (engine/profile.h) on analytic bodies whose distance fields are exact: a
// sphere, a capsule torso with capsule arms, and a capsule torso on two capsule legs. Tolerances
// are in voxels of the marching-cubes grid.
#include <algorithm>
#include <cmath>
#include <functional>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "profile.h"

using namespace gs;

namespace {

constexpr float kVoxel = 0.02f;

float capsule(glm::vec3 p, glm::vec3 a, glm::vec3 b, float r) {
  glm::vec3 ab = b - a;
  float s = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0f, 1.0f);
  return glm::length(p - (a + s * ab)) - r;
}

ScalarField analyticField(const std::function<float(glm::vec3)>& sdf, glm::vec3 lo, glm::vec3 hi) {
  ScalarField f;
  f.grid.voxel = kVoxel;
  f.grid.origin = lo;
  f.grid.dims = glm::ivec3(glm::ceil((hi - lo) / kVoxel)) + 1;
  f.values.resize(f.grid.sampleCount());
  for (int k = 0; k < f.grid.dims.z; ++k)
    for (int j = 0; j < f.grid.dims.y; ++j)
      for (int i = 0; i < f.grid.dims.x; ++i)
        f.values[f.grid.index(i, j, k)] = sdf(f.grid.position(i, j, k));
  return f;
}

GarmentDesign garment(const std::string& name, std::vector<ProfileStroke> body,
                      std::vector<ProfileStroke> arms = {}) {
  GarmentDesign g;
  g.name = name;
  g.strokes[0] = std::move(body);
  g.strokes[1] = arms;
  g.strokes[2] = arms;
  return g;
}

ProfileStroke constant(float t0, float t1, float d) {
  return {{t0, d}, {t1, d}};
}

// Sphere of radius 0.3 at (0, 0.5, 0); body axis y = 0.2 to 0.8 through its centre.
const glm::vec3 kCentre{0.0f, 0.5f, 0.0f};
constexpr float kRadius = 0.3f;
float sphere(glm::vec3 p) {
  return glm::length(p - kCentre) - kRadius;
}
BodyAxes sphereAxes() {
  BodyAxes axes;
  axes.body = {{0.0f, 0.2f, 0.0f}, {0.0f, 0.8f, 0.0f}};
  axes.source = "test";
  return axes;
}

// Torso capsule (radius 0.1) on the y axis with horizontal capsule arms at y = 1.0 whose
// shoulder joints, as on a human body, lie outside the torso's column.
float torsoWithArms(glm::vec3 p) {
  float torso = capsule(p, {0, 0.25f, 0}, {0, 1.15f, 0}, 0.1f);
  float left = capsule(p, {0.05f, 1.0f, 0}, {0.6f, 1.0f, 0}, 0.04f);
  float right = capsule(p, {-0.05f, 1.0f, 0}, {-0.6f, 1.0f, 0}, 0.04f);
  return std::min(torso, std::min(left, right));
}
BodyAxes torsoAxes() {
  BodyAxes axes;
  axes.body = {{0.0f, 0.13f, 0.0f}, {0.0f, 1.27f, 0.0f}};
  axes.arms[0] = Axis{{0.13f, 1.0f, 0.0f}, {0.64f, 1.0f, 0.0f}};
  axes.arms[1] = Axis{{-0.13f, 1.0f, 0.0f}, {-0.64f, 1.0f, 0.0f}};
  axes.source = "test";
  return axes;
}

} // namespace

TEST_CASE("constant-distance stroke on a sphere: every vertex at the distance, openings planar") {
  ScalarField field =
      analyticField(sphere, glm::vec3(-0.5f, 0.0f, -0.5f), glm::vec3(0.5f, 1.0f, 0.5f));
  Design design;
  design.garments.push_back(garment("band", {constant(0.2f, 0.8f, 0.05f)}));
  std::vector<ProfileGarment> out = buildProfileGarments(field, sphereAxes(), design, "test");
  REQUIRE(out.size() == 1);
  const ProfileGarment& g = out[0];
  REQUIRE(g.mesh.triangleCount() > 500);
  for (glm::vec3 p : g.mesh.positions) {
    CAPTURE(p.x, p.y, p.z);
    REQUIRE(std::abs(sphere(p) - 0.05f) <= 0.1f * kVoxel);
  }
  MeshTopology topology = analyzeTopology(g.mesh);
  CHECK(topology.nonManifoldEdges == 0);
  CHECK(topology.components == 1);
  // Two openings, each on the plane of its range end: y = 0.2 + 0.6 t.
  auto loops = boundaryLoops(g.mesh);
  REQUIRE(loops.size() == 2);
  REQUIRE(g.openings == 2);
  for (const auto& loop : loops) {
    REQUIRE(loop.size() > 20);
    float y0 = g.mesh.positions[loop[0]].y;
    float expected = y0 < 0.5f ? 0.2f + 0.6f * 0.2f : 0.2f + 0.6f * 0.8f;
    for (uint32_t v : loop) {
      CAPTURE(v, expected);
      REQUIRE(std::abs(g.mesh.positions[v].y - expected) <= 1e-4f * kVoxel + 1e-6f);
    }
  }
  // Normals from the field's gradient point away from the sphere.
  for (size_t v = 0; v < g.normals.size(); ++v)
    REQUIRE(glm::dot(g.normals[v], glm::normalize(g.mesh.positions[v] - kCentre)) > 0.95f);
}

TEST_CASE("a stroke covering no part of the grid's body makes no surface and is refused") {
  ScalarField field =
      analyticField(sphere, glm::vec3(-0.5f, 0.0f, -0.5f), glm::vec3(0.5f, 1.0f, 0.5f));
  Design design;
  design.garments.push_back(garment("far", {constant(0.2f, 0.8f, 0.45f)}));
  try {
    buildProfileGarments(field, sphereAxes(), design, "d.json");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("d.json: garment 0 'far' makes no surface") == 0);
  }
}

TEST_CASE("sleeved and sleeveless garments on a torso with arms") {
  ScalarField field =
      analyticField(torsoWithArms, glm::vec3(-0.8f, 0.0f, -0.3f), glm::vec3(0.8f, 1.4f, 0.3f));
  constexpr float d = 0.02f;
  // The neckline (t = 0.868, y = 1.12) passes above the armholes (arm top + d = 1.06).
  constexpr float neck = 0.868f;
  SECTION("sleeveless: no tube along the arm, armholes cut") {
    Design design;
    design.garments.push_back(garment("vest", {constant(0.3f, neck, d)}));
    auto out = buildProfileGarments(field, torsoAxes(), design, "test");
    float maxX = 0.0f;
    for (glm::vec3 p : out[0].mesh.positions)
      maxX = std::max(maxX, std::abs(p.x));
    // The torso's surface reaches |x| = 0.12 (the armhole's rim a little more); an arm tube
    // would reach 0.6.
    CHECK(maxX < 0.2f);
    CHECK(out[0].openings == 4); // hem, neck, two armholes
    CHECK(analyzeTopology(out[0].mesh).nonManifoldEdges == 0);
  }
  SECTION("sleeved with one distance everywhere: one surface, every vertex at the distance") {
    Design design;
    design.garments.push_back(
        garment("shirt", {constant(0.3f, neck, d)}, {constant(0.0f, 0.7f, d)}));
    auto out = buildProfileGarments(field, torsoAxes(), design, "test");
    const ProfileGarment& g = out[0];
    float maxX = 0.0f;
    size_t within = 0;
    for (glm::vec3 p : g.mesh.positions) {
      maxX = std::max(maxX, std::abs(p.x));
      CAPTURE(p.x, p.y, p.z);
      // The union's field has a crease in the armpit, where linear interpolation along a grid
      // edge that crosses it is off by more than elsewhere; everywhere else 0.1 voxel holds.
      REQUIRE(std::abs(torsoWithArms(p) - d) <= 0.2f * kVoxel);
      within += std::abs(torsoWithArms(p) - d) <= 0.1f * kVoxel;
    }
    CHECK(double(within) >= 0.99 * double(g.mesh.positions.size()));
    // Cuffs at t = 0.7 of the arm axes: |x| = 0.13 + 0.7 * 0.51.
    CHECK(std::abs(maxX - (0.13f + 0.7f * 0.51f)) < 1e-4f);
    CHECK(g.openings == 4); // hem, neck, two cuffs: the sleeves join the torso with no hole
    MeshTopology topology = analyzeTopology(g.mesh);
    CHECK(topology.nonManifoldEdges == 0);
    CHECK(topology.components == 1);
  }
  SECTION("a tighter sleeve blends into a loose torso without a gap") {
    Design design;
    design.garments.push_back(
        garment("shirt", {constant(0.3f, neck, 0.05f)}, {constant(0.0f, 0.7f, 0.01f)}));
    auto out = buildProfileGarments(field, torsoAxes(), design, "test");
    CHECK(out[0].openings == 4);
    CHECK(analyzeTopology(out[0].mesh).components == 1);
    CHECK(analyzeTopology(out[0].mesh).nonManifoldEdges == 0);
  }
  SECTION("arm strokes on a body without arm axes are refused") {
    BodyAxes axes = torsoAxes();
    axes.arms[0].reset();
    axes.arms[1].reset();
    Design design;
    design.garments.push_back(
        garment("shirt", {constant(0.3f, neck, d)}, {constant(0.0f, 0.7f, d)}));
    try {
      buildProfileGarments(field, axes, design, "d.json");
      FAIL("no error");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find("d.json: garment 0 'shirt' has arm strokes, but the body "
                                       "has no arm axes") == 0);
    }
  }
}

namespace {

// Torso on two legs 4 cm apart; the legs part below y = 0.8.
float torsoOnLegs(glm::vec3 p) {
  float torso = capsule(p, {0, 0.95f, 0}, {0, 1.35f, 0}, 0.15f);
  float left = capsule(p, {0.1f, 0.1f, 0}, {0.1f, 0.95f, 0}, 0.06f);
  float right = capsule(p, {-0.1f, 0.1f, 0}, {-0.1f, 0.95f, 0}, 0.06f);
  return std::min(torso, std::min(left, right));
}

// Points where the mesh's edges cross the plane y = h.
std::vector<glm::vec2> section(const TriangleMesh& mesh, float h) {
  std::vector<glm::vec2> points;
  for (size_t t = 0; t < mesh.indices.size(); t += 3)
    for (int e = 0; e < 3; ++e) {
      glm::vec3 a = mesh.positions[mesh.indices[t + e]];
      glm::vec3 b = mesh.positions[mesh.indices[t + (e + 1) % 3]];
      if ((a.y < h) != (b.y < h)) {
        float s = (h - a.y) / (b.y - a.y);
        points.emplace_back(a.x + s * (b.x - a.x), a.z + s * (b.z - a.z));
      }
    }
  return points;
}

// Largest distance of a section point inside the section's convex hull from the hull's boundary
// (0 for a convex section).
float concavity(std::vector<glm::vec2> points) {
  std::vector<glm::vec2> sorted = points;
  std::sort(sorted.begin(), sorted.end(),
            [](glm::vec2 a, glm::vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  auto cross = [](glm::vec2 o, glm::vec2 a, glm::vec2 b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<glm::vec2> hull(2 * sorted.size());
  size_t k = 0;
  for (size_t i = 0; i < sorted.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], sorted[i]) <= 0.0f)
      --k;
    hull[k++] = sorted[i];
  }
  for (size_t i = sorted.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], sorted[i]) <= 0.0f)
      --k;
    hull[k++] = sorted[i];
  }
  hull.resize(k - 1);
  float worst = 0.0f;
  for (glm::vec2 q : points) {
    float best = 1e9f;
    for (size_t i = 0, j = hull.size() - 1; i < hull.size(); j = i++) {
      glm::vec2 e = hull[i] - hull[j], w = q - hull[j];
      float s = std::clamp(glm::dot(w, e) / glm::dot(e, e), 0.0f, 1.0f);
      best = std::min(best, glm::length(w - s * e));
    }
    worst = std::max(worst, best);
  }
  return worst;
}

} // namespace

TEST_CASE("skirt mode: sections below the hips are convex; pants mode follows the legs") {
  ScalarField field =
      analyticField(torsoOnLegs, glm::vec3(-0.4f, -0.1f, -0.35f), glm::vec3(0.4f, 1.6f, 0.35f));
  BodyAxes axes;
  axes.body = {{0.0f, 0.04f, 0.0f}, {0.0f, 1.5f, 0.0f}};
  axes.hipT = (0.95f - 0.04f) / 1.46f;
  axes.source = "test";
  for (LowerMode mode : {LowerMode::Skirt, LowerMode::Pants}) {
    Design design;
    design.garments.push_back(garment("lower", {constant(0.2f, 0.8f, 0.02f)}));
    design.garments[0].mode = mode;
    auto out = buildProfileGarments(field, axes, design, "test");
    for (float h : {0.4f, 0.55f, 0.7f, 0.8f}) {
      std::vector<glm::vec2> points = section(out[0].mesh, h);
      REQUIRE(points.size() > 10);
      CAPTURE(h);
      if (mode == LowerMode::Skirt)
        CHECK(concavity(points) < 0.1f * kVoxel);
      else if (h < 0.75f)
        CHECK(concavity(points) > 0.05f); // the gap between the legs
    }
    CHECK(out[0].openings == (mode == LowerMode::Skirt ? 2u : 3u));
  }
}

TEST_CASE("layers: an outer garment stays outside the inner one by the gap") {
  ScalarField field =
      analyticField(sphere, glm::vec3(-0.5f, 0.0f, -0.5f), glm::vec3(0.5f, 1.0f, 0.5f));
  Design design;
  design.gap = 0.003f;
  // The outer garment's own stroke (0.02) is inside the inner one (0.04 to 0.05): it must be
  // pushed out where they overlap, and follow its own stroke where they do not.
  design.garments.push_back(garment("inner", {{{0.3f, 0.04f}, {0.7f, 0.05f}}}));
  design.garments.push_back(garment("outer", {constant(0.15f, 0.85f, 0.02f)}));
  auto out = buildProfileGarments(field, sphereAxes(), design, "test");
  REQUIRE(out.size() == 2);
  for (glm::vec3 p : out[1].mesh.positions) {
    float t = (p.y - 0.2f) / 0.6f;
    float innerD = 0.04f + (std::clamp(t, 0.3f, 0.7f) - 0.3f) / 0.4f * 0.01f;
    CAPTURE(p.x, p.y, p.z, t);
    if (t >= 0.3f && t <= 0.7f)
      REQUIRE(sphere(p) - innerD >= design.gap - 0.5f * kVoxel);
    REQUIRE(sphere(p) >= 0.02f - 0.1f * kVoxel);
  }
}

TEST_CASE("region assignment: torso, sleeve, and a continuous blend across the armhole") {
  GarmentDesign shirt =
      garment("shirt", {constant(0.3f, 0.868f, 0.05f)}, {constant(0.0f, 0.7f, 0.01f)});
  BodyAxes axes = torsoAxes();
  ProfileSample sleeve = sampleProfile(shirt, axes, {0.4f, 1.0f, 0.05f}, kVoxel);
  CHECK(sleeve.region == 1);
  CHECK(sleeve.threshold == 0.01f);
  ProfileSample right = sampleProfile(shirt, axes, {-0.4f, 1.0f, 0.05f}, kVoxel);
  CHECK(right.region == 2);
  ProfileSample torso = sampleProfile(shirt, axes, {0.0f, 0.6f, 0.12f}, kVoxel);
  CHECK(torso.region == 0);
  CHECK(torso.threshold == 0.05f);
  CHECK(torso.clip < 0.0f);
  // On the shoulder plane (g = 0) the blend is half way.
  CHECK(std::abs(sampleProfile(shirt, axes, {0.13f, 1.0f, 0.15f}, kVoxel).threshold - 0.03f) <
        1e-6f);
  // Walking across the boundary in 1 mm steps the threshold never jumps: its slope is at most
  // 1.5 (smoothstep's) times the difference over the blend's width.
  float last = sampleProfile(shirt, axes, {0.05f, 1.0f, 0.15f}, kVoxel).threshold;
  for (float x = 0.051f; x <= 0.25f; x += 0.001f) {
    float now = sampleProfile(shirt, axes, {x, 1.0f, 0.15f}, kVoxel).threshold;
    CAPTURE(x);
    REQUIRE(std::abs(now - last) <= 1.5f * 0.04f / (2.0f * 0.03f) * 0.001f + 1e-6f);
    last = now;
  }
  // Beyond the cuff: no threshold once past the clip margin, and the clip value is the distance
  // past the cuff's plane.
  ProfileSample hand = sampleProfile(shirt, axes, {0.13f + 0.9f * 0.51f, 1.0f, 0.0f}, kVoxel);
  CHECK(std::isnan(hand.threshold));
  CHECK(std::abs(hand.clip - 0.2f * 0.51f) < 1e-5f);
}
