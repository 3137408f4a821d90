// garmentsketch-viewer end to end under Xvfb and lavapipe: the example skirt's strokes, turned
// into recorded mouse events, are replayed through the viewer's input path with the Vulkan
// validation layer on (the viewer exits 3 on any message). Checks that the garment appears on
// screen with its segments classified, that undo removes it, that the export is a glTF the
// project's loader reads back with triangles, that a second export does not overwrite the first,
// and that the saved sketch holds the strokes drawn; and that the Vulkan regeneration path
// (sharing the renderer's device and queue) shows the garment too. Profile mode: strokes drawn as
// drags in the panels make a garment on screen, export it as a node named after its layer, save
// a design file that the engine builds into the same garment; layers: an outline skirt and a
// profile top export as two nodes, the session folder holds the command line's files and opens
// again, and undo takes a layer away. Skips with a message when the
// viewer was not built (no GLFW), xvfb-run is missing or there is no Vulkan device.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>
#include <glm/vector_relational.hpp>
#include <nlohmann/json.hpp>

#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#include "axes.h"
#include "body_io.h"
#include "design.h"
#include "layers.h"
#include "mannequin.h"
#include "outline_garment.h"
#include "profile.h"
#include "sketch.h"
#include "test_util.h"

namespace {

using nlohmann::json;

struct PixelCounts {
  size_t garment = 0, silhouette = 0, border = 0, total = 0;
};

// Counts pixels by colour class. The garment's linear (0.55, 0.18, 0.20) stays clearly red with
// green and blue alike under any shading; the overlay's silhouette orange has much more green than
// blue and the border blue is blue-dominated; the body (skin) and background are far less red.
PixelCounts countPixels(const std::string& path) {
  int w = 0, h = 0, channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &channels, 3);
  REQUIRE(data != nullptr);
  PixelCounts counts;
  counts.total = size_t(w) * size_t(h);
  for (size_t i = 0; i < counts.total; ++i) {
    int r = data[3 * i], g = data[3 * i + 1], b = data[3 * i + 2];
    if (r > 60 && r * 100 > g * 135 && r * 100 > b * 135 && std::abs(g - b) * 4 < r)
      ++counts.garment;
    if (r > 200 && g > 120 && g < 200 && b < 90)
      ++counts.silhouette;
    if (b > 150 && r < 80 && g < 160)
      ++counts.border;
  }
  stbi_image_free(data);
  return counts;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The triangle count of the last "garment on screen ...: N triangles at a P mm pixel" line.
size_t lastShownTriangles(const std::string& output, const std::string& pixelMm) {
  size_t shown = output.rfind(" triangles at a " + pixelMm + " mm pixel");
  REQUIRE(shown != std::string::npos);
  size_t begin = output.rfind(' ', shown - 1) + 1;
  return std::stoul(output.substr(begin, shown - begin));
}

// The JSON chunk of a .glb file.
json glbJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(bytes.size() > 20);
  uint32_t jsonLength = 0;
  std::memcpy(&jsonLength, bytes.data() + 12, 4);
  return json::parse(bytes.substr(20, jsonLength));
}

// The names of a glTF's nodes that hold a mesh, in order.
std::vector<std::string> meshNodeNames(const json& gltf) {
  std::vector<std::string> names;
  for (const json& node : gltf["nodes"])
    if (node.contains("mesh"))
      names.push_back(node.value("name", std::string()));
  return names;
}

// A left-button drag through profile points (t, d) of a profile-mode panel ("body" or "arm").
// With `shift` the press holds Shift: the stroke is added beside the axis's strokes instead of
// redrawing them over its range.
void profileDrag(json& events, const char* panel, std::vector<std::pair<float, float>> points,
                 bool shift = false) {
  for (size_t i = 0; i < points.size(); ++i) {
    events.push_back({{"type", i == 0 ? "press" : "move"},
                      {"profile", {panel, points[i].first, points[i].second}}});
    if (i == 0 && shift)
      events.back()["mods"] = {"shift"};
  }
  events.push_back({{"type", "release"}, {"button", "left"}});
}

// Points from (t0, d0) to (t1, d1), `n` steps.
std::vector<std::pair<float, float>> line(float t0, float d0, float t1, float d1, int n = 30) {
  std::vector<std::pair<float, float>> points;
  for (int i = 0; i <= n; ++i) {
    float f = float(i) / float(n);
    points.emplace_back(t0 + f * (t1 - t0), d0 + f * (d1 - d0));
  }
  return points;
}

// The example skirt's strokes as left-button drags, positions in sketch metres (the viewer maps
// them to window pixels through its front view, then handles them as cursor moves).
json skirtDrags(const gs::Sketch& skirt) {
  json events = json::array();
  for (const gs::Polyline2& stroke : skirt.front.strokes) {
    events.push_back(
        {{"type", "press"}, {"button", "left"}, {"sketch", {stroke[0].x, stroke[0].y}}});
    for (size_t i = 1; i < stroke.size(); ++i)
      events.push_back({{"type", "move"}, {"sketch", {stroke[i].x, stroke[i].y}}});
    events.push_back({{"type", "release"}, {"button", "left"}});
  }
  return events;
}

