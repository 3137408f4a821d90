// The viewer's document (session.h): strokes with undo and redo, the outline they build and the
// garment regenerated after every edit. Undo replays the remaining strokes from an empty outline,
// which is the same path a sketch file takes (Outline::replay), so an undone state is exactly the
// state those strokes give when loaded from a file.
#include "session.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "error.h"
#include "outline_gpu.h"
#include "sdf.h"

namespace gs::viewer {
namespace {

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

} // namespace

Session::Session(Body body, const SessionOptions& options, gpu::Context* ctx)
    : body_(std::move(body)), options_(options), outline_(outlineOptions(options.settings)) {
  bodyNormals_ = computeVertexNormals(body_.mesh);
  if (options_.gpuCompute) {
    if (!ctx)
      throw InputError("viewer: the GPU compute path needs a Vulkan context");
    GridSpec grid = makeGridSpec(computeBounds(body_.mesh), options_.solver.field);
    ScalarField field = computeSdfCpu(body_.mesh, grid, options_.solver.sdf);
    gpuSolver_ = std::make_unique<gpu::OutlineGpuSolver>(*ctx, body_.mesh, std::move(field),
                                                         options_.solver);
  } else {
    cpuSolver_ = std::make_unique<OutlineSolver>(body_.mesh, options_.solver);
  }
}

Session::~Session() = default;

const BodyView& Session::bodyView(float pixel) {
  return gpuSolver_ ? gpuSolver_->bodyView(pixel) : cpuSolver_->bodyView(pixel);
}

void Session::addStroke(const Polyline2& stroke) {
  strokes_.push_back(stroke);
  redo_.clear();
  EditResult result = outline_.addStroke(stroke);
  status_ = std::string(gestureName(result.gesture.kind));
  if (!result.gesture.reason.empty())
    status_ += " (" + result.gesture.reason + ")";
  regenerate();
}

void Session::undo() {
  if (strokes_.empty())
    return;
  redo_.push_back(std::move(strokes_.back()));
  strokes_.pop_back();
  rebuildOutline();
  status_ = "undo";
  regenerate();
}

void Session::redo() {
  if (redo_.empty())
    return;
  strokes_.push_back(std::move(redo_.back()));
  redo_.pop_back();
  rebuildOutline();
  status_ = "redo";
  regenerate();
}

void Session::rebuildOutline() {
  outline_ = Outline(outlineOptions(options_.settings));
  outline_.replay(strokes_);
}

void Session::regenerate() {
  classes_.clear();
  bool had = garment_.has_value();
  std::optional<ClosedOutline> closed = outline_.closedOutline();
  if (!closed) {
    garment_.reset();
    if (had)
      ++garmentVersion_;
    return;
  }
  auto start = std::chrono::steady_clock::now();
  try {
    std::vector<SegmentClass> classes = classifySegments(
        *closed, bodyView(options_.garment.panel.pixel), options_.garment.panel.classify);
    for (size_t i = 0; i < closed->segments.size(); ++i)
      classes_.emplace_back(closed->segments[i].id, classes[i]);
    Sketch current = sketch();
    if (gpuSolver_) {
      garment_ =
          gpu::buildOutlineGarmentGpu(*gpuSolver_, current, nullptr, options_.garment, "viewer");
    } else {
      if (!garment_)
        garment_.emplace();
      buildOutlineGarment(*cpuSolver_, current, nullptr, options_.garment, "viewer", *garment_);
    }
  } catch (const InputError& e) {
    garment_.reset();
    ++garmentVersion_;
    status_ += std::string("; no garment: ") + e.what();
    return;
  }
  lastRegenerationMs_ = msSince(start);
  ++garmentVersion_;
  char text[160];
  std::snprintf(text, sizeof text, "; garment %zu triangles in %.0f ms (%s path)",
                garment_->mesh.triangleCount(), lastRegenerationMs_, gpuSolver_ ? "GPU" : "CPU");
  status_ += text;
}

Sketch Session::sketch() const {
  Sketch s;
  s.name = "viewer";
  s.front.strokes = strokes_;
  s.settings = options_.settings;
  return s;
}

void Session::exportGarment(const std::string& path, bool overwrite, bool withBody) const {
  if (!garment_)
    throw InputError(path + ": nothing to export: the outline is not a closed garment yet");
  if (!overwrite && std::filesystem::exists(path))
    throw InputError(path + ": exists; not overwritten");
  ExportScene scene;
  scene.meshes.push_back(garment_->exportMesh);
  if (withBody)
    scene.meshes.push_back(bodyExportMesh(body_));
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".obj" || ext == ".OBJ")
    saveObj(scene, path);
  else
    saveGltf(scene, path);
}

} // namespace gs::viewer
