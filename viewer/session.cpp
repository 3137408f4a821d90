// The viewer's document (session.h): garment layers with one undo and redo history, and the
// garments regenerated after every edit. Undo restores the saved Document; each outline layer is
// then replayed from an empty outline, the same path a sketch file takes (Outline::replay), so an
// undone state is exactly the state those strokes give when loaded from a file.
//
// Only stale layers are rebuilt: an outline layer whose content, pixel or layers beneath changed,
// and a profile run (its layers together, one Design, innermost first) when any of them changed,
// moved, a layer was added or deleted among them, or a layer beneath changed (Session::runKey).
// Regeneration results cycle through storage by swap, so that the garments' arrays are reused
// across strokes. A garment that no later layer of the job needs and that is drawn from a display
// mesh is built in two results: solveOutlineGarment and the display mesh first (Part::Shown, drawn
// at once), then meshOutlineGarment's full mesh (Part::Mesh) once the window has drawn the first.
#include "session.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>

#if GS_HAVE_MESHOPTIMIZER
#include <meshoptimizer.h>
#endif

#include "error.h"
#include "file_util.h"
#include "layers.h"
#include "outline_gpu.h"
#include "profile_gpu.h"
#include "sdf.h"

namespace gs::viewer {

bool Layer::empty() const {
  if (kind == LayerKind::Outline)
    return strokes.empty() && backStrokes.empty();
  for (const std::vector<ProfileStroke>& axis : profile)
    if (!axis.empty())
      return false;
  return true;
}

Sketch layerSketch(const Layer& layer, const SketchSettings& settings) {
  Sketch sketch;
  sketch.name = layer.name;
  sketch.front.strokes = layer.strokes;
  if (!layer.backStrokes.empty())
    sketch.back = SketchView{layer.backStrokes};
  sketch.settings = settings;
  return sketch;
}

Session::Session(Body body, const SessionOptions& options, std::shared_ptr<ComputeDevice> compute)
    : body_(std::move(body)), options_(options) {
  bodyNormals_ = computeVertexNormals(body_.mesh);
  simplifyBodyForDisplay();
  if (options_.gpuCompute) {
    if (!compute || !compute->context)
      throw InputError("viewer: the GPU compute path needs a Vulkan compute device");
    compute_ = std::move(compute);
    GridSpec grid = makeGridSpec(computeBounds(body_.mesh), options_.solver.field);
    ScalarField field = computeSdfCpu(body_.mesh, grid, options_.solver.sdf);
    std::lock_guard<std::mutex> device(compute_->lock);
    gpuSolver_ = std::make_unique<gpu::OutlineGpuSolver>(*compute_->context, body_.mesh,
                                                         std::move(field), options_.solver);
  } else {
    cpuSolver_ = std::make_unique<OutlineSolver>(body_.mesh, options_.solver);
  }
  measureAxes();
  Layer first;
  first.id = nextLayerId_++;
  first.name = "outline 1";
  changed(first);
  doc_.layers.push_back(std::move(first));
  syncViews();
  LayerView& view = views_.at(doc_.layers[0].id);
  view.builtContent = doc_.layers[0].content; // empty: nothing to build
  view.builtPixel = pixel();
  if (options_.background)
    worker_ = std::thread([this] { workerLoop(); });
}

void Session::simplifyBodyForDisplay() {
#if GS_HAVE_MESHOPTIMIZER
  const TriangleMesh& mesh = body_.mesh;
  size_t target = options_.bodyDisplayTriangles;
  if (target == 0 || mesh.triangleCount() <= target)
    return;
  // Vertices split at UV or normal seams are welded by position first (a shadow index buffer),
  // so the simplifier may collapse across seams; the result still indexes the body's own
  // vertices, whose normals shade it.
  std::vector<uint32_t> shadow(mesh.indices.size());
  meshopt_generateShadowIndexBuffer(shadow.data(), mesh.indices.data(), mesh.indices.size(),
                                    &mesh.positions[0].x, mesh.positions.size(), sizeof(glm::vec3),
                                    sizeof(glm::vec3));
  bodyDisplayIndices_.resize(mesh.indices.size());
  size_t count = meshopt_simplify(bodyDisplayIndices_.data(), shadow.data(), shadow.size(),
                                  &mesh.positions[0].x, mesh.positions.size(), sizeof(glm::vec3),
                                  3 * target, 2e-3f, 0, nullptr);
  bodyDisplayIndices_.resize(count);
  if (count == 0)
    bodyDisplayIndices_.clear();
#endif
}

void Session::measureAxes() {
  try {
    axes_ = fitAxes(body_, body_.name);
  } catch (const InputError& e) {
    axesError_ = e.what();
    return;
  }
  // The inscribed radius along each axis, read from the distance field the garments use.
  const ScalarField& field = gpuSolver_ ? gpuSolver_->field() : cpuSolver_->field();
  const Axis* axes[kAxisCount] = {&axes_->body, axes_->arms[0] ? &*axes_->arms[0] : nullptr,
                                  axes_->arms[1] ? &*axes_->arms[1] : nullptr};
  for (int a = 0; a < kAxisCount; ++a) {
    if (!axes[a])
      continue;
    radius_[a].resize(kRadiusSamples);
    for (int i = 0; i < kRadiusSamples; ++i)
      radius_[a][size_t(i)] =
          std::max(0.0f, -field.sample(axes[a]->at(float(i) / float(kRadiusSamples - 1))));
  }
}

Session::~Session() {
  if (worker_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    presented_.notify_all();
    worker_.join();
  }
  if (compute_) {
    // The device's other user (the next session's set-up) may be submitting meanwhile.
    std::lock_guard<std::mutex> device(compute_->lock);
    grounds_.clear();
    profileGpuSolver_.reset();
    gpuSolver_.reset();
  }
}

// ---------------------------------------------------------------------------------------------
// Edits.

void Session::beginEdit() {
  history_.push_back(doc_);
  redo_.clear();
}

void Session::addStroke(const Polyline2& stroke) {
  if (active().kind != LayerKind::Outline) {
    status_ = "'" + active().name + "' is a profile layer: draw in its panels";
    return;
  }
  beginEdit();
  Layer& layer = activeLayer();
  // The layer's view holds the outline of its strokes so far: the new stroke goes through the
  // gesture path there, which tells what it did (the same outline replay() gives).
  LayerView& view = views_.at(layer.id);
  EditResult result = view.outline.addStroke(stroke);
  layer.strokes.push_back(stroke);
  changed(layer);
  view.outlineContent = layer.content;
  std::string status = gestureName(result.gesture.kind);
  if (result.gesture.kind == GestureKind::Ignored && !result.gesture.reason.empty())
    status += " (" + result.gesture.reason + ")";
  edited(status);
}

void Session::addBackStroke(const Polyline2& stroke) {
  if (active().kind != LayerKind::Outline) {
    status_ = "'" + active().name + "' is a profile layer: draw in its panels";
    return;
  }
  beginEdit();
  Layer& layer = activeLayer();
  layer.backStrokes.push_back(stroke);
  changed(layer);
  edited("back stroke " + std::to_string(layer.backStrokes.size()));
}

void Session::replaceStrokes(std::vector<Polyline2> strokes, std::string status,
                             std::vector<Polyline2> backStrokes) {
  if (active().kind != LayerKind::Outline) {
    status_ = "'" + active().name + "' is a profile layer: select an outline layer first";
    return;
  }
  beginEdit();
  Layer& layer = activeLayer();
  layer.strokes = std::move(strokes);
  layer.backStrokes = std::move(backStrokes);
  changed(layer);
  edited(std::move(status));
}

bool Session::strokesWith(AxisId axis, const std::vector<ProfilePoint>& drawn,
                          ProfileStrokeMode mode, std::vector<ProfileStroke> (&strokes)[kAxisCount],
                          bool& redrew) {
  const Layer& layer = active();
  if (layer.kind != LayerKind::Profile) {
    status_ = "'" + layer.name + "' is an outline layer: draw over the front view";
    return false;
  }
  if (!axes_) {
    status_ = "no profile garments on this body: " + axesError_;
    return false;
  }
  if (axis != AxisId::Body && !axes_->hasArms()) {
    status_ = "the body has no arm axes (" + axes_->source + "): no sleeves";
    return false;
  }
  ProfileStroke stroke;
  try {
    if (drawn.size() > DesignLimits::kMaxPointsPerStroke)
      throw InputError(std::string(axisName(axis)) + " stroke: more than " +
                       std::to_string(DesignLimits::kMaxPointsPerStroke) + " points");
    stroke = makeFunctionOfT(drawn, std::string(axisName(axis)) + " stroke");
  } catch (const InputError& e) {
    status_ = e.what();
    return false;
  }
  for (int a = 0; a < kAxisCount; ++a)
    strokes[a] = layer.profile[a];
  redrew = false;
  auto join = [&](AxisId to) {
    std::vector<ProfileStroke>& axisStrokes = strokes[int(to)];
    if (mode == ProfileStrokeMode::Redraw) {
      redrew = redrawStrokes(axisStrokes, stroke) || redrew;
    } else {
      axisStrokes.push_back(stroke);
    }
  };
  if (axis != AxisId::Body && layer.armsLinked) {
    join(AxisId::LeftArm);
    join(AxisId::RightArm);
  } else {
    join(axis);
  }
  // The design file's limits (engine/design.h), so that every session can be saved and read back.
  for (int a = 0; a < kAxisCount; ++a)
    if (strokes[a].size() > DesignLimits::kMaxStrokesPerAxis) {
      status_ = "at most " + std::to_string(DesignLimits::kMaxStrokesPerAxis) + " strokes on the " +
                axisName(AxisId(a)) + " axis";
      return false;
    }
  return true;
}

bool Session::previewProfileStroke(AxisId axis, const std::vector<ProfilePoint>& drawn,
                                   ProfileStrokeMode mode) {
  std::string status = status_;
  ProfilePreview preview;
  bool redrew = false;
  if (!strokesWith(axis, drawn, mode, preview.strokes, redrew)) {
    status_ = status; // a stroke just begun is no fault yet
    return false;
  }
  preview.layer = active().id;
  preview.serial = ++previewSerial_;
  preview_ = std::move(preview);
  edited(std::string(redrew ? "redrawing the " : "drawing a ") + axisName(axis) + " stroke", false);
  return true;
}

void Session::endProfilePreview() {
  if (!preview_)
    return;
  preview_.reset();
  edited("stroke given up", false);
}

bool Session::addProfileStroke(AxisId axis, const std::vector<ProfilePoint>& drawn,
                               ProfileStrokeMode mode) {
  bool previewed = preview_.has_value();
  preview_.reset();
  std::vector<ProfileStroke> strokes[kAxisCount];
  bool redrew = false;
  if (!strokesWith(axis, drawn, mode, strokes, redrew)) {
    if (previewed)
      edited(status_, false); // the garments without the preview
    return false;
  }
  beginEdit();
  Layer& layer = activeLayer();
  for (int a = 0; a < kAxisCount; ++a)
    layer.profile[a] = std::move(strokes[a]);
  changed(layer);
  const std::string axisLabel = axis == AxisId::Body ? "body"
                                : layer.armsLinked   ? "arms"
                                                     : axisName(axis);
  const ProfileStroke& stroke = layer.profile[int(axis)].back();
  char range[64];
  std::snprintf(range, sizeof range, " over t = %.2f..%.2f", double(stroke.front().t),
                double(stroke.back().t));
  const size_t count = layer.profile[int(axis)].size();
  edited(redrew ? axisLabel + " redrawn" + range + " (" + std::to_string(count) +
                      (count == 1 ? " stroke)" : " strokes)")
                : axisLabel + " stroke " + std::to_string(count));
  return true;
}

void Session::setLowerMode(LowerMode mode) {
  if (active().kind != LayerKind::Profile || active().mode == mode)
    return;
  beginEdit();
  activeLayer().mode = mode;
  changed(activeLayer());
  edited(mode == LowerMode::Skirt ? "skirt" : "pants");
}

void Session::setArmsLinked(bool linked) {
  if (active().kind != LayerKind::Profile || active().armsLinked == linked)
    return;
  beginEdit();
  activeLayer().armsLinked = linked; // how the next arm stroke goes; the strokes stay
  edited(linked ? "arms linked" : "arms separate");
}

std::string Session::uniqueName(std::string name, uint64_t except) const {
  auto used = [&](const std::string& n) {
    for (const Layer& layer : doc_.layers)
      if (layer.id != except && layer.name == n)
        return true;
    return false;
  };
  if (!used(name))
    return name;
  for (int k = 2;; ++k) {
    std::string candidate = name + " " + std::to_string(k);
    if (!used(candidate))
      return candidate;
  }
}

bool Session::addLayer(LayerKind kind) {
  if (doc_.layers.size() >= kMaxLayers) {
    status_ = "at most " + std::to_string(kMaxLayers) + " layers";
    return false;
  }
  beginEdit();
  Layer layer;
  layer.id = nextLayerId_++;
  layer.kind = kind;
  size_t sameKind = 1;
  for (const Layer& l : doc_.layers)
    sameKind += l.kind == kind ? 1 : 0;
  layer.name = uniqueName(
      (kind == LayerKind::Outline ? "outline " : "profile ") + std::to_string(sameKind), 0);
  if (kind == LayerKind::Profile)
    layer.material = materialPreset("cotton");
  changed(layer);
  std::string name = layer.name;
  doc_.layers.insert(doc_.layers.begin() + std::ptrdiff_t(doc_.active + 1), std::move(layer));
  doc_.active += 1;
  edited("added layer '" + name + "'");
  return true;
}

bool Session::deleteLayer() {
  if (doc_.layers.size() <= 1) {
    status_ = "the only layer cannot be deleted";
    return false;
  }
  beginEdit();
  std::string name = active().name;
  doc_.layers.erase(doc_.layers.begin() + std::ptrdiff_t(doc_.active));
  doc_.active = std::min(doc_.active, doc_.layers.size() - 1);
  edited("deleted layer '" + name + "'");
  return true;
}

void Session::moveLayer(int step) {
  long to = long(doc_.active) + step;
  if (to < 0 || to >= long(doc_.layers.size()) || step == 0)
    return;
  beginEdit();
  std::string name = active().name;
  Layer moved = std::move(activeLayer());
  doc_.layers.erase(doc_.layers.begin() + std::ptrdiff_t(doc_.active));
  doc_.layers.insert(doc_.layers.begin() + to, std::move(moved));
  doc_.active = size_t(to);
  edited("moved '" + name + "' " + (step > 0 ? "outwards" : "inwards"));
}

void Session::setVisible(bool visible) {
  if (active().visible == visible)
    return;
  beginEdit();
  activeLayer().visible = visible;
  edited((visible ? "shown '" : "hidden '") + active().name + "'");
}

bool Session::renameLayer(std::string name) {
  if (name.empty()) {
    status_ = "a layer needs a name";
    return false;
  }
  name = uniqueName(std::move(name), active().id);
  if (name == active().name)
    return true;
  beginEdit();
  std::string old = active().name;
  activeLayer().name = name;
  edited("renamed '" + old + "' to '" + name + "'");
  return true;
}

void Session::setMaterial(std::optional<Material> material) {
  if (!material && active().kind == LayerKind::Profile)
    material = materialPreset("cotton");
  beginEdit();
  activeLayer().material = std::move(material);
  edited("material of '" + active().name +
         "': " + (active().material ? active().material->preset : std::string("default")));
}

void Session::selectLayer(size_t index) {
  if (index < doc_.layers.size())
    doc_.active = index;
}

void Session::undo() {
  if (history_.empty())
    return;
  redo_.push_back(std::move(doc_));
  doc_ = std::move(history_.back());
  history_.pop_back();
  edited("undo");
}

void Session::redo() {
  if (redo_.empty())
    return;
  history_.push_back(std::move(doc_));
  doc_ = std::move(redo_.back());
  redo_.pop_back();
  edited("redo");
}

void Session::replaceDocument(Document doc, std::string status) {
  if (doc.layers.empty())
    throw InputError("a session needs at least one layer");
  if (doc.layers.size() > kMaxLayers)
    throw InputError("a session has at most " + std::to_string(kMaxLayers) + " layers, not " +
                     std::to_string(doc.layers.size()));
  for (Layer& layer : doc.layers) {
    layer.id = nextLayerId_++;
    changed(layer);
  }
  doc.active = std::min(doc.active, doc.layers.size() - 1);
  beginEdit();
  doc_ = std::move(doc);
  edited(std::move(status));
}

void Session::adoptDocument(Session& from, std::string status) {
  from.waitIdle(); // its worker must not be inside its solvers when it goes
  doc_ = from.doc_;
  history_ = from.history_;
  redo_ = from.redo_;
  nextLayerId_ = std::max(nextLayerId_, from.nextLayerId_);
  contentCounter_ = std::max(contentCounter_, from.contentCounter_);
  edited(std::move(status));
}

void Session::setPixel(float pixel) {
  options_.garment.panel.pixel = pixel;
  char text[64];
  std::snprintf(text, sizeof text, "pixel %.2g mm", double(pixel) * 1000.0);
  edited(text);
}

// ---------------------------------------------------------------------------------------------
// Regeneration.

void Session::syncViews() {
  std::map<uint64_t, LayerView> kept;
  for (const Layer& layer : doc_.layers) {
    auto found = views_.find(layer.id);
    LayerView& view = kept[layer.id];
    if (found != views_.end())
      view = std::move(found->second);
    if (layer.kind == LayerKind::Outline && view.outlineContent != layer.content) {
      view.outline = Outline(outlineOptions(options_.settings));
      view.outline.replay(layer.strokes);
      view.outlineContent = layer.content;
      view.classes.clear();
    }
  }
  views_ = std::move(kept);
}

namespace {

// A key entry for the pixel outline garments are built at: layer id 0 (never a layer's), the
// pixel's bits.
std::pair<uint64_t, uint64_t> pixelEntry(float pixel) {
  uint32_t bits = 0;
  std::memcpy(&bits, &pixel, sizeof bits);
  return {0, bits};
}

} // namespace

bool Session::shapes(const Layer& layer) const {
  return layer.kind == LayerKind::Outline &&
         views_.at(layer.id).outline.closedOutline().has_value();
}

std::vector<std::pair<size_t, size_t>> Session::profileRuns() const {
  std::vector<std::pair<size_t, size_t>> runs;
  size_t begin = 0;
  bool anyProfile = false;
  for (size_t i = 0; i <= doc_.layers.size(); ++i) {
    if (i == doc_.layers.size() || shapes(doc_.layers[i])) {
      if (anyProfile)
        runs.emplace_back(begin, i);
      begin = i + 1;
      anyProfile = false;
    } else if (doc_.layers[i].kind == LayerKind::Profile) {
      anyProfile = true;
    }
  }
  return runs;
}

void Session::resetRun(size_t begin, size_t end, const ProfileKey& key, const std::string& error) {
  for (size_t i = begin; i < end; ++i) {
    const Layer& layer = doc_.layers[i];
    if (layer.kind != LayerKind::Profile)
      continue;
    LayerView& view = views_.at(layer.id);
    view.profile.reset();
    redrawn(view);
    view.builtRun = key;
    view.error = drawsProfile(layer) ? error : "";
  }
}

std::pair<size_t, size_t> Session::runOf(size_t index) const {
  size_t begin = index, end = index + 1;
  while (begin > 0 && !shapes(doc_.layers[begin - 1]))
    --begin;
  while (end < doc_.layers.size() && !shapes(doc_.layers[end]))
    ++end;
  return {begin, end};
}

Session::ProfileKey Session::runKey(size_t begin, size_t end) const {
  // Empty profile layers make no garment and change no other: adding one rebuilds nothing.
  ProfileKey key;
  bool previewed = false;
  for (size_t i = begin; i < end; ++i) {
    const Layer& layer = doc_.layers[i];
    if (drawsProfile(layer))
      key.emplace_back(layer.id, layer.content);
    previewed = previewed || (preview_ && preview_->layer == layer.id);
  }
  if (key.empty())
    return key;
  if (previewed)
    key.emplace_back(~uint64_t(0), preview_->serial); // never a layer's id
  // The layers beneath, which the run encloses, and the pixel their outline garments are built
  // at (under layer id 0, never a layer's).
  BeneathKey beneath = beneathKey(begin);
  key.insert(key.end(), beneath.begin(), beneath.end());
  for (size_t i = 0; i < begin; ++i)
    if (shapes(doc_.layers[i])) {
      key.push_back(pixelEntry(pixel()));
      break;
    }
  return key;
}

Session::BeneathKey Session::beneathKey(size_t index) const {
  BeneathKey key;
  for (size_t i = 0; i < index; ++i) {
    const Layer& layer = doc_.layers[i];
    if (layer.kind == LayerKind::Profile ? !layer.empty() : shapes(layer))
      key.emplace_back(layer.id, layer.content);
  }
  return key;
}

bool Session::stale(size_t index) const {
  const Layer& layer = doc_.layers[index];
  const LayerView& view = views_.at(layer.id);
  if (layer.kind == LayerKind::Outline)
    return view.builtContent != layer.content || view.builtPixel != pixel() ||
           view.builtBeneath != beneathKey(index);
  auto [begin, end] = runOf(index);
  return view.builtRun != runKey(begin, end);
}

namespace {

GarmentDesign layerGarment(const Layer& layer) {
  GarmentDesign garment;
  garment.name = layer.name;
  garment.mode = layer.mode;
  garment.material = layer.material ? *layer.material : *materialPreset("cotton");
  for (int a = 0; a < kAxisCount; ++a)
    garment.strokes[a] = layer.profile[a];
  return garment;
}

} // namespace

Design Session::design() const {
  Design design;
  for (const Layer& layer : doc_.layers)
    if (layer.kind == LayerKind::Profile && !layer.empty())
      design.garments.push_back(layerGarment(layer));
  return design;
}

Design Session::runDesign(size_t begin, size_t end) const {
  Design design;
  for (size_t i = begin; i < end; ++i) {
    const Layer& layer = doc_.layers[i];
    if (!drawsProfile(layer))
      continue;
    GarmentDesign garment = layerGarment(layer);
    if (preview_ && preview_->layer == layer.id) // as addProfileStroke will make them
      for (int a = 0; a < kAxisCount; ++a)
        garment.strokes[a] = preview_->strokes[a];
    design.garments.push_back(std::move(garment));
  }
  return design;
}

bool Session::drawsProfile(const Layer& layer) const {
  return layer.kind == LayerKind::Profile &&
         (!layer.empty() || (preview_ && preview_->layer == layer.id));
}

void Session::edited(std::string status, bool document) {
  ++editVersion_;
  if (document)
    ++documentVersion_;
  ++garmentVersion_; // visibility, order or materials may have changed
  editTime_ = Clock::now();
  editStatus_ = std::move(status);
  syncViews();
  Job job;
  job.edit = editVersion_;
  job.garment = options_.garment;
  bool anyStale = false;
  // Whether an outline layer, or a profile layer with a garment, lies above each layer: only then
  // does a garment shape another.
  std::vector<bool> outlineAbove(doc_.layers.size(), false),
      profileAbove(doc_.layers.size(), false);
  for (size_t i = doc_.layers.size(); i-- > 1;) {
    outlineAbove[i - 1] = outlineAbove[i] || doc_.layers[i].kind == LayerKind::Outline;
    profileAbove[i - 1] = profileAbove[i] || drawsProfile(doc_.layers[i]);
  }
  for (size_t index = 0; index < doc_.layers.size(); ++index) {
    const Layer& layer = doc_.layers[index];
    if (layer.kind == LayerKind::Profile)
      continue;
    LayerView& view = views_.at(layer.id);
    bool isStale = stale(index);
    std::optional<ClosedOutline> closed = view.outline.closedOutline();
    if (isStale) {
      view.classes.clear();
      if (!closed) {
        // Nothing to build: an open outline has no garment, now, whatever is still running.
        recycle(view.garment);
        view.display.reset();
        redrawn(view);
        view.meshPending = false;
        view.builtContent = layer.content;
        view.builtPixel = pixel();
        view.builtBeneath = beneathKey(index);
        view.error.clear(); // an open outline is no fault: the user is still drawing
        continue;
      }
    }
    if (!closed)
      continue;
    anyStale = anyStale || isStale;
    OutlineTask task;
    task.layer = layer.id;
    task.content = layer.content;
    task.stale = isStale;
    task.index = index;
    task.keepMesh = outlineAbove[index] || profileAbove[index];
    task.beneath = beneathKey(index);
    task.sketch = layerSketch(layer, options_.settings);
    task.outline = std::move(*closed);
    job.outlines.push_back(std::move(task));
  }

  // The profile runs, each one Design over the layers beneath it: the stale ones, and those
  // whose meshes an outline layer being built above may need (the worker builds those only if it
  // no longer holds them).
  bool anyRunStale = false;
  for (auto [begin, end] : profileRuns()) {
    ProfileKey key = runKey(begin, end);
    bool runStale = false;
    for (size_t i = begin; i < end; ++i)
      runStale = runStale || (doc_.layers[i].kind == LayerKind::Profile && stale(i));
    bool needed = anyStale && !key.empty() && outlineAbove[end - 1];
    if (!runStale && !needed)
      continue;
    ProfileTask task;
    task.index = begin;
    task.key = key;
    task.stale = runStale;
    task.design = runDesign(begin, end);
    for (size_t i = begin; i < end; ++i)
      if (drawsProfile(doc_.layers[i]))
        task.layers.push_back(doc_.layers[i].id);
    task.over = beneathKey(begin);
    if (runStale && (task.design.garments.empty() || !axes_)) {
      // No profile garment to build: every layer of the run is empty (or the body has no axes).
      resetRun(begin, end, key, "no profile garments on this body: " + axesError_);
      continue;
    }
    anyRunStale = anyRunStale || runStale;
    job.profiles.push_back(std::move(task));
  }
  for (const Layer& layer : doc_.layers)
    if (layer.kind == LayerKind::Profile)
      job.profileLayers.push_back(layer.id);
  if (!anyStale && !anyRunStale) {
    // Every layer is shown: nothing to build.
    job.outlines.clear();
    job.profiles.clear();
  }
  if (job.outlines.empty() && job.profiles.empty()) {
    if (worker_.joinable()) {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_.reset();
    }
    finishIfIdle();
    return;
  }
  if (worker_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_ = std::move(job); // replaces an older request not started yet
    }
    wake_.notify_one();
    status_ = editStatus_ + "; regenerating";
    return;
  }
  Result result;
  regenerate(job, result, nullptr);
  publish(result);
}

