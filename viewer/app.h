#pragma once
// The viewer's controller: turns input events (input.h) into camera moves and session edits
// (session.h), and describes each frame for the renderer (renderer.h). Owns no algorithm.
//
// Controls (docs/viewer.md has the full table): Tab switches between the active layer's drawing
// mode and orbit mode (left drag orbits). Outline mode is the orthographic front view, where the
// left button draws strokes; profile mode shows the garments in orbit beside a panel per axis
// (body, arm: t across, the distance d from the body up), where the left button draws profile
// strokes. Right or middle drag pans and the wheel zooms. N adds an outline layer, Shift+N a
// profile layer, Delete deletes the active one, PageUp/PageDown (or 1..8) select, Shift+PageUp /
// PageDown move it, H hides it, F2 renames it, M and C change its material and colour; in profile
// mode K switches skirt/pants, L links or separates the arms, A picks the arm. Ctrl+Z / Ctrl+Y
// undo and redo any of these. Ctrl+E exports, Ctrl+S saves the active outline layer as a sketch
// file, Ctrl+Shift+S the session folder (for each, a second press in a row overwrites an
// existing file), F12 saves a screenshot, Escape drops the stroke being drawn, Ctrl+Q quits.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "autosave.h"
#include "camera.h"
#include "input.h"
#include "renderer.h"
#include "session.h"

namespace gs::viewer {

enum class Mode { Outline, Orbit, Profile };

// An outline layer's colour without a material (the outline command's default red; linear).
inline constexpr glm::vec4 kDefaultGarmentColour{0.55f, 0.18f, 0.20f, 1.0f};
// Colours that C cycles a layer through, and the panel's swatches (linear RGB).
inline constexpr glm::vec3 kLayerPalette[] = {
    {0.55f, 0.08f, 0.12f}, {0.07f, 0.13f, 0.30f}, {0.78f, 0.78f, 0.74f}, {0.10f, 0.35f, 0.12f},
    {0.60f, 0.45f, 0.08f}, {0.30f, 0.10f, 0.40f}, {0.05f, 0.05f, 0.06f}, {0.85f, 0.40f, 0.05f}};

struct AppOptions {
  std::string exportPath = "garment.glb";
  std::string savePath = "sketch.json"; // Ctrl+S: the active outline layer as a sketch file
  std::string sessionDir = "session";   // Ctrl+Shift+S: the session folder (session_file.h)
  bool overwrite = false; // exports and saves may replace an existing file without asking
  bool exportWithBody = false;
  std::string screenshotPath = "screenshot.png"; // F12
  Autosave* autosave = nullptr; // written after every edit; Ctrl+R restores a crashed session
};

// "2 mm", "0.5 mm": a pixel or voxel size for the status line and the panel.
std::string millimetres(float metres);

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
  // Window coordinates of layer `index`'s row in the layer list as last drawn (its colour swatch
  // with `swatch`), for replayed "layer" positions.
  glm::vec2 layerRowToWindow(size_t index, bool swatch) const;
  // Window coordinates of profile point (t, d) in panel `panel` (0 body, 1 arm) of profile mode
  // (replayed "profile" positions).
  glm::vec2 panelToWindow(int panel, glm::vec2 td, glm::vec2 windowSize) const;

