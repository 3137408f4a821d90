// The profile case: regeneration of each profile example (engine/profile.h) after a stroke
// change, with the body's distance field cached as the viewer keeps it, at several voxel sizes:
// per stage (threshold field, marching cubes, openings) on the CPU path and on the GPU path
// (compute/profile_gpu.h: threshold and marching cubes on the device), the whole regeneration,
// triangle counts, and VTK's vtkFlyingEdges3D (the peer) on the same garment fields exported as
// NRRD, its triangle count compared with our marching cubes before the cut.
#include "bench_profile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include "axes.h"
#include "bench_util.h"
#include "body_io.h"
#include "design.h"
#include "error.h"
#include "grid.h"
#include "mannequin.h"
#include "marching_cubes.h"
#include "parallel.h"
#include "profile.h"
#include "profile_gpu.h"
#include "sdf.h"
#include "vk_context.h"

namespace gs::bench {

namespace {

struct Example {
  std::string name;
  Design design;
  BodyAxes axes;
};

// Medians of the per-run figures of one path.
struct StageFigures {
  std::vector<double> threshold, march, openings, other, total;
  // other: the rest of the regeneration (skirt mode's hip prism, allocation, copies).
  void add(double t, double m, double o, double all) {
    threshold.push_back(t);
    march.push_back(m);
    openings.push_back(o);
    other.push_back(all - t - m - o);
    total.push_back(all);
  }
};

} // namespace

int runProfileBench(const std::vector<std::string>& args) {
  static const cli::CommandSpec spec = caseSpec(
      "profile",
      "Regenerates each profile example (examples/profile/NAME.json, or a path to a design) on\n"
      "the body (default: the mannequin) with its distance field cached, one field per voxel\n"
      "size for all examples; median of --runs after a warm-up, per stage, on the CPU and GPU\n"
      "paths, and VTK's vtkFlyingEdges3D (python3-vtk9) on the same garment fields. --full-grid\n"
      "also runs both paths without the work bound (ProfileOptions::bound = false: every node\n"
      "evaluated, the whole grid marched), back to back with the bounded runs, and checks that\n"
      "the garments are the same.",
      {{"--body", "FILE", "body mesh (.glb, .gltf, .obj); default: the mannequin"},
       {"--examples", "NAME,...", "examples or design files (default: every example)"},
       {"--voxels-mm", "MM,...", "voxel sizes, 2.5 to 100 mm (default 20,10,5,2.5)"},
       {"--full-grid", "", "also run without the work bound and compare"}},
      3, "VTK");
  cli::Args given(spec, args);
  if (given.helpRequested()) {
    std::fputs(cli::helpText(spec).c_str(), stdout);
    return 0;
  }
  auto [runs, jsonFile, device, cpu, gpu, peer] = caseChoices(given, 3);
  std::string bodyFile = given.valueOr("--body", "");
  std::vector<std::string> names =
      given.nameList("--examples")
          .value_or(std::vector<std::string>{"long_sleeved_shirt", "t_shirt", "tank_top", "shorts",
                                             "trousers", "dress", "robe", "layered_outfit"});
  std::vector<float> voxels =
      sizesInMetres(given, "--voxels-mm", 2.5f, 100.0f, {0.02f, 0.01f, 0.005f, 0.0025f});
  bool compareFull = given.flag("--full-grid");

  std::unique_ptr<gpu::Context> context;
  if (gpu)
    context = openBenchContext(device);
  std::printf("CPU: %u threads\n", defaultThreadCount());
  Body body = bodyFile.empty() ? buildMannequin() : loadBody(bodyFile);
  std::string bodySource = bodyFile.empty() ? "mannequin" : bodyFile;
  std::optional<BodyAxes> fitted;
  std::vector<Example> examples;
  for (const std::string& name : names) {
    std::string file = name.find(".json") != std::string::npos
                           ? name
                           : std::string(GS_SOURCE_DIR) + "/examples/profile/" + name + ".json";
    Example e;
    e.name = std::filesystem::path(file).stem().string();
    e.design = readDesign(file);
    if (e.design.axes) {
      e.axes = *e.design.axes;
    } else {
      if (!fitted)
        fitted = fitAxes(body, bodySource);
      e.axes = *fitted;
    }
    checkDesignAgainstAxes(e.design, e.axes, file);
    examples.push_back(std::move(e));
  }

  Report report;
  report.columns = {"example",  "voxel mm", "grid",     "path",      "threshold",    "march",
                    "openings", "other",    "total ms", "triangles", "MC triangles", "detail"};
  for (float voxel : voxels) {
    // One grid for every example, with the largest margin any of them needs, so that the field
    // is computed once per voxel size.
    GridOptions gridOptions;
    gridOptions.voxel = voxel;
    gridOptions.margin = 0.0f;
    for (const Example& e : examples)
      gridOptions.margin = std::max(gridOptions.margin, profileGridMargin(e.design, voxel));
    GridSpec grid = makeGridSpec(computeBounds(body.mesh), gridOptions);
    std::string gridText = std::to_string(grid.dims.x) + "x" + std::to_string(grid.dims.y) + "x" +
                           std::to_string(grid.dims.z);
    double fieldStart = nowMs();
    ScalarField field = computeSdfCpu(body.mesh, grid);
    std::printf("%s field %s at %.1f mm: %.0f ms (cached for every example below)\n",
                bodySource.c_str(), gridText.c_str(), voxel * 1000.0f, nowMs() - fieldStart);
    std::fflush(stdout);
    // The GPU solver keeps this field on the device for every example, as the CPU one does.
    std::unique_ptr<gpu::ProfileGpuSolver> gpuSolver, gpuFullSolver;
    ProfileOptions fullOptions;
    fullOptions.bound = false;
    if (context) {
      gpuSolver = std::make_unique<gpu::ProfileGpuSolver>(*context, field);
      if (compareFull)
        gpuFullSolver = std::make_unique<gpu::ProfileGpuSolver>(*context, field, fullOptions);
    }
    for (const Example& e : examples) {
      auto addRow = [&](const std::string& path, const StageFigures& f, size_t triangles,
                        size_t isoTriangles, const std::string& detail, nlohmann::json extra) {
        auto cell = [](const std::vector<double>& v) {
          return v.empty() ? std::string("-") : fixed(median(v), 1);
        };
        report.rows.push_back({e.name, fixed(voxel * 1000.0, 1), gridText, path, cell(f.threshold),
                               cell(f.march), cell(f.openings), cell(f.other), cell(f.total),
                               triangles ? std::to_string(triangles) : "-",
                               std::to_string(isoTriangles), detail});
        nlohmann::json row = {{"example", e.name},
                              {"voxel_m", voxel},
                              {"dims", {grid.dims.x, grid.dims.y, grid.dims.z}},
                              {"path", path},
                              {"threshold_ms", f.threshold.empty() ? 0.0 : median(f.threshold)},
                              {"march_ms", f.march.empty() ? 0.0 : median(f.march)},
                              {"openings_ms", f.openings.empty() ? 0.0 : median(f.openings)},
                              {"other_ms", f.other.empty() ? 0.0 : median(f.other)},
                              {"total_ms", f.total.empty() ? 0.0 : median(f.total)},
                              {"triangles", triangles},
                              {"march_triangles", isoTriangles},
                              {"runs", runs}};
        row.update(extra);
        report.json.push_back(row);
        std::printf("  %s %.1f mm %s: threshold %s, march %s, openings %s, total %s ms%s\n",
                    e.name.c_str(), voxel * 1000.0f, path.c_str(), cell(f.threshold).c_str(),
                    cell(f.march).c_str(), cell(f.openings).c_str(), cell(f.total).c_str(),
                    detail.empty() ? "" : (" (" + detail + ")").c_str());
        std::fflush(stdout);
      };

      // The CPU path; its garments' fields also feed the peer. Into the same garments on one
      // solver, as the viewer regenerates: storage is reused.
      auto runCpu = [&](const ProfileOptions& options, std::vector<ProfileGarment>& garments) {
        ProfileSolver solver(field, options);
        StageFigures figures;
        for (int r = 0; r <= runs; ++r) {
          ProfileTimings t;
          double start = nowMs();
          solver.build(e.axes, e.design, e.name, garments, &t);
          double total = nowMs() - start;
          if (r > 0)
            figures.add(t.thresholdMs + t.prismMs, t.marchMs, t.clipMs, total);
        }
        return figures;
      };
      std::vector<ProfileGarment> garments;
      StageFigures cpuFigures = runCpu(ProfileOptions{}, garments);
      size_t triangles = 0, isoTriangles = 0;
      for (const ProfileGarment& g : garments) {
        triangles += g.mesh.triangleCount();
        isoTriangles += marchingCubes(g.field).mesh.triangleCount();
      }
      std::string cpuDetail = std::to_string(defaultThreadCount()) + " threads, " +
                              std::to_string(garments.size()) + " garments";
      {
        // The work bound of the whole design (what the GPU path runs over).
        ProfileBand band = profileBand(e.design, voxel);
        std::vector<float> prism;
        if (band.anySkirt)
          prism = profileHipPrism(field, e.axes.body.at(e.axes.hipT).y, e.name);
        ProfileBounds b = profileBounds(summarizeProfileField(field), field.grid, e.axes, e.design,
                                        band, prism, -1);
        glm::ivec3 size = b.hi - b.lo;
        double active = double(std::count(b.active.begin(), b.active.end(), uint8_t(1)));
        cpuDetail += ", box " + std::to_string(size.x) + "x" + std::to_string(size.y) + "x" +
                     std::to_string(size.z) + ", " +
                     fixed(100.0 * active / double(std::max<size_t>(b.active.size(), 1)), 1) +
                     "% of bricks active";
      }
      if (cpu)
        addRow("cpu", cpuFigures, triangles, isoTriangles, cpuDetail,
               {{"threads", defaultThreadCount()}});
      if (cpu && compareFull) {
        std::vector<ProfileGarment> full;
        StageFigures fullFigures = runCpu(fullOptions, full);
        bool same = full.size() == garments.size();
        for (size_t g = 0; same && g < garments.size(); ++g) {
          const std::vector<float>&a = full[g].field.values, &b = garments[g].field.values;
          same = full[g].mesh.positions == garments[g].mesh.positions &&
                 full[g].mesh.indices == garments[g].mesh.indices &&
                 full[g].normals == garments[g].normals && a.size() == b.size() &&
                 std::memcmp(a.data(), b.data(), 4 * a.size()) == 0;
        }
        addRow("cpu full grid", fullFigures, triangles, isoTriangles,
               cpuDetail + (same ? ", same as bounded bit for bit" : ", DIFFERS from bounded"),
               {{"threads", defaultThreadCount()}, {"same_as_bounded", same}});
      }

      // The GPU chain: threshold and marching cubes on the device (GPU timestamps), openings on
      // the CPU; total = the wall time of the whole build, uploads and readbacks included.
      auto runGpu = [&](gpu::ProfileGpuSolver& solver, const std::string& path) {
        StageFigures gpuFigures;
        std::vector<double> uploadMs, readbackMs;
        std::vector<ProfileGarment> onGpu;
        std::string stages; // the last run's GPU stages
        for (int r = 0; r <= runs; ++r) {
          gpu::ProfileGpuTimings t;
          solver.build(e.axes, e.design, e.name, onGpu, &t);
          stages = ", bricks " + std::to_string(t.activeBricks) + " + " +
                   std::to_string(t.haloBricks) + " around";
          for (const gpu::StageTime& st : t.stages)
            stages += ", " + st.name + " " + fixed(st.ms, 1);
          if (r > 0) {
            gpuFigures.add(t.thresholdMs, t.marchMs, t.clipMs, t.wallMs);
            uploadMs.push_back(t.uploadMs);
            readbackMs.push_back(t.readbackMs);
          }
        }
        bool same = onGpu.size() == garments.size();
        size_t gpuTriangles = 0;
        for (size_t g = 0; same && g < garments.size(); ++g) {
          same = onGpu[g].mesh.indices == garments[g].mesh.indices;
          gpuTriangles += onGpu[g].mesh.triangleCount();
        }
        addRow(path + " " + context->device().name, gpuFigures, gpuTriangles, isoTriangles,
               "upload " + fixed(median(uploadMs), 1) + " ms, readback " +
                   fixed(median(readbackMs), 1) + " ms, " +
                   (same ? "same triangles as CPU" : "DIFFERS from CPU") + stages,
               {{"device", context->device().name},
                {"upload_ms", median(uploadMs)},
                {"readback_ms", median(readbackMs)},
                {"same_as_cpu", same}});
      };
      if (gpuSolver)
        runGpu(*gpuSolver, "gpu");
      if (gpuFullSolver)
        runGpu(*gpuFullSolver, "gpu full grid");

      if (peer) {
        // VTK has no undefined samples, so the field it gets has every NaN node (no stroke
        // there) set to +1 m, outside; our marching cubes runs on that same field for the
        // triangle comparison and the timing beside it.
        StageFigures peerFigures;
        double peerMs = 0.0, oursMs = 0.0;
        size_t peerTriangles = 0, oursTriangles = 0;
        std::string why;
        nlohmann::json peers = nlohmann::json::array();
        for (const ProfileGarment& g : garments) {
          ScalarField exported = g.field;
          for (float& v : exported.values)
            if (std::isnan(v))
              v = 1.0f;
          std::vector<double> times;
          for (int r = 0; r <= runs; ++r) {
            double start = nowMs();
            IsoSurface s = marchingCubes(exported);
            if (r > 0)
              times.push_back(nowMs() - start);
            oursTriangles += r == 0 ? s.mesh.triangleCount() : 0;
          }
          oursMs += median(times);
          FlyingEdgesPeer p = runFlyingEdgesPeer(exported, 0.0f, runs);
          if (!p.ran) {
            why = p.why;
            break;
          }
          peerMs += p.medianMs;
          peerTriangles += p.triangles;
          peers.push_back(p.json);
        }
        if (!why.empty()) {
          std::printf("  peer skipped: %s\n", why.c_str());
        } else {
          peerFigures.march.push_back(peerMs);
          double difference =
              oursTriangles
                  ? 100.0 * (double(peerTriangles) - double(oursTriangles)) / double(oursTriangles)
                  : 0.0;
          addRow("VTK vtkFlyingEdges3D", peerFigures, 0, peerTriangles,
                 "on the fields with NaN set to +1 m; ours there " + fixed(oursMs, 1) + " ms, " +
                     std::to_string(oursTriangles) + " triangles: " + fixed(difference, 2) + "%" +
                     (std::abs(difference) <= 1.0 ? " (within 1%)" : " (MORE than 1% off)"),
                 {{"peer", peers},
                  {"ours_same_field_ms", oursMs},
                  {"ours_same_field_triangles", oursTriangles},
                  {"triangle_difference_percent", difference}});
        }
      }
    }
  }
  std::printf("\nprofile benchmark (regeneration after a stroke change, distance field cached), "
              "medians of %d runs after a warm-up, ms; MC triangles: marching cubes before the "
              "openings are cut\n",
              runs);
  report.print();
  if (!jsonFile.empty())
    report.writeJson(jsonFile);
  return 0;
}

} // namespace gs::bench
