// Layering (engine/layers.h) and the z-line sign it needs (SdfSign::ViewAxis, engine/sdf.h):
// an open tube's solid exactly; a closed mesh signed as the robust test signs it; and outline
// garments built over earlier ones (over the ground) staying at least half the gap outside every
// garment beneath, where the same pair built on the body alone cuts through (so the property
// can fail).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "axes.h"
#include "design.h"
#include "error.h"
#include "layers.h"
#include "mannequin.h"
#include "outline_garment.h"
#include "primitives.h"
#include "profile.h"
#include "sdf.h"
#include "test_util.h"

using namespace gs;

namespace {

// An open cylinder along y (no caps), radius r, counter-clockwise seen from outside (flip: from
// inside).
TriangleMesh openCylinder(float r, float y0, float y1, int around, int rings, bool flip) {
  TriangleMesh mesh;
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i < around; ++i) {
      float a = 2.0f * std::numbers::pi_v<float> * (float(i) + 0.37f) / float(around);
      mesh.positions.push_back(
          {r * std::cos(a), y0 + (y1 - y0) * float(j) / float(rings), r * std::sin(a)});
    }
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < around; ++i) {
      uint32_t a = uint32_t(j * around + i), b = uint32_t(j * around + (i + 1) % around);
      uint32_t c = a + uint32_t(around), d = b + uint32_t(around);
      // Angle grows from +x toward +z; seen from outside, (a, c, b) winds counter-clockwise.
      uint32_t tri[6] = {a, c, b, b, c, d};
      if (flip) {
        std::swap(tri[1], tri[2]);
        std::swap(tri[4], tri[5]);
      }
      mesh.indices.insert(mesh.indices.end(), tri, tri + 6);
    }
  return mesh;
}

const Body& mannequinBody() {
  static Body body = buildMannequin();
  return body;
}

OutlineSolverOptions solverOptions() {
  OutlineSolverOptions options;
  options.field.voxel = 0.015f;
  return options;
}

OutlineSolver& bodySolver() {
  static OutlineSolver solver(mannequinBody().mesh, solverOptions());
  return solver;
}

OutlineGarmentOptions garmentOptions() {
  OutlineGarmentOptions options;
  options.panel.pixel = 0.004f;
  return options;
}

OutlineGarment build(OutlineSolver& solver, const char* example) {
  Sketch sketch = readSketch(std::string(GS_SOURCE_DIR) + "/examples/" + example + ".json");
  return buildOutlineGarment(solver, sketch, nullptr, garmentOptions(), example);
}

// The lowest signed distance of `upper`'s vertices to `lower`'s solid, on a 3 mm field.
float lowestDistanceTo(const TriangleMesh& lower, const TriangleMesh& upper) {
  return lowestSolidDistance(lower, upper, 0.003f);
}

} // namespace

TEST_CASE("layers: the z-line sign gives an open cylinder's solid exactly", "[layers][sdf]") {
  // The tube runs along y through the grid's middle and ends inside it: nodes within the radius
  // and between the ends are inside; beyond the ends (the open holes) and outside the radius,
  // outside. Either winding gives the same solid.
  const float r = 0.2f, y0 = -0.3f, y1 = 0.3f;
  GridSpec grid{{41, 45, 43}, {-0.41f, -0.45f, -0.42f}, 0.02f};
  for (bool flip : {false, true}) {
    CAPTURE(flip);
    TriangleMesh tube = openCylinder(r, y0, y1, 256, 24, flip);
    SdfOptions options;
    options.sign = SdfSign::ViewAxis;
    ScalarField field = computeSdfCpu(tube, grid, options);
    size_t wrong = 0, inside = 0;
    // The polygon's facets sag inwards by r (1 - cos(pi / 256)) < 0.02 mm; nodes within 0.1 mm
    // of the circle or of an end plane are left out.
    for (int k = 0; k < grid.dims.z; ++k)
      for (int j = 0; j < grid.dims.y; ++j)
        for (int i = 0; i < grid.dims.x; ++i) {
          glm::vec3 p = grid.position(i, j, k);
          float radial = std::sqrt(p.x * p.x + p.z * p.z);
          if (std::abs(radial - r) < 1e-4f || std::abs(p.y - y0) < 1e-4f ||
              std::abs(p.y - y1) < 1e-4f)
            continue;
          bool expected = radial < r && p.y > y0 && p.y < y1;
          bool got = field.at(i, j, k) < 0.0f;
          inside += got;
          if (expected != got) {
            CAPTURE(i, j, k, field.at(i, j, k));
            ++wrong;
          }
        }
    CHECK(wrong == 0);
    CHECK(inside > 1000);
    // The brute-force reference agrees: the same sign, and the distance within the field's
    // accuracy away from the surface (sdf.h: 0.5 voxel at worst).
    for (size_t n = 0; n < field.values.size(); n += 211) {
      glm::ivec3 node(int(n % size_t(grid.dims.x)), int(n / size_t(grid.dims.x)) % grid.dims.y,
                      int(n / (size_t(grid.dims.x) * size_t(grid.dims.y))));
      glm::vec3 p = grid.position(node.x, node.y, node.z);
      float exact = exactGarmentSolidDistance(tube, p);
      CAPTURE(n, exact, field.values[n]);
      REQUIRE(std::abs(exact - field.values[n]) <= 0.5f * grid.voxel);
      if (std::abs(exact) > 1e-4f)
        REQUIRE((exact < 0.0f) == (field.values[n] < 0.0f));
    }
    // The distances are the unsigned ones the robust sign gives.
    ScalarField robust = computeSdfCpu(tube, grid);
    for (size_t n = 0; n < field.values.size(); n += 97)
      REQUIRE(std::abs(field.values[n]) == std::abs(robust.values[n]));
  }
}

