#pragma once
// From a closed outline to the front and back panels of a garment (Turquin, Cani, Hughes, SBIM
// 2004, sections 3 to 5): the stages classify (classify.h), infer (infer.h), outline pixels
// (outline_pixels.h), propagate (propagate.h), solve depth (solve_depth.h) and tension
// (tension.h), run against a body whose distance field and views are computed once and kept.
//
// Frames and units: metres, body frame (Y up, facing +Z). Every image is on the panel's
// PixelGrid (engine/pixel_grid.h: pixel (i, j) centred at origin + pixel * (i, j), index
// i + width * j, row 0 at the bottom; centres on the lattice pixel * integers). Both panels are in
// body (x, y): the back panel is NOT mirrored in x. Front-panel z is the garment's front surface
// (the largest z found), back-panel z its back surface (the smallest).
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "body_view.h"
#include "classify.h"
#include "grid.h"
#include "infer.h"
#include "mesh.h"
#include "outline_pixels.h"
#include "propagate.h"
#include "sdf.h"
#include "sketch.h"
#include "solve_depth.h"
#include "tension.h"

namespace gs {

struct OutlineSolverOptions {
  GridOptions field{128, 0.0f, 0.3f}; // the body's distance field grid
  SdfOptions sdf;
  unsigned threads = 0; // 0 = all hardware threads; also used for the body views
};

struct PanelOptions {
  float pixel = 0.002f; // metres
  int marginPixels = 2; // around the outline's bounding box
  bool tension = true;  // run the tension stage
  ClassifyOptions classify;
  InferOptions infer;
  PropagateOptions propagate;
  SolveDepthOptions solveDepth;
  TensionOptions tensionOptions;
  size_t maxPixels = size_t(1) << 26;
  unsigned threads = 0; // 0 = all hardware threads (overrides the stages' own)
};

// Wall times of one panel's stages, milliseconds.
struct PanelStats {
  double viewMs = 0.0; // body view for a new pixel size (0 when cached) and its window
  double classifyMs = 0.0;
  double inferMs = 0.0;
  double pixelsMs = 0.0; // outline pixels
  double propagateMs = 0.0;
  bool propagateReused = false; // the previous panel's propagation was reused (same contour)
  double solveMs = 0.0;         // solveDepth
  double tensionMs = 0.0;
  double totalMs = 0.0;
  PropagateStats propagate;
  SolveDepthStats solveDepth;
  TensionStats tension;
};

// A piece of the rim between two breakpoints.
struct OutlineRimPiece {
  SegmentClass kind = SegmentClass::Silhouette;
  bool seam = false;           // silhouette: sewn to the other panel
  bool open = false;           // border: a free edge of the garment
  size_t begin = 0, count = 0; // rim points begin .. begin + count - 1, wrapping; ends shared
};

// One panel: everything the panel mesher needs.
struct Panel {
  PixelGrid grid;
  std::vector<uint8_t> classes; // PixelClass: Fixed = the rim's pixels, Free = inside, Outside
  std::vector<uint8_t> inside;  // 1 on Fixed and Free pixels (the garment), else 0
  Image depth;                  // z, metres: finite where inside, NaN elsewhere
  Image distance;               // d, metres: finite where inside, NaN elsewhere
  std::vector<uint8_t> bridged; // 1 where tension bridged the pixel
  // The rim: the outline's points in order (counter-clockwise in body (x, y)), first not
  // repeated, with their z; d per point; pieces per segment, in outline order.
  std::vector<glm::vec3> rim;
  std::vector<float> rimDistance;
  std::vector<OutlineRimPiece> pieces;
  PanelStats stats;
};

struct Garment {
  Panel front, back;
};

// The outline of `outline`, or InputError saying why it is not closed: no segments, free chain
// ends (named with their positions), several chains, or a self-crossing (with its position).
// `name` starts the message ("front outline").
ClosedOutline closedOutlineOrThrow(const Outline& outline, const std::string& name);

// The back view's outline: the front outline with parts redrawn from the back (a higher
// neckline). Each back stroke must start and end within settings.joinDistance of two different
// breakpoints of the front outline; the shorter way (in length) between them along the outline
// is replaced by the stroke (Outline::deleteSegments, then addSegment joining both free ends).
// Throws InputError naming the stroke whose ends are not on two breakpoints, or a result that
// is not closed (closedOutlineOrThrow's message).
ClosedOutline backViewOutline(const Outline& front, const SketchView& back,
                              const SketchSettings& settings, const std::string& name = "back");

// The back panel's first steps (OutlineSolver::solveBack's rules, shared with the GPU solver),
// in the mirrored frame z' = -z: the back outline's segment classes (classified over the
// mirrored body view for a back outline of its own, else the front panel's) and its inferred
// outline, which takes the front panel's rim values where the panels share points (see
// outline.cpp). Adds classifyMs and inferMs to stats. Throws InputError naming `name` when
// front's rim does not match frontOutline, or as segmentSpans does.
InferredOutline inferBackOutline(const ClosedOutline& frontOutline, const Panel& front,
                                 const ClosedOutline* backOutline, const ScalarField& mirroredField,
                                 const BodyView& mirroredView, const PanelOptions& options,
                                 const std::string& name, PanelStats& stats);

// The back panel's last step: its depth (solved in the mirrored frame) back to the body frame,
// kept behind the front's where both panels cover a pixel of the same grid (see outline.cpp).
void joinBackDepth(const Panel& front, Panel& back);

// A panel's rim, rim distances and pieces from its inferred outline (silhouettes are seams,
// borders open ends). Throws InputError as segmentSpans does; `name` starts the message.
void setPanelRim(const ClosedOutline& outline, const InferredOutline& inferred,
                 const std::string& name, Panel& panel);

struct OutlineGarmentScratch; // outline_garment.h: buildOutlineGarment's reused intermediates

// Keeps the body's distance field (built once, the slow part) and its views at the last pixel
// size asked for, so that re-solving after each stroke costs only the per-outline stages.
class OutlineSolver {
public:
  // Computes the field of `body` on makeGridSpec(bounds, options.field). Throws InputError as
  // makeGridSpec and computeSdfCpu do.
  OutlineSolver(const TriangleMesh& body, const OutlineSolverOptions& options = {});
  // Uses a given field of the same body (tests: analytic fields; or a field read from disk).
  OutlineSolver(const TriangleMesh& body, ScalarField field,
                const OutlineSolverOptions& options = {});

