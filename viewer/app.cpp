// The viewer's controller (app.h): input to camera moves and session edits, and the per-frame
// description of what to draw. Outline strokes are collected in body metres through the front
// view and handed to Session::addStroke whole, as a sketch file's strokes are; profile strokes
// are collected as (t, d) through the panels, previewed live (Session::previewProfileStroke) and
// handed to Session::addProfileStroke whole when the pen lifts.
#include "app.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <GLFW/glfw3.h>

#include "error.h"
#include "session_file.h"
#include "status_text.h"

namespace gs::viewer {
namespace {

// Overlay colours, linear RGBA: silhouettes and borders in two colours as in the paper's
// figure 2; segments of an outline that is not closed yet in a neutral dark grey.
constexpr glm::vec4 kSilhouetteColour{0.95f, 0.35f, 0.02f, 1.0f};
constexpr glm::vec4 kBorderColour{0.02f, 0.25f, 0.90f, 1.0f};
constexpr glm::vec4 kOpenColour{0.10f, 0.10f, 0.12f, 1.0f};
constexpr glm::vec4 kBackStrokeColour{0.55f, 0.20f, 0.75f, 1.0f}; // back-view strokes: purple
constexpr glm::vec4 kStrokeColour{0.05f, 0.45f, 0.10f, 1.0f};
constexpr glm::vec4 kBreakpointColour{0.0f, 0.0f, 0.0f, 1.0f};
constexpr glm::vec4 kOtherLayerColour{0.35f, 0.35f, 0.40f, 0.8f}; // other layers' strokes
constexpr glm::vec4 kPanelColour{0.06f, 0.06f, 0.08f, 0.55f};
constexpr glm::vec4 kPanelRadiusColour{0.90f, 0.70f, 0.55f, 0.18f}; // the body, faint
constexpr glm::vec4 kPanelRadiusEdge{0.90f, 0.70f, 0.55f, 0.45f};
constexpr glm::vec4 kPanelGuideColour{1.0f, 1.0f, 1.0f, 0.18f};
constexpr glm::vec4 kProfileStrokeColour{1.0f, 0.85f, 0.10f, 1.0f}; // the active layer's
constexpr float kLinePixels = 3.0f;
// The layer list at the top left: rows kListLine pixels apart from kListLeft, a kListSwatch
// square of the layer's colour (a click hides or shows it), then the text (a click selects it).
constexpr float kListScale = 1.3f, kListLine = 14.0f, kListLeft = 8.0f, kListSwatch = 10.0f;
constexpr float kListWidth = 300.0f;
// Profile panels: d from 0 (the body) to kPanelMaxD metres up each panel.
constexpr float kPanelMaxD = 0.15f;
constexpr float kDotPixels = 9.0f;
constexpr float kMinStepPixels = 1.0f; // cursor moves shorter than this add no stroke point

// A polyline as quads `width` metres wide in the plane z.
void addPolyline(const Polyline2& points, float width, float z, glm::vec4 colour,
                 std::vector<DrawVertex>& vertices, std::vector<uint32_t>& indices) {
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    glm::vec2 a = points[i], b = points[i + 1];
    glm::vec2 d = b - a;
    float length = std::sqrt(d.x * d.x + d.y * d.y);
    if (length <= 0.0f)
      continue;
    glm::vec2 n = glm::vec2(-d.y, d.x) * (0.5f * width / length);
    glm::vec2 e = d * (0.5f * width / length); // extend so that joints have no gaps
    uint32_t base = uint32_t(vertices.size());
    for (glm::vec2 p : {a - e + n, a - e - n, b + e - n, b + e + n})
      vertices.push_back({glm::vec4(p, z, 1.0f), colour});
    for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u})
      indices.push_back(base + k);
  }
}

// An axis-aligned rectangle (no extension at the ends, unlike addPolyline).
void addRect(glm::vec2 lo, glm::vec2 hi, float z, glm::vec4 colour,
             std::vector<DrawVertex>& vertices, std::vector<uint32_t>& indices) {
  uint32_t base = uint32_t(vertices.size());
  for (glm::vec2 p : {lo, glm::vec2(hi.x, lo.y), hi, glm::vec2(lo.x, hi.y)})
    vertices.push_back({glm::vec4(p, z, 1.0f), colour});
  for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u})
    indices.push_back(base + k);
}

void addDot(glm::vec2 centre, float diameter, float z, glm::vec4 colour,
            std::vector<DrawVertex>& vertices, std::vector<uint32_t>& indices) {
  constexpr int kSides = 12;
  uint32_t base = uint32_t(vertices.size());
  vertices.push_back({glm::vec4(centre, z, 1.0f), colour});
  for (int k = 0; k < kSides; ++k) {
    float a = 6.2831853f * float(k) / kSides;
    glm::vec2 p = centre + 0.5f * diameter * glm::vec2(std::cos(a), std::sin(a));
    vertices.push_back({glm::vec4(p, z, 1.0f), colour});
  }
  for (int k = 0; k < kSides; ++k) {
    indices.push_back(base);
    indices.push_back(base + 1 + uint32_t(k));
    indices.push_back(base + 1 + uint32_t((k + 1) % kSides));
  }
}

void meshVertices(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                  std::vector<DrawVertex>& out) {
  out.resize(positions.size());
  for (size_t i = 0; i < positions.size(); ++i)
    out[i] = {glm::vec4(positions[i], 1.0f),
              glm::vec4(i < normals.size() ? normals[i] : glm::vec3(0.0f), 0.0f)};
}

} // namespace

