#pragma once
// What the user is editing: the body and a list of garment layers, with one undo and redo
// history over every edit, and the garments regenerated from them. Every algorithm is the
// engine's (or compute/'s on the GPU path):
// - an outline layer's strokes go through Outline::addStroke exactly as a sketch file's do
//   (engine/sketch.h), its segments are classified by classifySegments (engine/classify.h) and its
//   garment is buildOutlineGarment's (engine/outline_garment.h), as in `garmentsketch outline`.
//   An outline layer with garments beneath it (outline or profile, hidden ones included, so
//   hiding never reshapes) is fitted to their ground (engine/layers.h: the body and every garment
//   beneath grown by kLayerGap), as `garmentsketch outline --over` fits it, so it never cuts into
//   them; the first layer with a garment is fitted to the body's own cached solver.
// - the profile layers between two outline layers that shape what is above them (a profile run),
//   in list order (innermost first), are one Design (engine/design.h) built by ProfileSolver
//   (engine/profile.h; gpu::ProfileGpuSolver on the GPU path) on the session's distance field, as
//   `garmentsketch profile` builds a design file's garments, so no profile layer cuts into the
//   profile layers beneath it; over the ground of every garment beneath the run (engine/profile.h,
//   Layers), as `garmentsketch profile --over` does, so none cuts into an outline layer or an
//   earlier run either. Their drawn strokes go through makeFunctionOfT. Hidden profile layers are
//   still built (hiding only stops drawing and exporting), so hiding a layer never reshapes the
//   others.
//
// History: every edit (a stroke, a layer added, deleted, moved, hidden, renamed, a material, a
// skirt/pants or arm-link switch) saves the whole Document (a few KB of strokes) before it
// changes, so undo and redo are unlimited and restore exactly the earlier document; each layer's
// outline is then rebuilt by replaying its strokes, the path a sketch file takes.
//
// Regeneration runs on a worker thread, so the window keeps drawing while garments are rebuilt:
// each edit bumps editVersion(); the worker takes the newest request (the stale layers of the
// newest document; older requests not started are dropped), and poll() publishes each garment
// whose layer still has the content it was built from. On the GPU path the worker computes on a
// ComputeDevice, a Vulkan context of its own beside the renderer's (Vulkan lets one thread at a
// time use a queue, so the two never share one).
//
// Threads: every member function is called from one thread (the UI's); the worker touches only
// the solvers and its own job and result slots.
//
// Frames and units: metres, body (x, y) of the front view (engine/sketch.h); profile strokes are
// (t, d) along the body's axes (engine/design.h).
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "axes.h"
#include "classify.h"
#include "design.h"
#include "outline_display.h"
#include "outline_garment.h"
#include "profile.h"
#include "sketch.h"

namespace gs::gpu {
class Context;
class OutlineGpuSolver;
class ProfileGpuSolver;
} // namespace gs::gpu

