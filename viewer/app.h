#pragma once
// The viewer's controller: turns input events (input.h) into camera moves and session edits
// (session.h), and describes each frame for the renderer (renderer.h). Owns no algorithm.
//
// Controls (docs/viewer.md): Tab switches between outline mode (the orthographic front view;
// the left button draws strokes) and orbit mode (left drag orbits). In both, right or middle drag
// pans and the wheel zooms. F resets to the front view, B cycles the body solid / translucent /
// hidden, Ctrl+Z undoes a stroke, Ctrl+Y or Ctrl+Shift+Z redoes it, Ctrl+E exports the garment,
// Ctrl+S saves the strokes as a sketch file (for either, a second press in a row overwrites an
// existing file), F12 saves a screenshot, Escape drops the stroke being drawn, Ctrl+Q quits.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "autosave.h"
#include "camera.h"
#include "input.h"
#include "renderer.h"
#include "session.h"

namespace gs::viewer {

enum class Mode { Outline, Orbit };

struct AppOptions {
  std::string exportPath = "garment.glb";
  std::string savePath = "sketch.json"; // Ctrl+S: the strokes as a sketch file
  bool overwrite = false; // exports and saves may replace an existing file without asking
  bool exportWithBody = false;
  std::string screenshotPath = "screenshot.png"; // F12
  Autosave* autosave = nullptr; // written after every edit; Ctrl+R restores a crashed session
};

class App {
public:
  App(Session& session, const AppOptions& options);

  // Handles one event; `windowSize` is the window's size in window coordinates.
  void handle(const InputEvent& event, glm::vec2 windowSize);
  // The frame to draw for a framebuffer of `framebuffer` pixels; uploads changed meshes.
  FrameParams frame(Renderer& renderer, glm::vec2 windowSize, glm::uvec2 framebuffer);
  // The front view's mapping for a window of `windowSize`: sketch = origin + scale * (x, -y) for
  // window pixel (x, y) (printed at startup for scripts that drive the window, docs/viewer.md).
  glm::vec2 frontOrigin(glm::vec2 windowSize) const { return front_.toSketch({0, 0}, windowSize); }
  float frontScale(glm::vec2 windowSize) const { return front_.metresPerPixel(windowSize); }
  // Window coordinates of a sketch point through the current front view (replayed "sketch"
  // positions).
  glm::vec2 sketchToWindow(glm::vec2 sketch, glm::vec2 windowSize) const;

  // Switches to another session (a new body), resetting the views to it.
  void setSession(Session& session);
  // Files dropped on the window (or replayed drops) not yet opened; cleared by the call. Opening
  // them needs a new Session for a body, which main() builds.
  std::vector<std::string> takeDroppedFiles();
  // A distance-field voxel asked for (Shift+[ or Shift+]) and not yet applied: it needs a new
  // Session, which main() builds. Cleared by the call.
  std::optional<float> takeVoxelRequest();
  Mode mode() const { return mode_; }
  // Ctrl+Q was pressed: the window should close.
  bool quitRequested() const { return quit_; }
  // A screenshot asked for (F12 or a replayed screenshot event) and not yet taken: its file.
  std::optional<std::string> takeScreenshotRequest();
  // One line for the title bar: the mode, the last edit and the regeneration.
  std::string statusLine() const;
  // The last frame's time, shown in the status line.
  void setFrameMs(double ms) { frameMs_ = ms; }
  // Work running in the background (a new body's distance field), shown in the status line;
  // empty when none.
  void setBackgroundNote(std::string note) { backgroundNote_ = std::move(note); }
  // Messages for stdout (exports, refusals, edits), in order; cleared by the call.
  std::vector<std::string> takeMessages();

private:
  void onKey(int key, int mods);
  void resetView();
  // False (with a message) when `path` exists and neither --overwrite nor a second Ctrl+key
  // press in a row allows replacing it.
  bool mayWrite(int key, const std::string& path, const char* keyName);
  void exportGarment();
  void saveSketch();
  void restoreRecovered();
  void buildOverlay(std::vector<DrawVertex>& vertices, std::vector<uint32_t>& indices,
                    float metresPerPixel, float z) const;

  Session* session_;
  AppOptions options_;
  Mode mode_ = Mode::Outline;
  BodyMode bodyMode_ = BodyMode::Solid;
  OrbitCamera orbit_;
  FrontView front_;
  Bounds bounds_;
  glm::dvec2 cursor_{0.0};
  bool buttons_[3] = {false, false, false};
  bool drawing_ = false;
  Polyline2 stroke_;            // body (x, y) metres
  int pendingOverwriteKey_ = 0; // Ctrl+<key> was refused for an existing file; again overwrites
  std::optional<std::string> screenshotRequest_;
  std::optional<float> voxelRequest_;
  std::vector<std::string> dropped_;
  std::vector<std::string> messages_;
  double frameMs_ = 0.0;
  std::string backgroundNote_;
  bool quit_ = false;
  bool bodyUploaded_ = false;
  uint64_t garmentVersion_ = ~uint64_t(0);
  uint64_t autosavedEdit_ = 0; // the session's editVersion() last autosaved (0: none yet)
};

} // namespace gs::viewer
