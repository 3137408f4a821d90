#pragma once
// Shared pieces of garmentsketch-bench: timing, statistics, and the table/JSON report.
#include <algorithm>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "args.h"
#include "grid.h"
#include "mesh.h"
#include "vk_context.h"

namespace gs::bench {

inline double nowMs() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

inline double median(std::vector<double> v) {
  if (v.empty())
    return 0.0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// One printed row and one JSON object per measured case.
struct Report {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  nlohmann::json json = nlohmann::json::array();

  void print() const;
  // Writes `json` to path (through writeFileAtomically) and says so on stdout.
  void writeJson(const std::string& path) const;
};

std::string fixed(double v, int decimals);

// A timing case's command line (cli/args/args.h): its own options, then those every timing case
// shares: --runs N (default `defaultRuns`), --json FILE, --no-gpu, --no-cpu, --no-peer (only
// when `peer` names the case's peer) and --device NAME|INDEX.
cli::CommandSpec caseSpec(std::string name, std::string summary, std::vector<cli::OptionSpec> own,
                          int defaultRuns, const std::string& peer);
// The shared options' values.
struct CaseChoices {
  int runs = 5;
  std::string jsonFile, device; // empty: none, the first device
  bool cpu = true, gpu = true, peer = true;
};
CaseChoices caseChoices(const cli::Args& given, int defaultRuns);
// --json FILE ("" when absent), checked before the benchmark runs (checkOutputFile: a .json in a
// folder that exists), not after its minutes.
std::string jsonFileOf(const cli::Args& given);

// The sizes option `name` (millimetres, each in [lo, hi]) in metres, or `defaults` (metres) when
// it is not given.
std::vector<float> sizesInMetres(const cli::Args& given, const std::string& name, float lo,
                                 float hi, std::vector<float> defaults);

// The Vulkan device the bench times the GPU path on (any device, software ones included, since
// the bench compares paths rather than picks one), and a line saying which; or null after a line
// saying why the GPU path is skipped. `device` is a name substring or index, empty for the first.
std::unique_ptr<gpu::Context> openBenchContext(const std::string& device);

// VTK's vtkFlyingEdges3D (bench/peers/flying_edges.py, run with Debian's /usr/bin/python3, which
// has python3-vtk9) on `field` written as NRRD to a temporary file: the median of `runs` after a
// warm-up, its triangle count and the script's JSON; or ran = false and why.
struct FlyingEdgesPeer {
  bool ran = false;
  std::string why; // when it did not run
  double medianMs = 0.0;
  size_t triangles = 0;
  nlohmann::json json;
};
FlyingEdgesPeer runFlyingEdgesPeer(const ScalarField& field, float iso, int runs);

// OpenVDB's wide-band meshToVolume plus a dense copy (bench/peers/openvdb_sdf.py, Debian's
// python3-openvdb) of `mesh` on `grid`, with every node within `band` metres of the surface in
// its narrow band: the median of `runs` after a warm-up, the script's JSON and the dense field
// it made; or ran = false and why.
struct SdfPeer {
  bool ran = false;
  std::string why;
  double medianMs = 0.0;
  ScalarField field;
  nlohmann::json json;
};
SdfPeer runOpenVdbPeer(const TriangleMesh& mesh, const GridSpec& grid, float band, int runs);

} // namespace gs::bench
