// Outline inference against a sphere body with an analytic field: breakpoints on the body and
// off it, silhouettes (depth interpolated, distance read) and borders (distance interpolated,
// depth solved) against their exact values; the mirrored back frame.
#include <cmath>
#include <functional>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "infer.h"

using namespace gs;

namespace {

const glm::vec3 kCentre{0.0f, 0.0f, 0.0f};
const float kRadius = 0.2f;
const float kVoxel = 0.01f;

// Sphere distance sampled on a 81 x 61 x 81 grid of 1 cm, centred on the sphere (z nodes at
// multiples of the voxel, so z = 0 is a node layer).
ScalarField sphereField() {
  ScalarField field;
  field.grid.dims = {81, 61, 81};
  field.grid.origin = {-0.4f, -0.3f, -0.4f};
  field.grid.voxel = kVoxel;
  field.values.resize(field.grid.sampleCount());
  for (int k = 0; k < 81; ++k)
    for (int j = 0; j < 61; ++j)
      for (int i = 0; i < 81; ++i)
        field.values[field.grid.index(i, j, k)] =
            glm::length(field.grid.position(i, j, k) - kCentre) - kRadius;
  return field;
}

BodyView sphereView() {
  BodyView view;
  view.grid.width = 81;
  view.grid.height = 61;
  view.grid.pixel = 0.01f;
  view.grid.origin = {-0.4f, -0.3f};
  const size_t n = view.grid.pixelCount();
  view.mask.assign(n, 0);
  view.crossings.assign(n, 0);
  view.front.grid = view.back.grid = view.grid;
  view.front.values.assign(n, NAN);
  view.back.values.assign(n, NAN);
  for (int j = 0; j < view.grid.height; ++j)
    for (int i = 0; i < view.grid.width; ++i) {
      glm::vec2 p = view.grid.centre(i, j);
      float rho2 = p.x * p.x + p.y * p.y;
      if (rho2 >= kRadius * kRadius)
        continue;
      size_t k = view.grid.index(i, j);
      view.mask[k] = 1;
      view.front.values[k] = std::sqrt(kRadius * kRadius - rho2);
      view.back.values[k] = -view.front.values[k];
    }
  return view;
}

ClosedOutline polygonOutline(const std::vector<glm::vec2>& corners, float spacing) {
  ClosedOutline outline;
  for (size_t c = 0; c < corners.size(); ++c) {
    glm::vec2 a = corners[c], b = corners[(c + 1) % corners.size()];
    int steps = std::max(1, int(std::ceil(glm::distance(a, b) / spacing)));
    outline.breakpointIndices.push_back(outline.points.size());
    outline.breakpoints.push_back(BreakpointId(c));
    outline.segments.push_back({SegmentId(c), false});
    for (int k = 0; k < steps; ++k)
      outline.points.push_back(a + (b - a) * (float(k) / float(steps)));
  }
  return outline;
}

} // namespace

TEST_CASE("infer: a band across a sphere: corners, silhouettes and borders match exact values") {
  // Outline x in [-0.3, 0.3], y in [-0.1, 0.1]. Corners are off the sphere: their ray passes
  // closest at z = 0, at distance sqrt(0.1) - 0.2. The top and bottom cross the sphere: borders
  // with that constant d, so z = sqrt((r + d)^2 - x^2 - y^2) = sqrt(0.09 - x^2). The sides are
  // silhouettes: z = 0 (both corners), d = sqrt(0.09 + y^2) - 0.2.
  // Tolerances: trilinear sampling of the sphere errs by about voxel^2 / (8 |p|) (< 0.01 voxel);
  // along the ray the error grows by |p| / z, so 0.05 voxel on z where z > 0.1.
  ScalarField field = sphereField();
  BodyView view = sphereView();
  ClosedOutline outline =
      polygonOutline({{-0.3f, -0.1f}, {0.3f, -0.1f}, {0.3f, 0.1f}, {-0.3f, 0.1f}}, 0.005f);
  std::vector<SegmentClass> classes = classifySegments(outline, view);
  REQUIRE(classes == std::vector<SegmentClass>{SegmentClass::Border, SegmentClass::Silhouette,
                                               SegmentClass::Border, SegmentClass::Silhouette});
  InferredOutline inferred = inferOutline(outline, classes, field, view);
  REQUIRE(inferred.points.size() == outline.points.size());
  const float cornerD = std::sqrt(0.1f) - kRadius;
  for (size_t index : outline.breakpointIndices) {
    CAPTURE(index);
    CHECK(inferred.points[index].w == Approx(cornerD).margin(0.01f * kVoxel));
    CHECK(inferred.points[index].z == Approx(0.0f).margin(0.05f * kVoxel));
  }
  size_t borders = 0, silhouettes = 0;
  for (size_t k = 0; k < outline.points.size(); ++k) {
    glm::vec4 p = inferred.points[k];
    CAPTURE(k, p.x, p.y, p.z, p.w);
    CHECK(p.x == outline.points[k].x);
    CHECK(p.y == outline.points[k].y);
    if (std::abs(std::abs(p.y) - 0.1f) < 1e-6f && std::abs(p.x) < 0.26f) {
      ++borders;
      CHECK(p.w == Approx(cornerD).margin(0.01f * kVoxel));
      CHECK(p.z == Approx(std::sqrt(0.09f - p.x * p.x)).margin(0.05f * kVoxel));
    }
    if (std::abs(std::abs(p.x) - 0.3f) < 1e-6f) {
      ++silhouettes;
      CHECK(p.z == Approx(0.0f).margin(0.05f * kVoxel));
      CHECK(p.w == Approx(std::sqrt(0.09f + p.y * p.y) - kRadius).margin(0.01f * kVoxel));
    }
  }
  CHECK(borders > 150);
  CHECK(silhouettes > 60);
}

