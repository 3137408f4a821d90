#pragma once
// What the user is editing: the body, the outline strokes with their undo and redo history, and
// the garment regenerated from them. Every algorithm is the engine's (or compute/'s on the GPU
// path): strokes go through Outline::addStroke exactly as a sketch file's do (engine/sketch.h),
// segments are classified by classifySegments (engine/classify.h), and the garment is
// buildOutlineGarment's (engine/outline_garment.h), as in `garmentsketch outline`.
//
// Regeneration runs on a worker thread on the CPU path, so the window keeps drawing while a
// garment is rebuilt: each edit bumps editVersion(); the worker always takes the newest closed
// outline (older pending requests are dropped), and poll() publishes a result only if no edit came
// after it. On the GPU path it runs synchronously in the edit, because the renderer and the
// compute stages share the Context's one queue, which Vulkan does not let two threads use at once.
//
// Threads: every member function is called from one thread (the UI's); the worker touches only
// the solver and its own job and result slots.
//
// Frames and units: metres, body (x, y) of the front view (engine/sketch.h).
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "classify.h"
#include "design.h"
#include "outline_display.h"
#include "outline_garment.h"
#include "sketch.h"

namespace gs::gpu {
class Context;
class OutlineGpuSolver;
} // namespace gs::gpu

namespace gs::viewer {

struct SessionOptions {
  OutlineSolverOptions solver;   // the body's distance field
  OutlineGarmentOptions garment; // pixel size and stages
  SketchSettings settings;       // join distance, corner angle
  // Regenerate on the device's compute path (compute/outline_gpu.h) instead of the CPU reference;
  // needs the context given to Session. Always synchronous (see above).
  bool gpuCompute = false;
  // CPU path: regenerate on a worker thread (false: synchronously in each edit).
  bool background = true;
  // Garments with more triangles are drawn from a display mesh of at most this many
  // (engine/outline_display.h), built right after each regeneration; 0 draws the full garment.
  // Export always writes the full garment.
  size_t displayTriangles = 0;
  // The body is drawn from a simplification to about this many triangles (meshoptimizer's
  // meshopt_simplify, when the viewer was built with it; 0 draws the full body).
  size_t bodyDisplayTriangles = 0;
  // Called on the worker thread when a result is ready for poll() (e.g. glfwPostEmptyEvent).
  std::function<void()> onResult;
};

using Clock = std::chrono::steady_clock;

class Session {
public:
  // Builds the body's distance field (the slow part, once per body). `ctx` is used only when
  // options.gpuCompute. Throws InputError as OutlineSolver does.
  Session(Body body, const SessionOptions& options, gpu::Context* ctx);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const Body& body() const { return body_; }
  const std::vector<glm::vec3>& bodyNormals() const { return bodyNormals_; }
  // The body's triangles to draw (indices into body().mesh.positions): its own, or fewer
  // (SessionOptions::bodyDisplayTriangles).
  const std::vector<uint32_t>& bodyDisplayIndices() const {
    return bodyDisplayIndices_.empty() ? body_.mesh.indices : bodyDisplayIndices_;
  }
  const Outline& outline() const { return outline_; }
  const std::vector<Polyline2>& strokes() const { return strokes_; }
  // Segment classes of the closed outline, keyed by segment id of outline(); empty while it is
  // open or while its regeneration is still running.
  const std::vector<std::pair<SegmentId, SegmentClass>>& segmentClasses() const { return classes_; }
  // The garment last regenerated; null when the outline is open or its garment failed. While a
  // regeneration runs this is still the previous edit's garment (busy() is true).
  const OutlineGarment* garment() const { return garment_ ? &*garment_ : nullptr; }
  // The mesh to draw garment() with when it is over SessionOptions::displayTriangles, else null.
  const DisplayMesh* display() const { return display_ ? &*display_ : nullptr; }
  // Bumped whenever garment() changes (to a new mesh or to none), so the renderer re-uploads.
  uint64_t garmentVersion() const { return garmentVersion_; }
  uint64_t editVersion() const { return editVersion_; }
  // True while the current edit's garment is being regenerated.
  bool busy() const { return publishedEdit_ != editVersion_; }
  // Publishes a finished regeneration of the current edit; true when anything shown changed.
  bool poll();
  // Blocks until the current edit's regeneration is published (poll() included).
  void waitIdle();
  // When the edit that garment() (or its absence) belongs to was made.
  Clock::time_point garmentEditTime() const { return garmentEditTime_; }
  // One line on the last edit: the gesture, the regeneration time and triangle count, or why
  // there is no garment (the engine's InputError message).
  const std::string& status() const { return status_; }
  double lastRegenerationMs() const { return lastRegenerationMs_; }