App::App(Session& session, const AppOptions& options)
    : session_(&session), options_(options), bounds_(computeBounds(session.body().mesh)) {
  resetView();
}

void App::setSession(Session& session, bool newBody) {
  session_ = &session;
  bodyUploaded_ = false;
  garmentVersion_ = ~uint64_t(0);
  for (SlotKey& key : slotKeys_)
    key = {};
  if (!newBody)
    return;
  bounds_ = computeBounds(session.body().mesh);
  drawing_ = false;
  stroke_.clear();
  pendingOverwriteKey_ = 0;
  resetView();
  syncMode();
}

std::vector<std::string> App::takeDroppedFiles() {
  std::vector<std::string> files = std::move(dropped_);
  dropped_.clear();
  return files;
}

void App::resetView() {
  orbit_ = frontOrbit(bounds_);
  front_ = frontView(bounds_);
}

glm::vec2 App::sketchToWindow(glm::vec2 sketch, glm::vec2 windowSize) const {
  return front_.toWindow(sketch, windowSize);
}

std::optional<std::string> App::takeScreenshotRequest() {
  std::optional<std::string> r = std::move(screenshotRequest_);
  screenshotRequest_.reset();
  return r;
}

std::vector<std::string> App::takeMessages() {
  std::vector<std::string> m = std::move(messages_);
  messages_.clear();
  return m;
}

namespace {

// `line` broken at its `separator`s into lines at most `width` pixels wide at `scale` (a piece
// wider than that keeps a line of its own).
std::vector<std::string> wrapAt(const std::string& line, const std::string& separator, float width,
                                float scale) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start <= line.size()) {
    size_t end = line.find(separator, start);
    std::string piece = line.substr(start, end == std::string::npos ? end : end - start);
    if (!lines.empty() && textSize(lines.back() + separator + piece, scale).x <= width)
      lines.back() += separator + piece;
    else
      lines.push_back(std::move(piece));
    if (end == std::string::npos)
      break;
    start = end + separator.size();
  }
  return lines;
}

// The sizes [ and ] step through (metres): the sketch plane's pixel, and with Shift the distance
// field's voxel.
constexpr float kPixelSizes[] = {0.0005f, 0.001f, 0.0015f, 0.002f, 0.003f, 0.004f, 0.006f, 0.008f};
constexpr float kVoxelSizes[] = {0.004f, 0.005f, 0.0075f, 0.01f, 0.015f, 0.02f};

// The next size of `sizes` finer (step -1) or coarser (+1) than `current`, or current at an end.
template <size_t N>
float stepSize(const float (&sizes)[N], float current, int step) {
  if (step < 0) {
    for (size_t i = N; i-- > 0;)
      if (sizes[i] < current * 0.999f)
        return sizes[i];
  } else {
    for (float size : sizes)
      if (size > current * 1.001f)
        return size;
  }
  return current;
}

} // namespace

std::string millimetres(float metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2g mm", double(metres) * 1000.0);
  return text;
}

std::optional<float> App::takeVoxelRequest() {
  std::optional<float> request = voxelRequest_;
  voxelRequest_.reset();
  return request;
}

std::string App::statusLine(bool edit) const {
  std::string line = mode_ == Mode::Orbit     ? "orbit mode"
                     : mode_ == Mode::Profile ? "profile mode"
                     : front_.back            ? "outline mode, back view"
                                              : "outline mode";
  line +=
      " | pixel " + millimetres(session_->pixel()) + ", voxel " + millimetres(session_->voxel());
  const Layer& layer = session_->active();
  line += " | layer " + std::to_string(session_->activeIndex() + 1) + " '" + layer.name + "'";
  if (layer.material)
    line += " " + layer.material->preset;
  if (layer.kind == LayerKind::Outline) {
    line += " | " + std::to_string(layer.strokes.size()) + " strokes";
    if (!layer.backStrokes.empty())
      line += " + " + std::to_string(layer.backStrokes.size()) + " back";
  } else {
    line += layer.mode == LowerMode::Skirt ? " | skirt" : " | pants";
    line += layer.armsLinked ? ", arms linked" : std::string(", arms separate");
  }
  if (edit && !session_->status().empty())
    line += " | " + session_->status();
  if (!backgroundNote_.empty())
    line += " | " + backgroundNote_;
  return line;
}

glm::vec2 App::panelToWindow(int panel, glm::vec2 td, glm::vec2 windowSize) const {
  PanelRect r = panelRect(panel, windowSize);
  return {r.min.x + td.x * (r.max.x - r.min.x),
          r.max.y - std::min(td.y / kPanelMaxD, 1.0f) * (r.max.y - r.min.y)};
}

App::PanelRect App::panelRect(int panel, glm::vec2 windowSize) const {
  // The right half of the window below the status band: the body panel above the arm panel,
  // each with its title above it (room for two lines).
  constexpr float kTop = 70.0f, kTitle = 36.0f, kMargin = 14.0f;
  float height = std::max((windowSize.y - kTop - 2.0f * kTitle - kMargin) * 0.5f, 20.0f);
  PanelRect r;
  r.min.x = std::floor(windowSize.x * 0.5f);
  r.max.x = windowSize.x - kMargin;
  r.min.y = kTop + kTitle + float(panel) * (height + kTitle);
  r.max.y = r.min.y + height;
  return r;
}