namespace gs::viewer {

struct SessionOptions {
  OutlineSolverOptions solver;   // the body's distance field
  OutlineGarmentOptions garment; // pixel size and stages
  SketchSettings settings;       // join distance, corner angle
  // Regenerate outline layers on the device's compute path (compute/outline_gpu.h) instead of the
  // CPU reference; needs the ComputeDevice given to Session.
  bool gpuCompute = false;
  // Regenerate on a worker thread (false: synchronously in each edit).
  bool background = true;
  // Garments with more triangles are drawn from a display mesh of at most this many
  // (engine/outline_display.h), built from the solved panels before the full mesh and shown
  // while the worker makes it (Session::shown); 0 draws the full garment. Export always writes
  // the full garment.
  size_t displayTriangles = 0;
  // The body is drawn from a simplification to about this many triangles (meshoptimizer's
  // meshopt_simplify, when the viewer was built with it; 0 draws the full body).
  size_t bodyDisplayTriangles = 0;
  // Called on the worker thread when a result is ready for poll() (e.g. glfwPostEmptyEvent).
  std::function<void()> onResult;
  // Before its first job the worker builds a throwaway garment (Session::warmUp), so that the
  // first outline that closes does not pay for the body's views at the pixel and for faulting
  // in the solver's memory (at 1 mm on this 2-core VM the first skirt took 0.4 s, the next
  // ones 40-60 ms). Needs `background`.
  bool warmUp = false;
};

using Clock = std::chrono::steady_clock;

// Metres between an outline layer and the garments beneath it (LayerOptions' default, the
// design files' default gap).
constexpr float kLayerGap = 0.003f;

enum class LayerKind { Outline, Profile };

// How a profile stroke joins the strokes already on its axis (Session::addProfileStroke).
enum class ProfileStrokeMode {
  Redraw, // replaces them over its range (the viewer's plain drag)
  Add,    // beside them; where they overlap the larger d wins (a Shift drag)
};
constexpr size_t kMaxLayers = 8; // the renderer's garment slots

// One garment of the document: what undo restores and session files save.
struct Layer {
  uint64_t id = 0; // stable identity within a session (not saved)
  std::string name;
  LayerKind kind = LayerKind::Outline;
  bool visible = true;
  // Outline layers: nullopt is the default red the outline command exports. Profile layers always
  // have one (cotton when new), as design files do.
  std::optional<Material> material;
  // Outline layers: the strokes of the front and the back view, in drawing order.
  std::vector<Polyline2> strokes, backStrokes;
  // Profile layers: strokes per axis (AxisId), each already a function of t; skirt or pants.
  LowerMode mode = LowerMode::Pants;
  std::vector<ProfileStroke> profile[kAxisCount];
  bool armsLinked = true; // an arm stroke goes to both arms (else to the selected one)
  // Changes whenever what the garment is built from changes (a number never used before in the
  // session, so an undone state is told apart from every other).
  uint64_t content = 0;

  bool empty() const;
};

// An outline layer's strokes as a sketch file (docs/sketch-format.md) named after the layer.
Sketch layerSketch(const Layer& layer, const SketchSettings& settings);

struct Document {
  std::vector<Layer> layers; // innermost (drawn first, built first) first
  size_t active = 0;         // the layer that strokes go to
};

// What each layer's garment is now (derived from the Document, not in the history).
struct LayerView {
  uint64_t outlineContent = ~uint64_t(0); // the content `outline` was replayed from
  Outline outline{OutlineOptions{}};
  std::vector<std::pair<SegmentId, SegmentClass>> classes;
  std::optional<OutlineGarment> garment;
  std::optional<DisplayMesh> display;
  // The display mesh is the built garment's, whose full mesh the worker is still making (until
  // then `garment` holds an older garment's storage, or nothing).
  bool meshPending = false;
  std::optional<ProfileGarment> profile;
  uint64_t builtContent = ~uint64_t(0); // the content the garment (or its absence) belongs to
  float builtPixel = 0.0f;
  // Outline layers: the (layer, content) of every layer beneath that the garment was fitted over
  // (Session::beneathKey), innermost first; empty: fitted to the body.
  std::vector<std::pair<uint64_t, uint64_t>> builtBeneath;
  // Profile layers: the key of the profile run (Session::runKey) the garment belongs to.
  std::vector<std::pair<uint64_t, uint64_t>> builtRun;
  std::string error; // why there is no garment
  // Changes (to a new value, session-wide unique) whenever the mesh the layer draws (display,
  // else garment, else profile) may have changed; the full mesh arriving behind its display
  // mesh leaves it alone. The window re-uploads a layer's mesh only when this changed.
  uint64_t drawn = 0;
};

// The Vulkan context the GPU path computes on: not the renderer's, so that a session's worker
// can submit while the window draws. One per viewer, shared by the sessions it opens one after
// another (the next body's field may build while the last session's worker still regenerates);
// `lock` is held by whoever uses it, for a whole regeneration or solver set-up, so that one
// thread at a time touches its queue.
struct ComputeDevice {
  std::unique_ptr<gpu::Context> context;
  std::mutex lock;
};

class Session {
public:
  // Builds the body's distance field (the slow part, once per body) and fits its axes (a body
  // that is not T-posed gets none: profile layers then say why). Starts with one empty outline
  // layer. `compute` is used only when options.gpuCompute. Throws InputError as OutlineSolver does.
  Session(Body body, const SessionOptions& options, std::shared_ptr<ComputeDevice> compute);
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
  // The body's axes, or nullopt with axesError() saying why (not T-posed).
  const std::optional<BodyAxes>& axes() const { return axes_; }
  const std::string& axesError() const { return axesError_; }
  // The body's radius around each axis at kRadiusSamples even steps of t from 0 to 1: the
  // distance from the axis point to the body's surface where it is inside (the distance
  // field's value, negated), 0 where the axis is outside (between the legs); for the panels'
  // outline. Empty without axes.
  static constexpr int kRadiusSamples = 128;
  const std::vector<float>& axisRadius(AxisId axis) const { return radius_[int(axis)]; }