json key(const char* name) {
  return {{"type", "key"}, {"key", name}, {"mods", {"ctrl"}}};
}

struct Run {
  bool skipped = false;
  int status = 0;
  std::string output;
};

// Runs the viewer under xvfb-run with validation on, replaying `events`, with `flags` added.
// The panel (ui.h) is off (--no-panel) unless `panel`: the other tests count the sketch's colours.
Run runViewer(const gs::test::TempFolder& tmp, const json& events, const std::string& flags,
              bool panel = false) {
  Run run;
#ifndef GS_VIEWER_EXE
  (void)tmp, (void)events, (void)flags, (void)panel;
  WARN("skipped: garmentsketch-viewer was not built (GLFW not found)");
  run.skipped = true;
#else
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) {
    WARN("skipped: xvfb-run is not installed (Debian package xvfb)");
    run.skipped = true;
    return run;
  }
  json file = {{"format", "garmentsketch-events"}, {"version", 1}, {"events", events}};
  std::string eventsPath = tmp.file("events.json"), log = tmp.file("log.txt");
  std::ofstream(eventsPath) << file.dump();
  // Under AddressSanitizer (scripts/test-sanitize.sh) leak checking is off for the viewer only:
  // LeakSanitizer reports about 100 bytes from a module that is unloaded before exit (one the
  // window system loads at run time), which no suppression can name. Memory errors still abort.
  std::string command = std::string("ASAN_OPTIONS=\"${ASAN_OPTIONS:-}:detect_leaks=0\" ") +
                        "xvfb-run -a -s '-screen 0 1024x768x24' '" + GS_VIEWER_EXE +
                        "' --validation --window 800x600 --replay '" + eventsPath + "' " +
                        (panel ? "" : "--no-panel ") + flags + " > '" + log + "' 2>&1";
  run.status = std::system(command.c_str());
  run.output = readText(log);
  if (run.output.find("cannot draw: no Vulkan") != std::string::npos) {
    WARN("skipped: no Vulkan device to draw on");
    run.skipped = true;
  }
#endif
  return run;
}

} // namespace

TEST_CASE("viewer replays the example skirt, undoes it, exports and saves it", "[viewer]") {
  gs::test::TempFolder tmp;
  gs::Sketch skirt = gs::readSketch(std::string(GS_SOURCE_DIR) + "/examples/skirt.json");
  REQUIRE(skirt.front.strokes.size() == 3);
  std::string drawn = tmp.file("drawn.png"), undone = tmp.file("undone.png");
  std::string glb = tmp.file("skirt.glb"), saved = tmp.file("saved.json");
  json events = skirtDrags(skirt);
  events.push_back({{"type", "screenshot"}, {"file", drawn}});
  events.push_back(key("e")); // export
  events.push_back(key("s")); // save the sketch
  events.push_back(key("z")); // undo the last stroke
  events.push_back({{"type", "screenshot"}, {"file", undone}});
  events.push_back(key("y")); // redo
  events.push_back(key("e")); // refused: the file exists
  Run run = runViewer(tmp, events, "--cpu --export '" + glb + "' --save '" + saved + "'");
  if (run.skipped)
    return;
  INFO(run.output);
  REQUIRE(run.status == 0); // exit 3 would mean a validation message

  // The closed skirt: a garment on screen, two silhouettes and a border (the waist) classified.
  PixelCounts withGarment = countPixels(drawn);
  CHECK(withGarment.garment > withGarment.total / 50);
  CHECK(withGarment.silhouette > 200);
  CHECK(withGarment.border > 100);
  // After undoing the second side, the outline is open: no garment, no classified segment.
  PixelCounts without = countPixels(undone);
  CHECK(without.garment < without.total / 1000);
  CHECK(without.silhouette < 20);
  CHECK(without.border < 20);

  // The export reads back through the project's loader, with triangles; the second is refused.
  gs::Body exported = gs::loadBody(glb);
  CHECK(exported.mesh.triangleCount() > 1000);
  CHECK(run.output.find("wrote " + glb) != std::string::npos);
  CHECK(run.output.find(glb + " exists: not overwritten") != std::string::npos);

  // The saved sketch holds the three strokes as drawn: each starts where the example's does
  // (through window pixels and back, so within float rounding) and keeps most of its points (the
  // viewer drops cursor moves under a pixel).
  gs::Sketch back = gs::readSketch(saved);
  REQUIRE(back.front.strokes.size() == 3);
  for (size_t s = 0; s < 3; ++s) {
    CAPTURE(s);
    const gs::Polyline2& a = skirt.front.strokes[s];
    const gs::Polyline2& b = back.front.strokes[s];
    CHECK(std::abs(a[0].x - b[0].x) < 1e-5f);
    CHECK(std::abs(a[0].y - b[0].y) < 1e-5f);
    CHECK(b.size() * 10 >= a.size() * 8);
    CHECK(b.size() <= a.size());
  }
}