void Session::regenerate(Job& job, Result& result, Result* deferred) {
  auto start = Clock::now();
  result.started = start;
  std::unique_lock<std::mutex> device;
  if (compute_)
    device = std::unique_lock<std::mutex>(compute_->lock);
  result.edit = job.edit;
  result.groundMs = 0.0;
  const OutlineGarmentOptions& options = job.garment;
  float pixel = options.panel.pixel;
  const ScalarField& bodyField = gpuSolver_ ? gpuSolver_->field() : cpuSolver_->field();

  // The garments beneath a layer (those of `key` that this cache holds: profile ones from their
  // run's last build, outline ones built for that content and pixel), and their solids
  // (engine/layers.h), each made once per mesh and shared by every ground that has it.
  struct Beneath {
    std::vector<const TriangleMesh*> meshes;
    std::vector<std::pair<uint64_t, uint64_t>> solidKeys; // (layer, mesh serial)
    BeneathKey found;
  };
  auto garmentsBeneath = [&](const BeneathKey& key) {
    Beneath out;
    for (const auto& [layer, content] : key) {
      const BuiltMesh* built = nullptr;
      if (auto p = builtProfiles_.find(layer); p != builtProfiles_.end())
        built = &p->second;
      else if (auto o = builtOutlines_.find(layer); o != builtOutlines_.end() && o->second.ok &&
                                                    o->second.content == content &&
                                                    o->second.pixel == pixel)
        built = &o->second.built;
      if (!built)
        continue;
      out.meshes.push_back(&built->mesh);
      out.solidKeys.emplace_back(layer, built->serial);
      out.found.emplace_back(layer, content);
    }
    return out;
  };
  auto solidsOf = [&](const Beneath& beneath) {
    std::vector<const ScalarField*> out;
    for (size_t g = 0; g < beneath.meshes.size(); ++g) {
      auto [layer, serial] = beneath.solidKeys[g];
      Solid& solid = solids_[layer];
      if (solid.serial != serial || solid.field.values.empty()) {
        solid.field = garmentSolidField(*beneath.meshes[g], bodyField.grid);
        solid.serial = serial;
      }
      out.push_back(&solid.field);
    }
    return out;
  };

  // The profile runs, each after the layers beneath it (which its design encloses) and before
  // the layers above it (fitted over its garments). A run that is not stale comes only so that it
  // can be rebuilt here when this cache no longer holds it (an undo back to a state never built
  // here).
  result.profileCount = 0;
  auto buildProfile = [&](const ProfileTask& task) {
    if (!axes_ || task.layers.empty())
      return;
    BuiltRun& built = builtRuns_[task.layers.front()];
    if (!task.stale && built.key == task.key)
      return;
    if (result.profiles.size() <= result.profileCount)
      result.profiles.emplace_back();
    Result::ProfileResult& r = result.profiles[result.profileCount++];
    r.key = task.key;
    r.layers = task.layers;
    r.ok = false;
    r.error.clear();
    built.key = task.key;
    for (uint64_t layer : task.layers)
      builtProfiles_.erase(layer);
    try {
      // The ground of the garments beneath the run (built above in this job, or kept), keyed by
      // them alone, so that the run's own strokes reuse it.
      Beneath over = garmentsBeneath(task.over);
      BeneathKey groundKey = over.found;
      groundKey.push_back(pixelEntry(pixel));
      if (over.meshes.empty()) {
        built.ground.reset();
      } else if (!built.ground || built.groundKey != groundKey) {
        auto groundStart = Clock::now();
        built.ground = groundField(bodyField, solidsOf(over), task.design.gap);
        built.groundKey = groundKey;
        built.groundVersion = ++groundVersions_;
        result.groundMs +=
            std::chrono::duration<double, std::milli>(Clock::now() - groundStart).count();
      }
      const ScalarField* ground = over.meshes.empty() ? nullptr : &*built.ground;
      if (gpuSolver_) {
        if (!profileGpuSolver_)
          profileGpuSolver_ =
              std::make_unique<gpu::ProfileGpuSolver>(*compute_->context, gpuSolver_->field());
        profileGpuSolver_->build(*axes_, task.design, "profile layers", r.garments, nullptr, ground,
                                 built.groundVersion);
      } else {
        if (!profileSolver_)
          profileSolver_ = std::make_unique<ProfileSolver>(cpuSolver_->field());
        profileSolver_->build(*axes_, task.design, "profile layers", r.garments, nullptr, ground);
      }
      r.ok = true;
      for (size_t g = 0; g < r.layers.size() && g < r.garments.size(); ++g)
        builtProfiles_[r.layers[g]] = BuiltMesh{++meshSerial_, r.garments[g].mesh};
    } catch (const std::exception& e) {
      r.error = e.what();
    }
  };

  // Outline layers innermost first, each over the garments beneath it.
  std::map<uint64_t, uint64_t> live; // outline layers of this job (content), for pruning caches
  size_t used = 0;                   // result.outlines entries filled (they keep their storage)
  size_t usedDeferred = 0;           // and deferred->outlines entries
  auto buildOutline = [&](const OutlineTask& task) {
    live[task.layer] = task.content;
    auto held = builtOutlines_.find(task.layer);
    bool heldNow = held != builtOutlines_.end() && held->second.content == task.content &&
                   held->second.pixel == pixel && held->second.beneath == task.beneath;
    if (!task.stale && (heldNow || !task.keepMesh))
      return; // shown already, and either held for the layers above or needed by none
    if (result.outlines.size() <= used)
      result.outlines.emplace_back();
    OutlineResult& r = result.outlines[used++];
    r.part = Part::Whole;
    r.layer = task.layer;
    r.content = task.content;
    r.pixel = pixel;
    r.beneath = task.beneath;
    r.classes.clear();
    r.error.clear();
    r.ok = false;
    try {
      // The garments beneath (built above in this job when they changed).
      Beneath beneath = garmentsBeneath(task.beneath);
      OutlineSolver* cpu = cpuSolver_.get();
      gpu::OutlineGpuSolver* gpu = gpuSolver_.get();
      const ScalarField* field = &bodyField;
      if (!beneath.meshes.empty()) {
        GroundSolver& ground = grounds_[task.layer];
        if (!(ground.cpu || ground.gpu) || ground.beneath != task.beneath ||
            ground.pixel != pixel) {
          auto groundStart = Clock::now();
          ground.cpu.reset();
          ground.gpu.reset();
          std::vector<const ScalarField*> solids = solidsOf(beneath);
          Ground built;
          built.field = groundField(bodyField, solids, kLayerGap);
          built.mesh = groundMesh(body_.mesh, beneath.meshes, solids, kLayerGap);
          if (gpuSolver_)
            ground.gpu = std::make_unique<gpu::OutlineGpuSolver>(
                *compute_->context, built.mesh, std::move(built.field), options_.solver);
          else
            ground.cpu = std::make_unique<OutlineSolver>(built.mesh, std::move(built.field),
                                                         options_.solver);
          ground.beneath = task.beneath;
          ground.pixel = pixel;
          result.groundMs +=
              std::chrono::duration<double, std::milli>(Clock::now() - groundStart).count();
        }
        cpu = ground.cpu.get();
        gpu = ground.gpu.get();
        field = gpu ? &gpu->field() : &cpu->field();
      } else {
        grounds_.erase(task.layer);
      }
      const BodyView& view = gpu ? gpu->bodyView(pixel) : cpu->bodyView(pixel);
      std::vector<SegmentClass> classes =
          classifySegments(task.outline, view, options.panel.classify);
      for (size_t s = 0; s < task.outline.segments.size(); ++s)
        r.classes.emplace_back(task.outline.segments[s].id, classes[s]);
      OutlinePanelSolver panels;
      if (gpu) {
        panels = panelSolverOf(*gpu, gpu->garmentScratch());
      } else {
        if (!cpu->garmentScratch())
          cpu->garmentScratch() = std::make_shared<OutlineGarmentScratch>();
        panels = panelSolverOf(*cpu, *cpu->garmentScratch());
      }
      solveOutlineGarment(panels, task.sketch, nullptr, options, task.sketch.name, r.garment);
      // The display mesh from the solved panels (their triangles estimated before meshing).
      r.display.reset();
      size_t triangles = estimatedTriangles(r.garment.panels);
      if (options_.displayTriangles && triangles > options_.displayTriangles) {
        try {
          r.display = buildDisplayMesh(r.garment.panels,
                                       displayStride(triangles, options_.displayTriangles), *field,
                                       options.minGap);
        } catch (const InputError&) {
          // An outline too small for the display pixel: draw the full garment.
        }
      }
      if (deferred && r.display && !task.keepMesh) {
        // No layer of this job needs the mesh: the display goes to the screen first.
        if (deferred->outlines.size() <= usedDeferred)
          deferred->outlines.emplace_back();
        OutlineResult& m = deferred->outlines[usedDeferred++];
        m.part = Part::Mesh;
        m.layer = r.layer;
        m.content = r.content;
        m.pixel = r.pixel;
        m.beneath = r.beneath;
        m.ok = false;
        m.error.clear();
        m.classes.clear();
        m.display.reset();
        std::swap(m.garment, r.garment);
        m.cpu = gpu ? nullptr : cpu;
        m.gpu = gpu;
        m.name = outlineGarmentName(task.sketch);
        r.part = Part::Shown;
      } else {
        meshOutlineGarment(panels, options, outlineGarmentName(task.sketch), r.garment);
      }
      r.ok = true;
    } catch (const std::exception& e) {
      // InputError (what is wrong with the outline) or a failure of the device; either way the
      // user sees the message and the outline stays editable.
      r.error = e.what();
    }
    if (task.keepMesh) {
      BuiltOutline& kept = builtOutlines_[task.layer];
      kept.content = task.content;
      kept.pixel = pixel;
      kept.beneath = task.beneath;
      kept.ok = r.ok;
      kept.built.serial = ++meshSerial_;
      if (r.ok)
        kept.built.mesh = r.garment.mesh;
      else
        kept.built.mesh = TriangleMesh{};
    } else {
      builtOutlines_.erase(task.layer);
    }
  };
  // Every layer after the ones beneath it: outline layers and profile runs in document order.
  size_t nextRun = 0;
  for (const OutlineTask& task : job.outlines) {
    for (; nextRun < job.profiles.size() && job.profiles[nextRun].index < task.index; ++nextRun)
      buildProfile(job.profiles[nextRun]);
    buildOutline(task);
  }
  for (; nextRun < job.profiles.size(); ++nextRun)
    buildProfile(job.profiles[nextRun]);
  result.outlineCount = used;
  // Profile layers deleted free their meshes and runs' grounds.
  std::erase_if(builtProfiles_, [&](const auto& entry) {
    return std::find(job.profileLayers.begin(), job.profileLayers.end(), entry.first) ==
           job.profileLayers.end();
  });
  std::erase_if(builtRuns_, [&](const auto& entry) {
    return std::find(job.profileLayers.begin(), job.profileLayers.end(), entry.first) ==
           job.profileLayers.end();
  });
  if (deferred) {
    deferred->outlineCount = usedDeferred;
    deferred->edit = job.edit;
    deferred->started = start;
    deferred->profileCount = 0;
    deferred->groundMs = 0.0;
  }
  if (!job.outlines.empty()) {
    // Layers deleted (or no longer closed) free their meshes and grounds.
    std::erase_if(builtOutlines_, [&](const auto& entry) { return !live.count(entry.first); });
    // Solids of meshes no longer held.
    std::erase_if(solids_, [&](const auto& entry) {
      return !builtOutlines_.count(entry.first) && !builtProfiles_.count(entry.first);
    });
    std::erase_if(grounds_, [&](const auto& entry) { return !live.count(entry.first); });
  }
  result.ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

void Session::meshDeferred(const OutlineGarmentOptions& options, Result& deferred) {
  for (size_t k = 0; k < deferred.outlineCount; ++k) {
    OutlineResult& m = deferred.outlines[k];
    try {
      OutlinePanelSolver panels = m.gpu ? panelSolverOf(*m.gpu, m.gpu->garmentScratch())
                                        : panelSolverOf(*m.cpu, *m.cpu->garmentScratch());
      meshOutlineGarment(panels, options, m.name, m.garment);
      m.ok = true;
    } catch (const std::exception& e) {
      m.error = e.what();
    }
  }
  deferred.ms = std::chrono::duration<double, std::milli>(Clock::now() - deferred.started).count();
}

void Session::publish(Result& result) {
  bool any = false, meshes = false;
  for (size_t k = 0; k < result.outlineCount; ++k) {
    OutlineResult& r = result.outlines[k];
    auto found = std::find_if(doc_.layers.begin(), doc_.layers.end(),
                              [&](const Layer& l) { return l.id == r.layer; });
    if (found == doc_.layers.end())
      continue; // deleted
    LayerView& view = views_.at(r.layer);
    bool current = found->content == r.content && r.pixel == pixel() &&
                   r.beneath == beneathKey(size_t(found - doc_.layers.begin()));
    if (r.part == Part::Mesh) {
      if (!view.meshPending || view.builtContent != r.content || view.builtPixel != r.pixel ||
          view.builtBeneath != r.beneath)
        continue; // the display shown is another build's
      view.meshPending = false;
      if (!current) {
        // The layer was edited since: its display stays drawn until the rebuild, and an undo
        // back to this content must rebuild it too, as no full mesh of it is coming.
        view.builtContent = ~uint64_t(0);
        continue;
      }
      meshes = true;
      any = true;
      if (!r.ok || !view.display)
        redrawn(view); // else the display mesh drawn stays as it is
      if (!r.ok) {
        view.error = r.error;
        view.garment.reset();
        view.display.reset();
      } else if (view.garment) {
        std::swap(*view.garment, r.garment);
      } else {
        view.garment.emplace(std::move(r.garment));
      }
      continue;
    }
    if (!current)
      continue; // superseded by a later edit
    view.classes = r.classes;
    view.builtContent = r.content;
    view.builtPixel = r.pixel;
    view.builtBeneath = r.beneath;
    view.error = r.error;
    view.meshPending = r.ok && r.part == Part::Shown;
    redrawn(view);
    if (r.ok) {
      if (r.part == Part::Whole) {
        if (view.garment)
          std::swap(*view.garment, r.garment);
        else
          view.garment.emplace(std::move(r.garment));
      }
      view.display = std::move(r.display);
    } else {
      view.garment.reset();
      view.display.reset();
    }
    any = true;
  }
  for (size_t k = 0; k < result.profileCount; ++k) {
    Result::ProfileResult& r = result.profiles[k];
    auto found = std::find_if(doc_.layers.begin(), doc_.layers.end(),
                              [&](const Layer& l) { return l.id == r.layers.front(); });
    if (found == doc_.layers.end())
      continue; // deleted
    auto [begin, end] = runOf(size_t(found - doc_.layers.begin()));
    if (runKey(begin, end) != r.key)
      continue; // superseded by a later edit
    resetRun(begin, end, r.key, r.ok ? "" : r.error);
    for (size_t g = 0; r.ok && g < r.layers.size() && g < r.garments.size(); ++g) {
      LayerView& view = views_.at(r.layers[g]);
      view.profile = std::move(r.garments[g]);
      redrawn(view);
    }
    any = true;
  }
  if (!any) {
    finishIfIdle(); // a job that only refreshed the worker's caches
    return;
  }
  ++garmentVersion_;
  if (meshes) {
    lastCompleteMs_ = result.ms;
  } else {
    lastRegenerationMs_ = lastCompleteMs_ = result.ms;
    lastGroundMs_ = result.groundMs;
  }
  finishIfIdle();
}

void Session::finishIfIdle() {
  for (size_t index = 0; index < doc_.layers.size(); ++index)
    if (stale(index))
      return;
  shownEdit_ = editVersion_;
  garmentEditTime_ = editTime_;
  bool meshing = false;
  for (const auto& [id, view] : views_)
    meshing = meshing || view.meshPending;
  if (!meshing)
    publishedEdit_ = editVersion_;
  // The status names what the active layer now has, or why it has nothing.
  const LayerView& view = activeView();
  char text[200] = "";
  if (active().kind == LayerKind::Outline && view.meshPending) {
    std::snprintf(text, sizeof text, "; garment drawn in %.0f ms (%s), its full mesh being made",
                  lastRegenerationMs_, gpuSolver_ ? "GPU" : "CPU");
  } else if (active().kind == LayerKind::Outline && view.garment) {
    std::snprintf(text, sizeof text, "; garment %zu triangles, %.0f ms (%s)",
                  view.garment->mesh.triangleCount(), lastCompleteMs_, gpuSolver_ ? "GPU" : "CPU");
    if (lastRegenerationMs_ < lastCompleteMs_) {
      size_t used = std::strlen(text);
      std::snprintf(text + used, sizeof text - used, ", drawn after %.0f", lastRegenerationMs_);
    }
    if (!view.builtBeneath.empty()) {
      size_t used = std::strlen(text);
      std::snprintf(text + used, sizeof text - used, ", over %zu layer%s", view.builtBeneath.size(),
                    view.builtBeneath.size() == 1 ? "" : "s");
      if (lastGroundMs_ > 0.0) {
        used = std::strlen(text);
        std::snprintf(text + used, sizeof text - used, " (ground %.0f ms)", lastGroundMs_);
      }
    }
    if (view.display) {
      size_t used = std::strlen(text);
      std::snprintf(text + used, sizeof text - used, ", drawn as %zu",
                    view.display->mesh.triangleCount());
    }
  } else if (active().kind == LayerKind::Profile && view.profile) {
    std::snprintf(text, sizeof text, "; profile garment %zu triangles, layers %.0f ms (CPU)",
                  view.profile->mesh.triangleCount(), lastRegenerationMs_);
  }
  status_ = editStatus_ + (view.error.empty() ? std::string(text) : "; no garment: " + view.error);
}

bool Session::poll() {
  std::vector<std::unique_ptr<Result>> results;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    results.swap(ready_);
  }
  if (results.empty())
    return false;
  uint64_t shown = garmentVersion_;
  for (std::unique_ptr<Result>& result : results)
    publish(*result);
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::unique_ptr<Result>& result : results)
    if (spare_.size() < 3)
      spare_.push_back(std::move(result)); // with the garments swapped out of the views
  return shown != garmentVersion_;
}

