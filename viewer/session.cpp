// The viewer's document (session.h): strokes with undo and redo, the outline they build and the
// garment regenerated after every edit. Undo replays the remaining strokes from an empty outline,
// which is the same path a sketch file takes (Outline::replay), so an undone state is exactly the
// state those strokes give when loaded from a file.
//
// Regeneration results cycle through three OutlineGarments (shown, ready, being built) by swap,
// so that buildOutlineGarment's 'into' overload keeps reusing their storage across strokes.
#include "session.h"

#include <cstdio>
#include <cstring>
#include <filesystem>

#if GS_HAVE_MESHOPTIMIZER
#include <meshoptimizer.h>
#endif

#include "error.h"
#include "outline_gpu.h"
#include "sdf.h"

namespace gs::viewer {

Session::Session(Body body, const SessionOptions& options, gpu::Context* ctx)
    : body_(std::move(body)), options_(options), outline_(outlineOptions(options.settings)) {
  bodyNormals_ = computeVertexNormals(body_.mesh);
  simplifyBodyForDisplay();
  if (options_.gpuCompute) {
    if (!ctx)
      throw InputError("viewer: the GPU compute path needs a Vulkan context");
    options_.background = false; // the renderer shares the queue (session.h)
    GridSpec grid = makeGridSpec(computeBounds(body_.mesh), options_.solver.field);
    ScalarField field = computeSdfCpu(body_.mesh, grid, options_.solver.sdf);
    gpuSolver_ = std::make_unique<gpu::OutlineGpuSolver>(*ctx, body_.mesh, std::move(field),
                                                         options_.solver);
  } else {
    cpuSolver_ = std::make_unique<OutlineSolver>(body_.mesh, options_.solver);
  }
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

Session::~Session() {
  if (worker_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    worker_.join();
  }
}

void Session::apply(DrawnStroke stroke) {
  (stroke.back ? backStrokes_ : strokes_).push_back(stroke.points);
  history_.push_back(std::move(stroke));
}

void Session::addStroke(const Polyline2& stroke) {
  apply({false, stroke});
  redo_.clear();
  EditResult result = outline_.addStroke(stroke);
  std::string status = gestureName(result.gesture.kind);
  if (result.gesture.kind == GestureKind::Ignored && !result.gesture.reason.empty())
    status += " (" + result.gesture.reason + ")";
  edited(status);
}

void Session::addBackStroke(const Polyline2& stroke) {
  apply({true, stroke});
  redo_.clear();
  edited("back stroke " + std::to_string(backStrokes_.size()));
}

void Session::undo() {
  if (history_.empty())
    return;
  DrawnStroke last = std::move(history_.back());
  history_.pop_back();
  (last.back ? backStrokes_ : strokes_).pop_back();
  redo_.push_back(std::move(last));
  rebuildOutline();
  edited("undo");
}

void Session::redo() {
  if (redo_.empty())
    return;
  DrawnStroke next = std::move(redo_.back());
  redo_.pop_back();
  apply(std::move(next));
  rebuildOutline();
  edited("redo");
}

void Session::setPixel(float pixel) {
  options_.garment.panel.pixel = pixel;
  char text[64];
  std::snprintf(text, sizeof text, "pixel %.2g mm", double(pixel) * 1000.0);
  edited(text);
}

void Session::replaceStrokes(std::vector<Polyline2> strokes, std::string status,
                             std::vector<Polyline2> backStrokes) {
  strokes_.clear();
  backStrokes_.clear();
  history_.clear();
  redo_.clear();
  for (Polyline2& stroke : strokes)
    apply({false, std::move(stroke)});
  for (Polyline2& stroke : backStrokes)
    apply({true, std::move(stroke)});
  rebuildOutline();
  edited(std::move(status));
}

void Session::rebuildOutline() {
  outline_ = Outline(outlineOptions(options_.settings));
  outline_.replay(strokes_);
}

void Session::edited(std::string status) {
  ++editVersion_;
  editTime_ = Clock::now();
  editStatus_ = std::move(status);
  classes_.clear();
  std::optional<ClosedOutline> closed = outline_.closedOutline();
  if (!closed) {
    // Nothing to build: an open outline has no garment, now, whatever is still running.
    if (worker_.joinable()) {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_.reset();
    }
    if (garment_) {
      garment_.reset();
      display_.reset();
      ++garmentVersion_;
    }
    publishedEdit_ = editVersion_;
    garmentEditTime_ = editTime_;
    status_ = editStatus_;
    return;
  }
  Job job{editVersion_, options_.garment, sketch(), std::move(*closed)};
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
  regenerate(job, result);
  publish(result);
}

void Session::regenerate(const Job& job, Result& result) {
  auto start = Clock::now();
  result.edit = job.edit;
  result.classes.clear();
  result.error.clear();
  result.ok = false;
  try {
    const OutlineGarmentOptions& options = job.garment;
    float pixel = options.panel.pixel;
    const BodyView& view = gpuSolver_ ? gpuSolver_->bodyView(pixel) : cpuSolver_->bodyView(pixel);
    std::vector<SegmentClass> classes = classifySegments(job.outline, view, options.panel.classify);
    for (size_t i = 0; i < job.outline.segments.size(); ++i)
      result.classes.emplace_back(job.outline.segments[i].id, classes[i]);
    if (gpuSolver_)
      result.garment =
          gpu::buildOutlineGarmentGpu(*gpuSolver_, job.sketch, nullptr, options, "viewer");
    else
      buildOutlineGarment(*cpuSolver_, job.sketch, nullptr, options, "viewer", result.garment);
    result.display.reset();
    size_t triangles = result.garment.mesh.triangleCount();
    if (options_.displayTriangles && triangles > options_.displayTriangles) {
      const ScalarField& field = gpuSolver_ ? gpuSolver_->field() : cpuSolver_->field();
      try {
        result.display =
            buildDisplayMesh(result.garment, displayStride(triangles, options_.displayTriangles),
                             field, options.minGap);
      } catch (const InputError&) {
        // An outline too small for the display pixel: draw the full garment.
      }
    }
    result.ok = true;
  } catch (const std::exception& e) {
    // InputError (what is wrong with the outline) or a failure of the device; either way the
    // user sees the message and the outline stays editable.
    result.error = e.what();
  }
  result.ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

void Session::publish(Result& result) {
  classes_ = result.classes;
  if (result.ok) {
    if (garment_)
      std::swap(*garment_, result.garment);
    else
      garment_.emplace(std::move(result.garment));
    display_ = std::move(result.display);
  } else {
    garment_.reset();
    display_.reset();
  }
  ++garmentVersion_;
  publishedEdit_ = result.edit;
  garmentEditTime_ = editTime_;
  lastRegenerationMs_ = result.ms;
  char text[200];
  if (result.ok) {
    std::snprintf(text, sizeof text, "; garment %zu triangles, %.0f ms (%s)",
                  garment_->mesh.triangleCount(), result.ms, gpuSolver_ ? "GPU" : "CPU");
    if (display_) {
      size_t used = std::strlen(text);
      std::snprintf(text + used, sizeof text - used, ", drawn as %zu",
                    display_->mesh.triangleCount());
    }
  }
  status_ = editStatus_ + (result.ok ? std::string(text) : "; no garment: " + result.error);
}

bool Session::poll() {
  std::unique_ptr<Result> result;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    result = std::move(ready_);
  }
  if (!result)
    return false;
  bool current = result->edit == editVersion_;
  if (current)
    publish(*result);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!spare_)
    spare_ = std::move(result);
  return current;
}

void Session::waitIdle() {
  while (busy()) {
    if (poll())
      continue;
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return ready_ != nullptr; });
  }
}

