#pragma once
// The whole outline-sketching pipeline from a sketch file to a garment mesh (Turquin, Cani,
// Hughes, SBIM 2004, sections 3-5, and past the paper: a back panel stitched to the front along
// the silhouettes), and its conversion to an exportable mesh. The command line and the viewer
// both call buildOutlineGarment, so neither owns any of the algorithm.
#include <exception>
#include <functional>
#include <optional>
#include <string>

#include "body_io.h"
#include "outline.h"
#include "outline_mesh.h"
#include "sketch.h"

namespace gs {

struct OutlineGarmentOptions {
  PanelOptions panel;     // pixel size and the stages' options
  bool frontOnly = false; // the paper's single front panel, open at its silhouettes
  float minGap = 0.0f;    // metres; vertices closer to the body than this are pushed out
};

struct OutlineGarmentStats {
  PanelStats front, back;
  double meshMs = 0.0;  // panel meshes and stitching
  double totalMs = 0.0; // everything after the cached field and views
  size_t boundaryLoops = 0;
  size_t unmatchedSeamVertices = 0;
  size_t projectedVertices = 0; // vertices pushed out of the body (OutlineGarmentOptions::minGap)
  float lowestBodyDistance = 0.0f; // smallest signed distance of a garment vertex to the body, m
};

struct OutlineGarment {
  Garment panels;    // front and back panels as solved (back empty when frontOnly)
  TriangleMesh mesh; // welded: one manifold mesh with the open ends as boundary loops
  std::vector<glm::vec3> normals;
  ExportMesh exportMesh; // split at UV seams, ready for saveGltf / saveObj
  OutlineGarmentStats stats;
};

// Replays `sketch` (its front view, and its back view when present, or `backSketch`'s when
// given: its back view, else its front view), solves the panels against the solver's body and
// builds the garment. Throws InputError naming what is wrong with the sketch (open outline,
// self-crossing, wholly off the body, ...), each message starting with `source`.
OutlineGarment buildOutlineGarment(OutlineSolver& solver, const Sketch& sketch,
                                   const Sketch* backSketch, const OutlineGarmentOptions& options,
                                   const std::string& source);

// The same into `out` (bit-identical to the by-value overload's result). Regenerating after each
// stroke reuses memory instead of faulting in a fresh few hundred MiB: out's mesh, normals and
// export mesh keep their storage, and the intermediates (panel meshes, stitched garment) live in
// solver.garmentScratch() between calls. After a throw `out` is left in an unspecified state.
void buildOutlineGarment(OutlineSolver& solver, const Sketch& sketch, const Sketch* backSketch,
                         const OutlineGarmentOptions& options, const std::string& source,
                         OutlineGarment& out);

// buildOutlineGarment's intermediates, kept in OutlineSolver::garmentScratch() so that their
// arrays keep their storage between regenerations. Contents between calls are meaningless.
struct OutlineGarmentScratch {
  PanelMesh front, back;
  // What each panel's thread computes beside its mesh (outline_garment.cpp), and the weld.
  struct PanelExtras {
    std::vector<uint8_t> nearSeam; // per vertex: 1 on the corners of triangles that touch a
                                   // seam rim vertex (their normals are redone after the weld)
    std::vector<uint32_t> seamTriangles; // those triangles and the others that touch such a corner
    std::vector<glm::vec3> normals;      // per vertex, over the panel's triangles
    std::vector<uint32_t> firstUse;      // per vertex: the rank of its first corner, or ~0u
    uint32_t used = 0;                   // vertices with a corner
    size_t moved = 0;                    // vertices pushed out of the body (seam ones excepted)
    float lowest = 0.0f;                 // their lowest distance to the body
  } frontExtras, backExtras;
  SeamWeld weld;
  // The normals redone after the weld: per garment vertex, its slot in the two lists below plus
  // one (0 between calls), and the flagged vertices with their sums, in the order first met.
  std::vector<uint32_t> normalSlot;
  std::vector<uint32_t> flaggedVertices;
  std::vector<glm::vec3> flaggedSums;
};

// The panel solves buildOutlineGarment calls, for a solver other than OutlineSolver (the GPU one,
// compute/outline_gpu.h) to reuse the whole flow: solveFront and solveBack with the contracts of
// OutlineSolver's, the body's field the garment is pushed out of, and the scratch kept between
// calls (all three must outlive the call).
struct OutlinePanelSolver {
  std::function<Panel(const ClosedOutline& outline, const PanelOptions& options,
                      const std::string& name)>
      solveFront;
  std::function<Panel(const ClosedOutline& frontOutline, const Panel& front,
                      const ClosedOutline* backOutline, const PanelOptions& options,
                      const std::string& name)>
      solveBack;
  // Both panels with OutlineSolver::solveGarment's contract (the back's solve error returned in
  // backError, the front complete).
  std::function<Garment(const ClosedOutline& front,
                        const std::function<std::optional<ClosedOutline>()>& backOutline,
                        const PanelOptions& options, const std::string& frontName,
                        const std::string& backName, std::exception_ptr& backError)>
      solveGarment;
  const ScalarField* field = nullptr;
  OutlineGarmentScratch* scratch = nullptr;
};

// The OutlinePanelSolver of any solver with OutlineSolver's solveFront, solveBack and field()
// (OutlineSolver itself, gpu::OutlineGpuSolver); `solver` and `scratch` must outlive its use.
template <class Solver>
OutlinePanelSolver panelSolverOf(Solver& solver, OutlineGarmentScratch& scratch) {
  OutlinePanelSolver panels;
  panels.solveFront = [&solver](const ClosedOutline& outline, const PanelOptions& options,
                                const std::string& name) {
    return solver.solveFront(outline, options, name);
  };
  panels.solveBack = [&solver](const ClosedOutline& frontOutline, const Panel& front,
                               const ClosedOutline* backOutline, const PanelOptions& options,
                               const std::string& name) {
    return solver.solveBack(frontOutline, front, backOutline, options, name);
  };
  if constexpr (requires { &Solver::solveGarment; }) {
    panels.solveGarment = [&solver](const ClosedOutline& front,
                                    const std::function<std::optional<ClosedOutline>()>& back,
                                    const PanelOptions& options, const std::string& frontName,
                                    const std::string& backName, std::exception_ptr& backError) {
      return solver.solveGarment(front, back, options, frontName, backName, backError);
    };
  } else {
    // One panel after the other, with the same errors in the same order.
    panels.solveGarment = [&solver](const ClosedOutline& front,
                                    const std::function<std::optional<ClosedOutline>()>& back,
                                    const PanelOptions& options, const std::string& frontName,
                                    const std::string& backName, std::exception_ptr& backError) {
      backError = nullptr;
      Garment garment;
      garment.front = solver.solveFront(front, options, frontName);
      std::optional<ClosedOutline> backOutline = back();
      try {
        garment.back = solver.solveBack(front, garment.front, backOutline ? &*backOutline : nullptr,
                                        options, backName);
      } catch (...) {
        backError = std::current_exception();
      }
      return garment;
    };
  }
  panels.field = &solver.field();
  panels.scratch = &scratch;
  return panels;
}

// buildOutlineGarment(OutlineSolver&, ..., out) with the panels solved by `solver`.
void buildOutlineGarment(const OutlinePanelSolver& solver, const Sketch& sketch,
                         const Sketch* backSketch, const OutlineGarmentOptions& options,
                         const std::string& source, OutlineGarment& out);

// buildOutlineGarment in its two halves, for a caller that shows something of the garment
// before its mesh exists (the viewer draws a display mesh, engine/outline_display.h, from the
// solved panels alone). solveOutlineGarment sets out.panels and out.stats' panel figures and
// throws what buildOutlineGarment throws for the sketch; out's mesh, normals and export mesh
// keep what they held. meshOutlineGarment then builds those from out.panels (`name` names the
// export mesh: outlineGarmentName of the sketch) and adds the mesh time to out.stats.
// buildOutlineGarment is the one after the other, the same bits.
void solveOutlineGarment(const OutlinePanelSolver& solver, const Sketch& sketch,
                         const Sketch* backSketch, const OutlineGarmentOptions& options,
                         const std::string& source, OutlineGarment& out);
void meshOutlineGarment(const OutlinePanelSolver& solver, const OutlineGarmentOptions& options,
                        const std::string& name, OutlineGarment& out);

// The export mesh's name for a garment of `sketch`: its name, or "garment" when it has none.
std::string outlineGarmentName(const Sketch& sketch);

// A solved panel's rim as buildPanelMesh takes it (pieces sorted by their start).
PanelRim panelRim(const Panel& panel);

// Moves every vertex closer to the body than minGap out along the field's gradient until it is
// minGap away (a few Newton steps on the trilinear field). Returns how many moved. The panels'
// depth solve keeps nearly all vertices outside already; this catches the rest (rim vertices
// interpolated between breakpoints, zipped band triangles, averaged seams). `lowest` gets the
// lowest signed distance to the body over the vertices where they end up (float max for none):
// the samples the push takes anyway, so that no second pass over the field is needed.
size_t pushOutOfBody(const ScalarField& field, TriangleMesh& mesh, float minGap, float& lowest);

// The colour garments are exported with unless told otherwise (linear RGBA).
inline const glm::vec4 kGarmentColour{0.55f, 0.18f, 0.20f, 1.0f};

// The garment as one ExportMesh named `name`. Seam vertices are shared in the welded garment but
// have one UV on the front panel and another on the back, so a vertex is split where its corners
// disagree on the UV; split copies keep the welded normal, so the seams shade without a crease.
ExportMesh garmentExportMesh(const StitchedGarment& garment, const std::string& name,
                             glm::vec4 baseColor = kGarmentColour);

// A single panel (front-only garments) as an ExportMesh.
ExportMesh panelExportMesh(const PanelMesh& panel, const std::string& name,
                           glm::vec4 baseColor = kGarmentColour);

// The body as an ExportMesh with area-weighted normals and a skin material.
ExportMesh bodyExportMesh(const Body& body);

} // namespace gs
