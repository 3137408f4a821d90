// The outline case: regeneration of each example garment after a stroke, stage by stage, with
// the body's distance field cached (as the viewer keeps it), at several pixel sizes, on the CPU
// path and on the GPU path (compute/outline_gpu.h) side by side; and the check that the
// accelerated propagation reaches plain Jacobi's converged solution. GPU rows give propagate and
// depth as GPU timestamps (depth: the selection, the solve and the rim merge), the whole device
// part apart from upload and readback ("gpu": propagation, depth and tension's stages; "xfer"),
// and the wall time of the batches less the transfers ("batch"; tension's included).
// A stage column is the sum of both panels' times for that stage; on the CPU path the front
// panel's depth and tension run beside the back panel's solve (OutlineSolver::solveGarment), so
// those columns add up to more than the wall time they take ("regen ms" is the wall time). Under
// each GPU row, "gpu stages" lists the GPU time of every timestamped stage by name (both panels,
// tension's included; JSON gpu_stages_ms).
#include "bench_outline.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <sstream>
#include <utility>

#include "bench_util.h"
#include "error.h"
#include "mannequin.h"
#include "outline_garment.h"
#include "outline_gpu.h"
#include "propagate.h"
#include "vk_context.h"

namespace gs::bench {

namespace {

// Propagation on a solved panel's own domain, multigrid from the contour mean at its default
// stopping rule, against two references: plain Jacobi run to convergence (double precision,
// stopped when its estimated remaining error is under 1e-4 of the range; engine/propagate.h),
// and the multigrid itself run down to the float floor. Differences are relative to the largest
// distance. Plain Jacobi needs O(n^2) sweeps of O(n^2) pixels: about 1e5 sweeps at 1 mm and 1e6
// at 0.5 mm, 2e12 pixel updates, too slow for a bench on 2 cores, so it runs only where asked.
struct JacobiCheck {
  double multigridSweeps = 0.0;
  double toFloor = 0.0; // multigrid against multigrid to the float floor
  bool jacobiRun = false;
  double toJacobi = 0.0;      // multigrid against plain Jacobi
  double floorToJacobi = 0.0; // the floor against plain Jacobi
  double jacobiError = 0.0;   // plain Jacobi's estimate of its own remaining error
  int jacobiSweeps = 0;
  bool jacobiConverged = false;
  double jacobiMs = 0.0;
};

JacobiCheck checkAgainstJacobi(const Panel& panel, bool runJacobi) {
  Image start = panel.distance;
  float largest = 0.0f;
  for (size_t i = 0; i < start.values.size(); ++i) {
    if (panel.classes[i] == uint8_t(PixelClass::Outside))
      start.values[i] = 0.0f;
    else if (std::isfinite(start.values[i]))
      largest = std::max(largest, std::abs(start.values[i]));
  }
  auto difference = [&](const Image& a, const Image& b) {
    double worst = 0.0;
    for (size_t i = 0; i < start.values.size(); ++i)
      if (panel.classes[i] == uint8_t(PixelClass::Free))
        worst = std::max(worst, double(std::abs(a.values[i] - b.values[i])));
    return worst / double(std::max(largest, 1e-9f));
  };
  JacobiCheck check;
  Image multigrid = start, floor = start;
  check.multigridSweeps = propagate(multigrid, panel.classes).sweepEquivalents;
  PropagateOptions toFloor;
  toFloor.tolerance = 0.0f; // stops when the cycles stall at float rounding
  propagate(floor, panel.classes, toFloor);
  check.toFloor = difference(multigrid, floor);
  if (runJacobi) {
    Image jacobi = start;
    PropagateOptions plain;
    plain.tolerance = 1e-4f;
    plain.maxSweepEquivalents = std::numeric_limits<int>::max();
    double begin = nowMs();
    PropagateStats b = propagatePlainJacobi(jacobi, panel.classes, plain);
    check.jacobiMs = nowMs() - begin;
    check.jacobiRun = true;
    check.toJacobi = difference(multigrid, jacobi);
    check.floorToJacobi = difference(floor, jacobi);
    check.jacobiError = b.errorEstimate / double(std::max(largest, 1e-9f));
    check.jacobiSweeps = b.fineSweeps;
    check.jacobiConverged = b.converged;
  }
  return check;
}

// Writes the result of one case, every array that a faster implementation must reproduce bit
// for bit (the welded mesh, its normals, the export mesh, and both panels' depth and distance
// images), as raw little-endian arrays each preceded by its byte count, so that builds can be
// compared with cmp. Returns the FNV-1a hash of the bytes written (printed, for a quick look).
uint64_t dumpGarment(const OutlineGarment& garment, const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file)
    throw InputError(path + ": cannot be written");
  uint64_t hash = 1469598103934665603ull;
  auto write = [&](const void* data, size_t bytes) {
    uint64_t size = bytes;
    for (const auto& [p, n] : {std::pair<const void*, size_t>{&size, sizeof size}, {data, bytes}}) {
      if (n && std::fwrite(p, 1, n, file) != n)
        throw InputError(path + ": write failed");
      for (size_t i = 0; i < n; ++i)
        hash = (hash ^ static_cast<const unsigned char*>(p)[i]) * 1099511628211ull;
    }
  };
  auto array = [&](const auto& v) { write(v.data(), v.size() * sizeof(v[0])); };
  array(garment.mesh.positions);
  array(garment.mesh.indices);
  array(garment.normals);
  array(garment.exportMesh.positions);
  array(garment.exportMesh.normals);
  array(garment.exportMesh.uvs);
  array(garment.exportMesh.indices);
  for (const Panel* panel : {&garment.panels.front, &garment.panels.back}) {
    array(panel->depth.values);
    array(panel->distance.values);
    array(panel->bridged);
  }
  std::fclose(file);
  return hash;
}

} // namespace

