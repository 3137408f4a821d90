// garmentsketch-bench layers: the ground an outline layer is fitted to when a garment beneath it
// changes (engine/layers.h), step by step as the viewer rebuilds it: the garment's solid, the
// ground field, the ground mesh and the new solver's front view of it. The solid is timed with
// both of computeSdfCpu's near fields (engine/sdf.h, SdfNearField), and the two are compared.
#include "bench_layers.h"

#include <cmath>
#include <cstdio>

#include "bench_util.h"
#include "error.h"
#include "layers.h"
#include "mannequin.h"
#include "outline.h"
#include "outline_garment.h"
#include "sdf.h"
#include "sketch.h"

namespace gs::bench {

int runLayersBench(const std::vector<std::string>& args) {
  std::string examples = std::string(GS_SOURCE_DIR) + "/examples";
  static const cli::CommandSpec spec = caseSpec(
      "layers",
      "Builds each example garment on the mannequin (field at 10 mm, CPU path) and times the\n"
      "ground a layer above it is fitted to, as the viewer rebuilds it when that garment\n"
      "changes: the garment's solid (SdfSign::ViewAxis on the body field's grid) by triangle\n"
      "boxes and by the triangle tree, the ground field, the ground mesh, and a solver over the\n"
      "ground with its front view at the garment's pixel size. Median of --runs after a\n"
      "warm-up; 'solid diff' is the largest difference between the two solids, in voxels.\n"
      "CPU only.",
      {{"--examples", "NAME,...", "examples/NAME.json to run (default: skirt,dress)"},
       {"--pixels-mm", "MM,...", "the garments' pixel sizes, 0.5 to 50 mm (default 2,1)"}},
      3, "");
  cli::Args given(spec, args);
  if (given.helpRequested()) {
    std::fputs(cli::helpText(spec).c_str(), stdout);
    return 0;
  }
  auto [runs, jsonFile, device, cpu, gpu, peer] = caseChoices(given, 3);
  (void)device;
  (void)gpu;
  (void)peer;
  if (!cpu) {
    std::printf("layers: the case is CPU only and --no-cpu leaves nothing to time\n");
    return 0;
  }
  std::vector<std::string> names =
      given.nameList("--examples").value_or(std::vector<std::string>{"skirt", "dress"});
  std::vector<float> pixels = sizesInMetres(given, "--pixels-mm", 0.5f, 50.0f, {0.002f, 0.001f});
  Body body = buildMannequin();
  OutlineSolverOptions solverOptions;
  solverOptions.field.voxel = 0.01f;
  OutlineSolver solver(body.mesh, solverOptions);
  const ScalarField& bodyField = solver.field();
  std::printf("mannequin field %dx%dx%d at %.0f mm\n", bodyField.grid.dims.x, bodyField.grid.dims.y,
              bodyField.grid.dims.z, bodyField.grid.voxel * 1000.0f);

  Report report;
  report.columns = {"garment",        "pixel mm",       "triangles",  "solid boxes ms",
                    "solid tree ms",  "auto",           "solid diff", "ground ms",
                    "ground mesh ms", "solver view ms", "rebuild ms"};
  LayerOptions layer;
  for (const std::string& name : names) {
    Sketch sketch = readSketch(examples + "/" + name + ".json");
    for (float pixel : pixels) {
      OutlineGarmentOptions options;
      options.panel.pixel = pixel;
      OutlineGarment garment = buildOutlineGarment(solver, sketch, nullptr, options, name);
      const TriangleMesh& mesh = garment.mesh;
      std::vector<double> boxesMs, treeMs, groundMs, meshMs, viewMs, rebuildMs;
      double worstDiff = 0.0;
      SdfOptions autoChoice;
      autoChoice.sign = SdfSign::ViewAxis;
      for (int r = 0; r <= runs; ++r) {
        ScalarField solids[2];
        double times[2];
        for (int m = 0; m < 2; ++m) {
          SdfOptions sdf = autoChoice;
          sdf.nearField = m == 0 ? SdfNearField::TriangleBoxes : SdfNearField::TriangleTree;
          double start = nowMs();
          solids[m] = computeSdfCpu(mesh, bodyField.grid, sdf);
          times[m] = nowMs() - start;
        }
        double start = nowMs();
        ScalarField ground = groundField(bodyField, {&solids[1]}, layer.gap);
        double groundEnd = nowMs();
        TriangleMesh groundTriangles = groundMesh(body.mesh, {&mesh}, {&solids[1]}, layer.gap);
        double meshEnd = nowMs();
        OutlineSolver over(groundTriangles, std::move(ground), solverOptions);
        over.bodyView(pixel);
        double viewEnd = nowMs();
        if (r == 0) {
          for (size_t i = 0; i < solids[0].values.size(); ++i)
            worstDiff =
                std::max(worstDiff, double(std::abs(solids[0].values[i] - solids[1].values[i])));
          continue;
        }
        boxesMs.push_back(times[0]);
        treeMs.push_back(times[1]);
        groundMs.push_back(groundEnd - start);
        meshMs.push_back(meshEnd - groundEnd);
        viewMs.push_back(viewEnd - meshEnd);
        rebuildMs.push_back(viewEnd - start + times[1]);
      }
      SdfTimings chosen;
      computeSdfCpu(mesh, bodyField.grid, autoChoice, &chosen);
      bool autoIsTree = chosen.nearField == SdfNearField::TriangleTree;
      double diffVoxels = worstDiff / bodyField.grid.voxel;
      report.rows.push_back({name, fixed(pixel * 1000.0, 1), std::to_string(mesh.triangleCount()),
                             fixed(median(boxesMs), 0), fixed(median(treeMs), 0),
                             autoIsTree ? "tree" : "boxes", fixed(diffVoxels, 3),
                             fixed(median(groundMs), 0), fixed(median(meshMs), 0),
                             fixed(median(viewMs), 0), fixed(median(rebuildMs), 0)});
      report.json.push_back({{"garment", name},
                             {"pixel_m", pixel},
                             {"triangles", mesh.triangleCount()},
                             {"solid_boxes_ms", median(boxesMs)},
                             {"solid_tree_ms", median(treeMs)},
                             {"auto_near_field", autoIsTree ? "tree" : "boxes"},
                             {"solid_difference_voxels", diffVoxels},
                             {"ground_field_ms", median(groundMs)},
                             {"ground_mesh_ms", median(meshMs)},
                             {"solver_view_ms", median(viewMs)},
                             {"rebuild_with_tree_ms", median(rebuildMs)},
                             {"runs", runs}});
      std::printf("  %s %.1f mm: solid %.0f ms by boxes, %.0f ms by the tree\n", name.c_str(),
                  pixel * 1000.0f, median(boxesMs), median(treeMs));
      std::fflush(stdout);
    }
  }
  report.print();
  if (!jsonFile.empty())
    report.writeJson(jsonFile);
  return 0;
}

} // namespace gs::bench
