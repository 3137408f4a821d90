// The viewer's controller (app.h): input to camera moves and session edits, and the per-frame
// description of what to draw. Strokes are collected in body metres through the front view and
// handed to Session::addStroke whole, as a sketch file's strokes are.
#include "app.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <GLFW/glfw3.h>

#include "error.h"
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
constexpr float kLinePixels = 3.0f;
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

void App::setSession(Session& session) {
  session_ = &session;
  bounds_ = computeBounds(session.body().mesh);
  bodyUploaded_ = false;
  garmentVersion_ = ~uint64_t(0);
  drawing_ = false;
  stroke_.clear();
  pendingOverwriteKey_ = 0;
  resetView();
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

std::string millimetres(float metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2g mm", double(metres) * 1000.0);
  return text;
}

} // namespace

std::optional<float> App::takeVoxelRequest() {
  std::optional<float> request = voxelRequest_;
  voxelRequest_.reset();
  return request;
}

std::string App::statusLine() const {
  std::string line = mode_ == Mode::Orbit ? "orbit mode"
                     : front_.back        ? "outline mode, back view"
                                          : "outline mode";
  line +=
      " | pixel " + millimetres(session_->pixel()) + ", voxel " + millimetres(session_->voxel());
  if (session_->material())
    line += " | " + session_->material()->preset;
  line += " | " + std::to_string(session_->strokes().size()) + " strokes";
  if (!session_->backStrokes().empty())
    line += " + " + std::to_string(session_->backStrokes().size()) + " back";
  if (!session_->status().empty())
    line += " | " + session_->status();
  if (!backgroundNote_.empty())
    line += " | " + backgroundNote_;
  return line;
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
    } else if (buttons_[int(MouseButton::Right)] || buttons_[int(MouseButton::Middle)]) {
      if (mode_ == Mode::Outline)
        front_.pan(d.x, d.y, windowSize);
      else
        orbit_.pan(d.x, d.y, windowSize.y);
    } else if (buttons_[int(MouseButton::Left)] && mode_ == Mode::Orbit) {
      orbit_.orbit(d.x, d.y);
    }
    break;
  }
  case EventType::Press:
    buttons_[int(event.button)] = true;
    if (event.button == MouseButton::Left && mode_ == Mode::Outline) {
      drawing_ = true;
      stroke_.assign(1, front_.toSketch(glm::vec2(cursor_), windowSize));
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
  }
}

void App::onKey(int key, int mods) {
  bool ctrl = (mods & GLFW_MOD_CONTROL) != 0;
  bool shift = (mods & GLFW_MOD_SHIFT) != 0;
  if (!(ctrl && key == pendingOverwriteKey_))
    pendingOverwriteKey_ = 0; // any other key cancels a pending overwrite
  if (ctrl && key == GLFW_KEY_E) {
    exportGarment();
  } else if (ctrl && key == GLFW_KEY_S) {
    saveSketch();
  } else if (ctrl && key == GLFW_KEY_R) {
    restoreRecovered();
  } else if (ctrl && key == GLFW_KEY_Q) {
    quit_ = true;
  } else if (ctrl && (key == GLFW_KEY_Y || (key == GLFW_KEY_Z && shift))) {
    session_->redo();
    messages_.push_back("redo: " + session_->status());
  } else if (ctrl && key == GLFW_KEY_Z) {
    session_->undo();
    messages_.push_back("undo: " + session_->status());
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
  } else if (key == GLFW_KEY_M) {
    // The default red, then each preset in turn.
    static const char* const kPresets[] = {"cotton", "denim", "silk", "wool", "leather"};
    const std::optional<Material>& current = session_->material();
    size_t next = 0;
    if (current) {
      next = std::size(kPresets) + 1;
      for (size_t i = 0; i < std::size(kPresets); ++i)
        if (current->preset == kPresets[i])
          next = i + 1;
    }
    session_->setMaterial(next < std::size(kPresets) ? materialPreset(kPresets[next])
                                                     : std::nullopt);
    messages_.push_back("material: " + (session_->material() ? session_->material()->preset
                                                             : std::string("default")));
  } else if (key == GLFW_KEY_V && mode_ == Mode::Outline) {
    front_.back = !front_.back;
    drawing_ = false;
    stroke_.clear();
    messages_.push_back(front_.back ? "back view: strokes redraw the outline seen from behind"
                                    : "front view");
  } else if (key == GLFW_KEY_TAB) {
    mode_ = mode_ == Mode::Outline ? Mode::Orbit : Mode::Outline;
    drawing_ = false;
    stroke_.clear();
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
  }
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
  session_->waitIdle(); // export the garment of the last edit, not the one still on screen
  if (!session_->garment()) {
    pendingOverwriteKey_ = 0;
    messages_.push_back("export: nothing to export, the outline is not a closed garment yet");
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
    Sketch sketch = readSketch(path);
    size_t strokes = sketch.front.strokes.size();
    session_->replaceStrokes(std::move(sketch.front.strokes),
                             "restored " + std::to_string(strokes) + " strokes from " + path,
                             sketch.back ? std::move(sketch.back->strokes)
                                         : std::vector<Polyline2>{});
    messages_.push_back(session_->status());
  } catch (const InputError& e) {
    messages_.push_back(std::string("restore failed: ") + e.what());
  }
}

