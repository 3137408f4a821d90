// The --replay events file (docs/viewer-events.md) parsed into InputEvents.
#include "replay.h"

#include <cmath>

#include <GLFW/glfw3.h>
#include <nlohmann/json.hpp>

#include "body_io.h"
#include "error.h"
#include "json_input.h"

namespace gs::viewer {
namespace {

using nlohmann::json;

double number(const json& e, const char* key, const std::string& where) {
  auto it = e.find(key);
  if (it == e.end() || !it->is_number())
    throw InputError(where + ": \"" + key + "\" must be a number");
  double v = it->get<double>();
  if (!std::isfinite(v))
    throw InputError(where + ": \"" + key + "\" is not finite");
  return v;
}

MouseButton button(const json& e, const std::string& where) {
  std::string name = e.value("button", std::string("left"));
  if (name == "left")
    return MouseButton::Left;
  if (name == "right")
    return MouseButton::Right;
  if (name == "middle")
    return MouseButton::Middle;
  throw InputError(where + ": unknown button \"" + name + "\" (left, right or middle)");
}

// The event's "mods" (a key's, or a button's held while it is pressed) as GLFW_MOD_* bits.
int modifiers(const json& e, const std::string& where) {
  if (!e.contains("mods"))
    return 0;
  if (!e["mods"].is_array())
    throw InputError(where + ": \"mods\" must be an array of names");
  int mods = 0;
  for (const json& m : e["mods"]) {
    std::string mod = m.is_string() ? m.get<std::string>() : "";
    if (mod == "ctrl")
      mods |= GLFW_MOD_CONTROL;
    else if (mod == "shift")
      mods |= GLFW_MOD_SHIFT;
    else if (mod == "alt")
      mods |= GLFW_MOD_ALT;
    else
      throw InputError(where + ": unknown modifier (ctrl, shift or alt)");
  }
  return mods;
}

} // namespace

int keyFromName(const std::string& name) {
  if (name.size() == 1 && name[0] >= 'a' && name[0] <= 'z')
    return GLFW_KEY_A + (name[0] - 'a');
  if (name.size() == 1 && name[0] >= '0' && name[0] <= '9')
    return GLFW_KEY_0 + (name[0] - '0');
  if (name == "tab")
    return GLFW_KEY_TAB;
  if (name == "escape")
    return GLFW_KEY_ESCAPE;
  if (name == "enter")
    return GLFW_KEY_ENTER;
  if (name == "space")
    return GLFW_KEY_SPACE;
  if (name == "delete")
    return GLFW_KEY_DELETE;
  if (name == "backspace")
    return GLFW_KEY_BACKSPACE;
  if (name == "home")
    return GLFW_KEY_HOME;
  if (name == "pageup")
    return GLFW_KEY_PAGE_UP;
  if (name == "pagedown")
    return GLFW_KEY_PAGE_DOWN;
  if (name == "-")
    return GLFW_KEY_MINUS;
  if (name == "[")
    return GLFW_KEY_LEFT_BRACKET;
  if (name == "]")
    return GLFW_KEY_RIGHT_BRACKET;
  if (name.size() >= 2 && name.size() <= 3 && name[0] == 'f') {
    int n = 0;
    for (size_t i = 1; i < name.size(); ++i) {
      if (name[i] < '0' || name[i] > '9')
        return -1;
      n = n * 10 + (name[i] - '0');
    }
    if (n >= 1 && n <= 12)
      return GLFW_KEY_F1 + (n - 1);
  }
  return -1;
}

std::vector<ReplayEvent> parseReplay(const std::string& text, const std::string& source) {
  json_input::checkNesting(text, 64, source); // nlohmann's parser recurses
  json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object())
    throw InputError(source + ": not a JSON object");
  if (doc.value("format", std::string()) != "garmentsketch-events")
    throw InputError(source + ": \"format\" must be \"garmentsketch-events\"");
  if (!doc.contains("version") || doc["version"] != 1)
    throw InputError(source + ": \"version\" must be 1");
  auto events = doc.find("events");
  if (events == doc.end() || !events->is_array())
    throw InputError(source + ": \"events\" must be an array");
  std::vector<ReplayEvent> result;
  for (size_t i = 0; i < events->size(); ++i) {
    const json& e = (*events)[i];
    std::string where = source + ": event " + std::to_string(i);
    if (!e.is_object() || !e.contains("type") || !e["type"].is_string())
      throw InputError(where + ": not an object with a \"type\" string");
    std::string type = e["type"].get<std::string>();
    ReplayEvent r;
    InputEvent& ev = r.event;
    if (type == "move" || type == "press" || type == "release") {
      if (type != "move") {
        ev.button = button(e, where);
        ev.mods = modifiers(e, where);
      }
      if (e.contains("sketch")) {
        const json& p = e["sketch"];
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
          throw InputError(where + ": \"sketch\" must be [x, y] in metres");
        r.sketchPosition = true;
        r.sketch = {p[0].get<float>(), p[1].get<float>()};
        if (!std::isfinite(r.sketch.x) || !std::isfinite(r.sketch.y))
          throw InputError(where + ": \"sketch\" is not finite");
      } else if (e.contains("profile")) {
        const json& p = e["profile"];
        std::string panel = p.is_array() && p.size() == 3 && p[0].is_string()
                                ? p[0].get<std::string>()
                                : std::string();
        if ((panel != "body" && panel != "arm") || !p[1].is_number() || !p[2].is_number())
          throw InputError(where + ": \"profile\" must be [\"body\" or \"arm\", t, d metres]");
        r.panelPosition = true;
        r.panel = panel == "body" ? 0 : 1;
        r.profile = {p[1].get<float>(), p[2].get<float>()};
        if (!std::isfinite(r.profile.x) || !std::isfinite(r.profile.y))
          throw InputError(where + ": \"profile\" is not finite");
      } else if (e.contains("layer")) {
        const json& p = e["layer"];
        if (!p.is_array() || p.size() != 2 || !p[0].is_number_unsigned() || !p[1].is_string() ||
            (p[1] != "name" && p[1] != "swatch"))
          throw InputError(where + ": \"layer\" must be [index, \"name\" or \"swatch\"]");
        r.layerPosition = true;
        r.layer = p[0].get<size_t>();
        r.swatch = p[1] == "swatch";
      } else if (e.contains("panel")) {
        if (!e["panel"].is_string() || e["panel"].get<std::string>().empty())
          throw InputError(where + ": \"panel\" must be a button's label");
        r.panelButton = e["panel"].get<std::string>();
      } else if (e.contains("x") || type == "move") {
        ev.position = {number(e, "x", where), number(e, "y", where)};
      } else {
        ev.type = type == "press" ? EventType::Press : EventType::Release;
        result.push_back(r);
        continue;
      }
      // A press or release with a position is a move there first, as a real cursor would be.
      if (type != "move") {
        ReplayEvent move = r;
        move.event.type = EventType::Move;
        result.push_back(move);
        r.sketchPosition = false;
        r.panelPosition = false;
        r.layerPosition = false;
        r.panelButton.clear();
        ev.type = type == "press" ? EventType::Press : EventType::Release;
      } else {
        ev.type = EventType::Move;
      }
    } else if (type == "scroll") {
      ev.type = EventType::Scroll;
      ev.scroll = {e.contains("dx") ? number(e, "dx", where) : 0.0, number(e, "dy", where)};
    } else if (type == "key") {
      ev.type = EventType::Key;
      std::string name = e.value("key", std::string());
      ev.key = keyFromName(name);
      if (ev.key < 0)
        throw InputError(where + ": unknown key \"" + name + "\"");
      ev.mods = modifiers(e, where);
    } else if (type == "text") {
      // Valid UTF-8: the JSON parser refuses anything else.
      if (!e.contains("text") || !e["text"].is_string() || e["text"].get<std::string>().empty())
        throw InputError(where + ": a text event needs \"text\", a non-empty string");
      ev.type = EventType::Text;
      ev.text = e["text"].get<std::string>();
    } else if (type == "drop") {
      ev.type = EventType::Drop;
      if (!e.contains("files") || !e["files"].is_array() || e["files"].empty())
        throw InputError(where + ": a drop needs \"files\", an array of paths");
      for (const json& f : e["files"]) {
        if (!f.is_string())
          throw InputError(where + ": \"files\" must hold strings");
        ev.files.push_back(f.get<std::string>());
      }
    } else if (type == "screenshot") {
      ev.type = EventType::Screenshot;
      ev.file = e.value("file", std::string());
      if (ev.file.empty())
        throw InputError(where + ": a screenshot needs \"file\"");
    } else {
      throw InputError(where + ": unknown type \"" + type + "\"");
    }
    result.push_back(r);
  }
  return result;
}

std::vector<ReplayEvent> readReplay(const std::string& path) {
  return parseReplay(readWholeFile(path), path);
}

} // namespace gs::viewer