namespace {
// A left click on the panel's button labelled `label` (ui.h).
void clickPanel(json& events, const char* label) {
  events.push_back({{"type", "press"}, {"button", "left"}, {"panel", label}});
  events.push_back({{"type", "release"}, {"button", "left"}, {"panel", label}});
}
} // namespace

TEST_CASE("viewer panel: name field, add a layer, undo, colour picker, export, no overwrite",
          "[viewer]") {
  gs::test::TempFolder tmp;
  gs::Sketch skirt = gs::readSketch(std::string(GS_SOURCE_DIR) + "/examples/skirt.json");
  std::string glb = tmp.file("skirt.glb"), shown = tmp.file("shown.png");
  std::string picking = tmp.file("picking.png");
  json events = skirtDrags(skirt);
  // Hidden, the panel has no buttons: the click is reported and lands where the cursor was.
  events.push_back({{"type", "key"}, {"key", "f1"}}); // hide
  clickPanel(events, "+ outline");
  events.push_back({{"type", "key"}, {"key", "f1"}}); // show
  // The name field: select all, type (its keys are not shortcuts: N adds no layer), Enter. The
  // name goes past ASCII: the panel's font has it, the overlay lines draw '?' for it.
  clickPanel(events, "##name");
  events.push_back({{"type", "key"}, {"key", "a"}, {"mods", {"ctrl"}}});
  events.push_back({{"type", "key"}, {"key", "n"}});
  events.push_back({{"type", "text"}, {"text", "Jupe plissée – été"}});
  events.push_back({{"type", "key"}, {"key", "enter"}});
  clickPanel(events, "+ outline");
  clickPanel(events, "undo");
  // The colour picker: opened from the current colour, a hue and a shade picked (where ImGui
  // 1.86 lays the popup out in an 800 x 600 window), closed by a click outside it, which starts
  // no stroke: one edit.
  clickPanel(events, "##current");
  for (auto [x, y] : {std::pair{780, 420}, std::pair{700, 300}, std::pair{100, 500}}) {
    if (x == 100) // the picker still open: the garment is drawn in the colour picked
      events.push_back({{"type", "screenshot"}, {"file", picking}});
    events.push_back({{"type", "press"}, {"button", "left"}, {"x", x}, {"y", y}});
    events.push_back({{"type", "release"}, {"button", "left"}, {"x", x}, {"y", y}});
  }
  clickPanel(events, "export");
  clickPanel(events, "export"); // the file exists now: refused (a third would overwrite)
  events.push_back({{"type", "screenshot"}, {"file", shown}});
  Run run = runViewer(tmp, events, "--cpu --export '" + glb + "'", true);
  if (run.skipped)
    return;
  INFO(run.output);
  REQUIRE(run.status == 0); // exit 3 would mean a validation message
  CHECK(run.output.find("no panel button '+ outline' (hidden") != std::string::npos);
  CHECK(run.output.find("renamed 'outline 1' to 'Jupe plissée – été'") != std::string::npos);
  CHECK(run.output.find("added layer 'outline 2'") != std::string::npos);
  CHECK(run.output.find("added layer 'outline 3'") == std::string::npos);
  CHECK(run.output.find("material of 'Jupe plissée – été': cotton") != std::string::npos);
  CHECK(run.output.find("stroke 4") == std::string::npos);
  CHECK(run.output.find("undo: ") != std::string::npos);
  CHECK(run.output.find("wrote " + glb) != std::string::npos);
  CHECK(run.output.find(glb + " exists: not overwritten") != std::string::npos);
  gs::Body exported = gs::loadBody(glb);
  CHECK(exported.mesh.triangleCount() > 1000);
  // While the picker was open the skirt was drawn pink, not in its default red.
  CHECK(countPixels(picking).garment < countPixels(picking).total / 500);
  // The skirt's outline is on screen beside the panel, its classes drawn as without the panel
  // (the garment itself is in the picked colour now).
  PixelCounts counts = countPixels(shown);
  CHECK(counts.silhouette > 200);
  CHECK(counts.border > 100);
}

TEST_CASE("viewer regenerates on the Vulkan path next to its own drawing", "[viewer]") {
  gs::test::TempFolder tmp;
  gs::Sketch skirt = gs::readSketch(std::string(GS_SOURCE_DIR) + "/examples/skirt.json");
  std::string drawn = tmp.file("drawn.png");
  Run run = runViewer(tmp, skirtDrags(skirt), "--gpu --screenshot '" + drawn + "'");
  if (run.skipped)
    return;
  INFO(run.output);
  REQUIRE(run.status == 0);
  CHECK(run.output.find("regeneration on the GPU") != std::string::npos);
  PixelCounts counts = countPixels(drawn);
  CHECK(counts.garment > counts.total / 50);
  CHECK(counts.silhouette > 200);
}