ProfilePoint App::panelPoint(int panel, glm::vec2 window, glm::vec2 windowSize) const {
  PanelRect r = panelRect(panel, windowSize);
  ProfilePoint p;
  p.t = std::clamp((window.x - r.min.x) / (r.max.x - r.min.x), 0.0f, 1.0f);
  p.d = std::clamp((r.max.y - window.y) / (r.max.y - r.min.y), 0.0f, 1.0f) * kPanelMaxD;
  return p;
}

AxisId App::panelAxis(int panel) const {
  if (panel == 0)
    return AxisId::Body;
  return session_->active().armsLinked ? AxisId::LeftArm : selectedArm_;
}

void App::syncMode() {
  if (mode_ != Mode::Orbit)
    mode_ = session_->active().kind == LayerKind::Profile ? Mode::Profile : Mode::Outline;
  drawing_ = false;
  stroke_.clear();
  panelDrawing_ = -1;
  profileStroke_.clear();
}

void App::handle(const InputEvent& event, glm::vec2 windowSize) {
  switch (event.type) {
  case EventType::Move: {
    glm::dvec2 delta = event.position - cursor_;
    cursor_ = event.position;
    glm::vec2 d(delta);
    if (drawing_) {
      glm::vec2 p = front_.toSketch(glm::vec2(cursor_), windowSize);
      float step = front_.metresPerPixel(windowSize) * kMinStepPixels;
      glm::vec2 gap = p - stroke_.back();
      if (gap.x * gap.x + gap.y * gap.y >= step * step)
        stroke_.push_back(p);
    } else if (panelDrawing_ >= 0) {
      ProfilePoint p = panelPoint(panelDrawing_, glm::vec2(cursor_), windowSize);
      PanelRect r = panelRect(panelDrawing_, windowSize);
      float stepT = kMinStepPixels / (r.max.x - r.min.x);
      float stepD = kMinStepPixels * kPanelMaxD / (r.max.y - r.min.y);
      const ProfilePoint& last = profileStroke_.back();
      if (std::abs(p.t - last.t) >= stepT || std::abs(p.d - last.d) >= stepD) {
        profileStroke_.push_back(p);
        // The garment follows the pen: the worker builds the newest preview it is given.
        session_->previewProfileStroke(panelAxis(panelDrawing_), profileStroke_,
                                       profileStrokeMode_);
      }
    } else if (buttons_[int(MouseButton::Right)] || buttons_[int(MouseButton::Middle)]) {
      if (mode_ == Mode::Outline)
        front_.pan(d.x, d.y, windowSize);
      else
        orbit_.pan(d.x, d.y, windowSize.y);
    } else if (buttons_[int(MouseButton::Left)] && mode_ != Mode::Outline) {
      orbit_.orbit(d.x, d.y);
    }
    break;
  }
  case EventType::Press:
    buttons_[int(event.button)] = true;
    if (event.button == MouseButton::Left && clickLayerList(glm::vec2(cursor_))) {
      buttons_[int(event.button)] = false; // a click on the list starts no drag
    } else if (event.button == MouseButton::Left && mode_ == Mode::Outline) {
      drawing_ = true;
      stroke_.assign(1, front_.toSketch(glm::vec2(cursor_), windowSize));
    } else if (event.button == MouseButton::Left && mode_ == Mode::Profile) {
      for (int panel = 0; panel < 2; ++panel)
        if (panelRect(panel, windowSize).contains(glm::vec2(cursor_))) {
          panelDrawing_ = panel;
          profileStroke_.assign(1, panelPoint(panel, glm::vec2(cursor_), windowSize));
          profileStrokeMode_ =
              (event.mods & GLFW_MOD_SHIFT) ? ProfileStrokeMode::Add : ProfileStrokeMode::Redraw;
        }
    }
    break;
  case EventType::Release:
    buttons_[int(event.button)] = false;
    if (event.button == MouseButton::Left && drawing_) {
      drawing_ = false;
      if (stroke_.size() >= 2) {
        pendingOverwriteKey_ = 0;
        if (front_.back) {
          session_->addBackStroke(stroke_);
          messages_.push_back(session_->status());
        } else {
          session_->addStroke(stroke_);
          messages_.push_back("stroke " + std::to_string(session_->strokes().size()) + ": " +
                              session_->status());
        }
      }
      stroke_.clear();
    } else if (event.button == MouseButton::Left && panelDrawing_ >= 0) {
      int panel = panelDrawing_;
      panelDrawing_ = -1;
      if (profileStroke_.size() >= 2) {
        pendingOverwriteKey_ = 0;
        session_->addProfileStroke(panelAxis(panel), profileStroke_, profileStrokeMode_);
        messages_.push_back("profile stroke: " + session_->status());
      } else {
        session_->endProfilePreview();
      }
      profileStroke_.clear();
    }
    break;
  case EventType::Scroll:
    if (mode_ == Mode::Outline)
      front_.zoom(float(event.scroll.y));
    else
      orbit_.zoom(float(event.scroll.y));
    break;
  case EventType::Key:
    onKey(event.key, event.mods);
    break;
  case EventType::Screenshot:
    screenshotRequest_ = event.file;
    break;
  case EventType::Drop:
    dropped_.insert(dropped_.end(), event.files.begin(), event.files.end());
    break;
  case EventType::Text:
    break; // the views take keys (F2 renames through them); text is the panel's
  }
}

