// garmentsketch demo: the main job on the built-in mannequin. Builds the mannequin, computes its
// distance field on the GPU (a hardware GPU, else the software device) and on the CPU, writes
// everything to the output folder and prints a table of times and their agreement.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "axes.h"
#include "body_io.h"
#include "body_report.h"
#include "commands.h"
#include "design.h"
#include "error.h"
#include "mannequin.h"
#include "outline_garment.h"
#include "preview.h"
#include "profile.h"
#include "vk_context.h"

namespace gs::cli {

namespace {

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

} // namespace

int runDemo(const std::vector<std::string>& argv) {
  CommandSpec spec{
      "demo",
      "Builds the mannequin and its distance field on the GPU and the CPU, then the example "
      "outline and profile garments on it, writes everything (glb, nrrd, png) to the output "
      "folder, and prints tables of times.",
      {{"--out-dir", "DIR", "output folder (default out/demo)"},
       {"--res", "N", "distance field samples along the longest side (default 128)"},
       {"--cpu", "", "skip the Vulkan path"},
       {"--examples", "DIR", "example sketches (default: the source tree's)"},
       {"--device", "NAME|INDEX", "Vulkan device to use"}}};
  Args args(spec, argv);
  if (args.helpRequested()) {
    std::fputs(helpText(spec).c_str(), stdout);
    return 0;
  }
  std::string dir = args.valueOr("--out-dir", "out/demo");
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error)
    throw InputError(dir + ": cannot create folder: " + error.message());

  struct Row {
    std::string stage, path;
    double ms;
    std::string output;
  };
  std::vector<Row> rows;

  auto start = std::chrono::steady_clock::now();
  Body body = buildMannequin();
  body.name = "mannequin";
  rows.push_back({"mannequin", "CPU", msSince(start), ""});
  std::string bodyFile = dir + "/mannequin.glb";
  ExportScene scene;
  ExportMesh mesh;
  mesh.name = "mannequin";
  mesh.positions = body.mesh.positions;
  mesh.indices = body.mesh.indices;
  mesh.normals = computeVertexNormals(body.mesh);
  mesh.baseColor = {0.80f, 0.62f, 0.52f, 1.0f};
  scene.meshes.push_back(std::move(mesh));
  scene.joints = body.joints;
  saveGltf(scene, bodyFile);
  rows.back().output = bodyFile;
  std::printf("%s\n", describeBody(body).c_str());

  GridOptions gridOptions;
  gridOptions.resolution = args.intValue("--res", 2, 4096).value_or(128);
  GridSpec grid = makeGridSpec(computeBounds(body.mesh), gridOptions);
  std::printf("%s\n", describeGrid(grid).c_str());

  // The GPU column: a hardware device if there is one, else the software one (slower than the
  // CPU path, but it shows the shaders agree). --cpu skips it.
  ComputePath gpuPath;
  if (!args.flag("--cpu")) {
    gpu::ContextOptions options;
    options.allowSoftware = true;
    options.device = args.valueOr("--device", "");
    std::string whyNot;
    gpuPath.gpu = gpu::Context::create(options, &whyNot);
    if (gpuPath.gpu)
      gpuPath.description = gpuPath.gpu->device().name + " (" + gpuPath.gpu->device().type + ")";
    else
      std::printf("GPU path skipped: %s\n", whyNot.c_str());
  }

  ComputePath cpuPath;
  cpuPath.description = "CPU";
  SdfRun cpu = computeSdfOnPath(cpuPath, body.mesh, grid);
  std::string cpuFile = dir + "/mannequin_sdf_cpu.nrrd";
  writeNrrd(cpu.field, cpuFile);
  rows.push_back({"sdf", "CPU", cpu.wallMs, cpuFile});

  std::string agreement;
  if (gpuPath.gpu) {
    SdfRun gpu = computeSdfOnPath(gpuPath, body.mesh, grid);
    std::string gpuFile = dir + "/mannequin_sdf_gpu.nrrd";
    writeNrrd(gpu.field, gpuFile);
    rows.push_back({"sdf", "GPU " + gpuPath.description, gpu.wallMs, gpuFile});
    float largest = 0.0f;
    size_t signDiffer = 0;
    for (size_t i = 0; i < cpu.field.values.size(); ++i) {
      float a = cpu.field.values[i], b = gpu.field.values[i];
      largest = std::max(largest, std::abs(a - b));
      signDiffer += (a < 0.0f) != (b < 0.0f);
    }
    char text[200];
    std::snprintf(text, sizeof text,
                  "GPU vs CPU field: largest difference %.3f voxel, %zu signs differ of %s",
                  largest / grid.voxel, signDiffer, withThousands(grid.sampleCount()).c_str());
    agreement = text;
  }