TEST_CASE("viewer opens dropped sketch and body files", "[viewer]") {
  gs::test::TempFolder tmp;
  std::string dress = tmp.file("dress.png"), moved = tmp.file("moved.png");
  std::vector<std::string> bodies = gs::test::sharedBodies();
  json events = json::array();
  events.push_back(
      {{"type", "drop"}, {"files", {std::string(GS_SOURCE_DIR) + "/examples/dress.json"}}});
  events.push_back({{"type", "screenshot"}, {"file", dress}});
  if (!bodies.empty()) {
    events.push_back({{"type", "drop"}, {"files", {bodies.back()}}});
    events.push_back({{"type", "screenshot"}, {"file", moved}});
  } else {
    WARN("no shared bodies: only the sketch drop is checked");
  }
  events.push_back({{"type", "drop"}, {"files", {tmp.file("missing.glb")}}});
  Run run = runViewer(tmp, events, "--cpu");
  if (run.skipped)
    return;
  INFO(run.output);
  REQUIRE(run.status == 0);
  // The dress sketch replaces the (empty) strokes and its garment appears.
  CHECK(run.output.find("dress.json: 4 strokes") != std::string::npos);
  PixelCounts counts = countPixels(dress);
  CHECK(counts.garment > counts.total / 30);
  if (!bodies.empty()) {
    // The new body keeps the strokes, and the dress is regenerated on it.
    PixelCounts onBody = countPixels(moved);
    CHECK(onBody.garment > onBody.total / 30);
  }
  // A file that cannot be opened is reported and changes nothing.
  CHECK(run.output.find("cannot open " + tmp.file("missing.glb")) != std::string::npos);
}

TEST_CASE("viewer autosaves, and offers a crashed session's strokes back", "[viewer]") {
  gs::test::TempFolder tmp;
  gs::Sketch skirt = gs::readSketch(std::string(GS_SOURCE_DIR) + "/examples/skirt.json");
  std::string autosave = tmp.file("autosave.json"), recovered = tmp.file("autosave.recovered.json");
  std::string restored = tmp.file("restored.png");
  // A crashed session: its autosave and a lock naming a process that is not running.
  gs::writeSketch(skirt, autosave);
  std::ofstream(autosave + ".lock") << "2147483000\n";
  json events = json::array();
  events.push_back(key("r")); // Ctrl+R: restore
  events.push_back({{"type", "screenshot"}, {"file", restored}});
  events.push_back({{"type", "key"}, {"key", "n"}}); // an edit after the restore: a new layer
  Run run = runViewer(tmp, events, "--cpu --autosave '" + autosave + "'");
  if (run.skipped)
    return;
  INFO(run.output);
  REQUIRE(run.status == 0);
  CHECK(run.output.find("did not end cleanly") != std::string::npos);
  CHECK(run.output.find("restored 3 strokes") != std::string::npos);
  CHECK(countPixels(restored).garment > countPixels(restored).total / 50);
  // The crashed session's file was moved aside intact; the autosave holds this session's last
  // edit, every layer inline (the restored skirt and the new empty layer above it); a clean exit
  // removed the lock.
  CHECK(gs::readSketch(recovered).front.strokes.size() == 3);
  json saved = json::parse(readText(autosave));
  CHECK(saved["format"] == "garmentsketch-session");
  REQUIRE(saved["layers"].size() == 2);
  CHECK(saved["layers"][0]["sketch"]["front"]["strokes"].size() == 3);
  CHECK(saved["layers"][1]["sketch"]["front"]["strokes"].size() == 0);
  CHECK(saved["active"] == 1);
  CHECK(!std::filesystem::exists(autosave + ".lock"));
}

