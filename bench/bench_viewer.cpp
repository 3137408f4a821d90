// The viewer case: garmentsketch-viewer itself, under Xvfb, fed an example's strokes as recorded
// mouse drags (--replay) and then undo / redo pairs, each redo an edit that regenerates the whole
// garment. With --measure the viewer does not wait for regenerations: after each edit it keeps
// drawing, as a live window does, and prints the edit's latency (from the edit to the first frame
// that shows its garment) and the frames drawn meanwhile. This case collects those lines.
#include "bench_viewer.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "bench_util.h"
#include "error.h"
#include "sketch.h"

namespace gs::bench {

namespace {

struct EditFigures {
  double latencyMs = 0.0, regenerationMs = 0.0, completeMs = 0.0, fps = 0.0, medianFrameMs = 0.0,
         worstFrameMs = 0.0;
  size_t frames = 0, triangles = 0;
};

// The strokes as left-button drags in sketch metres, then `edits` undo / redo pairs.
nlohmann::json replayEvents(const Sketch& sketch, int edits) {
  nlohmann::json events = nlohmann::json::array();
  for (const Polyline2& stroke : sketch.front.strokes) {
    events.push_back(
        {{"type", "press"}, {"button", "left"}, {"sketch", {stroke[0].x, stroke[0].y}}});
    for (size_t i = 1; i < stroke.size(); ++i)
      events.push_back({{"type", "move"}, {"sketch", {stroke[i].x, stroke[i].y}}});
    events.push_back({{"type", "release"}, {"button", "left"}});
  }
  for (int e = 0; e < edits; ++e) {
    events.push_back({{"type", "key"}, {"key", "z"}, {"mods", {"ctrl"}}});
    events.push_back({{"type", "key"}, {"key", "y"}, {"mods", {"ctrl"}}});
  }
  return {{"format", "garmentsketch-events"}, {"version", 1}, {"events", events}};
}

// Reads "measure: edit N: on screen L ms after the edit (regeneration R ms), complete after C ms;
// F frames meanwhile, S fps, median interval M ms, worst W ms; T triangles" lines.
std::vector<EditFigures> parseMeasures(const std::string& output) {
  std::vector<EditFigures> edits;
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    EditFigures f;
    int edit = 0;
    if (std::sscanf(line.c_str(),
                    "measure: edit %d: on screen %lf ms after the edit (regeneration %lf ms), "
                    "complete after %lf ms; %zu frames meanwhile, %lf fps, median interval %lf "
                    "ms, worst %lf ms; %zu triangles",
                    &edit, &f.latencyMs, &f.regenerationMs, &f.completeMs, &f.frames, &f.fps,
                    &f.medianFrameMs, &f.worstFrameMs, &f.triangles) == 9)
      edits.push_back(f);
  }
  return edits;
}

} // namespace