void App::saveSketch() {
  const std::string& path = options_.savePath;
  if (!mayWrite(GLFW_KEY_S, path, "Ctrl+S"))
    return;
  try {
    writeSketch(session_->sketch(), path);
    messages_.push_back("wrote " + path);
  } catch (const InputError& e) {
    messages_.push_back(std::string("save failed: ") + e.what());
  }
}

void App::buildOverlay(std::vector<DrawVertex>& vertices, std::vector<uint32_t>& indices,
                       float metresPerPixel, float z) const {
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

FrameParams App::frame(Renderer& renderer, glm::vec2 windowSize, glm::uvec2 framebuffer) {
  // Every edit dirties the frame, so autosaving here catches each one (a few KB, atomic).
  if (options_.autosave && session_->editVersion() != autosavedEdit_) {
    autosavedEdit_ = session_->editVersion();
    std::string error = options_.autosave->save(session_->sketch());
    if (!error.empty())
      messages_.push_back(error);
  }
  std::vector<DrawVertex> vertices;
  if (!bodyUploaded_) {
    meshVertices(session_->body().mesh.positions, session_->bodyNormals(), vertices);
    renderer.setMesh(Slot::Body, vertices, session_->bodyDisplayIndices());
    bodyUploaded_ = true;
  }
  if (garmentVersion_ != session_->garmentVersion()) {
    garmentVersion_ = session_->garmentVersion();
    if (const DisplayMesh* display = session_->display()) {
      meshVertices(display->mesh.positions, display->normals, vertices);
      renderer.setMesh(Slot::Garment, vertices, display->mesh.indices);
    } else if (const OutlineGarment* garment = session_->garment()) {
      meshVertices(garment->mesh.positions, garment->normals, vertices);
      renderer.setMesh(Slot::Garment, vertices, garment->mesh.indices);
    } else {
      renderer.setMesh(Slot::Garment, {}, {});
    }
  }

  FrameParams params;
  params.body = bodyMode_;
  if (session_->material())
    params.garmentColour = session_->material()->baseColor;
  if (bodyMode_ == BodyMode::Translucent)
    params.bodyColour.w = 0.35f;
  float aspect = float(framebuffer.x) / float(std::max(framebuffer.y, 1u));
  float margin = 0.05f + 0.1f * bounds_.extent().z;
  float zFront = bounds_.max.z + margin, zBack = bounds_.min.z - margin;
  glm::mat4 frontProj = front_.viewProj(aspect, zFront, zBack);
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
    params.eye = glm::vec4(orbit_.eye(), 1.0f);
  }

  // The status line at the top left, on a dark translucent band, and the key help below it.
  char frameText[40];
  std::snprintf(frameText, sizeof frameText, " | frame %.0f ms", frameMs_);
  std::string lines[2] = {
      statusLine() + frameText,
      "Tab mode  F front  B body  ^Z/^Y undo/redo  ^E export  ^S save  F12 screenshot"};
  constexpr float kScale = 1.5f, kMargin = 6.0f, kLineGap = 4.0f;
  std::vector<DrawVertex> text;
  std::vector<uint32_t> textIndices;
  float width = 0.0f, y = kMargin;
  for (const std::string& line : lines)
    width = std::max(width, textSize(line, kScale).x);
  float height = 2.0f * (textSize("X", kScale).y + kLineGap) + kMargin;
  Polyline2 band = {{0.0f, 0.5f * height}, {width + 2.0f * kMargin, 0.5f * height}};
  addPolyline(band, height, 0.0f, glm::vec4(0.0f, 0.0f, 0.0f, 0.45f), text, textIndices);
  for (const std::string& line : lines) {
    appendText(line, {kMargin, y}, kScale, glm::vec4(1.0f), text, textIndices);
    y += textSize("X", kScale).y + kLineGap;
  }
  renderer.setMesh(Slot::Text, text, textIndices);
  params.textViewProj = glm::mat4(1.0f);
  params.textViewProj[0][0] = 2.0f / std::max(windowSize.x, 1.0f);
  params.textViewProj[1][1] = 2.0f / std::max(windowSize.y, 1.0f);
  params.textViewProj[3][0] = -1.0f;
  params.textViewProj[3][1] = -1.0f;
  return params;
}

} // namespace gs::viewer
