// Tension on the GPU (compute/tension_gpu.h) against engine/tension.cpp on the same untensioned
// panels: every shipped example's front panel over the mannequin at 4 and 2.5 mm (a size that
// divides no panel evenly), and the same panels in the z-mirrored frame of a back panel. The
// decisions (bridged pixels, bridge and window counts) must be the CPU's exactly, d and z agree
// within a small fraction of a voxel (z: but for rare pixels where the other path's depth fits
// the pixel's distance as well). Validation on; no message allowed.
#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

#include "body_view.h"
#include "gpu_test_util.h"
#include "infer.h"
#include "mannequin.h"
#include "outline.h"
#include "sketch.h"
#include "solve_depth_gpu.h"
#include "tension.h"
#include "tension_gpu.h"

using namespace gs;

namespace {

struct Result {
  TensionStats stats;
  Image distance, depth;
  std::vector<uint8_t> bridged;
};

Result cpuTension(const ScalarField& field, const BodyView& view, const Panel& panel,
                  const Image& depth, const TensionOptions& options) {
  Result r{{}, panel.distance, depth, {}};
  r.stats = applyTension(field, view, panel.classes, r.distance, r.depth, options, &r.bridged);
  return r;
}

Result gpuTension(gpu::Context& ctx, gpu::TensionGpuSolver& tension,
                  gpu::SolveDepthGpuSolver& depthSolver, const BodyView& view, const Panel& panel,
                  const Image& depth, const TensionOptions& options) {
  const size_t count = panel.grid.pixelCount();
  gpu::Buffer classes =
      ctx.createTexelBuffer(4 * count, gpu::MemoryKind::DeviceLocal, "classes", VK_FORMAT_R32_UINT);
  gpu::Buffer distance =
      ctx.createTexelBuffer(4 * count, gpu::MemoryKind::DeviceLocal, "d", VK_FORMAT_R32_SFLOAT);
  gpu::Buffer z = ctx.createBuffer(4 * count, gpu::MemoryKind::DeviceLocal, "z");
  std::vector<uint32_t> words(panel.classes.begin(), panel.classes.end());
  ctx.upload(classes, words.data(), 4 * count);
  ctx.upload(distance, panel.distance.values.data(), 4 * count);
  ctx.upload(z, depth.values.data(), 4 * count);
  Result r{{}, panel.distance, depth, {}};
  r.stats = tension.apply(panel.grid, view, classes, distance, z, depthSolver, options, r.bridged);
  ctx.readback(distance, r.distance.values.data(), 4 * count);
  ctx.readback(z, r.depth.values.data(), 4 * count);
  return r;
}

// Largest |a - b| over the inside pixels, with the pixel where it is.
float largestDifference(const Panel& panel, const Image& a, const Image& b) {
  float worst = 0.0f;
  for (size_t k = 0; k < a.values.size(); ++k) {
    if (panel.classes[k] == uint8_t(PixelClass::Outside))
      continue;
    CAPTURE(k % size_t(panel.grid.width), k / size_t(panel.grid.width), a.values[k], b.values[k]);
    REQUIRE(std::isfinite(b.values[k]) == std::isfinite(a.values[k]));
    if (std::isfinite(a.values[k]))
      worst = std::max(worst, std::abs(a.values[k] - b.values[k]));
  }
  return worst;
}

} // namespace

TEST_CASE("tension gpu: every example's panel is tensioned as on the CPU") {
  test::GpuTestContext gpu;
  if (!gpu)
    return;
  OutlineSolver& cpu = test::outlineCpuSolver();
  const ScalarField& field = cpu.field();
  const ScalarField mirrored = mirrorFieldZ(field);
  gpu::TensionGpuSolver tension(*gpu), mirroredTension(*gpu);
  tension.setField(field);
  mirroredTension.setField(mirrored);
  gpu::SolveDepthGpuSolver depthSolver(*gpu), mirroredDepthSolver(*gpu);
  depthSolver.setField(field);
  mirroredDepthSolver.setField(mirrored);
  const float voxel = field.grid.voxel;
  const std::vector<std::string> names = test::exampleNames();
  REQUIRE(names.size() >= 8);
  size_t bridgedPanels = 0;
  for (float pixel : {0.004f, 0.0025f}) {
    for (const std::string& name : names) {
      Sketch sketch = readSketch(std::string(GS_SOURCE_DIR) + "/examples/" + name + ".json");
      ClosedOutline outline = closedOutlineOrThrow(replayView(sketch.front, sketch.settings), name);
      PanelOptions options;
      options.pixel = pixel;
      options.tension = false;
      const Panel panel = cpu.solveFront(outline, options, name);
      const BodyView view = renderBodyView(test::mannequin().mesh, panel.grid);
      TensionOptions tensionOptions;
      for (bool back : {false, true}) {
        CAPTURE(name, pixel, back);
        // The back panel's frame: the z-mirrored field and view, negated depths.
        Image depth = panel.depth;
        if (back)
          for (float& z : depth.values)
            z = -z;
        const BodyView frameView = back ? mirrorViewZ(view) : view;
        const Result a =
            cpuTension(back ? mirrored : field, frameView, panel, depth, tensionOptions);
        const Result b = gpuTension(*gpu, back ? mirroredTension : tension,
                                    back ? mirroredDepthSolver : depthSolver, frameView, panel,
                                    depth, tensionOptions);
        CHECK(b.stats.bridges == a.stats.bridges);
        CHECK(b.stats.bridgedPixels == a.stats.bridgedPixels);
        CHECK(b.stats.windowPixels == a.stats.windowPixels);
        CHECK(b.stats.smoothUndone == a.stats.smoothUndone);
        REQUIRE(b.bridged == a.bridged);
        bridgedPanels += a.stats.bridgedPixels > 0;
        const float dd = largestDifference(panel, a.distance, b.distance);
        CAPTURE(dd / voxel);
        CHECK(dd <= 0.02f * voxel);
        // Depths agree within 0.02 voxel, except where the two paths' float rounding picks a
        // different depth on the ray that fits the pixel's distance as well (a knife-edge pixel
        // of the re-solve, e.g. the robe's back at 2.5 mm has one 12 cm apart): there the field
        // at both depths must give the same distance. At most one inside pixel in 10^4.
        const ScalarField& frameField = back ? mirrored : field;
        size_t inside = 0, ambiguous = 0;
        for (size_t k = 0; k < a.depth.values.size(); ++k) {
          if (panel.classes[k] == uint8_t(PixelClass::Outside))
            continue;
          ++inside;
          float za = a.depth.values[k], zb = b.depth.values[k];
          REQUIRE(std::isfinite(za) == std::isfinite(zb));
          if (!std::isfinite(za) || std::abs(za - zb) <= 0.02f * voxel)
            continue;
          glm::vec2 xy = panel.grid.centre(int(k % size_t(panel.grid.width)),
                                           int(k / size_t(panel.grid.width)));
          float da = frameField.sample(glm::vec3(xy, za)),
                db = frameField.sample(glm::vec3(xy, zb));
          CAPTURE(k, za, zb, da, db);
          CHECK(std::abs(da - db) <= 0.02f * voxel);
          ++ambiguous;
        }
        CHECK(ambiguous * 10000 <= inside);
      }
    }
  }
  // The skirt, the trousers and the dress bridge the gap between the legs.
  CHECK(bridgedPanels >= 6);
}