TEST_CASE("viewer steps the pixel with [ and ] and the voxel with Shift", "[viewer]") {
  gs::test::TempFolder tmp;
  gs::Sketch skirt = gs::readSketch(std::string(GS_SOURCE_DIR) + "/examples/skirt.json");
  std::string coarse = tmp.file("coarse.png");
  json events = skirtDrags(skirt);
  events.push_back({{"type", "key"}, {"key", "]"}});                      // 4 -> 6 mm pixels
  events.push_back({{"type", "key"}, {"key", "]"}, {"mods", {"shift"}}}); // 10 -> 15 mm voxel
  events.push_back({{"type", "screenshot"}, {"file", coarse}});
  events.push_back({{"type", "key"}, {"key", "["}}); // back to 4 mm
  events.push_back({{"type", "key"}, {"key", "m"}}); // cotton
  events.push_back({{"type", "key"}, {"key", "m"}}); // denim
  std::string denim = tmp.file("denim.png"), glb = tmp.file("denim.glb");
  events.push_back({{"type", "screenshot"}, {"file", denim}});
  events.push_back(key("e"));
  Run run = runViewer(tmp, events, "--cpu --pixel 0.004 --export '" + glb + "'");
  if (run.skipped)
    return;
  INFO(run.output);
  REQUIRE(run.status == 0);
  // Each garment shown is reported with its triangles and pixel: fewer at 6 mm.
  auto triangles = [&](const std::string& pixel) {
    size_t at = run.output.find(" triangles at a " + pixel + " mm pixel");
    REQUIRE(at != std::string::npos);
    size_t begin = run.output.rfind(' ', at - 1) + 1;
    return std::stoul(run.output.substr(begin, at - begin));
  };
  size_t at6 = triangles("6"), at4 = triangles("4");
  CHECK(at6 * 2 < at4);
  CHECK(run.output.find("building the distance field at a 15.0 mm voxel") != std::string::npos);
  CHECK(run.output.find("voxel 15.0 mm") != std::string::npos);
  CHECK(countPixels(coarse).garment > countPixels(coarse).total / 50);
  // The denim preset: drawn in its colour (no longer the default red) and exported with it.
  CHECK(run.output.find("material: denim") != std::string::npos);
  CHECK(countPixels(denim).garment < countPixels(denim).total / 1000);
  json gltf = glbJson(glb);
  json colour = gltf["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"];
  std::optional<gs::Material> preset = gs::materialPreset("denim");
  REQUIRE(preset);
  CHECK(std::abs(colour[2].get<float>() - preset->baseColor.z) < 1e-4f);
  CHECK(std::abs(colour[0].get<float>() - preset->baseColor.x) < 1e-4f);
}

TEST_CASE("viewer draws back-view strokes that the command line builds alike", "[viewer]") {
  gs::test::TempFolder tmp;
  gs::Sketch skirt = gs::readSketch(std::string(GS_SOURCE_DIR) + "/examples/skirt.json");
  std::string back = tmp.file("back.png"), saved = tmp.file("saved.json");
  json events = skirtDrags(skirt);
  events.push_back({{"type", "key"}, {"key", "v"}}); // the back view
  // A higher back waist: from the waist's left breakpoint to its right one, arching up 5 cm.
  glm::vec2 left = skirt.front.strokes[0].front(), right = skirt.front.strokes[0].back();
  for (int i = 0; i <= 40; ++i) {
    float t = float(i) / 40.0f;
    glm::vec2 p = left + t * (right - left) + glm::vec2(0.0f, 0.05f * std::sin(3.14159f * t));
    events.push_back({{"type", i == 0 ? "press" : "move"}, {"sketch", {p.x, p.y}}});
  }
  events.push_back({{"type", "release"}, {"button", "left"}});
  events.push_back({{"type", "screenshot"}, {"file", back}});
  events.push_back(key("s"));
  Run run = runViewer(tmp, events, "--cpu --pixel 0.004 --save '" + saved + "'");
  if (run.skipped)
    return;
  INFO(run.output);
  REQUIRE(run.status == 0);
  CHECK(run.output.find("back stroke 1") != std::string::npos);
  CHECK(countPixels(back).garment > countPixels(back).total / 50);
  // The saved sketch has the stroke as its back view, in body coordinates (left end first).
  gs::Sketch reread = gs::readSketch(saved);
  REQUIRE(reread.back);
  REQUIRE(reread.back->strokes.size() == 1);
  CHECK(std::abs(reread.back->strokes[0].front().x - left.x) < 1e-3f);
  // The command line's engine calls on the saved sketch give the garment the viewer showed last.
  size_t viewerTriangles = lastShownTriangles(run.output, "4");
  gs::Body mannequin = gs::buildMannequin();
  gs::OutlineSolverOptions solverOptions;
  solverOptions.field.voxel = 0.01f; // the viewer's default
  gs::OutlineSolver solver(mannequin.mesh, solverOptions);
  gs::OutlineGarmentOptions options;
  options.panel.pixel = 0.004f;
  gs::OutlineGarment garment = gs::buildOutlineGarment(solver, reread, nullptr, options, "saved");
  CHECK(garment.mesh.triangleCount() == viewerTriangles);
}

