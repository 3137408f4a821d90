// The sdf case: dense signed distance on the built-in mannequin and given bodies at several grid
// sizes, CPU reference against the GPU path, with accuracy measured against brute-force exact
// distances and winding numbers at random samples.
#include "bench_sdf.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <sstream>

#include "bench_util.h"
#include "body_io.h"
#include "error.h"
#include "grid.h"
#include "mannequin.h"
#include "parallel.h"
#include "sdf.h"
#include "sdf_gpu.h"
#include "vk_context.h"

namespace gs::bench {

namespace {

struct Truth {
  std::vector<size_t> index;     // sampled grid nodes
  std::vector<float> distance;   // exact unsigned distance
  std::vector<signed char> sign; // -1 inside, +1 outside, 0 when within one voxel (not judged)
};

Truth sampleTruth(const TriangleMesh& mesh, const GridSpec& grid, size_t count) {
  Truth truth;
  std::mt19937_64 random(12345);
  std::uniform_int_distribution<size_t> pick(0, grid.sampleCount() - 1);
  truth.index.resize(count);
  for (size_t& i : truth.index)
    i = pick(random);
  truth.distance.resize(count);
  truth.sign.resize(count);
  parallelFor(count, 16, 0, [&](size_t s) {
    size_t i = truth.index[s];
    int x = int(i % size_t(grid.dims.x)), y = int(i / size_t(grid.dims.x) % size_t(grid.dims.y)),
        z = int(i / (size_t(grid.dims.x) * size_t(grid.dims.y)));
    glm::vec3 p = grid.position(x, y, z);
    truth.distance[s] = exactUnsignedDistance(mesh, p);
    truth.sign[s] = truth.distance[s] <= grid.voxel ? 0 : windingNumber(mesh, p) > 0.5f ? -1 : 1;
  });
  return truth;
}

struct Accuracy {
  double within01 = 0.0; // fraction of samples within 0.1 voxel
  double maxVoxels = 0.0;
  size_t wrongSigns = 0; // farther than one voxel from the surface
  size_t judged = 0;     // samples measured
};

// Judges the samples whose exact distance is at most `within` (all by default).
Accuracy measure(const ScalarField& field, const Truth& truth,
                 float within = std::numeric_limits<float>::infinity()) {
  Accuracy a;
  size_t good = 0, judged = 0;
  for (size_t s = 0; s < truth.index.size(); ++s) {
    if (truth.distance[s] > within)
      continue;
    ++judged;
    float v = field.values[truth.index[s]];
    double error = std::abs(std::abs(v) - truth.distance[s]) / field.grid.voxel;
    good += error <= 0.1;
    a.maxVoxels = std::max(a.maxVoxels, error);
    if (truth.sign[s] != 0 && (v < 0.0f) != (truth.sign[s] < 0))
      a.wrongSigns++;
  }
  a.within01 = judged == 0 ? 1.0 : double(good) / double(judged);
  a.judged = judged;
  return a;
}

void printLastRow(const Report& report) {
  std::string line = " ";
  for (const std::string& cell : report.rows.back())
    line += " " + cell + " |";
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

} // namespace

int runSdfBench(const std::vector<std::string>& args) {
  static const cli::CommandSpec spec = caseSpec(
      "sdf",
      "Times the CPU and GPU distance fields on the mannequin and each --body at each size\n"
      "(samples along the longest side, margin 0.3 m): median of --runs after a warm-up.\n"
      "Accuracy against brute-force exact distances at random nodes. The peer is OpenVDB's\n"
      "wide-band meshToVolume plus a dense copy (bench/peers/openvdb_sdf.py, Debian's\n"
      "python3-openvdb) on the same mesh and grid, its band as wide as the margin; 'openvdb/x'\n"
      "is its time over each path's.",
      {{"--body", "FILE", "another body (.glb, .gltf, .obj) after the mannequin", true},
       {"--sizes", "N,...", "samples along the longest side (default 64,128,256,512)"},
       {"--accuracy-samples", "N",
        "random nodes checked against exact distances (default "
        "10000; 0 skips the check)"}},
      5, "OpenVDB");
  cli::Args given(spec, args);
  if (given.helpRequested()) {
    std::fputs(cli::helpText(spec).c_str(), stdout);
    return 0;
  }
  auto [runs, jsonFile, device, cpu, gpu, peer] = caseChoices(given, 5);
  std::vector<std::string> bodyFiles = given.values("--body");
  std::vector<int> sizes =
      given.intList("--sizes", 2, 2048).value_or(std::vector<int>{64, 128, 256, 512});
  size_t accuracySamples =
      size_t(given.intValue("--accuracy-samples", 0, 100000000).value_or(10000));

  std::unique_ptr<gpu::Context> context;
  std::unique_ptr<gpu::SdfGpuSolver> solver;
  if (gpu) {
    context = openBenchContext(device);
    if (context)
      solver = std::make_unique<gpu::SdfGpuSolver>(*context);
  }
  std::printf("CPU: %u threads\n", defaultThreadCount());

  std::vector<Body> bodies;
  bodies.push_back(buildMannequin());
  bodies.back().name = "mannequin";
  for (const std::string& file : bodyFiles)
    bodies.push_back(loadBody(file));

  Report report;
  report.columns = {"body",     "tris",       "grid",       "path",    "median ms", "stages (ms)",
                    "<=0.1 vx", "max err vx", "wrong sign", "cpu/gpu", "openvdb/x"};
  for (const Body& body : bodies) {
    for (int size : sizes) {
      GridOptions gridOptions;
      gridOptions.resolution = size;
      GridSpec grid = makeGridSpec(computeBounds(body.mesh), gridOptions);
      std::string gridText = std::to_string(grid.dims.x) + "x" + std::to_string(grid.dims.y) + "x" +
                             std::to_string(grid.dims.z);
      std::printf("%s %s: sampling exact distances...\n", body.name.c_str(), gridText.c_str());
      std::fflush(stdout);
      Truth truth = sampleTruth(body.mesh, grid, accuracySamples);
      double cpuMedian = 0.0, peerMedian = 0.0;
      if (peer) {
        SdfPeer vdb = runOpenVdbPeer(body.mesh, grid, gridOptions.margin, runs);
        if (vdb.ran) {
          peerMedian = vdb.medianMs;
          // Its field is only meant to be exact within its band (nodes beyond it hold the
          // background value), so only samples within the band are judged.
          Accuracy a = measure(vdb.field, truth, gridOptions.margin);
          std::string stages =
              "meshToVolume " + fixed(vdb.json.value("mesh_to_volume_ms", 0.0), 1) +
              ", dense copy " + fixed(vdb.json.value("dense_copy_ms", 0.0), 1) + ", half width " +
              fixed(vdb.json.value("half_width_voxels", 0.0), 1) + " voxels; accuracy of the " +
              std::to_string(a.judged) + " samples within it";
          report.rows.push_back({body.name, std::to_string(body.mesh.triangleCount()), gridText,
                                 "openvdb " + vdb.json.value("openvdb", std::string("?")),
                                 fixed(peerMedian, 1), stages, fixed(100.0 * a.within01, 3) + "%",
                                 fixed(a.maxVoxels, 3), std::to_string(a.wrongSigns), "-", "1.00"});
          nlohmann::json row = {{"body", body.name},
                                {"triangles", body.mesh.triangleCount()},
                                {"dims", {grid.dims.x, grid.dims.y, grid.dims.z}},
                                {"voxel_m", grid.voxel},
                                {"path", "openvdb"},
                                {"median_ms", peerMedian},
                                {"runs", runs},
                                {"within_0_1_voxel", a.within01},
                                {"max_error_voxels", a.maxVoxels},
                                {"wrong_signs_beyond_1_voxel", a.wrongSigns},
                                {"accuracy_samples", a.judged},
                                {"accuracy_within_m", gridOptions.margin},
                                {"peer", vdb.json}};
          report.json.push_back(row);
          printLastRow(report);
        } else {
          std::printf("  OpenVDB peer skipped: %s\n", vdb.why.c_str());
          peer = false; // the same reason holds for every case
        }
      }
      auto addRow = [&](const std::string& path, double ms, const std::string& stages,
                        const Accuracy& a, double ratio, nlohmann::json extra) {
        double overPeer = peerMedian > 0 && ms > 0 ? peerMedian / ms : 0.0;
        report.rows.push_back({body.name, std::to_string(body.mesh.triangleCount()), gridText, path,
                               fixed(ms, 1), stages, fixed(100.0 * a.within01, 3) + "%",
                               fixed(a.maxVoxels, 3), std::to_string(a.wrongSigns),
                               ratio > 0 ? fixed(ratio, 2) : "-",
                               overPeer > 0 ? fixed(overPeer, 2) : "-"});
        nlohmann::json row = {{"body", body.name},
                              {"triangles", body.mesh.triangleCount()},
                              {"dims", {grid.dims.x, grid.dims.y, grid.dims.z}},
                              {"voxel_m", grid.voxel},
                              {"path", path},
                              {"median_ms", ms},
                              {"runs", runs},
                              {"within_0_1_voxel", a.within01},
                              {"max_error_voxels", a.maxVoxels},
                              {"wrong_signs_beyond_1_voxel", a.wrongSigns},
                              {"accuracy_samples", truth.index.size()}};
        if (overPeer > 0)
          row["openvdb_over_this"] = overPeer;
        row.update(extra);
        report.json.push_back(row);
      };
      if (cpu) {
        std::vector<double> total, band, propagate, sign;
        ScalarField field;
        for (int r = 0; r <= runs; ++r) {
          SdfTimings t;
          field = computeSdfCpu(body.mesh, grid, {}, &t);
          if (r == 0)
            continue; // warm-up
          total.push_back(t.totalMs);
          band.push_back(t.bandMs);
          propagate.push_back(t.propagateMs);
          sign.push_back(t.signMs);
        }
        cpuMedian = median(total);
        std::string stages = "band " + fixed(median(band), 1) + ", propagate " +
                             fixed(median(propagate), 1) + ", sign " + fixed(median(sign), 1);
        addRow("cpu", cpuMedian, stages, measure(field, truth), 0.0,
               {{"band_ms", median(band)},
                {"propagate_ms", median(propagate)},
                {"sign_ms", median(sign)},
                {"threads", defaultThreadCount()}});
        printLastRow(report);
      }
      if (context) {
        std::vector<double> gpuTotal, wall, upload, readback;
        std::vector<std::vector<double>> stageMs;
        std::vector<std::string> stageNames;
        ScalarField field;
        for (int r = 0; r <= runs; ++r) {
          gpu::SdfGpuTimings t;
          field = solver->compute(body.mesh, grid, {}, &t);
          if (r == 0)
            continue;
          gpuTotal.push_back(t.gpuTotalMs);
          wall.push_back(t.wallMs);
          upload.push_back(t.uploadMs);
          readback.push_back(t.readbackMs);
          stageMs.resize(t.stages.size());
          stageNames.resize(t.stages.size());
          for (size_t s = 0; s < t.stages.size(); ++s) {
            stageNames[s] = t.stages[s].name;
            stageMs[s].push_back(t.stages[s].ms);
          }
        }
        std::string stages;
        nlohmann::json stageJson = nlohmann::json::object();
        for (size_t s = 0; s < stageNames.size(); ++s) {
          stages += (s ? ", " : "") + stageNames[s] + " " + fixed(median(stageMs[s]), 1);
          stageJson[stageNames[s]] = median(stageMs[s]);
        }
        stages += "; wall " + fixed(median(wall), 1) + " (upload " + fixed(median(upload), 1) +
                  ", readback " + fixed(median(readback), 1) + ")";
        double gpuMedian = median(gpuTotal);
        addRow("gpu " + context->device().name, gpuMedian, stages, measure(field, truth),
               cpuMedian > 0 && gpuMedian > 0 ? cpuMedian / gpuMedian : 0.0,
               {{"stages_ms", stageJson},
                {"wall_ms", median(wall)},
                {"upload_ms", median(upload)},
                {"readback_ms", median(readback)},
                {"device", context->device().name}});
        printLastRow(report);
      }
    }
  }
  std::printf("\nsdf benchmark, medians of %d runs after a warm-up\n", runs);
  report.print();
  if (!jsonFile.empty())
    report.writeJson(jsonFile);
  return 0;
}

} // namespace gs::bench
