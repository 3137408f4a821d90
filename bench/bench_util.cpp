#include "bench_util.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "error.h"
#include "file_util.h"

namespace gs::bench {

std::string fixed(double v, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

void Report::print() const {
  std::vector<size_t> width(columns.size());
  for (size_t c = 0; c < columns.size(); ++c) {
    width[c] = columns[c].size();
    for (const auto& row : rows)
      width[c] = std::max(width[c], row[c].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string text = "|";
    for (size_t c = 0; c < cells.size(); ++c)
      text += " " + cells[c] + std::string(width[c] - cells[c].size(), ' ') + " |";
    std::printf("%s\n", text.c_str());
  };
  line(columns);
  std::string rule = "|";
  for (size_t w : width)
    rule += std::string(w + 2, '-') + "|";
  std::printf("%s\n", rule.c_str());
  for (const auto& row : rows)
    line(row);
  std::fflush(stdout);
}

void Report::writeJson(const std::string& path) const {
  std::string text = json.dump(2) + "\n";
  writeFileAtomically(path, [&](std::ostream& out) { out << text; });
  std::printf("wrote %s\n", path.c_str());
}

std::vector<float> sizesInMetres(const cli::Args& given, const std::string& name, float lo,
                                 float hi, std::vector<float> defaults) {
  auto mm = given.floatList(name, lo, hi);
  if (!mm)
    return defaults;
  std::vector<float> metres;
  for (float v : *mm)
    metres.push_back(v * 0.001f);
  return metres;
}

std::unique_ptr<gpu::Context> openBenchContext(const std::string& device) {
  gpu::ContextOptions options;
  options.allowSoftware = true;
  options.device = device;
  std::string whyNot;
  std::unique_ptr<gpu::Context> context = gpu::Context::create(options, &whyNot);
  if (context)
    std::printf("GPU: %s (%s)\n", context->device().name.c_str(), context->device().type.c_str());
  else
    std::printf("GPU path skipped: %s\n", whyNot.c_str());
  return context;
}

cli::CommandSpec caseSpec(std::string name, std::string summary, std::vector<cli::OptionSpec> own,
                          int defaultRuns, const std::string& peer) {
  own.push_back(
      {"--runs", "N",
       "timed runs per case, after a warm-up (default " + std::to_string(defaultRuns) + ")"});
  own.push_back({"--json", "FILE", "also write the figures as JSON"});
  own.push_back({"--no-gpu", "", "skip the GPU path"});
  own.push_back({"--no-cpu", "", "skip the CPU path"});
  if (!peer.empty())
    own.push_back({"--no-peer", "", "skip " + peer});
  own.push_back({"--device", "NAME|INDEX", "the Vulkan device to time (default: the first)"});
  return {std::move(name), std::move(summary), std::move(own), "garmentsketch-bench"};
}

std::string jsonFileOf(const cli::Args& given) {
  std::string file = given.valueOr("--json", "");
  if (!file.empty())
    checkOutputFile(file, "JSON", {".json"});
  return file;
}

CaseChoices caseChoices(const cli::Args& given, int defaultRuns) {
  CaseChoices c;
  c.runs = given.intValue("--runs", 1, 1000).value_or(defaultRuns);
  c.jsonFile = jsonFileOf(given);
  c.device = given.valueOr("--device", "");
  c.cpu = !given.flag("--no-cpu");
  c.gpu = !given.flag("--no-gpu");
  c.peer = !given.flag("--no-peer");
  return c;
}

namespace {

// Runs bench/peers/`script` with `arguments` (already quoted) under Debian's interpreter, which
// has python3-vtk9 and python3-openvdb even when another python3 comes first in PATH. Returns
// the script's output, or sets `why` to its first line (or the reason it did not start).
std::string runPeerScript(const std::string& script, const std::string& arguments,
                          std::string& why) {
  const char* python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string command = std::string(python) + " '" GS_SOURCE_DIR "/bench/peers/" + script + "' " +
                        arguments + " 2>&1";
  std::string output;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buffer[4096];
    while (size_t n = std::fread(buffer, 1, sizeof buffer, pipe))
      output.append(buffer, n);
    int status = pclose(pipe);
    if (status != 0)
      why = output.empty() ? "the peer script failed" : output.substr(0, output.find('\n'));
  } else {
    why = "cannot start python3";
  }
  return output;
}

std::filesystem::path peerTempFile(const std::string& suffix) {
  return std::filesystem::temp_directory_path() /
         ("garmentsketch-bench-peer-" + std::to_string(::getpid()) + suffix);
}

template <typename T>
void writeRaw(std::ostream& out, const T* data, size_t count) {
  out.write(reinterpret_cast<const char*>(data), std::streamsize(count * sizeof(T)));
}

// The mesh and grid in the layout bench/peers/openvdb_sdf.py documents.
void writePeerMesh(const TriangleMesh& mesh, const GridSpec& grid, const std::string& path) {
  writeFileAtomically(path, [&](std::ostream& out) {
    uint32_t counts[2] = {uint32_t(mesh.positions.size()), uint32_t(mesh.triangleCount())};
    writeRaw(out, counts, 2);
    writeRaw(out, &mesh.positions[0].x, 3 * mesh.positions.size());
    writeRaw(out, mesh.indices.data(), mesh.indices.size());
    float placement[4] = {grid.origin.x, grid.origin.y, grid.origin.z, grid.voxel};
    writeRaw(out, placement, 4);
    int32_t dims[3] = {grid.dims.x, grid.dims.y, grid.dims.z};
    writeRaw(out, dims, 3);
  });
}

} // namespace

FlyingEdgesPeer runFlyingEdgesPeer(const ScalarField& field, float iso, int runs) {
  FlyingEdgesPeer result;
  std::filesystem::path file = peerTempFile(".nrrd");
  writeNrrd(field, file.string());
  std::string output = runPeerScript("flying_edges.py",
                                     "'" + file.string() + "' --iso " + std::to_string(iso) +
                                         " --runs " + std::to_string(runs),
                                     result.why);
  std::filesystem::remove(file);
  if (!result.why.empty())
    return result;
  try {
    result.json = nlohmann::json::parse(output);
    result.medianMs = result.json.at("median_ms").get<double>();
    result.triangles = result.json.at("triangles").get<size_t>();
    result.ran = true;
  } catch (const std::exception& e) {
    result.why = std::string("unreadable peer output: ") + e.what();
  }
  return result;
}

SdfPeer runOpenVdbPeer(const TriangleMesh& mesh, const GridSpec& grid, float band, int runs) {
  SdfPeer result;
  std::filesystem::path meshFile = peerTempFile(".mesh"), fieldFile = peerTempFile(".raw");
  writePeerMesh(mesh, grid, meshFile.string());
  std::string output =
      runPeerScript("openvdb_sdf.py",
                    "'" + meshFile.string() + "' --band " + std::to_string(band) + " --runs " +
                        std::to_string(runs) + " --field '" + fieldFile.string() + "'",
                    result.why);
  std::filesystem::remove(meshFile);
  if (result.why.empty()) {
    try {
      result.json = nlohmann::json::parse(output);
      result.medianMs = result.json.at("median_ms").get<double>();
      result.field.grid = grid;
      result.field.values.resize(grid.sampleCount());
      std::ifstream in(fieldFile, std::ios::binary);
      in.read(reinterpret_cast<char*>(result.field.values.data()),
              std::streamsize(result.field.values.size() * sizeof(float)));
      if (!in || in.peek() != std::char_traits<char>::eof())
        result.why =
            "the peer's field file does not hold " + std::to_string(grid.sampleCount()) + " floats";
      else
        result.ran = true;
    } catch (const std::exception& e) {
      result.why = std::string("unreadable peer output: ") + e.what();
    }
  }
  std::filesystem::remove(fieldFile);
  return result;
}

} // namespace gs::bench