  std::printf("\n%-10s  %-44s  %10s  %s\n", "stage", "path", "time (ms)", "output");
  for (const Row& row : rows)
    std::printf("%-10s  %-44s  %10.1f  %s\n", row.stage.c_str(), row.path.c_str(), row.ms,
                row.output.c_str());
  if (!agreement.empty())
    std::printf("\n%s\n", agreement.c_str());

  // The example garments of outline sketching, on the same mannequin.
  std::string examples = args.valueOr("--examples", GS_EXAMPLES_DIR);
  if (!std::filesystem::is_directory(examples)) {
    std::printf("\nexample garments skipped: %s is not a folder (use --examples DIR)\n",
                examples.c_str());
    return 0;
  }
  auto fieldStart = std::chrono::steady_clock::now();
  OutlineSolverOptions solverOptions;
  solverOptions.field.voxel = 0.01f;
  OutlineSolver solver(body.mesh, solverOptions);
  std::printf("\noutline garments (CPU path; body field %.0f ms at 10 mm, cached)\n",
              msSince(fieldStart));
  std::printf("%-22s  %10s  %12s  %10s  %s\n", "garment", "triangles", "open ends", "time (ms)",
              "output");
  ExportMesh bodyMesh = bodyExportMesh(body);
  for (const char* name : {"skirt", "skirt_added_corners", "pullover", "robe", "poncho", "scarf",
                           "trousers", "dress"}) {
    std::string file = examples + "/" + name + ".json";
    if (!std::filesystem::exists(file))
      continue;
    OutlineGarmentOptions options;
    options.panel.pixel = 0.002f;
    OutlineGarment garment = buildOutlineGarment(solver, readSketch(file), nullptr, options, file);
    ExportScene garmentScene;
    garmentScene.meshes.push_back(garment.exportMesh);
    garmentScene.meshes.push_back(bodyMesh);
    std::string out = dir + "/" + name + ".glb", png = dir + "/" + name + ".png";
    saveGltf(garmentScene, out);
    PreviewOptions preview;
    preview.bodyMesh = 1;
    writePng(renderPreview(garmentScene, preview), png);
    std::printf("%-22s  %10s  %12zu  %10.1f  %s, %s\n", name,
                withThousands(garment.mesh.triangleCount()).c_str(), garment.stats.boundaryLoops,
                garment.stats.totalMs, out.c_str(), png.c_str());
  }

  // The profile examples (examples/profile): one field at the default 20 mm voxel, grown to hold
  // the loosest design, shared by all of them.
  std::string profileDir = examples + "/profile";
  std::vector<std::pair<std::string, Design>> designs;
  for (const char* name : {"long_sleeved_shirt", "t_shirt", "tank_top", "shorts", "trousers",
                           "dress", "robe", "layered_outfit"}) {
    std::string file = profileDir + "/" + name + ".json";
    if (std::filesystem::exists(file))
      designs.emplace_back(name, readDesign(file));
  }
  if (designs.empty())
    return 0;
  constexpr float kProfileVoxel = 0.02f;
  GridOptions profileGrid;
  profileGrid.voxel = kProfileVoxel;
  profileGrid.margin = 0.0f;
  for (const auto& [name, design] : designs)
    profileGrid.margin = std::max(profileGrid.margin, profileGridMargin(design, kProfileVoxel));
  SdfRun profileField =
      computeSdfOnPath(cpuPath, body.mesh, makeGridSpec(computeBounds(body.mesh), profileGrid));
  BodyAxes axes = fitAxes(body, "mannequin");
  std::printf("\nprofile garments (CPU path; body field %.0f ms at 20 mm, cached)\n",
              profileField.wallMs);
  std::printf("%-22s  %10s  %12s  %10s  %s\n", "design", "triangles", "openings", "time (ms)",
              "output");
  for (const auto& [name, design] : designs) {
    ProfileTimings timings;
    std::vector<ProfileGarment> garments = buildProfileGarments(
        profileField.field, design.axes ? *design.axes : axes, design, name, {}, &timings);
    ExportScene profileScene;
    size_t triangles = 0, openings = 0;
    for (size_t i = 0; i < garments.size(); ++i) {
      profileScene.meshes.push_back(profileExportMesh(garments[i], design.garments[i].material));
      triangles += garments[i].mesh.triangleCount();
      openings += garments[i].openings;
    }
    profileScene.meshes.push_back(bodyMesh);
    std::string out = dir + "/profile_" + name + ".glb", png = dir + "/profile_" + name + ".png";
    saveGltf(profileScene, out);
    PreviewOptions preview;
    preview.bodyMesh = int(profileScene.meshes.size()) - 1;
    writePng(renderPreview(profileScene, preview), png);
    std::printf("%-22s  %10s  %12zu  %10.1f  %s, %s\n", name.c_str(),
                withThousands(triangles).c_str(), openings,
                timings.thresholdMs + timings.marchMs + timings.clipMs, out.c_str(), png.c_str());
  }
  return 0;
}

} // namespace gs::cli
