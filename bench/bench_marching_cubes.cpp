// The marching_cubes case: the surface at a fixed distance from a body (what a garment layer is)
// extracted from its distance field by the CPU reference, the GPU path, and VTK's
// vtkFlyingEdges3D (the peer, run by bench/peers/flying_edges.py on the same field written as
// NRRD), at several grid sizes, with triangle counts compared.
#include "bench_marching_cubes.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>

#include "bench_util.h"
#include "body_io.h"
#include "error.h"
#include "grid.h"
#include "mannequin.h"
#include "marching_cubes.h"
#include "marching_cubes_gpu.h"
#include "parallel.h"
#include "sdf.h"
#include "vk_context.h"

namespace gs::bench {

int runMarchingCubesBench(const std::vector<std::string>& args) {
  static const cli::CommandSpec spec = caseSpec(
      "marching_cubes",
      "Extracts the surface --offset metres from the body (default: the mannequin) from its\n"
      "distance field (sizes = samples along the longest side, margin 0.3 m): CPU, GPU and VTK's\n"
      "vtkFlyingEdges3D (python3-vtk9) on the same field; medians of --runs after a warm-up.",
      {{"--body", "FILE", "body mesh (.glb, .gltf, .obj); default: the mannequin"},
       {"--sizes", "N,...", "samples along the longest side (default 128,256,512)"},
       {"--offset", "M", "distance of the surface from the body, metres (default 0.02)"},
       {"--no-normals", "", "extract without vertex normals"}},
      5, "VTK");
  cli::Args given(spec, args);
  if (given.helpRequested()) {
    std::fputs(cli::helpText(spec).c_str(), stdout);
    return 0;
  }
  auto [runs, jsonFile, device, cpu, gpu, peer] = caseChoices(given, 5);
  std::string bodyFile = given.valueOr("--body", "");
  std::vector<int> sizes =
      given.intList("--sizes", 2, 2048).value_or(std::vector<int>{128, 256, 512});
  float offset = given.floatValue("--offset", -1.0f, 1.0f).value_or(0.02f);
  bool normals = !given.flag("--no-normals");

  std::unique_ptr<gpu::Context> context;
  std::unique_ptr<gpu::MarchingCubesGpu> mesher;
  if (gpu) {
    context = openBenchContext(device);
    if (context)
      mesher = std::make_unique<gpu::MarchingCubesGpu>(*context);
  }
  std::printf("CPU: %u threads\n", defaultThreadCount());
  Body body = bodyFile.empty() ? buildMannequin() : loadBody(bodyFile);
  if (bodyFile.empty())
    body.name = "mannequin";

  Report report;
  report.columns = {"body", "grid", "path", "median ms", "detail", "triangles", "vs CPU"};
  for (int size : sizes) {
    GridOptions gridOptions;
    gridOptions.resolution = size;
    GridSpec grid = makeGridSpec(computeBounds(body.mesh), gridOptions);
    std::string gridText = std::to_string(grid.dims.x) + "x" + std::to_string(grid.dims.y) + "x" +
                           std::to_string(grid.dims.z);
    std::printf("%s %s: computing the distance field...\n", body.name.c_str(), gridText.c_str());
    std::fflush(stdout);
    ScalarField field = computeSdfCpu(body.mesh, grid);
    MarchingCubesOptions options{.isoValue = offset, .normals = normals};
    IsoSurface reference;
    double cpuMs = 0.0;
    auto addRow = [&](const std::string& path, double ms, const std::string& detail,
                      size_t triangles, nlohmann::json extra) {
      double ratio = cpuMs > 0.0 && ms > 0.0 ? cpuMs / ms : 0.0;
      report.rows.push_back({body.name, gridText, path, fixed(ms, 1), detail,
                             std::to_string(triangles), ratio > 0.0 ? fixed(ratio, 2) : "-"});
      nlohmann::json row = {
          {"body", body.name},      {"dims", {grid.dims.x, grid.dims.y, grid.dims.z}},
          {"voxel_m", grid.voxel},  {"iso_m", offset},
          {"path", path},           {"median_ms", ms},
          {"triangles", triangles}, {"runs", runs}};
      row.update(extra);
      report.json.push_back(row);
      std::printf("  %s: %.1f ms, %zu triangles%s\n", path.c_str(), ms, triangles,
                  detail.empty() ? "" : (" (" + detail + ")").c_str());
      std::fflush(stdout);
    };
    if (cpu) {
      std::vector<double> times;
      for (int r = 0; r <= runs; ++r) {
        double start = nowMs();
        reference = marchingCubes(field, options);
        if (r > 0)
          times.push_back(nowMs() - start);
      }
      cpuMs = median(times);
      addRow("cpu", cpuMs, std::to_string(defaultThreadCount()) + " threads",
             reference.mesh.triangleCount(), {{"threads", defaultThreadCount()}});
    }
    if (mesher) {
      double uploadStart = nowMs();
      mesher->setField(field);
      double uploadMs = nowMs() - uploadStart;
      std::vector<double> gpuMs, wallMs;
      std::vector<std::vector<double>> stageMs;
      std::vector<std::string> stageNames;
      IsoSurface result;
      for (int r = 0; r <= runs; ++r) {
        gpu::MarchingCubesGpuTimings t;
        result = mesher->extract(options, &t);
        if (r == 0)
          continue;
        double sum = 0.0;
        stageMs.resize(t.stages.size());
        stageNames.resize(t.stages.size());
        for (size_t s = 0; s < t.stages.size(); ++s) {
          sum += t.stages[s].ms;
          stageMs[s].push_back(t.stages[s].ms);
          stageNames[s] = t.stages[s].name;
        }
        gpuMs.push_back(sum);
        wallMs.push_back(t.wallMs);
      }
      bool same = !cpu || (result.mesh.indices == reference.mesh.indices &&
                           result.mesh.positions.size() == reference.mesh.positions.size());
      std::string stages;
      nlohmann::json stageJson = nlohmann::json::object();
      for (size_t s = 0; s < stageNames.size(); ++s) {
        stages += stageNames[s] + " " + fixed(median(stageMs[s]), 1) + ", ";
        stageJson[stageNames[s]] = median(stageMs[s]);
      }
      addRow("gpu " + context->device().name, median(gpuMs),
             stages + "wall " + fixed(median(wallMs), 1) + ", field upload " + fixed(uploadMs, 1) +
                 (cpu ? (same ? ", same mesh as CPU" : ", DIFFERS from CPU") : ""),
             result.mesh.triangleCount(),
             {{"stages_ms", stageJson},
              {"wall_ms", median(wallMs)},
              {"upload_ms", uploadMs},
              {"device", context->device().name},
              {"same_as_cpu", same}});
    }
    if (peer) {
      FlyingEdgesPeer p = runFlyingEdgesPeer(field, offset, runs);
      if (!p.ran) {
        std::printf("  peer skipped: %s\n", p.why.c_str());
      } else {
        double difference =
            reference.mesh.triangleCount()
                ? 100.0 * (double(p.triangles) - double(reference.mesh.triangleCount())) /
                      double(reference.mesh.triangleCount())
                : 0.0;
        addRow("VTK vtkFlyingEdges3D", p.medianMs,
               "triangles " + fixed(difference, 2) + "% vs CPU, " +
                   p.json.value("smp_backend", std::string("?")) + " SMP",
               p.triangles, {{"peer", p.json}, {"triangle_difference_percent", difference}});
      }
    }
  }
  std::printf("\nmarching_cubes benchmark, medians of %d runs after a warm-up (vs CPU: CPU time / "
              "this time)\n",
              runs);
  report.print();
  if (!jsonFile.empty())
    report.writeJson(jsonFile);
  return 0;
}

} // namespace gs::bench