TEST_CASE("viewer draws a profile garment in its panels and exports it", "[viewer]") {
  gs::test::TempFolder tmp;
  std::string before = tmp.file("before.png"), drawn = tmp.file("profile.png");
  std::string glb = tmp.file("profile.glb");
  json events = json::array();
  events.push_back({{"type", "key"}, {"key", "n"}, {"mods", {"shift"}}}); // a profile layer
  events.push_back({{"type", "key"}, {"key", "m"}});                      // cotton -> denim
  events.push_back({{"type", "key"}, {"key", "m"}}); // -> silk, the red the pixel count knows
  events.push_back({{"type", "screenshot"}, {"file", before}});
  // A long top: from the hips (t 0.45) to below the neck (t 0.82), 3 cm out, then 1 cm; and
  // sleeves to mid-arm, drawn once for both arms (linked).
  // The body stroke with the pen held down at its end: the top is already drawn from the stroke
  // so far (a live preview). The first screenshot ends the replay's batch, so that the second
  // waits for the preview's regeneration, as a user holding the pen sees it.
  std::string early = tmp.file("early.png"), pressed = tmp.file("pressed.png");
  profileDrag(events, "body", line(0.45f, 0.03f, 0.82f, 0.01f));
  json release = events.back();
  events.erase(events.size() - 1);
  events.push_back({{"type", "screenshot"}, {"file", early}});
  events.push_back({{"type", "screenshot"}, {"file", pressed}});
  events.push_back(release);
  profileDrag(events, "arm", line(0.0f, 0.02f, 0.45f, 0.02f));
  events.push_back({{"type", "screenshot"}, {"file", drawn}});
  events.push_back(key("e"));
  // Skirt mode, then the arms separated: a longer right sleeve drawn for the right arm only,
  // with Shift (added beside the linked one, which a plain drag over it would have replaced).
  events.push_back({{"type", "key"}, {"key", "k"}});
  events.push_back({{"type", "key"}, {"key", "l"}});
  events.push_back({{"type", "key"}, {"key", "a"}});
  profileDrag(events, "arm", line(0.0f, 0.02f, 0.7f, 0.02f), true);
  std::string dir = tmp.file("session");
  events.push_back({{"type", "key"}, {"key", "s"}, {"mods", {"ctrl", "shift"}}});
  // Clicks on the layer list: the (empty) outline layer's name selects it, the profile layer's
  // colour swatch hides it, so nothing red is left on screen.
  std::string hidden = tmp.file("hidden.png");
  events.push_back({{"type", "press"}, {"button", "left"}, {"layer", {0, "name"}}});
  events.push_back({{"type", "release"}, {"button", "left"}});
  events.push_back({{"type", "press"}, {"button", "left"}, {"layer", {1, "swatch"}}});
  events.push_back({{"type", "release"}, {"button", "left"}});
  events.push_back({{"type", "screenshot"}, {"file", hidden}});
  Run run = runViewer(tmp, events, "--cpu --export '" + glb + "' --session '" + dir + "'");
  if (run.skipped)
    return;
  INFO(run.output);
  REQUIRE(run.status == 0);
  CHECK(run.output.find("body stroke 1") != std::string::npos);
  CHECK(run.output.find("arms stroke 1") != std::string::npos);
  // Before the strokes there is no garment; after them the silk top covers much of the left half
  // (the orbit view beside the panels).
  PixelCounts none = countPixels(before), top = countPixels(drawn);
  CHECK(none.garment < none.total / 1000);
  CHECK(top.garment > top.total / 40);
  PixelCounts held = countPixels(pressed);
  CHECK(held.garment > held.total / 50);
  // The export: one node, named after the layer, with the garment's triangles.
  gs::Body exported = gs::loadBody(glb);
  CHECK(exported.mesh.triangleCount() > 1000);
  CHECK(meshNodeNames(glbJson(glb)) == std::vector<std::string>{"profile 1"});
  CHECK(run.output.find("selected layer 1 'outline 1'") != std::string::npos);
  CHECK(run.output.find("hidden 'profile 1'") != std::string::npos);
  CHECK(countPixels(hidden).garment < countPixels(hidden).total / 1000);
  // The saved design is what was drawn: skirt mode, both arms with the linked sleeve, the right
  // one with the separate longer sleeve too; the design reader takes it.
  CHECK(run.output.find("right arm stroke 2") != std::string::npos);
  gs::Design design = gs::readDesign(dir + "/design.json");
  REQUIRE(design.garments.size() == 1);
  const gs::GarmentDesign& g = design.garments[0];
  CHECK(g.mode == gs::LowerMode::Skirt);
  CHECK(g.material.preset == "silk");
  CHECK(g.strokes[int(gs::AxisId::Body)].size() == 1);
  CHECK(g.strokes[int(gs::AxisId::LeftArm)].size() == 1);
  REQUIRE(g.strokes[int(gs::AxisId::RightArm)].size() == 2);
  CHECK(g.strokes[int(gs::AxisId::RightArm)][1].back().t > 0.65f);
  // The engine's profile stage on the saved design, on the viewer's field (the default 1 cm
  // voxel) and the body's fitted axes, gives the garment the viewer showed last.
  size_t viewerTriangles = lastShownTriangles(run.output, "2");
  gs::Body mannequin = gs::buildMannequin();
  gs::OutlineSolverOptions solverOptions;
  solverOptions.field.voxel = 0.01f;
  gs::OutlineSolver solver(mannequin.mesh, solverOptions);
  std::vector<gs::ProfileGarment> garments = gs::buildProfileGarments(
      solver.field(), gs::fitAxes(mannequin, "mannequin"), design, "saved");
  REQUIRE(garments.size() == 1);
  CHECK(garments[0].mesh.triangleCount() == viewerTriangles);
}