void App::renameKey(int key, bool shift) {
  std::string& name = *renaming_;
  if (key == GLFW_KEY_ENTER) {
    std::string typed = std::move(name);
    renaming_.reset();
    session_->renameLayer(typed);
    messages_.push_back("rename: " + session_->status());
  } else if (key == GLFW_KEY_ESCAPE) {
    renaming_.reset();
  } else if (key == GLFW_KEY_BACKSPACE) {
    if (!name.empty())
      name.pop_back();
  } else if (name.size() < 40) {
    // Key codes, not text input: letters (Shift for capitals), digits, space and '-', so that
    // replayed key events can type names too.
    if (key >= GLFW_KEY_A && key <= GLFW_KEY_Z)
      name += char((shift ? 'A' : 'a') + (key - GLFW_KEY_A));
    else if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9)
      name += char('0' + (key - GLFW_KEY_0));
    else if (key == GLFW_KEY_SPACE)
      name += ' ';
    else if (key == GLFW_KEY_MINUS)
      name += '-';
  }
}

void App::cycleMaterial() {
  // Outline layers: the default red, then each preset in turn; profile layers: the presets.
  const std::optional<Material>& current = session_->active().material;
  size_t next = 0;
  if (current) {
    next = std::size(kMaterialPresets);
    for (size_t i = 0; i < std::size(kMaterialPresets); ++i)
      if (current->preset == kMaterialPresets[i])
        next = i + 1;
  }
  session_->setMaterial(next < std::size(kMaterialPresets) ? materialPreset(kMaterialPresets[next])
                                                           : std::nullopt);
  const std::optional<Material>& now = session_->active().material;
  messages_.push_back("material: " + (now ? now->preset : std::string("default")));
}

void App::cycleColour() {
  std::optional<Material> material = session_->active().material;
  if (!material)
    material = materialPreset("cotton");
  size_t next = 0;
  for (size_t i = 0; i < std::size(kLayerPalette); ++i)
    if (glm::vec3(material->baseColor) == kLayerPalette[i])
      next = (i + 1) % std::size(kLayerPalette);
  material->baseColor = glm::vec4(kLayerPalette[next], 1.0f);
  session_->setMaterial(material);
  char text[96];
  std::snprintf(text, sizeof text, "colour: %.2f %.2f %.2f (linear)", double(kLayerPalette[next].x),
                double(kLayerPalette[next].y), double(kLayerPalette[next].z));
  messages_.push_back(text);
}

void App::onKey(int key, int mods) {
  bool ctrl = (mods & GLFW_MOD_CONTROL) != 0;
  bool shift = (mods & GLFW_MOD_SHIFT) != 0;
  if (renaming_) {
    if (!ctrl) // Ctrl chords wait until the name is kept or dropped
      renameKey(key, shift);
    return;
  }
  // A chord's code for the overwrite confirmation: Ctrl+S and Ctrl+Shift+S write different files.
  int chord = key | (shift ? 0x10000 : 0);
  if (!(ctrl && chord == pendingOverwriteKey_))
    pendingOverwriteKey_ = 0; // any other key cancels a pending overwrite
  bool layerChanged = false;
  if (ctrl && key == GLFW_KEY_E) {
    exportGarment();
  } else if (ctrl && key == GLFW_KEY_S && shift) {
    saveSession();
  } else if (ctrl && key == GLFW_KEY_S) {
    saveSketch();
  } else if (ctrl && key == GLFW_KEY_R) {
    restoreRecovered();
    layerChanged = true;
  } else if (ctrl && key == GLFW_KEY_Q) {
    quit_ = true;
  } else if (ctrl && (key == GLFW_KEY_Y || (key == GLFW_KEY_Z && shift))) {
    session_->redo();
    messages_.push_back("redo: " + session_->status());
    layerChanged = true;
  } else if (ctrl && key == GLFW_KEY_Z) {
    session_->undo();
    messages_.push_back("undo: " + session_->status());
    layerChanged = true;
  } else if (ctrl) {
    // No other Ctrl chords.
  } else if (key == GLFW_KEY_LEFT_BRACKET || key == GLFW_KEY_RIGHT_BRACKET) {
    int step = key == GLFW_KEY_LEFT_BRACKET ? -1 : 1;
    if (shift) {
      float voxel = stepSize(kVoxelSizes, session_->voxel(), step);
      if (voxel != session_->voxel())
        voxelRequest_ = voxel;
    } else {
      float pixel = stepSize(kPixelSizes, session_->pixel(), step);
      if (pixel != session_->pixel()) {
        session_->setPixel(pixel);
        messages_.push_back(session_->status());
      }
    }
  } else if (key == GLFW_KEY_N) {
    session_->addLayer(shift ? LayerKind::Profile : LayerKind::Outline);
    messages_.push_back(session_->status());
    layerChanged = true;
  } else if (key == GLFW_KEY_DELETE) {
    session_->deleteLayer();
    messages_.push_back(session_->status());
    layerChanged = true;
  } else if (key == GLFW_KEY_PAGE_UP || key == GLFW_KEY_PAGE_DOWN) {
    int step = key == GLFW_KEY_PAGE_UP ? 1 : -1;
    if (shift) {
      session_->moveLayer(step);
      messages_.push_back(session_->status());
    } else {
      long to = long(session_->activeIndex()) + step;
      if (to >= 0 && to < long(session_->layers().size()))
        session_->selectLayer(size_t(to));
    }
    layerChanged = true;
  } else if (key >= GLFW_KEY_1 && key <= GLFW_KEY_8) {
    session_->selectLayer(size_t(key - GLFW_KEY_1));
    layerChanged = true;
  } else if (key == GLFW_KEY_H) {
    session_->setVisible(!session_->active().visible);
    messages_.push_back(session_->status());
  } else if (key == GLFW_KEY_F2) {
    renaming_ = session_->active().name;
  } else if (key == GLFW_KEY_M) {
    cycleMaterial();
  } else if (key == GLFW_KEY_C) {
    cycleColour();
  } else if (key == GLFW_KEY_K && mode_ == Mode::Profile) {
    session_->setLowerMode(session_->active().mode == LowerMode::Skirt ? LowerMode::Pants
                                                                       : LowerMode::Skirt);
    messages_.push_back(session_->status());
  } else if (key == GLFW_KEY_L && mode_ == Mode::Profile) {
    session_->setArmsLinked(!session_->active().armsLinked);
    messages_.push_back(session_->status());
  } else if (key == GLFW_KEY_A && mode_ == Mode::Profile) {
    selectedArm_ = selectedArm_ == AxisId::LeftArm ? AxisId::RightArm : AxisId::LeftArm;
    messages_.push_back(std::string("arm panel: ") + axisName(selectedArm_) +
                        (session_->active().armsLinked ? " (arms linked: L separates them)" : ""));
  } else if (key == GLFW_KEY_V && mode_ == Mode::Outline) {
    front_.back = !front_.back;
    drawing_ = false;
    stroke_.clear();
    messages_.push_back(front_.back ? "back view: strokes redraw the outline seen from behind"
                                    : "front view");
  } else if (key == GLFW_KEY_TAB) {
    mode_ = mode_ != Mode::Orbit ? Mode::Orbit : Mode::Outline;
    layerChanged = true;
  } else if (key == GLFW_KEY_F || key == GLFW_KEY_HOME) {
    resetView();
  } else if (key == GLFW_KEY_B) {
    bodyMode_ = bodyMode_ == BodyMode::Solid         ? BodyMode::Translucent
                : bodyMode_ == BodyMode::Translucent ? BodyMode::Hidden
                                                     : BodyMode::Solid;
  } else if (key == GLFW_KEY_F12) {
    screenshotRequest_ = options_.screenshotPath;
  } else if (key == GLFW_KEY_ESCAPE) {
    drawing_ = false;
    stroke_.clear();
    panelDrawing_ = -1;
    profileStroke_.clear();
  }
  if (layerChanged)
    syncMode();
}