int runViewerBench(const std::vector<std::string>& args) {
  static const cli::CommandSpec spec{
      "viewer",
      "Runs garmentsketch-viewer under xvfb-run (Debian's xvfb) on each example's strokes as\n"
      "mouse drags, then --edits undo/redo pairs, with --replay --measure: per regenerating\n"
      "edit, the latency from the edit to the first frame showing its garment and the frame\n"
      "rate while it regenerates. Medians over the edits; the worst latency and frame interval\n"
      "too. The viewer's default path unless --cpu or --gpu.",
      {{"--examples", "NAME,...", "outline examples to draw (default skirt)"},
       {"--pixels-mm", "MM,...", "pixel sizes, 0.2 to 50 mm (default 1)"},
       {"--edits", "N", "undo/redo pairs after the drawing, 1 to 100 (default 5)"},
       {"--window", "WxH", "window size (default 800x600)"},
       {"--cpu", "", "regenerate on the CPU path"},
       {"--gpu", "", "regenerate on the Vulkan path"},
       {"--viewer", "PATH", "the viewer binary (default: the one built with the bench)"},
       {"--json", "FILE", "also write the figures as JSON"}},
      "garmentsketch-bench"};
  cli::Args given(spec, args);
  if (given.helpRequested()) {
    std::fputs(cli::helpText(spec).c_str(), stdout);
    return 0;
  }
  std::vector<std::string> examples =
      given.nameList("--examples").value_or(std::vector<std::string>{"skirt"});
  std::vector<double> pixelsMm;
  for (float mm : given.floatList("--pixels-mm", 0.2f, 50.0f).value_or(std::vector<float>{1.0f}))
    pixelsMm.push_back(double(mm));
  int edits = given.intValue("--edits", 1, 100).value_or(5);
  std::string jsonFile = jsonFileOf(given), window = given.valueOr("--window", "800x600");
  {
    int w = 0, h = 0;
    char tail = 0;
    if (std::sscanf(window.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 64 || h < 64 ||
        w > 8192 || h > 8192)
      throw cli::UsageError("viewer: --window: '" + window + "' is not WIDTHxHEIGHT (64 to 8192)");
  }
  if (given.flag("--cpu") && given.flag("--gpu"))
    throw cli::UsageError("viewer: --cpu and --gpu exclude each other");
  std::string path = given.flag("--cpu") ? "--cpu" : (given.flag("--gpu") ? "--gpu" : "");
#ifdef GS_VIEWER_EXE
  std::string viewer = given.valueOr("--viewer", GS_VIEWER_EXE);
#else
  std::string viewer = given.valueOr("--viewer", "");
#endif
  if (viewer.empty())
    throw InputError("garmentsketch-viewer was not built (GLFW not found); give --viewer PATH");
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0)
    throw InputError("xvfb-run is not installed (Debian package xvfb)");

  Report report;
  report.columns = {"example",  "pixel mm", "triangles",   "edits",         "latency ms",
                    "worst ms", "regen ms", "complete ms", "fps meanwhile", "worst frame ms"};
  std::filesystem::path folder = std::filesystem::temp_directory_path() /
                                 ("garmentsketch-bench-viewer-" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  for (const std::string& name : examples) {
    std::string file = name.find('/') != std::string::npos || name.ends_with(".json")
                           ? name
                           : std::string(GS_SOURCE_DIR) + "/examples/" + name + ".json";
    Sketch sketch = readSketch(file);
    std::string events = (folder / (name + "-events.json")).string();
    {
      std::ofstream out(events);
      out << replayEvents(sketch, edits).dump() << "\n";
    }
    for (double mm : pixelsMm) {
      std::string log = (folder / "log.txt").string();
      std::string command = "xvfb-run -a -s '-screen 0 1280x1024x24' '" + viewer + "' --window " +
                            window + " --pixel " + std::to_string(mm / 1000.0) + " --replay '" +
                            events + "' --measure " + path + " > '" + log + "' 2>&1";
      std::printf("%s at %.2f mm: %d edits...\n", name.c_str(), mm, edits + 1);
      std::fflush(stdout);
      int status = std::system(command.c_str());
      std::ifstream in(log);
      std::stringstream text;
      text << in.rdbuf();
      std::vector<EditFigures> figures = parseMeasures(text.str());
      if (status != 0 || figures.empty()) {
        std::string output = text.str();
        throw InputError("the viewer failed (status " + std::to_string(status) +
                         "): " + output.substr(0, 2000));
      }
      auto column = [&](double EditFigures::*field) {
        std::vector<double> v;
        for (const EditFigures& f : figures)
          v.push_back(f.*field);
        return v;
      };
      std::vector<double> latency = column(&EditFigures::latencyMs),
                          worstFrame = column(&EditFigures::worstFrameMs);
      double worstLatency = *std::max_element(latency.begin(), latency.end());
      double worstInterval = *std::max_element(worstFrame.begin(), worstFrame.end());
      report.rows.push_back({name, fixed(mm, 2), std::to_string(figures.back().triangles),
                             std::to_string(figures.size()), fixed(median(latency), 1),
                             fixed(worstLatency, 1),
                             fixed(median(column(&EditFigures::regenerationMs)), 1),
                             fixed(median(column(&EditFigures::completeMs)), 1),
                             fixed(median(column(&EditFigures::fps)), 1), fixed(worstInterval, 1)});
      nlohmann::json edited = nlohmann::json::array();
      for (const EditFigures& f : figures)
        edited.push_back({{"latency_ms", f.latencyMs},
                          {"regeneration_ms", f.regenerationMs},
                          {"complete_ms", f.completeMs},
                          {"frames", f.frames},
                          {"fps", f.fps},
                          {"median_frame_ms", f.medianFrameMs},
                          {"worst_frame_ms", f.worstFrameMs},
                          {"triangles", f.triangles}});
      report.json.push_back({{"example", name},
                             {"pixel_mm", mm},
                             {"window", window},
                             {"path", path.empty() ? "default" : path.substr(2)},
                             {"median_latency_ms", median(latency)},
                             {"worst_latency_ms", worstLatency},
                             {"median_complete_ms", median(column(&EditFigures::completeMs))},
                             {"median_fps", median(column(&EditFigures::fps))},
                             {"worst_frame_ms", worstInterval},
                             {"edits", edited}});
    }
  }
  std::filesystem::remove_all(folder);
  std::printf("\nviewer benchmark: latency from the edit to the first frame showing its garment,\n"
              "until the full meshes are made too (complete), and the frame rate while it\n"
              "regenerates (medians over the edits)\n");
  report.print();
  if (!jsonFile.empty())
    report.writeJson(jsonFile);
  return 0;
}

} // namespace gs::bench
