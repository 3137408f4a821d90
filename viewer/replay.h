#pragma once
// Recorded input for --replay: the events file of docs/viewer-events.md, parsed into the
// InputEvents that live input produces (input.h).
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "input.h"

namespace gs::viewer {

// One event of the file. A Move may be given in sketch coordinates (body x, y metres of the
// front view) instead of window pixels; the viewer converts it through its current front view
// when the event is played, then handles it as a window-pixel Move.
// Likewise a "profile" position, (t, d) in a profile-mode panel (0 body, 1 arm), is converted
// through the panels' current layout.
struct ReplayEvent {
  InputEvent event;
  bool sketchPosition = false;
  glm::vec2 sketch{0.0f};
  bool panelPosition = false;
  int panel = 0;
  glm::vec2 profile{0.0f}; // (t, d metres)
  // A "layer" position: layer `layer`'s row of the layer list (its colour swatch with `swatch`).
  bool layerPosition = false;
  size_t layer = 0;
  bool swatch = false;
  // A "panel" position: the centre of the panel's button labelled so (ui.h, Ui::buttonCentre).
  std::string panelButton;
};

// Parses an events file. Throws InputError "<source>: event 4: <fault>" for malformed JSON, a
// wrong "format" or "version", an unknown type, button, key or modifier, or a missing or
// non-finite field.
std::vector<ReplayEvent> parseReplay(const std::string& text, const std::string& source);
std::vector<ReplayEvent> readReplay(const std::string& path);

// The GLFW key code of a key name in an events file ("a".."z", "0".."9", "tab", "escape",
// "enter", "space", "delete", "backspace", "home", "pageup", "pagedown", "[", "]", "-",
// "f1".."f12"), or -1.
int keyFromName(const std::string& name);

} // namespace gs::viewer