bool App::mayWrite(int key, const std::string& path, const char* keyName) {
  bool confirmed = options_.overwrite || pendingOverwriteKey_ == key;
  pendingOverwriteKey_ = 0;
  if (confirmed || !std::filesystem::exists(path))
    return true;
  pendingOverwriteKey_ = key;
  messages_.push_back(path + " exists: not overwritten; press " + keyName +
                      " again to overwrite it");
  return false;
}

void App::exportGarment() {
  const std::string& path = options_.exportPath;
  session_->waitIdle(); // export the garments of the last edit, not the ones still on screen
  if (!session_->hasGarment()) {
    pendingOverwriteKey_ = 0;
    messages_.push_back("export: nothing to export, no visible layer has a garment yet");
    return;
  }
  if (!mayWrite(GLFW_KEY_E, path, "Ctrl+E"))
    return;
  try {
    session_->exportGarment(path, true, options_.exportWithBody);
    messages_.push_back("wrote " + path);
  } catch (const InputError& e) {
    messages_.push_back(std::string("export failed: ") + e.what());
  }
}

void App::restoreRecovered() {
  const std::string path = options_.autosave ? options_.autosave->recoveredPath() : "";
  if (path.empty() || !std::filesystem::exists(path)) {
    messages_.push_back("restore: no crashed session to restore");
    return;
  }
  try {
    if (isSessionFile(path)) {
      Document doc = readSession(path);
      size_t layers = doc.layers.size();
      session_->replaceDocument(std::move(doc),
                                "restored " + std::to_string(layers) + " layers from " + path);
    } else {
      // An autosave of an earlier viewer: one sketch file.
      Sketch sketch = readSketch(path);
      size_t strokes = sketch.front.strokes.size();
      session_->replaceStrokes(std::move(sketch.front.strokes),
                               "restored " + std::to_string(strokes) + " strokes from " + path,
                               sketch.back ? std::move(sketch.back->strokes)
                                           : std::vector<Polyline2>{});
    }
    messages_.push_back(session_->status());
  } catch (const InputError& e) {
    messages_.push_back(std::string("restore failed: ") + e.what());
  }
}

void App::saveSketch() {
  const std::string& path = options_.savePath;
  if (session_->active().kind != LayerKind::Outline) {
    messages_.push_back("save: the active layer is a profile layer; Ctrl+Shift+S saves the "
                        "session with its design file");
    return;
  }
  if (!mayWrite(GLFW_KEY_S, path, "Ctrl+S"))
    return;
  try {
    writeSketch(session_->sketch(), path);
    messages_.push_back("wrote " + path);
  } catch (const InputError& e) {
    messages_.push_back(std::string("save failed: ") + e.what());
  }
}

void App::saveSession() {
  std::string file = (std::filesystem::path(options_.sessionDir) / "session.json").string();
  if (!mayWrite(GLFW_KEY_S | 0x10000, file, "Ctrl+Shift+S"))
    return;
  try {
    messages_.push_back("wrote " + writeSessionFolder(*session_, options_.sessionDir));
  } catch (const InputError& e) {
    messages_.push_back(std::string("save failed: ") + e.what());
  }
}