TEST_CASE("viewer builds profile layers on the Vulkan path as on the CPU", "[viewer]") {
  gs::test::TempFolder tmp;
  json events = json::array();
  events.push_back({{"type", "key"}, {"key", "n"}, {"mods", {"shift"}}}); // a profile layer
  profileDrag(events, "body", line(0.45f, 0.03f, 0.82f, 0.01f));
  profileDrag(events, "arm", line(0.0f, 0.02f, 0.45f, 0.02f));
  events.push_back(key("e")); // export
  std::string cpuGlb = tmp.file("cpu.glb"), gpuGlb = tmp.file("gpu.glb");
  Run cpu = runViewer(tmp, events, "--cpu --export '" + cpuGlb + "'");
  if (cpu.skipped)
    return;
  Run gpu = runViewer(tmp, events, "--gpu --export '" + gpuGlb + "'");
  INFO(cpu.output);
  INFO(gpu.output);
  REQUIRE(cpu.status == 0);
  REQUIRE(gpu.status == 0);
  CHECK(gpu.output.find("regeneration on the GPU") != std::string::npos);
  size_t triangles = lastShownTriangles(cpu.output, "2");
  CHECK(triangles > 1000);
  CHECK(lastShownTriangles(gpu.output, "2") == triangles);
  CHECK(gs::loadBody(gpuGlb).mesh.triangleCount() == gs::loadBody(cpuGlb).mesh.triangleCount());
}

TEST_CASE("viewer layers an outline skirt and a profile top, saves, reopens and undoes",
          "[viewer]") {
  gs::test::TempFolder tmp;
  gs::Sketch skirt = gs::readSketch(std::string(GS_SOURCE_DIR) + "/examples/skirt.json");
  std::string glb = tmp.file("outfit.glb"), dir = tmp.file("session"), undone = tmp.file("u.png");
  std::string autosave = tmp.file("autosave.json");
  json events = skirtDrags(skirt);
  events.push_back({{"type", "key"}, {"key", "n"}, {"mods", {"shift"}}});
  profileDrag(events, "body", line(0.55f, 0.02f, 0.82f, 0.01f));
  events.push_back({{"type", "key"}, {"key", "f2"}}); // rename it "top"
  for (const char* k : {"backspace", "backspace", "backspace", "backspace", "backspace",
                        "backspace", "backspace", "backspace", "backspace", "t", "o", "p", "enter"})
    events.push_back({{"type", "key"}, {"key", k}});
  events.push_back(key("e"));
  events.push_back({{"type", "key"}, {"key", "s"}, {"mods", {"ctrl", "shift"}}});
  events.push_back(key("z")); // the rename
  events.push_back(key("z")); // the profile stroke
  events.push_back(key("z")); // the layer
  events.push_back({{"type", "screenshot"}, {"file", undone}});
  Run run = runViewer(tmp, events,
                      "--cpu --pixel 0.004 --export '" + glb + "' --session '" + dir +
                          "' --autosave '" + autosave + "'");
  if (run.skipped)
    return;
  INFO(run.output);
  REQUIRE(run.status == 0);
  CHECK(run.output.find("renamed 'profile 1' to 'top'") != std::string::npos);
  // Two layers exported: two nodes, innermost first, named after their layers.
  CHECK(meshNodeNames(glbJson(glb)) == std::vector<std::string>{"outline 1", "top"});
  // The session folder: the files the command line reads.
  json session = json::parse(readText(dir + "/session.json"));
  REQUIRE(session["layers"].size() == 2);
  CHECK(session["layers"][1]["name"] == "top");
  gs::Sketch layer0 = gs::readSketch(dir + "/" + session["layers"][0]["sketch"].get<std::string>());
  CHECK(layer0.front.strokes.size() == 3);
  gs::Design design = gs::readDesign(dir + "/design.json");
  REQUIRE(design.garments.size() == 1);
  CHECK(design.garments[0].name == "top");
  CHECK(design.garments[0].strokes[int(gs::AxisId::Body)].size() == 1);
  // Three undos took the layer away again: the autosave holds one layer, the skirt, and the
  // skirt alone is drawn (red).
  json saved = json::parse(readText(autosave));
  CHECK(saved["layers"].size() == 1);
  CHECK(countPixels(undone).garment > countPixels(undone).total / 50);

  // The saved folder opens again with both garments, and exports both.
  std::string again = tmp.file("again.glb");
  json none = json::array();
  none.push_back(key("e"));
  Run reopened =
      runViewer(tmp, none, "--cpu --pixel 0.004 --open '" + dir + "' --export '" + again + "'");
  INFO(reopened.output);
  REQUIRE(reopened.status == 0);
  CHECK(meshNodeNames(glbJson(again)) == std::vector<std::string>{"outline 1", "top"});
}