void Session::waitIdle() {
  while (busy()) {
    if (poll())
      continue;
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return !ready_.empty(); });
  }
}

void Session::waitForResult(Clock::time_point deadline) {
  if (!worker_.joinable())
    return;
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait_until(lock, deadline, [&] { return !ready_.empty(); });
}

void Session::framePresented() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!awaitingFrame_ || !ready_.empty())
      return; // nothing awaited, or the display meshes not published yet
    awaitingFrame_ = false;
  }
  presented_.notify_all();
}

void Session::recycle(std::optional<OutlineGarment>& garment) {
  if (!garment)
    return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (spare_.empty())
      spare_.push_back(std::make_unique<Result>());
    // Into the entry the worker's next outline layer solves into, unless it holds more already.
    std::vector<OutlineResult>& entries = spare_.back()->outlines;
    if (entries.empty())
      entries.emplace_back();
    if (entries[0].garment.mesh.positions.capacity() < garment->mesh.positions.capacity())
      std::swap(entries[0].garment, *garment);
  }
  garment.reset();
}

std::unique_ptr<Session::Result> Session::takeSpare() {
  if (spare_.empty())
    return std::make_unique<Result>();
  std::unique_ptr<Result> result = std::move(spare_.back());
  spare_.pop_back();
  return result;
}