void App::buildOverlay(std::vector<DrawVertex>& vertices, std::vector<uint32_t>& indices,
                       float metresPerPixel, float z) const {
  // Other outline layers' segments, faint, under the active one's.
  for (size_t i = 0; i < session_->layers().size(); ++i) {
    if (i == session_->activeIndex() || session_->layers()[i].kind != LayerKind::Outline ||
        !session_->layers()[i].visible)
      continue;
    for (const auto& [id, segment] : session_->view(i).outline.segments())
      addPolyline(segment.points, 0.7f * kLinePixels * metresPerPixel, z, kOtherLayerColour,
                  vertices, indices);
  }
  const Outline& outline = session_->outline();
  const auto& classes = session_->segmentClasses();
  for (const auto& [id, segment] : outline.segments()) {
    glm::vec4 colour = kOpenColour;
    for (const auto& [classified, kind] : classes)
      if (classified == id)
        colour = kind == SegmentClass::Silhouette ? kSilhouetteColour : kBorderColour;
    addPolyline(segment.points, kLinePixels * metresPerPixel, z, colour, vertices, indices);
  }
  for (const Polyline2& stroke : session_->backStrokes())
    addPolyline(stroke, kLinePixels * metresPerPixel, z, kBackStrokeColour, vertices, indices);
  for (const auto& [id, breakpoint] : outline.breakpoints())
    addDot(breakpoint.position, kDotPixels * metresPerPixel, z, kBreakpointColour, vertices,
           indices);
  if (drawing_)
    addPolyline(stroke_, 0.7f * kLinePixels * metresPerPixel, z, kStrokeColour, vertices, indices);
}

void App::buildPanels(std::vector<DrawVertex>& vertices, std::vector<uint32_t>& indices,
                      glm::vec2 windowSize) const {
  const Layer& layer = session_->active();
  for (int panel = 0; panel < 2; ++panel) {
    PanelRect r = panelRect(panel, windowSize);
    glm::vec2 size = r.max - r.min;
    AxisId axis = panelAxis(panel);
    std::string title = panel == 0         ? "body axis: soles (t 0) to head (t 1)"
                        : layer.armsLinked ? "arms (linked): shoulder (t 0) to hand (t 1)"
                                           : std::string(axisName(axis)) +
                                                 " (A: other arm): shoulder (t 0) to hand (t 1)";
    char range[48];
    std::snprintf(range, sizeof range, "; up: d 0 to %.0f cm", double(kPanelMaxD) * 100.0);
    title += range;
    // Wrapped to the panel's width (panelRect leaves room for two lines), the last line just
    // above the panel.
    std::vector<std::string> titleLines;
    for (const std::string& part : wrapAt(title, "; ", size.x, 1.2f))
      for (std::string& line : wrapAt(part, " ", size.x, 1.2f))
        titleLines.push_back(std::move(line));
    const float titleLine = textSize("X", 1.2f).y + 2.0f;
    float titleY = r.min.y - 16.0f - float(titleLines.size() - 1) * titleLine;
    for (const std::string& line : titleLines) {
      appendText(line, {r.min.x, titleY}, 1.2f, glm::vec4(1.0f), vertices, indices);
      titleY += titleLine;
    }
    addRect(r.min, r.max, 0.0f, kPanelColour, vertices, indices);
    // The body's radius around the axis, faint, scaled so that its largest value fills 80% of
    // the panel (orientation only: its scale is not d's).
    const std::vector<float>& radius = session_->axisRadius(axis);
    if (radius.empty()) {
      appendText(session_->axes() ? "the body has no arm axes"
                                  : "no axes: " + session_->axesError(),
                 {r.min.x + 8.0f, r.min.y + 8.0f}, 1.2f, glm::vec4(1.0f, 0.6f, 0.5f, 1.0f),
                 vertices, indices);
      continue;
    }
    float largest = *std::max_element(radius.begin(), radius.end());
    float scale = largest > 0.0f ? 0.8f * size.y / largest : 0.0f;
    float column = size.x / float(radius.size() - 1);
    Polyline2 edge;
    for (size_t i = 0; i < radius.size(); ++i)
      edge.push_back({r.min.x + float(i) * column, r.max.y - radius[i] * scale});
    addPolyline(edge, 1.5f, 0.0f, kPanelRadiusEdge, vertices, indices);
    for (size_t i = 0; i + 1 < radius.size(); ++i) {
      float h = 0.5f * (radius[i] + radius[i + 1]) * scale;
      if (h <= 0.0f)
        continue;
      float x = r.min.x + float(i) * column;
      addRect({x, r.max.y - h}, {x + column, r.max.y}, 0.0f, kPanelRadiusColour, vertices, indices);
    }
    // Guides: every 5 cm of d, and the hip line on the body axis (where skirt mode starts).
    for (float d = 0.05f; d < kPanelMaxD - 1e-4f; d += 0.05f) {
      float y = r.max.y - d / kPanelMaxD * size.y;
      addPolyline({{r.min.x, y}, {r.max.x, y}}, 1.0f, 0.0f, kPanelGuideColour, vertices, indices);
    }
    if (panel == 0 && session_->axes()) {
      float x = r.min.x + session_->axes()->hipT * size.x;
      addPolyline({{x, r.min.y}, {x, r.max.y}}, 1.0f, 0.0f, kPanelGuideColour, vertices, indices);
      appendText("hip", {x + 3.0f, r.min.y + 3.0f}, 1.0f, kPanelGuideColour * 3.0f, vertices,
                 indices);
    }
    auto toWindow = [&](const ProfilePoint& p) {
      return glm::vec2(r.min.x + p.t * size.x, r.max.y - std::min(p.d / kPanelMaxD, 1.0f) * size.y);
    };
    auto drawStrokes = [&](const std::vector<ProfileStroke>& strokes, glm::vec4 colour,
                           float width) {
      for (const ProfileStroke& stroke : strokes) {
        Polyline2 line;
        for (const ProfilePoint& p : stroke)
          line.push_back(toWindow(p));
        addPolyline(line, width, 0.0f, colour, vertices, indices);
      }
    };
    for (size_t i = 0; i < session_->layers().size(); ++i) {
      const Layer& other = session_->layers()[i];
      if (i != session_->activeIndex() && other.kind == LayerKind::Profile && other.visible)
        drawStrokes(other.profile[int(axis)], kOtherLayerColour, 2.0f);
    }
    if (layer.kind == LayerKind::Profile)
      drawStrokes(layer.profile[int(axis)], kProfileStrokeColour, kLinePixels);
    if (panelDrawing_ == panel) {
      Polyline2 line;
      for (const ProfilePoint& p : profileStroke_)
        line.push_back(toWindow(p));
      addPolyline(line, 0.7f * kLinePixels, 0.0f, kStrokeColour, vertices, indices);
    }
  }
}