namespace {

// Replays `events` (two layers drawn, the outline layer at 0 beneath the layer at 1), then hides
// layer 0, exports the upper layer alone (its node named `upperName`) and saves the session, at
// a 4 mm pixel and a 15 mm voxel. Returns the lowest signed distance of the export's vertices
// to the solid of the outline garment that the saved first layer's strokes build at the same
// sizes (what the viewer built beneath), or nullopt when the viewer could not run.
// `alsoCheck` gets the session folder and the lower garment, for more checks on them.
std::optional<float> lowestOverFirstLayer(
    json events, const std::string& upperName, const std::string& lowerName,
    const std::function<void(const std::string&, const gs::TriangleMesh&)>& alsoCheck = {}) {
  gs::test::TempFolder tmp;
  std::string glb = tmp.file("upper.glb"), dir = tmp.file("session");
  events.push_back({{"type", "press"}, {"button", "left"}, {"layer", {0, "swatch"}}});
  events.push_back({{"type", "release"}, {"button", "left"}});
  events.push_back(key("e"));
  events.push_back({{"type", "key"}, {"key", "s"}, {"mods", {"ctrl", "shift"}}});
  Run run =
      runViewer(tmp, events,
                "--cpu --pixel 0.004 --voxel 0.015 --export '" + glb + "' --session '" + dir + "'");
  if (run.skipped)
    return std::nullopt;
  INFO(run.output);
  REQUIRE(run.status == 0);
  CHECK(meshNodeNames(glbJson(glb)) == std::vector<std::string>{upperName});
  gs::TriangleMesh upper = gs::loadBody(glb).mesh;
  REQUIRE(upper.triangleCount() > 100);
  json session = json::parse(readText(dir + "/session.json"));
  REQUIRE(session["layers"].size() == 2);
  gs::Sketch drawn = gs::readSketch(dir + "/" + session["layers"][0]["sketch"].get<std::string>());
  gs::OutlineSolverOptions solverOptions;
  solverOptions.field.voxel = 0.015f;
  gs::OutlineSolver solver(gs::buildMannequin().mesh, solverOptions);
  gs::OutlineGarmentOptions options;
  options.panel.pixel = 0.004f;
  gs::OutlineGarment lower = gs::buildOutlineGarment(solver, drawn, nullptr, options, lowerName);
  if (alsoCheck)
    alsoCheck(dir, lower.mesh);
  return gs::lowestSolidDistance(lower.mesh, upper, 0.003f);
}

} // namespace

TEST_CASE("viewer fits an outline layer over the one beneath it, hidden or not", "[viewer]") {
  // The dress, then a robe in a second outline layer; the dress is hidden (it still shapes the
  // robe) and the robe alone exported. Every vertex of the export stays at least half the gap
  // outside the dress, where the robe fitted to the body alone cuts into it (test_layers.cpp).
  gs::Sketch dress = gs::readSketch(std::string(GS_SOURCE_DIR) + "/examples/dress.json");
  gs::Sketch robe = gs::readSketch(std::string(GS_SOURCE_DIR) + "/examples/robe.json");
  json events = skirtDrags(dress);
  events.push_back({{"type", "key"}, {"key", "n"}}); // an outline layer above
  for (const json& e : skirtDrags(robe))
    events.push_back(e);
  std::optional<float> lowest = lowestOverFirstLayer(events, "outline 2", "dress");
  if (!lowest)
    return;
  CAPTURE(*lowest);
  CHECK(*lowest >= 0.5f * gs::LayerOptions{}.gap);
}

TEST_CASE("viewer profile layers enclose the outline layer beneath them", "[viewer]") {
  // The pullover in an outline layer, then a tight profile top (2 cm to 1 cm from the body) in a
  // profile layer above it: the design encloses the pullover's ground, so every vertex of the
  // top (exported alone, the pullover hidden) stays at least half the gap outside the pullover.
  gs::Sketch pullover = gs::readSketch(std::string(GS_SOURCE_DIR) + "/examples/pullover.json");
  json events = skirtDrags(pullover);
  events.push_back({{"type", "key"}, {"key", "n"}, {"mods", {"shift"}}});
  profileDrag(events, "body", line(0.55f, 0.02f, 0.82f, 0.01f));
  // The saved design (the command line's input) built on the body alone cuts into the pullover,
  // so the check below can fail.
  auto alone = [](const std::string& dir, const gs::TriangleMesh& lower) {
    gs::Design design = gs::readDesign(dir + "/design.json");
    gs::OutlineSolverOptions solverOptions;
    solverOptions.field.voxel = 0.015f;
    gs::Body body = gs::buildMannequin();
    gs::OutlineSolver solver(body.mesh, solverOptions);
    std::vector<gs::ProfileGarment> top = gs::buildProfileGarments(
        solver.field(), gs::fitAxes(body, "mannequin"), design, "design.json");
    REQUIRE(top.size() == 1);
    float cut = gs::lowestSolidDistance(lower, top[0].mesh, 0.003f);
    CAPTURE(cut);
    CHECK(cut < 0.0f);
  };
  std::optional<float> lowest = lowestOverFirstLayer(events, "profile 1", "pullover", alone);
  if (!lowest)
    return;
  CAPTURE(*lowest);
  CHECK(*lowest >= 0.5f * gs::LayerOptions{}.gap);
}