  // The document.
  const Document& document() const { return doc_; }
  const std::vector<Layer>& layers() const { return doc_.layers; }
  size_t activeIndex() const { return doc_.active; }
  const Layer& active() const { return doc_.layers[doc_.active]; }
  const LayerView& view(size_t index) const { return views_.at(doc_.layers[index].id); }

  // The active layer's outline, strokes and segment classes (empty for a profile layer). Classes
  // are keyed by segment id of outline(); empty while it is open or still regenerating.
  const Outline& outline() const { return activeView().outline; }
  const std::vector<Polyline2>& strokes() const { return active().strokes; }
  const std::vector<Polyline2>& backStrokes() const { return active().backStrokes; }
  const std::vector<std::pair<SegmentId, SegmentClass>>& segmentClasses() const {
    return activeView().classes;
  }
  // Any visible layer has a garment; their triangles (full meshes made so far).
  bool hasGarment() const;
  size_t triangleCount() const;

  // Bumped whenever anything drawn of the layers changes (a garment, a visibility, the order, a
  // material), so the renderer re-uploads.
  uint64_t garmentVersion() const { return garmentVersion_; }
  // Bumped by every edit and by every live preview of a profile stroke being drawn.
  uint64_t editVersion() const { return editVersion_; }
  // Bumped by every edit of the document (not by previews): what autosave follows.
  uint64_t documentVersion() const { return documentVersion_; }
  // True while some layer's garment is being regenerated for the current document, its full
  // mesh included (export waits for it).
  bool busy() const { return publishedEdit_ != editVersion_; }
  // True once every layer of the current document can be drawn: its garment, or the display
  // mesh of a garment whose full mesh is still being made (SessionOptions::displayTriangles).
  // A garment's display mesh is built from its solved panels, before its full mesh, so that it
  // reaches the screen the sooner; the full mesh follows on the worker.
  bool shown() const { return shownEdit_ == editVersion_; }
  // The window tells the worker it has drawn what poll() published: after a display mesh the
  // worker waits for that frame (kFrameWait at most) before making the full mesh, so that the
  // frame is drawn on both cores.
  void framePresented();
  static constexpr std::chrono::milliseconds kFrameWait{60};
  // Publishes finished regenerations; true when anything shown changed.
  bool poll();
  // Blocks until the current edit's regeneration is published (poll() included).
  void waitIdle();
  // Blocks until the worker has a result for poll() or `deadline` passes (at once without a
  // worker or when a result is waiting).
  void waitForResult(Clock::time_point deadline);
  // When the edit that the garments on screen belong to was made.
  Clock::time_point garmentEditTime() const { return garmentEditTime_; }
  // One line on the last edit: the gesture, the regeneration time and triangle count, or why
  // there is no garment (the engine's InputError message).
  const std::string& status() const { return status_; }
  // The last regeneration's time until its garments could be drawn, and until their full meshes
  // were made too (the same without display meshes).
  double lastRegenerationMs() const { return lastRegenerationMs_; }
  double lastCompleteMs() const { return lastCompleteMs_; }

