#pragma once
// Input events as the viewer handles them. The GLFW callbacks (main.cpp) and the --replay file
// (replay.h) both produce these and hand them to App::handle, so a replayed session takes exactly
// the path that live mouse and keyboard input takes.
#include <string>
#include <vector>

#include <glm/vec2.hpp>

namespace gs::viewer {

enum class EventType {
  Move,       // the cursor moved to `position`
  Press,      // `button` went down (at the last cursor position)
  Release,    // `button` went up
  Scroll,     // wheel by `scroll` (y > 0: away from the user, i.e. zoom in)
  Key,        // `key` pressed with `mods`
  Screenshot, // replay only: save the next drawn frame to `file`
  Drop,       // `files` dropped on the window: a body (.glb, .gltf, .obj) or a sketch (.json)
  Text,       // `text` typed (after its keys), for the panel's text fields
};

enum class MouseButton { Left = 0, Right = 1, Middle = 2 };

struct InputEvent {
  EventType type = EventType::Move;
  glm::dvec2 position{0.0}; // Move: window coordinates (pixels, origin top left, y down)
  MouseButton button = MouseButton::Left;
  glm::dvec2 scroll{0.0};
  int key = 0;      // a GLFW_KEY_* code
  int mods = 0;     // GLFW_MOD_* bits
  std::string text; // Text: UTF-8
  std::string file;
  std::vector<std::string> files;
};

} // namespace gs::viewer
