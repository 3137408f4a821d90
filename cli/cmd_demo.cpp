// garmentsketch demo: the main job on the built-in mannequin. Builds the mannequin, computes its
// distance field on the GPU (a hardware GPU, else the software device) and on the CPU, writes
// everything to the output folder and prints a table of times and their agreement.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "body_io.h"
#include "body_report.h"
#include "commands.h"
#include "error.h"
#include "mannequin.h"
#include "vk_context.h"

namespace gs::cli {

namespace {

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

} // namespace

int runDemo(const std::vector<std::string>& argv) {
  CommandSpec spec{"demo",
                   "Builds the mannequin and its distance field on the GPU and the CPU, writes "
                   "them to the output folder, and prints a table of times.",
                   {{"--out-dir", "DIR", "output folder (default out/demo)"},
                    {"--res", "N", "distance field samples along the longest side (default 128)"},
                    {"--cpu", "", "skip the Vulkan path"},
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
  return 0;
}

} // namespace gs::cli
