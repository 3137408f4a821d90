// The bounded work of profile garments (engine/profile.h, ProfileOptions::bound): evaluating F
// only in the active bricks and marching cubes only over their box gives the full-grid
// evaluation's garments bit for bit (F everywhere, positions, normals, indices, openings) on
// every shipped example on the mannequin (and a one-sleeve and a two-stroke variant), at two voxels
// whose grids are not multiples of the brick; and the bound is a real one (some bricks are
// skipped).
#include <algorithm>
#include <bit>
#include <cstdint>

#include <catch2/catch.hpp>

#include "axes.h"
#include "design.h"
#include "mannequin.h"
#include "marching_cubes.h"
#include "profile.h"
#include "profile_examples.h"
#include "sdf.h"

using namespace gs;

namespace {

using Example = test::ProfileExample;

std::vector<Example> examples() {
  return test::profileExamples();
}

ScalarField mannequinField(const Body& body, const std::vector<Example>& list, float voxel) {
  GridOptions options;
  options.voxel = voxel;
  options.margin = 0.0f;
  for (const Example& e : list)
    options.margin = std::max(options.margin, profileGridMargin(e.design, voxel));
  return computeSdfCpu(body.mesh, makeGridSpec(computeBounds(body.mesh), options));
}

// Bit patterns, so that NaN nodes compare too (both paths write the same NaN).
bool sameBits(const std::vector<float>& a, const std::vector<float>& b, size_t& first) {
  if (a.size() != b.size())
    return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::bit_cast<uint32_t>(a[i]) != std::bit_cast<uint32_t>(b[i])) {
      first = i;
      return false;
    }
  return true;
}

} // namespace

TEST_CASE("bounded profile garments are the full-grid evaluation's, bit for bit",
          "[profile_bounds]") {
  Body body = buildMannequin();
  BodyAxes fitted = fitAxes(body, "mannequin");
  std::vector<Example> list = examples();
  for (float voxel : {0.02f, 0.013f}) {
    ScalarField field = mannequinField(body, list, voxel);
    ProfileOptions full;
    full.bound = false;
    // One bounded solver for all examples, as the viewer regenerates (reused summary, storage).
    ProfileSolver bounded(field);
    std::vector<ProfileGarment> got;
    for (const Example& e : list) {
      CAPTURE(voxel, e.name);
      const BodyAxes& axes = e.design.axes ? *e.design.axes : fitted;
      std::vector<ProfileGarment> want = buildProfileGarments(field, axes, e.design, e.name, full);
      bounded.build(axes, e.design, e.name, got);
      REQUIRE(got.size() == want.size());
      for (size_t g = 0; g < want.size(); ++g) {
        CAPTURE(g);
        size_t node = 0;
        bool same = sameBits(got[g].field.values, want[g].field.values, node);
        CAPTURE(node);
        CHECK(same);
        CHECK(got[g].mesh.positions == want[g].mesh.positions);
        CHECK(got[g].mesh.indices == want[g].mesh.indices);
        CHECK(got[g].normals == want[g].normals);
        CHECK(got[g].openings == want[g].openings);
      }
      // Some bricks are skipped (the robe reaches every side of the grid, so its box is the
      // whole grid), and marching cubes over the box gives the whole grid's mesh.
      ProfileBand band = profileBand(e.design, voxel);
      std::vector<float> prism;
      if (band.anySkirt)
        prism = profileHipPrism(field, axes.body.at(axes.hipT).y, e.name);
      ProfileBounds b =
          profileBounds(summarizeProfileField(field), field.grid, axes, e.design, band, prism, -1);
      REQUIRE(!b.empty());
      CHECK(std::count(b.active.begin(), b.active.end(), uint8_t(1)) <
            std::ptrdiff_t(b.active.size()));
      MarchingCubesOptions boxed;
      boxed.boxMin = b.lo;
      boxed.boxMax = b.hi;
      IsoSurface whole = marchingCubes(want.back().field);
      IsoSurface inBox = marchingCubes(want.back().field, boxed);
      CHECK(inBox.mesh.indices == whole.mesh.indices);
      CHECK(inBox.mesh.positions == whole.mesh.positions);
      CHECK(inBox.normals == whole.normals);
    }
  }
}
