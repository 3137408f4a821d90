// garmentsketch-bench: times each stage on the CPU and GPU paths in one run on one machine.
// Medians of several runs after a warm-up; GPU time from timestamps, kept apart from upload and
// readback. Prints a table and, with --json FILE, writes the same figures as JSON.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "args.h"
#include "bench_layers.h"
#include "bench_marching_cubes.h"
#include "bench_outline.h"
#include "bench_profile.h"
#include "bench_sdf.h"
#include "bench_viewer.h"
#include "error.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  const char* usage =
      "usage: garmentsketch-bench <case> [options]\n"
      "cases:\n"
      "  sdf      body signed distance field, CPU and GPU (--help for options)\n"
      "  outline  outline garments regenerated after a stroke, per stage\n"
      "  marching_cubes  offset surface of a body field: CPU, GPU, VTK flying edges\n"
      "  profile  profile garments regenerated after a stroke, per stage, with the peer\n"
      "  viewer   the viewer's regeneration latency and frame rate, replayed under Xvfb\n"
      "  layers   the ground a layer is fitted to, rebuilt when a garment beneath changes\n";
  if (args.empty() || args[0] == "--help") {
    std::fputs(usage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  std::string name = args[0];
  args.erase(args.begin());
  try {
    if (name == "sdf")
      return gs::bench::runSdfBench(args);
    if (name == "outline")
      return gs::bench::runOutlineBench(args);
    if (name == "marching_cubes")
      return gs::bench::runMarchingCubesBench(args);
    if (name == "profile")
      return gs::bench::runProfileBench(args);
    if (name == "viewer")
      return gs::bench::runViewerBench(args);
    if (name == "layers")
      return gs::bench::runLayersBench(args);
    std::fprintf(stderr, "garmentsketch-bench: unknown case '%s'\n%s", name.c_str(), usage);
    return 2;
  } catch (const gs::cli::UsageError& e) {
    std::fprintf(stderr, "garmentsketch-bench %s\n", e.what());
    return 2;
  } catch (const gs::InputError& e) {
    std::fprintf(stderr, "garmentsketch-bench %s: %s\n", name.c_str(), e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "garmentsketch-bench %s: %s\n", name.c_str(), e.what());
    return 1;
  }
}