  const ScalarField& field() const { return field_; }
  // Forgets the last propagated contour, so the next panel propagates even if its contour is
  // the same (benchmarks of regeneration after a stroke, where the contour always changes).
  void forgetPropagation() { lastClasses_.clear(); }
  // The body's front view over the whole body at pixel size `pixel` (rendered on first use).
  const BodyView& bodyView(float pixel);

  // The front panel of a closed outline. Throws InputError naming what is wrong: an outline
  // with fewer than 3 points or non-finite ones, one lying wholly off the body (with its
  // bounding box and the body's), a panel over maxPixels; `name` starts each message.
  Panel solveFront(const ClosedOutline& outline, const PanelOptions& options = {},
                   const std::string& name = "front outline");
  // The back panel. Without `backOutline`: the front outline seen from the back, with z searched
  // toward -Z (the body's back). Breakpoints off the body take the front's z and d (the point
  // where their ray passes closest to the body, one point for both panels); a silhouette between
  // two of them is the front's exactly (a shared seam); a silhouette ending on the body runs to
  // the body's back surface there (the front one to the front surface: the two seams part
  // toward that end, and both rims stay continuous). Borders take the front's d (the same
  // interpolation) and their own z. When no silhouette ends on the body the contour is
  // bit-identical to the front's and the front's propagation is reused. On the pixels of both
  // panels the back z is at most the front z (they meet where the asked distance is beyond the
  // ray's closest approach to the body; this removes rounding there). With a back outline:
  // that outline, classified and inferred the same way; each point of a silhouette between
  // breakpoints off the body takes the z and d of the nearest front silhouette point.
  // `frontOutline` is the outline `front` was solved from.
  Panel solveBack(const ClosedOutline& frontOutline, const Panel& front,
                  const ClosedOutline* backOutline = nullptr, const PanelOptions& options = {},
                  const std::string& name = "back outline");
  // Memory that buildOutlineGarment keeps between regenerations from this solver (its panel
  // meshes and stitched garment); held here because the solver already is the per-body cache
  // kept across strokes. Created and used by buildOutlineGarment only; empty until then.
  std::shared_ptr<OutlineGarmentScratch>& garmentScratch() { return garmentScratch_; }
  // solveFront, then backOutline() (the back panel's own outline, or nullopt for the front's),
  // then solveBack: the same panels, and the same errors in the same order, but the back panel
  // is solved on a thread of its own beside the front: its outline, inference and pixels while
  // the front's pixels and propagation run (the back needs only the front's inferred outline),
  // its propagation once the front's is done (often it is the front's, reused), and then its
  // depth and tension beside the front's (each with half of options.threads; no stage's result
  // depends on its thread count), so that the stages' serial parts overlap. An error of
  // backOutline() is thrown; an error of the back panel's solve is returned in backError instead,
  // with the front panel complete (buildOutlineGarment lets the front mesh's error come first, as
  // a serial caller meets it) and the back panel empty.
  Garment solveGarment(const ClosedOutline& front,
                       const std::function<std::optional<ClosedOutline>()>& backOutline,
                       const PanelOptions& options, const std::string& frontName,
                       const std::string& backName, std::exception_ptr& backError);
  // Both panels.
  Garment solve(const ClosedOutline& front, const ClosedOutline* back = nullptr,
                const PanelOptions& options = {});

private:
  // Per-panel scratch reused between panels (its arrays keep their capacity): the body view cut
  // to the panel's grid, the depth solver's input and tension's propagation workspace and arrays.
  // The front and back panels have one each, as solveGarment solves them side by side.
  struct PanelScratch {
    PanelScratch();
    ~PanelScratch();
    BodyView view;
    std::vector<float> nearest; // outlinePixels' scratch
    Image unknown;
    PropagateWorkspace workspace;
    TensionScratch tension;
  };
  // A panel solved up to its propagation.
  struct PendingPanel {
    OutlinePixels pixels;
    PanelStats stats;
  };
  // A panel's inferred outline and its pixels, propagated or not yet.
  struct PanelStart {
    InferredOutline inferred;
    PendingPanel pending;
  };
  // Solving the panel of an inferred outline against field and view in the front orientation
  // (for the back: the mirrored ones, with mirrored z in `inferred`), in three steps: pixelPanel
  // finds the outline pixels and cuts the view to them (into scratch.view); propagatePending
  // propagates (or reuses the last propagation when the contour is the last one's: it reads and
  // writes those members, so one runs at a time); finishPanel solves the depth, applies tension
  // and fills the panel's arrays.
  PendingPanel pixelPanel(const InferredOutline& inferred, const BodyView& fullView,
                          const PanelOptions& options, const std::string& name, PanelStats stats,
                          PanelScratch& scratch);
  void propagatePending(PendingPanel& pending, const PanelOptions& options);
  Panel finishPanel(const ClosedOutline& outline, const InferredOutline& inferred,
                    const ScalarField& field, PendingPanel& pending, const PanelOptions& options,
                    const std::string& name, PanelScratch& scratch);
  // solveFront up to its pixels: the front outline classified and inferred (all the back's start
  // needs). pixelBack: solveBack up to its propagation (it needs the front's rim, rimDistance and
  // pieces only; joinBackDepth its depth); finishBack its last steps, back to the body frame.
  InferredOutline inferFront(const ClosedOutline& outline, const PanelOptions& options,
                             const std::string& name, PanelStats& stats);
  PanelStart pixelBack(const ClosedOutline& frontOutline, const Panel& front,
                       const ClosedOutline* backOutline, const PanelOptions& options,
                       const std::string& name);
  Panel finishBack(const ClosedOutline& outline, PanelStart& back, const PanelOptions& options,
                   const std::string& name);

  TriangleMesh body_;
  OutlineSolverOptions options_;
  ScalarField field_, mirroredField_;
  float viewPixel_ = 0.0f;
  BodyView view_, mirroredView_;
  // The last propagation: its contour (the rasterised distances before propagation), classes and
  // result, reused when the next panel has the same (the back of the same outline, or the same
  // outline solved again). The propagation options are assumed unchanged between such calls.
  Image lastContour_, lastPropagated_;
  std::vector<uint8_t> lastClasses_;
  PropagateStats lastPropagateStats_;
  // Scratch memory of the panels' propagations, reused between panels.
  PropagateWorkspace propagateWorkspace_;
  PanelScratch frontScratch_, backScratch_;
  std::shared_ptr<OutlineGarmentScratch> garmentScratch_;
};

} // namespace gs