void Session::post(std::unique_ptr<Result> result) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ready_.push_back(std::move(result));
  }
  done_.notify_all();
  if (options_.onResult)
    options_.onResult();
}

void Session::warmUp() {
  // The box, from the body's extent in a slab at 55% of its height (its hips), widened by 15 cm
  // on each side, from 25% to 62% of the height: about as many pixels as the example skirt.
  const Bounds bounds = computeBounds(body_.mesh);
  const float height = bounds.max.y - bounds.min.y, centre = 0.5f * (bounds.min.x + bounds.max.x);
  const float slab = bounds.min.y + 0.55f * height;
  float left = INFINITY, right = -INFINITY;
  for (const glm::vec3& p : body_.mesh.positions)
    if (std::abs(p.y - slab) < 0.01f * height && std::abs(p.x - centre) < 0.25f * height) {
      left = std::min(left, p.x);
      right = std::max(right, p.x);
    }
  if (!(left < right))
    return;
  left -= 0.15f;
  right += 0.15f;
  const float bottom = bounds.min.y + 0.25f * height, top = bounds.min.y + 0.62f * height;
  const glm::vec2 corners[] = {{left, top}, {right, top}, {right, bottom}, {left, bottom}};
  Layer box;
  box.name = "warm-up";
  for (int side = 0; side < 4; ++side) {
    const glm::vec2 a = corners[side], b = corners[(side + 1) % 4];
    const int steps = std::max(2, int(glm::length(b - a) / 0.005f));
    Polyline2 stroke;
    for (int k = 0; k <= steps; ++k)
      stroke.push_back(a + (b - a) * (float(k) / float(steps)));
    box.strokes.push_back(std::move(stroke));
  }
  Outline outline(outlineOptions(options_.settings));
  outline.replay(box.strokes);
  std::optional<ClosedOutline> closed = outline.closedOutline();
  if (!closed)
    return;
  Job job;
  job.garment = options_.garment;
  OutlineTask task;
  task.layer = ~uint64_t(0); // never a layer's id
  task.stale = true;
  task.sketch = layerSketch(box, options_.settings);
  task.outline = std::move(*closed);
  job.outlines.push_back(std::move(task));
  std::unique_ptr<Result> result, deferred;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    result = takeSpare();
    deferred = takeSpare();
  }
  regenerate(job, *result, deferred.get()); // an outline's fault is kept in the result: ignored
  if (deferred->outlineCount > 0)
    meshDeferred(job.garment, *deferred);
  // The full mesh's storage back where the first job's outline is solved (recycle's entry).
  if (!deferred->outlines.empty() && !result->outlines.empty())
    std::swap(result->outlines[0].garment, deferred->outlines[0].garment);
  std::lock_guard<std::mutex> lock(mutex_);
  spare_.push_back(std::move(deferred));
  spare_.push_back(std::move(result)); // taken first
}