TEST_CASE("layers: on a closed body the z-line sign agrees with the robust sign", "[layers][sdf]") {
  // Away from the surface (more than a voxel) every node is signed alike: the mannequin's z lines
  // cross it an even number of times.
  const TriangleMesh& body = mannequinBody().mesh;
  GridSpec grid = makeGridSpec(computeBounds(body), GridOptions{0, 0.02f, 0.05f});
  SdfOptions options;
  options.sign = SdfSign::ViewAxis;
  ScalarField zLines = computeSdfCpu(body, grid, options);
  ScalarField robust = computeSdfCpu(body, grid);
  size_t differ = 0, inside = 0;
  for (size_t n = 0; n < robust.values.size(); ++n) {
    if (std::abs(robust.values[n]) <= grid.voxel)
      continue;
    inside += robust.values[n] < 0.0f;
    differ += (zLines.values[n] < 0.0f) != (robust.values[n] < 0.0f);
  }
  CHECK(inside > 1000);
  CHECK(differ == 0);
}

TEST_CASE("layers: the ground is the body and every garment grown by the gap", "[layers]") {
  // A box body in an open tube: ground = min(box, tube solid - gap) node for node; the mesh is
  // the box's triangles then the tube's, moved out by the gap (away from the tube's axis).
  TriangleMesh box = makeBox({-0.1f, -0.2f, -0.1f}, {0.1f, 0.2f, 0.1f});
  TriangleMesh tube = openCylinder(0.2f, -0.25f, 0.25f, 64, 8, true);
  GridSpec grid{{31, 35, 31}, {-0.3f, -0.35f, -0.3f}, 0.02f};
  ScalarField bodyField = computeSdfCpu(box, grid);
  const float gap = 0.01f;
  Ground ground = buildGround(box, bodyField, {&tube}, LayerOptions{gap, 0});
  ScalarField solid = garmentSolidField(tube, grid);
  for (size_t n = 0; n < bodyField.values.size(); ++n)
    REQUIRE(ground.field.values[n] == std::min(bodyField.values[n], solid.values[n] - gap));
  REQUIRE(ground.mesh.positions.size() == box.positions.size() + tube.positions.size());
  REQUIRE(ground.mesh.indices.size() == box.indices.size() + tube.indices.size());
  for (size_t v = 0; v < tube.positions.size(); ++v) {
    glm::vec3 p = ground.mesh.positions[box.positions.size() + v];
    // Vertex normals of the flat-shaded polygon point radially: the offset vertex is gap out.
    CHECK(std::sqrt(p.x * p.x + p.z * p.z) == Approx(0.2f + gap).margin(1e-4));
  }
  // Bad input is named.
  CHECK_THROWS_WITH(buildGround(box, bodyField, {&tube}, LayerOptions{0.2f, 0}),
                    Catch::Contains("gap"));
  TriangleMesh empty;
  CHECK_THROWS_WITH(buildGround(box, bodyField, {&tube, &empty}, LayerOptions{gap, 0}),
                    Catch::Contains("garment 2"));
}