int runOutlineBench(const std::vector<std::string>& args) {
  std::string examples = std::string(GS_SOURCE_DIR) + "/examples";
  static const cli::CommandSpec spec = caseSpec(
      "outline",
      "Regenerates each example garment (front and back, stitched) on the mannequin with the\n"
      "distance field cached; median of --runs after a warm-up, per stage, on the CPU path and\n"
      "on the GPU path (any Vulkan device, lavapipe included). At every pixel size, also checks\n"
      "the first example's front-panel propagation against multigrid run to the float floor\n"
      "and, at sizes of at least --jacobi-finest-mm, against plain Jacobi run to convergence\n"
      "(it needs ~8e4 sweeps at 2 mm, ~3e5 at 1 mm: minutes on 2 cores, ~1e6 at 0.5 mm). Goal:\n"
      "within 1e-3 of the largest distance in at most 100 sweep equivalents. --dump DIR writes\n"
      "each case's result (mesh, normals, export mesh, panel images) to DIR/NAME_MM.bin (CPU)\n"
      "and DIR/NAME_MM_gpu.bin (GPU), for bit-for-bit comparison between builds.",
      {{"--examples", "NAME,...", "examples/NAME.json to run (default: all eight)"},
       {"--pixels-mm", "MM,...", "pixel sizes, 0.2 to 50 mm (default 4,2,1,0.5)"},
       {"--no-jacobi", "", "skip the plain Jacobi check"},
       {"--jacobi-finest-mm", "MM",
        "plain Jacobi only at pixel sizes of at least this (default 2)"},
       {"--dump", "DIR", "write each result to DIR for comparison between builds"}},
      5, "");
  cli::Args given(spec, args);
  if (given.helpRequested()) {
    std::fputs(cli::helpText(spec).c_str(), stdout);
    return 0;
  }
  auto [runs, jsonFile, device, cpu, gpu, peer] = caseChoices(given, 5);
  (void)peer; // the outline case has no peer
  std::vector<std::string> names =
      given.nameList("--examples")
          .value_or(std::vector<std::string>{"skirt", "skirt_added_corners", "pullover", "robe",
                                             "poncho", "scarf", "trousers", "dress"});
  std::vector<float> pixels =
      sizesInMetres(given, "--pixels-mm", 0.2f, 50.0f, {0.004f, 0.002f, 0.001f, 0.0005f});
  std::string dumpDir = given.valueOr("--dump", "");
  bool jacobi = !given.flag("--no-jacobi");
  // Plain Jacobi runs at pixel sizes >= this: at 2 mm it takes tens of seconds; at 1 mm about
  // 3e5 sweeps, minutes on 2 cores, so that check is asked for with --jacobi-finest-mm 1.
  float jacobiFinest = given.floatValue("--jacobi-finest-mm", 0.2f, 50.0f).value_or(2.0f) * 0.001f;
  Body body = buildMannequin();
  double fieldStart = nowMs();
  OutlineSolverOptions solverOptions;
  solverOptions.field.voxel = 0.01f;
  OutlineSolver solver(body.mesh, solverOptions);
  std::printf("mannequin field %dx%dx%d at %.0f mm: %.0f ms (cached for every case below)\n",
              solver.field().grid.dims.x, solver.field().grid.dims.y, solver.field().grid.dims.z,
              solver.field().grid.voxel * 1000.0f, nowMs() - fieldStart);

  std::unique_ptr<gpu::Context> context;
  std::unique_ptr<gpu::OutlineGpuSolver> gpuSolver;
  if (gpu) {
    context = openBenchContext(device);
    if (context)
      gpuSolver = std::make_unique<gpu::OutlineGpuSolver>(*context, body.mesh, solver.field(),
                                                          solverOptions);
  }

  Report report;
  report.columns = {"garment",   "pixel mm",  "pixels",    "path",     "regen ms", "infer",
                    "pixels ms", "propagate", "depth",     "tension",  "mesh",     "gpu",
                    "xfer",      "batch",     "MG sweeps", "triangles"};
  for (const std::string& name : names) {
    Sketch sketch = readSketch(examples + "/" + name + ".json");
    for (float pixel : pixels) {
      OutlineGarmentOptions options;
      options.panel.pixel = pixel;
      for (const char* path : {"cpu", "gpu"}) {
        const bool onGpu = path == std::string("gpu");
        if (onGpu ? !gpuSolver : !cpu)
          continue;
        std::vector<double> total, infer, pix, prop, depth, tension, mesh, sweeps, onDevice, xfer,
            batch, bridgeMs, windowMs, resolveMs, smoothMs;
        // GPU stages by name, summed over both panels, per run (first-seen order).
        std::vector<std::pair<std::string, std::vector<double>>> stageMs;
        OutlineGarment garment;
        // The body view at a new pixel size is made once, like the field.
        if (onGpu)
          gpuSolver->bodyView(pixel);
        else
          solver.bodyView(pixel);
        for (int r = 0; r <= runs; ++r) {
          // After a real stroke the contour differs, so no run may reuse the last propagation
          // (within one run the back panel still reuses the front's when their contours agree).
          if (onGpu) {
            gpuSolver->forgetPropagation();
            // Into the same garment, as the viewer regenerates: its memory is reused.
            gpu::buildOutlineGarmentGpu(*gpuSolver, sketch, nullptr, options, name, garment);
          } else {
            solver.forgetPropagation();
            buildOutlineGarment(solver, sketch, nullptr, options, name, garment);
          }
          if (r == 0)
            continue;
          const OutlineGarmentStats& s = garment.stats;
          total.push_back(s.totalMs);
          infer.push_back(s.front.classifyMs + s.front.inferMs + s.back.classifyMs +
                          s.back.inferMs);
          pix.push_back(s.front.pixelsMs + s.back.pixelsMs);
          prop.push_back(s.front.propagateMs + s.back.propagateMs);
          depth.push_back(s.front.solveMs + s.back.solveMs);
          tension.push_back(s.front.tensionMs + s.back.tensionMs);
          mesh.push_back(s.meshMs);
          bridgeMs.push_back(s.front.tension.bridgeMs + s.back.tension.bridgeMs);
          windowMs.push_back(s.front.tension.propagateMs + s.back.tension.propagateMs);
          resolveMs.push_back(s.front.tension.solveMs + s.back.tension.solveMs);
          smoothMs.push_back(s.front.tension.smoothMs + s.back.tension.smoothMs);
          sweeps.push_back(s.front.propagate.sweepEquivalents);
          if (onGpu) {
            const gpu::OutlineGpuPanelTimings& f = gpuSolver->frontTimings();
            const gpu::OutlineGpuPanelTimings& b = gpuSolver->backTimings();
            // Tension's batches count too: its wall time is the tension column.
            onDevice.push_back(f.gpuMs() + f.tensionGpuMs() + b.gpuMs() + b.tensionGpuMs());
            xfer.push_back(f.uploadMs + f.readbackMs + f.tension.transferMs + b.uploadMs +
                           b.readbackMs + b.tension.transferMs);
            batch.push_back(f.submitMs + f.tension.wallMs - f.tension.transferMs + b.submitMs +
                            b.tension.wallMs - b.tension.transferMs);
            const size_t run = total.size() - 1;
            for (const std::vector<gpu::StageTime>* list :
                 {&f.stages, &f.tension.stages, &b.stages, &b.tension.stages})
              for (const gpu::StageTime& st : *list) {
                auto it = std::find_if(stageMs.begin(), stageMs.end(),
                                       [&](const auto& e) { return e.first == st.name; });
                if (it == stageMs.end())
                  it = stageMs.insert(stageMs.end(), {st.name, {}});
                it->second.resize(run + 1, 0.0);
                it->second[run] += st.ms;
              }
          }
        }
        auto gpuFigure = [&](const std::vector<double>& v) {
          return onGpu ? fixed(median(v), 1) : std::string("-");
        };
        size_t panelPixels = garment.panels.front.grid.pixelCount();
        report.rows.push_back(
            {name, fixed(pixel * 1000.0, 1), std::to_string(panelPixels), path,
             fixed(median(total), 1), fixed(median(infer), 1), fixed(median(pix), 1),
             fixed(median(prop), 1), fixed(median(depth), 1), fixed(median(tension), 1),
             fixed(median(mesh), 1), gpuFigure(onDevice), gpuFigure(xfer), gpuFigure(batch),
             fixed(median(sweeps), 0), std::to_string(garment.mesh.triangleCount())});
        nlohmann::json row = {{"garment", name},
                              {"pixel_m", pixel},
                              {"panel_pixels", panelPixels},
                              {"path", path},
                              {"regenerate_ms", median(total)},
                              {"infer_ms", median(infer)},
                              {"outline_pixels_ms", median(pix)},
                              {"propagate_ms", median(prop)},
                              {"solve_depth_ms", median(depth)},
                              {"tension_ms", median(tension)},
                              {"mesh_ms", median(mesh)},
                              {"propagate_sweep_equivalents", median(sweeps)},
                              {"triangles", garment.mesh.triangleCount()},
                              {"runs", runs}};
        if (onGpu) {
          row["gpu_ms"] = median(onDevice);
          row["transfer_ms"] = median(xfer);
          row["batch_ms"] = median(batch);
          nlohmann::json stages = nlohmann::json::object();
          for (const auto& [stage, ms] : stageMs)
            stages[stage] = median(ms);
          row["gpu_stages_ms"] = stages;
        }
        report.json.push_back(row);
        std::printf("  %s %.1f mm %s: %.1f ms\n", name.c_str(), pixel * 1000.0f, path,
                    median(total));
        if (onGpu) { // GPU timestamps by stage, both panels
          std::printf("    gpu stages (ms):");
          for (auto& [stage, ms] : stageMs)
            std::printf(" %s %.1f%s", stage.c_str(), median(ms),
                        &stage == &stageMs.back().first ? "" : ",");
          std::printf("\n");
        }
        if (!onGpu) // tension's parts, both panels (engine/tension.h, TensionStats)
          std::printf(
              "    tension: bridges %.2f, re-derived d + window propagation %.2f, re-solve %.2f, "
              "smoothing %.2f ms; front window %zu pixels, %.0f sweep equivalents, "
              "%zu bridged\n",
              median(bridgeMs), median(windowMs), median(resolveMs), median(smoothMs),
              garment.stats.front.tension.windowPixels,
              garment.stats.front.tension.propagate.sweepEquivalents,
              garment.stats.front.tension.bridgedPixels);
        if (!dumpDir.empty()) {
          std::string file = dumpDir + "/" + name + "_" + fixed(pixel * 1000.0, 1) +
                             (onGpu ? "_gpu" : "") + ".bin";
          std::printf("  result written to %s (hash %016llx)\n", file.c_str(),
                      static_cast<unsigned long long>(dumpGarment(garment, file)));
        }
        std::fflush(stdout);
        if (!onGpu && jacobi && name == names.front()) {
          const bool runJacobi = pixel >= jacobiFinest * 0.999f;
          JacobiCheck check = checkAgainstJacobi(garment.panels.front, runJacobi);
          const double worst = runJacobi ? check.toJacobi : check.toFloor;
          const bool pass = worst < 1e-3 && check.multigridSweeps <= 100.0 &&
                            (!runJacobi || check.jacobiConverged);
          std::printf("propagation check on %s's front panel at %.1f mm: multigrid %.1f sweep "
                      "equivalents; largest difference to multigrid run to the float floor "
                      "%.2e of the largest distance",
                      name.c_str(), pixel * 1000.0f, check.multigridSweeps, check.toFloor);
          if (runJacobi)
            std::printf(", to plain Jacobi run to convergence %.2e (Jacobi: %d sweeps, %s, "
                        "%.0f s, estimated error left %.2e; floor to Jacobi %.2e)",
                        check.toJacobi, check.jacobiSweeps,
                        check.jacobiConverged ? "converged" : "not converged",
                        check.jacobiMs / 1000.0, check.jacobiError, check.floorToJacobi);
          else
            std::printf(", plain Jacobi not run (finer than --jacobi-finest-mm %.1f)",
                        jacobiFinest * 1000.0f);
          std::printf(": %s\n", pass ? "goal met" : "goal NOT met");
          std::fflush(stdout);
          nlohmann::json& json = report.json.back();
          json["check_sweep_equivalents"] = check.multigridSweeps;
          json["check_to_floor"] = check.toFloor;
          if (runJacobi) {
            json["check_to_jacobi"] = check.toJacobi;
            json["check_jacobi_sweeps"] = check.jacobiSweeps;
            json["check_jacobi_error_estimate"] = check.jacobiError;
          }
        }
      }
    }
  }
  std::printf(
      "\noutline benchmark (regeneration after a stroke, field cached), medians of %d runs\n",
      runs);
  report.print();
  if (!jsonFile.empty())
    report.writeJson(jsonFile);
  return 0;
}

} // namespace gs::bench