void App::buildLayerList(std::vector<DrawVertex>& vertices, std::vector<uint32_t>& indices,
                         float top) const {
  // Outermost first, as a stack of clothes reads; the active layer marked with '>'.
  float y = top;
  appendText("layers (outermost first; click: select, on the colour: hide)", {kListLeft, y},
             kListScale, glm::vec4(1.0f), vertices, indices);
  y += kListLine;
  for (size_t k = session_->layers().size(); k-- > 0;) {
    const Layer& layer = session_->layers()[k];
    const LayerView& view = session_->view(k);
    bool active = k == session_->activeIndex();
    std::string name = active && renaming_ ? *renaming_ + "_" : layer.name;
    std::string line = std::string(active ? "> " : "  ") + std::to_string(k + 1) + " " + name +
                       (layer.kind == LayerKind::Outline ? "  outline" : "  profile") +
                       (layer.material ? "  " + layer.material->preset : "") +
                       (layer.visible ? "" : "  (hidden)") +
                       (view.error.empty() ? "" : "  (no garment)");
    glm::vec4 colour = layer.material ? layer.material->baseColor : kDefaultGarmentColour;
    colour.w = 1.0f;
    addRect({kListLeft, y}, {kListLeft + kListSwatch, y + kListSwatch}, 0.0f, colour, vertices,
            indices);
    appendText(line, {kListLeft + kListSwatch + 4.0f, y}, kListScale,
               active ? glm::vec4(1.0f, 1.0f, 0.6f, 1.0f) : glm::vec4(0.9f, 0.9f, 0.9f, 1.0f),
               vertices, indices);
    y += kListLine;
  }
}

glm::vec2 App::layerRowToWindow(size_t index, bool swatch) const {
  size_t row = session_->layers().size() - std::min(index, session_->layers().size() - 1);
  float y = layerListTop_ + float(row) * kListLine + 0.5f * kListSwatch;
  return {swatch ? kListLeft + 0.5f * kListSwatch : kListLeft + kListSwatch + 30.0f, y};
}

bool App::clickLayerList(glm::vec2 p) {
  if (layerListTop_ < 0.0f || p.x < kListLeft || p.x > kListLeft + kListWidth)
    return false;
  float row = std::floor((p.y - layerListTop_) / kListLine);
  size_t n = session_->layers().size();
  if (row < 1.0f || row > float(n))
    return false;
  size_t index = n - size_t(row); // rows list the outermost first
  session_->selectLayer(index);
  if (p.x <= kListLeft + kListSwatch) {
    session_->setVisible(!session_->active().visible);
    messages_.push_back(session_->status());
  } else {
    messages_.push_back("selected layer " + std::to_string(index + 1) + " '" +
                        session_->active().name + "'");
  }
  syncMode();
  return true;
}