TEST_CASE("layers: an outline layer over earlier garments never cuts into them", "[layers]") {
  // Pairs from the examples whose upper garment, fitted to the body alone, passes inside the
  // lower one somewhere. Over the ground of the lower one every upper vertex stays at least half
  // the gap outside it.
  struct Pair {
    const char* lower;
    const char* upper;
  };
  const float gap = LayerOptions{}.gap;
  for (Pair pair : {Pair{"dress", "robe"}, Pair{"skirt", "pullover"}}) {
    CAPTURE(pair.lower, pair.upper);
    OutlineGarment lower = build(bodySolver(), pair.lower);
    OutlineGarment alone = build(bodySolver(), pair.upper);
    float cut = lowestDistanceTo(lower.mesh, alone.mesh);
    CAPTURE(cut);
    CHECK(cut < 0.0f); // the test can fail: without layering the upper one cuts in

    Ground ground = buildGround(mannequinBody().mesh, bodySolver().field(), {&lower.mesh}, {});
    OutlineSolver groundSolver(ground.mesh, std::move(ground.field), solverOptions());
    OutlineGarment upper = build(groundSolver, pair.upper);
    float lowest = lowestDistanceTo(lower.mesh, upper.mesh);
    CAPTURE(lowest);
    CHECK(lowest >= 0.5f * gap);
    // And it is still outside the body.
    float bodyLowest = std::numeric_limits<float>::max();
    for (glm::vec3 p : upper.mesh.positions)
      bodyLowest = std::min(bodyLowest, bodySolver().field().sample(p));
    CHECK(bodyLowest >= -0.5f * bodySolver().field().grid.voxel);
  }
}

TEST_CASE("layers: an outline pullover over a profile t-shirt never cuts into it", "[layers]") {
  // The profile t-shirt (a tube along the body axis with sleeves along the arms) is a solid for
  // the z lines as well; the outline pullover fitted to the body alone passes inside it.
  Design design = readDesign(std::string(GS_SOURCE_DIR) + "/examples/profile/t_shirt.json");
  BodyAxes axes = fitAxes(mannequinBody(), "mannequin");
  std::vector<ProfileGarment> shirts =
      buildProfileGarments(bodySolver().field(), axes, design, "t_shirt.json");
  REQUIRE(shirts.size() == 1);
  const TriangleMesh& shirt = shirts[0].mesh;
  OutlineGarment alone = build(bodySolver(), "pullover");
  float cut = lowestDistanceTo(shirt, alone.mesh);
  CAPTURE(cut);
  CHECK(cut < 0.0f);
  Ground ground = buildGround(mannequinBody().mesh, bodySolver().field(), {&shirt}, {});
  OutlineSolver groundSolver(ground.mesh, std::move(ground.field), solverOptions());
  OutlineGarment upper = build(groundSolver, "pullover");
  float lowest = lowestDistanceTo(shirt, upper.mesh);
  CAPTURE(lowest);
  CHECK(lowest >= 0.5f * LayerOptions{}.gap);
}

TEST_CASE("layers: a profile t-shirt over an outline pullover encloses it", "[layers]") {
  // The profile stage takes the pullover's ground as one more term of its min (engine/profile.h,
  // Layers): the t-shirt, tight on the body alone, passes inside the looser pullover; over its
  // ground every t-shirt vertex stays at least half the gap outside it.
  Design design = readDesign(std::string(GS_SOURCE_DIR) + "/examples/profile/t_shirt.json");
  BodyAxes axes = fitAxes(mannequinBody(), "mannequin");
  OutlineGarment pullover = build(bodySolver(), "pullover");
  std::vector<ProfileGarment> alone =
      buildProfileGarments(bodySolver().field(), axes, design, "t_shirt.json");
  REQUIRE(alone.size() == 1);
  float cut = lowestDistanceTo(pullover.mesh, alone[0].mesh);
  CAPTURE(cut);
  CHECK(cut < 0.0f);
  ScalarField solid = garmentSolidField(pullover.mesh, bodySolver().field().grid);
  ScalarField ground = groundField(bodySolver().field(), {&solid}, design.gap);
  for (bool bound : {true, false}) {
    CAPTURE(bound);
    ProfileOptions options;
    options.bound = bound;
    std::vector<ProfileGarment> over = buildProfileGarments(
        bodySolver().field(), axes, design, "t_shirt.json", options, nullptr, &ground);
    REQUIRE(over.size() == 1);
    float lowest = lowestDistanceTo(pullover.mesh, over[0].mesh);
    CAPTURE(lowest);
    CHECK(lowest >= 0.5f * design.gap);
    if (bound)
      continue;
    // The bounded work (with `far` grown to the ground) gives the full evaluation's garment.
    std::vector<ProfileGarment> bounded = buildProfileGarments(
        bodySolver().field(), axes, design, "t_shirt.json", {}, nullptr, &ground);
    CHECK(bounded[0].mesh.positions == over[0].mesh.positions);
    CHECK(bounded[0].mesh.indices == over[0].mesh.indices);
  }
  // A ground on another grid is refused.
  ScalarField small;
  small.grid = GridSpec{{2, 2, 2}, {0.0f, 0.0f, 0.0f}, 0.1f};
  small.values.assign(8, 0.0f);
  CHECK_THROWS_WITH(
      buildProfileGarments(bodySolver().field(), axes, design, "t_shirt.json", {}, nullptr, &small),
      Catch::Contains("not on the body field's grid"));
}