void Session::workerLoop() {
  if (options_.warmUp)
    warmUp();
  for (;;) {
    Job job;
    std::unique_ptr<Result> result, deferred;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || pending_.has_value(); });
      if (stop_)
        return;
      job = std::move(*pending_);
      pending_.reset();
      result = takeSpare();
      deferred = takeSpare();
    }
    regenerate(job, *result, deferred.get());
    if (deferred->outlineCount == 0) {
      post(std::move(result));
      std::lock_guard<std::mutex> lock(mutex_);
      spare_.push_back(std::move(deferred));
      continue;
    }
    // The display meshes first; the full meshes once the window has drawn them (or kFrameWait
    // passed: a window that draws nothing, minimised, must not hold the worker).
    {
      std::lock_guard<std::mutex> lock(mutex_);
      awaitingFrame_ = true;
    }
    post(std::move(result));
    {
      std::unique_lock<std::mutex> lock(mutex_);
      presented_.wait_for(lock, kFrameWait, [&] { return stop_ || !awaitingFrame_; });
      awaitingFrame_ = false;
      if (stop_)
        return;
    }
    meshDeferred(job.garment, *deferred);
    post(std::move(deferred));
  }
}

// ---------------------------------------------------------------------------------------------
// Files.

bool Session::hasGarment() const {
  for (const Layer& layer : doc_.layers) {
    const LayerView& view = views_.at(layer.id);
    if (layer.visible && (view.garment || view.profile))
      return true;
  }
  return false;
}