  // The sketch plane's pixel (metres). setPixel regenerates the outline layers at the new size
  // (not undoable: it changes no stroke). The distance field's voxel (outline and profile
  // layers) is fixed per Session.
  float pixel() const { return options_.garment.panel.pixel; }
  void setPixel(float pixel);
  float voxel() const { return options_.solver.field.voxel; }

  // Outline edits on the active layer (ignored with a status when it is a profile layer).
  // A stroke drawn by the user over the front view.
  void addStroke(const Polyline2& stroke);
  // A stroke drawn over the back view, in body coordinates (docs/sketch-format.md: x mirrored
  // from the back image): it redraws the part of the outline between the two front breakpoints
  // its ends join (a lower back neckline, say). No gestures.
  void addBackStroke(const Polyline2& stroke);
  // Replaces the active outline layer's strokes (an opened sketch file) as one edit.
  void replaceStrokes(std::vector<Polyline2> strokes, std::string status,
                      std::vector<Polyline2> backStrokes = {});

  // Profile edits on the active layer. A stroke drawn in the panel of `axis` (Body, or an arm:
  // both arms when the layer's arms are linked), made a function of t by makeFunctionOfT; by
  // default it redraws the layer's strokes on that axis over its range (redrawStrokes,
  // engine/design.h), with ProfileStrokeMode::Add it is added beside them (where strokes overlap
  // the larger d wins). Returns false, with the reason in status(), when it is not one (fewer
  // than 2 distinct t), the axis would get more strokes than a design file holds, or the active
  // layer is not a profile layer.
  // A previewed stroke (below) ends here: it becomes the layer's stroke.
  bool addProfileStroke(AxisId axis, const std::vector<ProfilePoint>& drawn,
                        ProfileStrokeMode mode = ProfileStrokeMode::Redraw);
  // While a profile stroke is drawn: the profile layers regenerate as if `drawn`, the stroke so
  // far, were added (the same checks as addProfileStroke; false, and nothing changes, while it
  // fails them, e.g. with fewer than 2 distinct t). Not an edit: no history, no autosave. The
  // layers above the stroke's layer are not refitted to the preview, only to the finished stroke
  // (refitting an outline layer rebuilds its ground, too slow to follow the pen). Ended by
  // addProfileStroke or endProfilePreview (a stroke given up).
  bool previewProfileStroke(AxisId axis, const std::vector<ProfilePoint>& drawn,
                            ProfileStrokeMode mode = ProfileStrokeMode::Redraw);
  void endProfilePreview();
  void setLowerMode(LowerMode mode);
  void setArmsLinked(bool linked);

  // Layer edits (each undoable). addLayer puts a new empty layer above the active one and makes
  // it active; false (status says why) at kMaxLayers. deleteLayer removes the active layer
  // (false for the only one). moveLayer moves it `step` places outwards (positive) or inwards.
  bool addLayer(LayerKind kind);
  bool deleteLayer();
  void moveLayer(int step);
  void setVisible(bool visible);
  // Names are unique in a session (they name the glTF nodes and the design's garments): a name in
  // use gets " 2", " 3", ... appended; an empty name is refused (false).
  bool renameLayer(std::string name);
  // The active layer's material (nullopt: an outline layer's default red; a profile layer then
  // gets cotton). Drawn and exported.
  void setMaterial(std::optional<Material> material);
  // Not an edit: which layer strokes go to.
  void selectLayer(size_t index);

  bool canUndo() const { return !history_.empty(); }
  bool canRedo() const { return !redo_.empty(); }
  void undo();
  void redo();
  // Replaces the whole document (an opened session file) as one undoable edit.
  void replaceDocument(Document doc, std::string status);
  // Moves another session's document and history here (the same layers on a new body or voxel),
  // as one edit named `status`.
  void adoptDocument(Session& from, std::string status);

