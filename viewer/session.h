#pragma once
// What the user is editing: the body, the outline strokes with their undo and redo history, and
// the garment regenerated from them. Every algorithm is the engine's (or compute/'s on the GPU
// path): strokes go through Outline::addStroke exactly as a sketch file's do (engine/sketch.h),
// segments are classified by classifySegments (engine/classify.h), and the garment is
// buildOutlineGarment's (engine/outline_garment.h), as in `garmentsketch outline`.
//
// Frames and units: metres, body (x, y) of the front view (engine/sketch.h).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "classify.h"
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
  // needs the context given to Session.
  bool gpuCompute = false;
};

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
  const Outline& outline() const { return outline_; }
  const std::vector<Polyline2>& strokes() const { return strokes_; }
  // Segment classes of the closed outline, keyed by segment id; empty while it is open.
  const std::vector<std::pair<SegmentId, SegmentClass>>& segmentClasses() const { return classes_; }
  // The garment of the closed outline; null while the outline is open or its garment failed.
  const OutlineGarment* garment() const { return garment_ ? &*garment_ : nullptr; }
  // Bumped whenever garment() changes (to a new mesh or to none), so the renderer re-uploads.
  uint64_t garmentVersion() const { return garmentVersion_; }
  // One line on the last edit: the gesture, the regeneration time and triangle count, or why
  // there is no garment (the engine's InputError message).
  const std::string& status() const { return status_; }
  double lastRegenerationMs() const { return lastRegenerationMs_; }

  // Applies a stroke drawn by the user (clears the redo history).
  void addStroke(const Polyline2& stroke);
  bool canUndo() const { return !strokes_.empty(); }
  bool canRedo() const { return !redo_.empty(); }
  void undo();
  void redo();
  // The sketch file of the current strokes (docs/sketch-format.md).
  Sketch sketch() const;
  // Writes the garment (and the body with `withBody`) as glTF or OBJ by extension. Refuses, with
  // InputError "<path>: exists", an existing file unless `overwrite`; InputError too when there
  // is no garment.
  void exportGarment(const std::string& path, bool overwrite, bool withBody) const;

private:
  void rebuildOutline();
  void regenerate();
  const BodyView& bodyView(float pixel);

  Body body_;
  std::vector<glm::vec3> bodyNormals_;
  SessionOptions options_;
  std::unique_ptr<OutlineSolver> cpuSolver_;
  std::unique_ptr<gpu::OutlineGpuSolver> gpuSolver_;
  std::vector<Polyline2> strokes_, redo_;
  Outline outline_;
  std::vector<std::pair<SegmentId, SegmentClass>> classes_;
  std::optional<OutlineGarment> garment_;
  uint64_t garmentVersion_ = 0;
  std::string status_;
  double lastRegenerationMs_ = 0.0;
};

} // namespace gs::viewer
