// garmentsketch outline: a garment from an outline sketch (Turquin, Cani, Hughes, SBIM 2004),
// front and back panels stitched along the silhouettes, exported as glTF (and OBJ, PNG). The GPU
// path (compute/outline_gpu.h) computes the field on the device and chains propagation and the
// depth solve there; the choice of path is chooseComputePath's (cli/commands.h). With --over the
// garment is fitted to the ground of earlier garments (engine/layers.h) instead of the body.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>

#include "body_report.h"
#include "commands.h"
#include "error.h"
#include "file_util.h"
#include "layers.h"
#include "limits.h"
#include "outline_garment.h"
#include "outline_gpu.h"
#include "vk_context.h"

namespace gs::cli {

namespace {

// The panels' pixel grids cover the outline (bounded here by every stroke point) and the body
// view covers the body. Peak memory grew by about 1000 bytes for each pixel of the outline's box
// (measured with the skirt at pixel 2 and 1.3 mm, voxel 30 mm: the stages' arrays and the mesh
// they make), and the body view keeps 11 bytes a pixel (engine/body_view.h) over the body's
// box. outlinePixelGrid refuses more than PanelOptions::maxPixels; that is checked here too, so
// that no limit is hit after the field has been computed.
constexpr double kOutlineBytesPerPixel = 1024.0;
constexpr double kBodyViewBytesPerPixel = 16.0;

void checkOutlinePixels(const Sketch& sketch, const Sketch* back, const Bounds& body,
                        const PanelOptions& panel) {
  // Stroke bounds (the outline's grid, which maxPixels limits) and their union with the body
  // (every grid the panel keeps, for the memory estimate).
  double lo[2] = {1e30, 1e30}, hi[2] = {-1e30, -1e30};
  auto add = [&](const SketchView& view) {
    for (const Polyline2& stroke : view.strokes)
      for (glm::vec2 p : stroke)
        for (int a = 0; a < 2; ++a) {
          lo[a] = std::min(lo[a], double(p[a]));
          hi[a] = std::max(hi[a], double(p[a]));
        }
  };
  for (const Sketch* s : {&sketch, back}) {
    if (!s)
      continue;
    add(s->front);
    if (s->back)
      add(*s->back);
  }
  if (lo[0] > hi[0])
    return; // no strokes: the sketch reader refuses that
  double pixel = panel.pixel, margin = 2.0 * panel.marginPixels + 3.0;
  double width = (hi[0] - lo[0]) / pixel + margin, height = (hi[1] - lo[1]) / pixel + margin;
  checkPixelsFit("sketch plane", width, height, pixel, kOutlineBytesPerPixel, availableHostBytes(),
                 panel.maxPixels);
  for (int a = 0; a < 2; ++a) {
    lo[a] = std::min(lo[a], double(body.min[a]));
    hi[a] = std::max(hi[a], double(body.max[a]));
  }
  width = (hi[0] - lo[0]) / pixel + margin, height = (hi[1] - lo[1]) / pixel + margin;
  checkPixelsFit("body view", width, height, pixel, kBodyViewBytesPerPixel, availableHostBytes(),
                 0);
}

} // namespace

int runOutline(const std::vector<std::string>& argv) {
  CommandSpec spec{"outline",
                   "Builds a garment from an outline sketch drawn over the body's front view "
                   "(docs/sketch-format.md): front and back panels, stitched along the "
                   "silhouettes, written as glTF with a PBR material.",
                   {{"--sketch", "FILE.json", "the sketch; required"},
                    {"--back", "FILE.json", "a back-view sketch (its back view, else its front)"},
                    bodyOption(),
                    {"--pixel", "M", "pixel size of the sketch plane, metres (default 0.002)"},
                    {"--voxel", "M", "voxel of the body's distance field, metres (default 0.01)"},
                    {"--front-only", "", "only the front panel, as in the paper"},
                    {"--no-tension", "", "skip the tension step between limbs"},
                    {"--over", "GARMENT.glb",
                     "an earlier garment (glTF or OBJ, e.g. an outline or profile output) that "
                     "the new one is fitted over, at least --gap outside it; repeatable",
                     true},
                    {"--gap", "M", "with --over: metres between the layers (default 0.003)"},
                    {"--with-body", "", "also write the body into the glTF"},
                    {"--out", "GARMENT.glb", "output glTF (.glb or .gltf); required"},
                    {"--obj", "GARMENT.obj", "also write OBJ"},
                    {"--png", "PREVIEW.png", "also write a shaded front and side view"}}};
  for (auto& o : pathOptions())
    spec.options.push_back(o);
  Args args(spec, argv);
  if (args.helpRequested()) {
    std::fputs(helpText(spec).c_str(), stdout);
    return 0;
  }
  auto sketchFile = args.value("--sketch");
  auto out = args.value("--out");
  if (!sketchFile)
    throw UsageError("outline: --sketch FILE.json is required");
  if (!out)
    throw UsageError("outline: --out GARMENT.glb is required");
  std::vector<std::string> overFiles = args.values("--over");
  if (args.value("--gap") && overFiles.empty())
    throw UsageError("outline: --gap needs --over GARMENT.glb");
  std::vector<std::string> inputs = {*sketchFile, args.valueOr("--back", ""),
                                     args.valueOr("--body", "")};
  inputs.insert(inputs.end(), overFiles.begin(), overFiles.end());
  checkOutputPaths({*out, args.valueOr("--obj", ""), args.valueOr("--png", "")}, inputs);
  checkGarmentOutputs(args, *out);
  Sketch sketch = readSketch(*sketchFile);
  std::optional<Sketch> backSketch;
  if (auto back = args.value("--back"))
    backSketch = readSketch(*back);
  Body body = loadBodyOrMannequin(args);
  LayerOptions layerOptions;
  layerOptions.gap = args.floatValue("--gap", 0.0f, 0.05f).value_or(layerOptions.gap);
  // The garments beneath, each file's meshes merged (loadBody names the file in every fault).
  std::vector<TriangleMesh> beneath;
  for (const std::string& file : overFiles)
    beneath.push_back(loadBody(file).mesh);
  std::vector<const TriangleMesh*> beneathMeshes;
  for (const TriangleMesh& mesh : beneath)
    beneathMeshes.push_back(&mesh);
  // The body's field becomes the ground's: the body and every garment beneath grown by the gap.
  auto groundOf = [&](const ScalarField& bodyField) {
    auto start = std::chrono::steady_clock::now();
    Ground ground = buildGround(body.mesh, bodyField, beneathMeshes, layerOptions);
    std::printf("over %zu garment%s (%s triangles), %.1f mm gap: ground built in %.0f ms\n",
                beneath.size(), beneath.size() == 1 ? "" : "s",
                withThousands(ground.mesh.triangleCount() - body.mesh.triangleCount()).c_str(),
                double(layerOptions.gap) * 1000.0,
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count());
    return ground;
  };

  OutlineSolverOptions solverOptions;
  solverOptions.field.voxel = args.floatValue("--voxel", 1e-6f, 0.1f).value_or(0.01f);
  OutlineGarmentOptions options;
  options.panel.pixel = args.floatValue("--pixel", 1e-7f, 0.05f).value_or(0.002f);
  options.panel.tension = !args.flag("--no-tension");
  options.frontOnly = args.flag("--front-only");

  ComputePath path = chooseComputePath(args);
  Bounds bounds = computeBounds(body.mesh);
  // Both limits are checked before the field is computed, so a size that cannot fit is refused
  // at once. The field: its grid; the panels: the sketch plane over the body and the strokes.
  GridSpec grid = checkedGridSpec("grid", bounds, solverOptions.field, path, 0.0, "--voxel");
  checkOutlinePixels(sketch, backSketch ? &*backSketch : nullptr, bounds, options.panel);
  std::printf("%s\n", describeBody(body).c_str());
  std::printf("path: %s\n", path.description.c_str());
  std::fflush(stdout);
  OutlineGarment garment;
  bool onGpu = false; // set once the whole GPU path has run; a failure falls back to the CPU
  if (path.gpu)
    runGpuStage(path, "outline", [&] {
      // Field, body view, propagation and depth on the device; tension and meshing on the CPU.
      SdfRun field = computeSdfOnPath(path, body.mesh, grid);
      if (!path.gpu)
        return; // the field fell back to the CPU (with its warning): so does the rest
      std::printf("%s (distance field %.0f ms: %s)\n", describeGrid(grid).c_str(), field.wallMs,
                  field.stages.c_str());
      std::optional<Ground> ground;
      if (!beneath.empty())
        ground = groundOf(field.field);
      gpu::OutlineGpuSolver solver(*path.gpu, ground ? ground->mesh : body.mesh,
                                   ground ? std::move(ground->field) : std::move(field.field),
                                   solverOptions);
      garment = gpu::buildOutlineGarmentGpu(solver, sketch, backSketch ? &*backSketch : nullptr,
                                            options, *sketchFile);
      auto report = [](const char* panel, const gpu::OutlineGpuPanelTimings& t) {
        std::string stages;
        char text[128];
        for (const gpu::StageTime& stage : t.stages) {
          std::snprintf(text, sizeof text, " %s %.1f ms,", stage.name.c_str(), stage.ms);
          stages += text;
        }
        std::printf("  %s panel on the gpu:%s hierarchy %.1f ms, upload %.1f ms, batch %.1f ms, "
                    "readback %.1f ms\n",
                    panel, stages.c_str(), t.prepareMs, t.uploadMs, t.submitMs, t.readbackMs);
      };
      report("front", solver.frontTimings());
      if (!options.frontOnly)
        report("back", solver.backTimings());
      onGpu = true;
    });
  if (!onGpu) {
    auto start = std::chrono::steady_clock::now();
    OutlineSolver bodySolver(body.mesh, solverOptions);
    double fieldMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::printf("%s (distance field %.0f ms)\n", describeGrid(bodySolver.field().grid).c_str(),
                fieldMs);
    std::optional<OutlineSolver> groundSolver;
    if (!beneath.empty()) {
      Ground ground = groundOf(bodySolver.field());
      groundSolver.emplace(ground.mesh, std::move(ground.field), solverOptions);
    }
    garment = buildOutlineGarment(groundSolver ? *groundSolver : bodySolver, sketch,
                                  backSketch ? &*backSketch : nullptr, options, *sketchFile);
  }
  const OutlineGarmentStats& s = garment.stats;
  std::printf("garment '%s': %s triangles, %zu open boundary loops, lowest vertex %.1f mm from "
              "the %s\n",
              garment.exportMesh.name.c_str(), withThousands(garment.mesh.triangleCount()).c_str(),
              s.boundaryLoops, s.lowestBodyDistance * 1000.0f,
              beneath.empty() ? "body" : "ground (the body and the garments beneath, grown)");
  if (s.projectedVertices)
    std::printf("  %zu vertices were inside the %s and were pushed out onto its surface\n",
                s.projectedVertices, beneath.empty() ? "body" : "ground");
  std::printf("time: %.1f ms after the field (front panel %.1f ms, back panel %.1f ms, meshing "
              "%.1f ms)\n",
              s.totalMs, s.front.totalMs, s.back.totalMs, s.meshMs);

  ExportScene scene;
  scene.meshes.push_back(garment.exportMesh);
  writeGarmentFiles(args, std::move(scene), body, *out);
  return 0;
}

} // namespace gs::cli