  // The sketch file of the active outline layer's strokes (docs/sketch-format.md); `garmentsketch
  // outline --sketch` builds the same garment from it.
  Sketch sketch() const { return layerSketch(active(), options_.settings); }
  const SketchSettings& settings() const { return options_.settings; }
  // The design file of the profile layers (docs/design-format.md), innermost first, those with
  // strokes only; `garmentsketch profile --design` builds the same garments from it.
  Design design() const;
  // Writes every visible layer's garment (and the body with `withBody`) as glTF or OBJ by
  // extension, one node (mesh) per layer named after it, after waiting for the regeneration.
  // Refuses, with InputError "<path>: exists; not overwritten", an existing file unless
  // `overwrite`; InputError too when no visible layer has a garment.
  void exportGarment(const std::string& path, bool overwrite, bool withBody);

private:
  using ProfileKey = std::vector<std::pair<uint64_t, uint64_t>>; // (layer, content) in order
  using BeneathKey = std::vector<std::pair<uint64_t, uint64_t>>; // (layer, content) in order
  // Every closed outline layer is in a job, innermost first, so that the worker can fit each one
  // over the garments beneath it; only stale ones, and those whose garment the worker no longer
  // holds for a layer above, are built.
  struct OutlineTask {
    uint64_t layer = 0, content = 0;
    bool stale = false;
    size_t index = 0;      // in the document: the worker builds the tasks in this order
    bool keepMesh = false; // a layer above uses it: the worker keeps a copy of the mesh
    BeneathKey beneath;    // the layers beneath with a garment (or one being built)
    Sketch sketch;
    ClosedOutline outline;
  };
  // A profile run: consecutive profile layers (and outline layers without a closed outline)
  // between two outline layers that shape what is above them, built as one Design so that no
  // layer of it cuts into the ones beneath it, over the ground of every garment beneath the run.
  struct ProfileTask {
    size_t index = 0; // the run's first layer in the document
    ProfileKey key;
    bool stale = false;
    Design design;
    std::vector<uint64_t> layers; // the layer of each garment of `design`
    BeneathKey over; // the layers beneath the run that shape it, which the design encloses
  };
  struct Job {
    uint64_t edit = 0;
    OutlineGarmentOptions garment; // as at the edit (the UI may change the pixel meanwhile)
    std::vector<OutlineTask> outlines;
    std::vector<ProfileTask> profiles;   // by run, innermost first
    std::vector<uint64_t> profileLayers; // every profile layer of the document (cache pruning)
  };
  // What of a layer's regeneration a result carries: all of it; its classes and display mesh
  // (Shown), its full mesh to follow in the job's second result; or that full mesh (Mesh).
  enum class Part { Whole, Shown, Mesh };
  struct OutlineResult {
    Part part = Part::Whole;
    uint64_t layer = 0, content = 0;
    float pixel = 0.0f;
    BeneathKey beneath;
    bool ok = false;
    std::string error;
    std::vector<std::pair<SegmentId, SegmentClass>> classes;
    OutlineGarment garment; // Mesh: its panels solved, the mesh made by meshDeferred
    std::optional<DisplayMesh> display;
    // Mesh: the solver the panels were solved by (the worker's, alive until its next job).
    OutlineSolver* cpu = nullptr;
    gpu::OutlineGpuSolver* gpu = nullptr;
    std::string name; // the export mesh's
  };
  struct Result {
    uint64_t edit = 0;
    Clock::time_point started;           // the job's start
    double ms = 0.0;                     // from started to this result's end
    double groundMs = 0.0;               // of ms: building grounds for layers over garments
    std::vector<OutlineResult> outlines; // entries past `outlineCount` unused (kept storage)
    size_t outlineCount = 0;
    struct ProfileResult {
      ProfileKey key;
      bool ok = false;
      std::string error;
      std::vector<uint64_t> layers;
      std::vector<ProfileGarment> garments;
    };
    std::vector<ProfileResult> profiles; // the runs built (entries past `profileCount` unused)
    size_t profileCount = 0;
  };
  const LayerView& activeView() const { return views_.at(active().id); }
  Layer& activeLayer() { return doc_.layers[doc_.active]; }
  void simplifyBodyForDisplay(); // fills bodyDisplayIndices_
  void measureAxes();            // fills axes_, axesError_, radius_
  void beginEdit();              // saves the document for undo, clears redo
  void changed(Layer& layer) { layer.content = ++contentCounter_; }
  std::string uniqueName(std::string name, uint64_t except) const;
  void syncViews(); // a view per layer, each outline replayed for its content
  // The layers beneath doc_.layers[index] that shape it: non-empty profile layers and outline
  // layers whose outline is closed.
  BeneathKey beneathKey(size_t index) const;
  // An outline layer with a closed outline: it shapes the layers above it.
  bool shapes(const Layer& layer) const;
  // The profile runs (ProfileTask): [begin, end) of the document's layers, every range holding a
  // profile layer, innermost first.
  std::vector<std::pair<size_t, size_t>> profileRuns() const;
  // The run holding profile layer `index`: from just above the shaping layer beneath it to the
  // next one above it.
  std::pair<size_t, size_t> runOf(size_t index) const;
  // What a run's garments are built from: its drawing layers (layer, content), the preview's
  // serial, and the layers beneath that shape it with the pixel when one is an outline layer.
  ProfileKey runKey(size_t begin, size_t end) const;
  // The run's profile layers now have no garment, built for `key`; `error` is why (for those
  // with strokes; "" none).
  void resetRun(size_t begin, size_t end, const ProfileKey& key, const std::string& error);
  // The run's Design, the stroke being drawn included.
  Design runDesign(size_t begin, size_t end) const;
  bool stale(size_t index) const;
  // After every edit (and preview: `document` false): new version, regeneration requested.
  void edited(std::string status, bool document = true);
  // The checks of addProfileStroke and the stroke made a function of t; nullopt (the reason in
  // status_) when they fail.
  // The active layer's profile strokes with `drawn` joined to those of `axis` (and of the other
  // arm when linked) by `mode`, into `strokes`; false with status() saying why when it is refused.
  bool strokesWith(AxisId axis, const std::vector<ProfilePoint>& drawn, ProfileStrokeMode mode,
                   std::vector<ProfileStroke> (&strokes)[kAxisCount], bool& redrew);
  // A profile layer with strokes, or with the stroke being drawn on it: one garment of the design.
  bool drawsProfile(const Layer& layer) const;
  // Runs the engine for `job` into `result`; with `deferred`, the garments that no later layer
  // needs and that have a display mesh are only solved, into deferred's Mesh entries, for
  // meshDeferred to finish. No member state but the worker's (solvers and caches).
  void regenerate(Job& job, Result& result, Result* deferred);
  void meshDeferred(const OutlineGarmentOptions& options, Result& deferred);
  void publish(Result& result);
  std::unique_ptr<Result> takeSpare(); // under mutex_
  // Drops a layer's garment, its arrays handed to the worker for the next regeneration (a garment
  // faulted in afresh costs more than its meshing on these VMs).
  void recycle(std::optional<OutlineGarment>& garment);
  // Gives `view` a new LayerView::drawn.
  void redrawn(LayerView& view) { view.drawn = ++drawnSerial_; }
  void post(std::unique_ptr<Result> result); // to poll(), in order
  void finishIfIdle();
  void workerLoop();
  // SessionOptions::warmUp's garment: a box over the body's hips and thighs (borders across the
  // body, silhouettes beside it), regenerated and meshed as a layer's would be, into a spare
  // result whose storage the first job then takes; any failure is ignored.
  void warmUp();

