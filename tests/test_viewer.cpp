// garmentsketch-viewer end to end under Xvfb and lavapipe: the example skirt's strokes, turned
// into recorded mouse events, are replayed through the viewer's input path with the Vulkan
// validation layer on. Checks that the garment appears on screen with its segments classified,
// that undo removes it, that the export is a glTF the project's loader reads back with
// triangles, and that a second export does not overwrite the first. Skips with a message when
// the viewer was not built (no GLFW) or xvfb-run is missing.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#include "body_io.h"
#include "sketch.h"
#include "test_util.h"

namespace {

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

} // namespace

TEST_CASE("viewer replays the example skirt, undoes it and exports it", "[viewer]") {
#ifndef GS_VIEWER_EXE
  WARN("skipped: garmentsketch-viewer was not built (GLFW not found)");
  return;
#else
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) {
    WARN("skipped: xvfb-run is not installed (Debian package xvfb)");
    return;
  }
  gs::test::TempFolder tmp;
  gs::Sketch skirt = gs::readSketch(std::string(GS_SOURCE_DIR) + "/examples/skirt.json");
  REQUIRE(skirt.front.strokes.size() == 3);

  // Each stroke becomes a left-button drag, positions given in sketch metres (the viewer maps
  // them to window pixels through its front view, then handles them as cursor moves).
  using nlohmann::json;
  json events = json::array();
  for (const gs::Polyline2& stroke : skirt.front.strokes) {
    events.push_back(
        {{"type", "press"}, {"button", "left"}, {"sketch", {stroke[0].x, stroke[0].y}}});
    for (size_t i = 1; i < stroke.size(); ++i)
      events.push_back({{"type", "move"}, {"sketch", {stroke[i].x, stroke[i].y}}});
    events.push_back({{"type", "release"}, {"button", "left"}});
  }
  std::string drawn = tmp.file("drawn.png"), undone = tmp.file("undone.png");
  std::string glb = tmp.file("skirt.glb"), log = tmp.file("log.txt");
  events.push_back({{"type", "screenshot"}, {"file", drawn}});
  events.push_back({{"type", "key"}, {"key", "e"}, {"mods", {"ctrl"}}}); // export
  events.push_back({{"type", "key"}, {"key", "z"}, {"mods", {"ctrl"}}}); // undo the last stroke
  events.push_back({{"type", "screenshot"}, {"file", undone}});
  events.push_back({{"type", "key"}, {"key", "y"}, {"mods", {"ctrl"}}}); // redo
  events.push_back({{"type", "key"}, {"key", "e"}, {"mods", {"ctrl"}}}); // refused: exists
  json file = {{"format", "garmentsketch-events"}, {"version", 1}, {"events", events}};
  std::string eventsPath = tmp.file("events.json");
  std::ofstream(eventsPath) << file.dump();

  std::string command = std::string("xvfb-run -a -s '-screen 0 1024x768x24' '") + GS_VIEWER_EXE +
                        "' --validation --window 800x600 --replay '" + eventsPath + "' --export '" +
                        glb + "' > '" + log + "' 2>&1";
  int status = std::system(command.c_str());
  std::string output = readText(log);
  INFO(output);
  if (output.find("cannot draw: no Vulkan") != std::string::npos) {
    WARN("skipped: no Vulkan device to draw on");
    return;
  }
  REQUIRE(status == 0); // exit 3 would mean a validation message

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

  // The export reads back through the project's loader, with triangles.
  gs::Body exported = gs::loadBody(glb);
  CHECK(exported.mesh.triangleCount() > 1000);
  CHECK(output.find("wrote " + glb) != std::string::npos);
  CHECK(output.find(glb + " exists: not overwritten") != std::string::npos);
#endif
}
