#pragma once
// The viewer's panel, drawn with Dear ImGui (Debian's libimgui-dev, its Vulkan backend in the
// renderer's render pass): the layer list with its operations, the active layer's colour and
// material, the mode, the body's display, the pixel and voxel sizes, undo and redo, export and
// save, and the status line. It owns no behaviour: each button sends the key that does the same
// (App::onKey, through the event loop, so a button that writes a file waits for a distance field
// still being built as the key does), and the colour and material pickers call
// Session::setMaterial, as the C and M keys do.
//
// Input reaches ImGui from the viewer's own event path (input.h), not from GLFW callbacks, so a
// --replay drives the panel exactly as the mouse does. ImGui 1.86 reads the mouse buttons once a
// frame, so each button event runs an ImGui frame of its own (widgets built, nothing drawn):
// a press and its release handled before one drawn frame would otherwise be lost.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <vulkan/vulkan.h>

#include "input.h"

namespace gs::gpu {
class Context;
}

namespace gs::viewer {

class App;
class Renderer;

class Ui {
public:
  // Creates the ImGui context and its Vulkan objects for `renderer`'s render pass (the font
  // texture uploaded at once). `scale` is the window's content scale (glfwGetWindowContentScale:
  // the system's UI scale), which sizes the font, the widgets and the panel's width; it is kept
  // in [1, 4]. Throws VulkanError naming the failed call.
  Ui(gpu::Context& ctx, Renderer& renderer, float scale = 1.0f);
  ~Ui();
  Ui(const Ui&) = delete;
  Ui& operator=(const Ui&) = delete;

  // Feeds one event. True when the panel takes it: a press or a scroll over the panel, the
  // release of a press it took, a move while one of its widgets is held. Moves are always
  // followed (the panel's hover); a key or a typed character is taken while a text field has the
  // keyboard, and F1 always (it hides and shows the panel). Key
  // presses its buttons make are appended to `actions`, for the caller to handle as typed keys.
  bool handle(const InputEvent& event, glm::vec2 windowSize, App& app,
              std::vector<InputEvent>& actions);
  // Builds the panel for the frame about to be drawn (its actions appended as in handle); then
  // record() draws it inside the render pass (FrameParams::recordUi).
  void frame(glm::vec2 windowSize, App& app, std::vector<InputEvent>& actions);
  void record(VkCommandBuffer cmd);
  // The width, in window coordinates, of the strip at the window's right that the panel docks
  // in (0 while hidden); the views take the rest.
  float width() const;
  // The centre, in window coordinates, of the button labelled `label` (or of the name field,
  // "##name") as last built (replayed
  // "panel" positions, docs/viewer-events.md); nullopt when the panel is hidden or has none.
  std::optional<glm::vec2> buttonCentre(const std::string& label) const;

private:
  // One ImGui frame: new frame, the panel's widgets, end (and, with `draw`, its draw data).
  void run(glm::vec2 windowSize, App& app, std::vector<InputEvent>& actions, bool draw);
  void build(App& app, std::vector<InputEvent>& actions);
  // The last item's centre, for buttonCentre(label).
  void keepCentre(const char* label);
  // A button that sends `key` (with `mods`), its key named in the tooltip; its centre is kept.
  void keyButton(const char* label, const char* keyName, int key, int mods,
                 std::vector<InputEvent>& actions, bool enabled = true);

  gpu::Context& ctx_;
  float scale_ = 1.0f;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  glm::vec2 cursor_{-1.0f};
  bool down_[3] = {false, false, false}; // the buttons pressed on the panel, until released
  float wheel_ = 0.0f;
  bool drawn_ = false; // the last run() made draw data
  bool shown_ = true;  // F1 hides and shows the panel
  char name_[64] = {}; // the name field's text
  bool nameActive_ = false;
  glm::vec3 picked_{0.0f}; // the colour picker's colour while it is open
  bool picking_ = false;
  std::map<std::string, glm::vec2> buttons_;
};

} // namespace gs::viewer