  Body body_;
  std::vector<glm::vec3> bodyNormals_;
  std::vector<uint32_t> bodyDisplayIndices_; // empty: draw body_.mesh.indices
  std::optional<BodyAxes> axes_;
  std::string axesError_;
  std::vector<float> radius_[kAxisCount];
  SessionOptions options_;
  std::unique_ptr<OutlineSolver> cpuSolver_;
  std::unique_ptr<gpu::OutlineGpuSolver> gpuSolver_;
  std::unique_ptr<ProfileSolver> profileSolver_; // on the outline solver's field; worker's
  // The GPU path's device (its lock held around every use) and its profile stage
  // (compute/profile_gpu.h), on the same field; made on first use.
  std::shared_ptr<ComputeDevice> compute_;
  std::unique_ptr<gpu::ProfileGpuSolver> profileGpuSolver_;
  // What regenerate() keeps between jobs for layering (touched only by it: the worker's on the
  // CPU path). The last garment mesh built per outline layer that has an outline layer above,
  // with what it was built from; the profile garments' meshes of the last profile build; and per
  // outline layer the solver of its ground, kept while the layers beneath it do not change.
  // A mesh held for the layers above, with a serial (meshSerial_) new with every mesh stored.
  struct BuiltMesh {
    uint64_t serial = 0;
    TriangleMesh mesh;
  };
  struct BuiltOutline {
    uint64_t content = 0;
    float pixel = 0.0f;
    BeneathKey beneath;
    bool ok = false;
    BuiltMesh built;
  };
  std::map<uint64_t, BuiltOutline> builtOutlines_;
  std::map<uint64_t, BuiltMesh> builtProfiles_; // by layer
  uint64_t meshSerial_ = 0;
  // The solid (garmentSolidField) of each held mesh a ground was made from, by layer, with the
  // mesh's serial: every ground over that mesh shares it.
  struct Solid {
    uint64_t serial = 0;
    ScalarField field;
  };
  std::map<uint64_t, Solid> solids_;
  // Per profile run (by its first garment's layer): the key last built, and its ground (the
  // layers beneath it) with what that was built from.
  struct BuiltRun {
    ProfileKey key;
    BeneathKey groundKey;
    std::optional<ScalarField> ground;
    uint64_t groundVersion = 0; // unique in the session: the GPU solver keeps the last uploaded
  };
  std::map<uint64_t, BuiltRun> builtRuns_;
  uint64_t groundVersions_ = 0; // the last BuiltRun::groundVersion given out
  struct GroundSolver {
    BeneathKey beneath;
    float pixel = 0.0f;
    std::unique_ptr<OutlineSolver> cpu;
    std::unique_ptr<gpu::OutlineGpuSolver> gpu;
  };
  std::map<uint64_t, GroundSolver> grounds_;