  // The sketch plane's pixel (metres). setPixel regenerates at the new size as an edit (not
  // undoable: it changes no stroke). The distance field's voxel is fixed per Session.
  float pixel() const { return options_.garment.panel.pixel; }
  void setPixel(float pixel);
  float voxel() const { return options_.solver.field.voxel; }
  // The garment's material: a preset of engine/design.h (cotton, denim, silk, wool, leather), or
  // nullopt for the default red the outline command exports. Drawn and exported; not an edit.
  const std::optional<Material>& material() const { return material_; }
  void setMaterial(std::optional<Material> material) { material_ = std::move(material); }

  // Applies a stroke drawn by the user over the front view (clears the redo history).
  void addStroke(const Polyline2& stroke);
  // A stroke drawn over the back view, in body coordinates (docs/sketch-format.md: x mirrored
  // from the back image): it redraws the part of the outline between the two front breakpoints
  // its ends join (a lower back neckline, say). No gestures; an undo removes it like any stroke.
  void addBackStroke(const Polyline2& stroke);
  const std::vector<Polyline2>& backStrokes() const { return backStrokes_; }
  bool canUndo() const { return !history_.empty(); }
  bool canRedo() const { return !redo_.empty(); }
  void undo();
  void redo();
  // Replaces all strokes (an opened sketch file, or the strokes carried to a new body) as one
  // edit; the redo history is cleared. `status` names it ("opened dress.json").
  void replaceStrokes(std::vector<Polyline2> strokes, std::string status,
                      std::vector<Polyline2> backStrokes = {});
  // The sketch file of the current strokes (docs/sketch-format.md); `garmentsketch outline
  // --sketch` builds the same garment from it.
  Sketch sketch() const;
  // Writes the current edit's garment (and the body with `withBody`) as glTF or OBJ by extension,
  // after waiting for its regeneration. Refuses, with InputError "<path>: exists; not overwritten",
  // an existing file unless `overwrite`; InputError too when there is no garment.
  void exportGarment(const std::string& path, bool overwrite, bool withBody);

private:
  struct Result {
    uint64_t edit = 0;
    bool ok = false;
    std::string error;
    double ms = 0.0;
    std::vector<std::pair<SegmentId, SegmentClass>> classes;
    OutlineGarment garment;
    std::optional<DisplayMesh> display;
  };
  struct Job {
    uint64_t edit = 0;
    OutlineGarmentOptions garment; // as at the edit (the UI may change the pixel meanwhile)
    Sketch sketch;
    ClosedOutline outline;
  };
  void rebuildOutline();
  void simplifyBodyForDisplay();   // fills bodyDisplayIndices_
  void edited(std::string status); // after every edit: new version, regeneration requested
  void regenerate(const Job& job, Result& result); // runs the engine; no member state but solvers
  void publish(Result& result);
  void workerLoop();

  Body body_;
  std::vector<glm::vec3> bodyNormals_;
  std::vector<uint32_t> bodyDisplayIndices_; // empty: draw body_.mesh.indices
  SessionOptions options_;
  std::unique_ptr<OutlineSolver> cpuSolver_;
  std::unique_ptr<gpu::OutlineGpuSolver> gpuSolver_;
  // The strokes of each view, and every stroke in drawing order (for undo) with its view.
  struct DrawnStroke {
    bool back = false;
    Polyline2 points;
  };
  std::vector<Polyline2> strokes_, backStrokes_;
  std::vector<DrawnStroke> history_, redo_;
  void apply(DrawnStroke stroke); // appends to its view's list (no outline or edit bookkeeping)
  Outline outline_;
  std::vector<std::pair<SegmentId, SegmentClass>> classes_;
  std::optional<OutlineGarment> garment_;
  std::optional<DisplayMesh> display_;
  std::optional<Material> material_;
  uint64_t garmentVersion_ = 0;
  uint64_t editVersion_ = 0, publishedEdit_ = 0;
  Clock::time_point editTime_, garmentEditTime_;
  std::string editStatus_, status_;
  double lastRegenerationMs_ = 0.0;

  // Shared with the worker, under mutex_.
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::optional<Job> pending_;
  std::unique_ptr<Result> ready_, spare_; // a finished result, and storage for the next one
  bool stop_ = false;
  std::thread worker_;
};

} // namespace gs::viewer