TEST_CASE("infer: a breakpoint on the body lies on its front surface with d = 0") {
  ScalarField field = sphereField();
  BodyView view = sphereView();
  ClosedOutline outline = polygonOutline({{0.05f, 0.03f}, {0.3f, -0.1f}, {0.3f, 0.1f}}, 0.005f);
  std::vector<SegmentClass> classes = classifySegments(outline, view);
  InferredOutline inferred = inferOutline(outline, classes, field, view);
  glm::vec4 b = inferred.points[0];
  CHECK(b.w == 0.0f);
  CHECK(b.z == Approx(std::sqrt(0.04f - 0.05f * 0.05f - 0.03f * 0.03f)).margin(0.05f * kVoxel));
  // The mirrored frame finds the back surface: z' = -z_back.
  ScalarField mirrored = mirrorFieldZ(field);
  BodyView mirroredView = mirrorViewZ(view);
  InferredOutline back = inferOutline(outline, classes, mirrored, mirroredView);
  CHECK(back.points[0].z == Approx(b.z).margin(0.05f * kVoxel));
  // Silhouette z runs linearly from the breakpoint to the far corner, d is the field there.
  for (size_t k = 1; k < outline.breakpointIndices[1]; ++k) {
    glm::vec4 p = inferred.points[k];
    if (classes[0] != SegmentClass::Silhouette)
      break;
    CHECK(p.w ==
          Approx(std::max(0.0f, glm::length(glm::vec3(p)) - kRadius)).margin(0.02f * kVoxel));
  }
}

TEST_CASE("infer: the mirrored field samples the field at -z") {
  ScalarField field = sphereField();
  for (float& v : field.values)
    v += 0.001f * float(&v - field.values.data()) / float(field.values.size()); // break symmetry
  ScalarField mirrored = mirrorFieldZ(field);
  for (glm::vec3 p : {glm::vec3(0.1f, 0.02f, 0.13f), glm::vec3(-0.2f, 0.1f, -0.31f)})
    CHECK(mirrored.sample({p.x, p.y, -p.z}) == Approx(field.sample(p)).margin(1e-6f));
}

TEST_CASE("infer: closest approach and level search on rays") {
  ScalarField field = sphereField();
  glm::vec2 zd = closestApproach(field, {0.25f, 0.0f});
  CHECK(zd.x == Approx(0.0f).margin(0.05f * kVoxel));
  CHECK(zd.y == Approx(0.05f).margin(0.01f * kVoxel));
  CHECK(frontDepthAtLevel(field, {0.0f, 0.0f}, 0.1f) == Approx(0.3f).margin(0.02f * kVoxel));
  // A level the ray never reaches gives the closest depth.
  CHECK(frontDepthAtLevel(field, {0.25f, 0.0f}, 0.01f) == Approx(0.0f).margin(0.05f * kVoxel));
}

TEST_CASE("infer: the class count must match the segments") {
  ScalarField field = sphereField();
  BodyView view = sphereView();
  ClosedOutline outline = polygonOutline({{0.05f, 0.03f}, {0.3f, -0.1f}, {0.3f, 0.1f}}, 0.01f);
  std::vector<SegmentClass> classes(2, SegmentClass::Border);
  CHECK_THROWS_WITH(inferOutline(outline, classes, field, view),
                    Catch::Contains("2 classes for 3 segments"));
}