  // The drawing mode (outline or profile, unless in orbit) follows the active layer's kind; call
  // after changing the document from outside (an opened session). Drops a stroke in progress.
  void syncMode();
  // Switches to another session: for a new body the views reset to it and a stroke in progress
  // is dropped; for the same body (a new voxel) the views, mode and stroke in progress stay.
  void setSession(Session& session, bool newBody = true);
  // Files dropped on the window (or replayed drops) not yet opened; cleared by the call. Opening
  // them needs a new Session for a body, which main() builds.
  std::vector<std::string> takeDroppedFiles();
  // A distance-field voxel asked for (Shift+[ or Shift+]) and not yet applied: it needs a new
  // Session, which main() builds. Cleared by the call.
  std::optional<float> takeVoxelRequest();
  Mode mode() const { return mode_; }
  BodyMode bodyMode() const { return bodyMode_; }
  // The name being typed after F2, if any.
  const std::optional<std::string>& renaming() const { return renaming_; }
  // The active layer drawn in this colour instead of its own while the panel's colour picker is
  // open (nullopt: its own); not an edit.
  void setColourPreview(std::optional<glm::vec3> colour) { colourPreview_ = colour; }
  // Whether the panel (ui.h) is shown: it lists the layers, the keys and the last edit's status,
  // so the overlay then draws no layer list, no key help and only the status line's state part.
  void setPanelShown(bool shown) { panelShown_ = shown; }
  Session& session() const { return *session_; }
  // Ctrl+Q was pressed: the window should close.
  bool quitRequested() const { return quit_; }
  // A screenshot asked for (F12 or a replayed screenshot event) and not yet taken: its file.
  std::optional<std::string> takeScreenshotRequest();
  // One line for the title bar: the mode, the last edit and the regeneration (with `edit` false,
  // the mode, sizes and layer only).
  std::string statusLine(bool edit = true) const;
  // The last frame's time, shown in the status line.
  void setFrameMs(double ms) { frameMs_ = ms; }
  // Work running in the background (a new body's distance field), shown in the status line;
  // empty when none.
  void setBackgroundNote(std::string note) { backgroundNote_ = std::move(note); }
  // Adds a message for stdout (the panel's edits that call the session directly).
  void report(std::string message) { messages_.push_back(std::move(message)); }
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
  void saveSession();
  void restoreRecovered();
  // A left click at `p` on the layer list selects that layer, or on its swatch hides or shows it;
  // false when `p` is not on the list.
  bool clickLayerList(glm::vec2 p);
  void cycleMaterial();
  void cycleColour();
  void renameKey(int key, bool shift);
  // Profile panels, in window pixels: panel 0 the body axis, 1 the arm axis.
  struct PanelRect {
    glm::vec2 min{0.0f}, max{0.0f};
    bool contains(glm::vec2 p) const {
      return p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y;
    }
  };
  PanelRect panelRect(int panel, glm::vec2 windowSize) const;
  ProfilePoint panelPoint(int panel, glm::vec2 window, glm::vec2 windowSize) const;
  AxisId panelAxis(int panel) const;
  void buildPanels(std::vector<DrawVertex>& vertices, std::vector<uint32_t>& indices,
                   glm::vec2 windowSize) const;
  void buildLayerList(std::vector<DrawVertex>& vertices, std::vector<uint32_t>& indices,
                      float top) const;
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
  Polyline2 stroke_;      // body (x, y) metres
  int panelDrawing_ = -1; // the panel a profile stroke is being drawn in, or -1
  std::vector<ProfilePoint> profileStroke_;
  // Redraw for a plain drag, Add with Shift held at the press (Session::addProfileStroke).
  ProfileStrokeMode profileStrokeMode_ = ProfileStrokeMode::Redraw;
  AxisId selectedArm_ = AxisId::LeftArm; // the arm the arm panel edits when arms are separate
  std::optional<std::string> renaming_;  // F2: the name being typed
  float layerListTop_ = -1.0f;           // the layer list's top as last drawn; < 0: not shown
  bool panelShown_ = false;
  std::optional<glm::vec3> colourPreview_;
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
  // What each garment slot holds: the layer's id and LayerView::drawn (drawn 0: empty or
  // hidden); a slot is uploaded again only when its key changes.
  struct SlotKey {
    uint64_t layer = ~uint64_t(0), drawn = ~uint64_t(0);
    bool operator==(const SlotKey&) const = default;
  };
  SlotKey slotKeys_[kGarmentSlots];
  uint64_t autosavedEdit_ = 0; // the session's documentVersion() last autosaved (0: none yet)
};

} // namespace gs::viewer