  Document doc_;
  std::vector<Document> history_, redo_;
  uint64_t nextLayerId_ = 1, contentCounter_ = 0;
  std::map<uint64_t, LayerView> views_; // by Layer::id

  uint64_t garmentVersion_ = 0;
  uint64_t drawnSerial_ = 0; // the last LayerView::drawn given out
  uint64_t editVersion_ = 0, publishedEdit_ = 0, documentVersion_ = 0;
  // The profile stroke being drawn (previewProfileStroke), on layer `layer`; `serial` tells one
  // preview from the next in the profile key.
  struct ProfilePreview {
    uint64_t layer = 0;
    std::vector<ProfileStroke> strokes[kAxisCount]; // the layer's, the stroke so far joined
    uint64_t serial = 0;
  };
  std::optional<ProfilePreview> preview_;
  uint64_t previewSerial_ = 0;
  Clock::time_point editTime_, garmentEditTime_;
  std::string editStatus_, status_;
  uint64_t shownEdit_ = 0;
  double lastRegenerationMs_ = 0.0, lastCompleteMs_ = 0.0, lastGroundMs_ = 0.0;

  // Shared with the worker, under mutex_.
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::optional<Job> pending_;
  std::vector<std::unique_ptr<Result>> ready_; // finished results, oldest first
  std::vector<std::unique_ptr<Result>> spare_; // storage for the next ones (swapped garments)
  // The worker posted display meshes and waits for a frame drawn after their publishing.
  bool awaitingFrame_ = false;
  std::condition_variable presented_;
  bool stop_ = false;
  std::thread worker_;
};

} // namespace gs::viewer