void Session::workerLoop() {
  for (;;) {
    Job job;
    std::unique_ptr<Result> result;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || pending_.has_value(); });
      if (stop_)
        return;
      job = std::move(*pending_);
      pending_.reset();
      result = spare_ ? std::move(spare_) : std::make_unique<Result>();
    }
    regenerate(job, *result);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (ready_ && !spare_)
        spare_ = std::move(ready_); // an unpublished older result: superseded
      ready_ = std::move(result);
    }
    done_.notify_all();
    if (options_.onResult)
      options_.onResult();
  }
}

Sketch Session::sketch() const {
  Sketch s;
  s.name = "viewer";
  s.front.strokes = strokes_;
  if (!backStrokes_.empty())
    s.back = SketchView{backStrokes_};
  s.settings = options_.settings;
  return s;
}

void Session::exportGarment(const std::string& path, bool overwrite, bool withBody) {
  waitIdle();
  if (!garment_)
    throw InputError(path + ": nothing to export: the outline is not a closed garment yet");
  if (!overwrite && std::filesystem::exists(path))
    throw InputError(path + ": exists; not overwritten");
  ExportScene scene;
  scene.meshes.push_back(garment_->exportMesh);
  if (material_) {
    scene.meshes.back().baseColor = material_->baseColor;
    scene.meshes.back().metallic = material_->metallic;
    scene.meshes.back().roughness = material_->roughness;
  }
  if (withBody)
    scene.meshes.push_back(bodyExportMesh(body_));
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".obj" || ext == ".OBJ")
    saveObj(scene, path);
  else
    saveGltf(scene, path);
}

} // namespace gs::viewer
