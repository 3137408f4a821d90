#include <chrono>
#include <cstdio>

#include "commands.h"
#include "limits.h"
#include "sdf.h"
#include "sdf_gpu.h"
#include "vk_context.h"

namespace gs::cli {

std::vector<OptionSpec> gridOptions() {
  return {{"--res", "N", "samples along the longest side (default 128)"},
          {"--voxel", "M", "sample spacing in metres (overrides --res)"},
          {"--margin", "M", "space around the body, metres (default 0.3)"}};
}

GridSpec gridFromArgs(const Args& args, const Bounds& bounds) {
  return makeGridSpec(bounds, gridOptionsFromArgs(args));
}

GridOptions gridOptionsFromArgs(const Args& args) {
  GridOptions options;
  if (auto res = args.intValue("--res", 2, 1000000))
    options.resolution = *res;
  if (auto voxel = args.floatValue("--voxel", 1e-5f, 10.0f))
    options.voxel = *voxel;
  if (auto margin = args.floatValue("--margin", 0.0f, 10.0f))
    options.margin = *margin;
  return options;
}

GridSpec checkedGridSpec(const std::string& what, const Bounds& bounds, const GridOptions& options,
                         const ComputePath& path, double extraHostBytesPerSample,
                         const std::string& option) {
  // computeSdfCpu holds the field (float), the nearest triangle (uint32) and a pass stamp
  // (uint8) per sample: 9 bytes. The GPU path (compute/sdf_gpu.cpp) keeps two 8-byte states and
  // a 4-byte scratch per sample on the device, and the field plus its readback copy on the host.
  GridCost cost;
  cost.hostBytes = availableHostBytes();
  if (path.gpu) {
    cost.hostBytesPerSample = 8.0 + extraHostBytesPerSample;
    cost.deviceBytesPerSample = 20.0;
    cost.deviceBytes = path.gpu->device().deviceLocalBytes;
  } else {
    cost.hostBytesPerSample = 9.0 + extraHostBytesPerSample;
  }
  checkGridFits(what, bounds, options, cost, option);
  return makeGridSpec(bounds, options);
}

SdfRun computeSdfOnPath(ComputePath& path, const TriangleMesh& mesh, const GridSpec& grid) {
  SdfRun run;
  char text[256];
  auto start = std::chrono::steady_clock::now();
  bool onGpu =
      path.gpu && runGpuStage(path, "sdf", [&] {
        gpu::SdfGpuTimings timings;
        run.field = gpu::computeSdfGpu(*path.gpu, mesh, grid, &timings);
        run.stages = "gpu";
        for (const auto& stage : timings.stages) {
          std::snprintf(text, sizeof text, " %s %.1f ms,", stage.name.c_str(), stage.ms);
          run.stages += text;
        }
        std::snprintf(text, sizeof text, " total %.1f ms; upload %.1f ms, readback %.1f ms",
                      timings.gpuTotalMs, timings.uploadMs, timings.readbackMs);
        run.stages += text;
      });
  if (!onGpu) {
    Progress progress("sdf");
    SdfOptions options;
    options.progress = [&](float f) { progress(f); };
    SdfTimings timings;
    run.field = computeSdfCpu(mesh, grid, options, &timings);
    std::snprintf(text, sizeof text, "cpu band %.1f ms, propagate %.1f ms, sign %.1f ms",
                  timings.bandMs, timings.propagateMs, timings.signMs);
    run.stages = text;
  }
  run.wallMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return run;
}

} // namespace gs::cli