size_t Session::triangleCount() const {
  size_t n = 0;
  for (const Layer& layer : doc_.layers) {
    const LayerView& view = views_.at(layer.id);
    if (!layer.visible)
      continue;
    if (view.garment && !view.meshPending)
      n += view.garment->mesh.triangleCount();
    if (view.profile)
      n += view.profile->mesh.triangleCount();
  }
  return n;
}

void Session::exportGarment(const std::string& path, bool overwrite, bool withBody) {
  waitIdle();
  if (!hasGarment())
    throw InputError(path + ": nothing to export: no visible layer has a garment yet");
  if (!overwrite && std::filesystem::exists(path))
    throw InputError(path + ": exists; not overwritten");
  ExportScene scene;
  for (const Layer& layer : doc_.layers) {
    const LayerView& view = views_.at(layer.id);
    if (!layer.visible)
      continue;
    if (view.garment) {
      scene.meshes.push_back(view.garment->exportMesh);
      if (layer.material) {
        scene.meshes.back().baseColor = layer.material->baseColor;
        scene.meshes.back().metallic = layer.material->metallic;
        scene.meshes.back().roughness = layer.material->roughness;
      }
    } else if (view.profile) {
      scene.meshes.push_back(profileExportMesh(
          *view.profile, layer.material ? *layer.material : *materialPreset("cotton")));
    } else {
      continue;
    }
    scene.meshes.back().name = layer.name;
  }
  if (withBody)
    scene.meshes.push_back(bodyExportMesh(body_));
  if (lowerExtension(path) == ".obj")
    saveObj(scene, path);
  else
    saveGltf(scene, path);
}

} // namespace gs::viewer