FrameParams App::frame(Renderer& renderer, glm::vec2 windowSize, glm::uvec2 framebuffer) {
  // Every edit dirties the frame, so autosaving here catches each one (a few KB, atomic).
  if (options_.autosave && session_->documentVersion() != autosavedEdit_) {
    autosavedEdit_ = session_->documentVersion();
    std::string error;
    try {
      error = options_.autosave->save(formatSessionInline(*session_));
    } catch (const std::exception& e) {
      error = std::string("autosave failed: ") + e.what();
    }
    if (!error.empty())
      messages_.push_back(error);
  }
  std::vector<DrawVertex> vertices;
  if (!bodyUploaded_) {
    meshVertices(session_->body().mesh.positions, session_->bodyNormals(), vertices);
    renderer.setMesh(Slot::Body, vertices, session_->bodyDisplayIndices());
    bodyUploaded_ = true;
  }
  static const std::vector<uint32_t> kNoIndices;
  if (garmentVersion_ != session_->garmentVersion()) {
    garmentVersion_ = session_->garmentVersion();
    // Layer i draws from garment slot i, in its colour; hidden layers and layers without a
    // garment leave their slot empty.
    for (uint32_t i = 0; i < kGarmentSlots; ++i) {
      Slot slot = garmentSlot(i);
      const LayerView* view = i < session_->layers().size() && session_->layers()[i].visible
                                  ? &session_->view(i)
                                  : nullptr;
      const SlotKey key = view ? SlotKey{session_->layers()[i].id, view->drawn} : SlotKey{0, 0};
      if (key == slotKeys_[i])
        continue; // the same mesh as uploaded (the full mesh arriving behind its display)
      slotKeys_[i] = key;
      if (view && view->display) {
        meshVertices(view->display->mesh.positions, view->display->normals, vertices);
        renderer.setMesh(slot, vertices, view->display->mesh.indices);
      } else if (view && view->garment) {
        meshVertices(view->garment->mesh.positions, view->garment->normals, vertices);
        renderer.setMesh(slot, vertices, view->garment->mesh.indices);
      } else if (view && view->profile) {
        meshVertices(view->profile->mesh.positions, view->profile->normals, vertices);
        renderer.setMesh(slot, vertices, view->profile->mesh.indices);
      } else {
        renderer.setMesh(slot, {}, kNoIndices);
      }
    }
  }

  FrameParams params;
  params.body = bodyMode_;
  for (size_t i = 0; i < session_->layers().size() && i < kGarmentSlots; ++i) {
    const Layer& layer = session_->layers()[i];
    params.garmentColours[i] = layer.material ? layer.material->baseColor : kDefaultGarmentColour;
  }
  if (colourPreview_ && session_->activeIndex() < kGarmentSlots)
    params.garmentColours[session_->activeIndex()] = glm::vec4(*colourPreview_, 1.0f);
  if (bodyMode_ == BodyMode::Translucent)
    params.bodyColour.w = 0.35f;
  float aspect = float(framebuffer.x) / float(std::max(framebuffer.y, 1u));
  float margin = 0.05f + 0.1f * bounds_.extent().z;
  float zFront = bounds_.max.z + margin, zBack = bounds_.min.z - margin;
  glm::mat4 frontProj = front_.viewProj(aspect, zFront, zBack);
  std::vector<DrawVertex> text;
  std::vector<uint32_t> textIndices;
  if (mode_ == Mode::Outline) {
    params.viewProj = frontProj;
    params.eye = glm::vec4(0.0f, 0.0f, front_.back ? -1.0f : 1.0f, 0.0f);
    params.drawOverlay = true;
    params.overlayViewProj = frontProj;
    std::vector<uint32_t> indices;
    vertices.clear();
    // The overlay lies between the camera and the body: in front of it, or behind it from the back.
    buildOverlay(vertices, indices, front_.metresPerPixel(windowSize),
                 front_.back ? zBack + 0.5f * margin : zFront - 0.5f * margin);
    renderer.setMesh(Slot::Overlay, vertices, indices);
  } else {
    params.viewProj = orbit_.viewProj(aspect);
    if (mode_ == Mode::Profile) {
      // The garments in the left half, beside the panels: the orbit view moved left by a quarter
      // of the window (half a clip-space unit).
      glm::mat4 shift(1.0f);
      shift[3][0] = -0.5f;
      params.viewProj = shift * params.viewProj;
    }
    params.eye = glm::vec4(orbit_.eye(), 1.0f);
  }

  // The status line at the top left, on a dark translucent band, and the key help below it.
  char frameText[40];
  std::snprintf(frameText, sizeof frameText, " | frame %.0f ms", frameMs_);
  std::string help =
      mode_ == Mode::Profile
          ? "Tab orbit  K skirt/pants  L arms linked  A arm  N/Shift+N add  Del  H hide  M/C "
            "material  ^Z/^Y  ^E export  ^S+Shift session"
          : "Tab mode  F front  B body  N/Shift+N add layer  Del  PgUp/PgDn  H  F2 rename  M/C  "
            "^Z/^Y  ^E export  ^S save";
  constexpr float kScale = 1.5f, kMargin = 6.0f, kLineGap = 4.0f;
  // Wrapped to the view's width (the panel, when shown, takes the window's right).
  const float textWidth = std::max(windowSize.x - 2.0f * kMargin, 1.0f);
  std::vector<std::string> lines =
      wrapAt(statusLine(!panelShown_) + frameText, " | ", textWidth, kScale);
  if (!panelShown_)
    for (std::string& line : wrapAt(help, "  ", textWidth, kScale))
      lines.push_back(std::move(line));
  float width = 0.0f, y = kMargin;
  for (const std::string& line : lines)
    width = std::max(width, textSize(line, kScale).x);
  float height = float(lines.size()) * (textSize("X", kScale).y + kLineGap) + kMargin;
  Polyline2 band = {{0.0f, 0.5f * height}, {width + 2.0f * kMargin, 0.5f * height}};
  addPolyline(band, height, 0.0f, glm::vec4(0.0f, 0.0f, 0.0f, 0.45f), text, textIndices);
  for (const std::string& line : lines) {
    appendText(line, {kMargin, y}, kScale, glm::vec4(1.0f), text, textIndices);
    y += textSize("X", kScale).y + kLineGap;
  }
  layerListTop_ = -1.0f;
  if (!panelShown_ && (session_->layers().size() > 1 || mode_ == Mode::Profile || renaming_)) {
    layerListTop_ = height + 8.0f;
    buildLayerList(text, textIndices, layerListTop_);
  }
  if (mode_ == Mode::Profile)
    buildPanels(text, textIndices, windowSize);
  renderer.setMesh(Slot::Text, text, textIndices);
  params.textViewProj = glm::mat4(1.0f);
  params.textViewProj[0][0] = 2.0f / std::max(windowSize.x, 1.0f);
  params.textViewProj[1][1] = 2.0f / std::max(windowSize.y, 1.0f);
  params.textViewProj[3][0] = -1.0f;
  params.textViewProj[3][1] = -1.0f;
  return params;
}

} // namespace gs::viewer
