#pragma once
// Garment panels from a sketched outline (Turquin, Cani, Hughes, "Sketching garments for virtual
// characters", SBIM 2004, figure 8): the pixel grid inside the outline becomes a
// triangle mesh whose rim lies exactly on the drawn strokes, and the front and back panels are
// welded along their silhouettes into one garment.
//
// Frame and units: metres. The sketch plane is the orthographic front view (pixel_grid.h): x is
// body x, y is body y, z the depth toward the front camera (+Z). Rims are closed polylines in that
// plane, counter-clockwise in body (x, y) coordinates for both panels (as ClosedOutline gives
// them); the back panel is the same kind of rim, its triangles wound the other way.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "corners.h"
#include "mesh.h"
#include "pixel_grid.h"

namespace gs {

// What a piece of the rim becomes in the garment.
enum class RimKind : uint8_t {
  Seam, // a silhouette: stitched to the other panel's identical piece
  Open, // a border (neckline, hem, cuff, waist): stays an open boundary
};

// A piece of the rim: from points[start] to the next piece's start (cyclically; the last piece
// runs back to the first piece's start). ClosedOutline::breakpointIndices are such starts.
struct RimPiece {
  size_t start = 0;
  RimKind kind = RimKind::Open;
};

// The closed rim of a panel. points: counter-clockwise in body (x, y), metres, first point not
// repeated, simple (not self-crossing; not checked, a crossing rim gives folded band triangles). z:
// depth of each point, metres (same size as points). pieces: sorted by strictly increasing start;
// empty means one Open piece starting at points[0].
struct PanelRim {
  Polyline2 points;
  std::vector<float> z;
  std::vector<RimPiece> pieces;
};

enum class PanelSide : uint8_t {
  Front, // triangles counter-clockwise seen from +Z: normals toward +Z
  Back,  // clockwise seen from +Z: normals toward -Z
};

// The rectangle of UV space that the outline's (x, y) bounding box maps to: u grows with x
// (against it when mirrorU), v grows with y.
struct UvRect {
  glm::vec2 min{0.0f}, max{1.0f};
  bool mirrorU = false;
};

// Default UVs: the front panel fills u in [0, 0.5], the back u in [0.5, 1] mirrored (so that the
// back reads left to right seen from behind); v in [0, 1] for both.
UvRect defaultUvRect(PanelSide side);

struct PanelMeshOptions {
  PanelSide side = PanelSide::Front;
  // Rim vertex spacing along every piece, metres; 0 means one pixel. Seam pieces of the front and
  // back panels must use the same spacing to get the same vertices.
  float rimSpacing = 0.0f;
  // Rim vertices are added (polyline points, chosen by their distance to the chord, recursively)
  // until every rim polyline point is within rimTolerance * spacing of the mesh boundary (a
  // fraction of the spacing, not of the pixel, so that the seam vertices depend on the spacing
  // only). With the default spacing that is 0.2 pixel.
  float rimTolerance = 0.2f;
  // Grid cells closer than this many pixels to the rim (as squares) are left out of the grid
  // part, so that the band between grid and rim has no slivers.
  float rimMargin = 0.5f;
  std::optional<UvRect> uv;          // nullopt: defaultUvRect(side)
  std::optional<glm::vec4> uvBounds; // (min x, min y, max x, max y) metres; nullopt: the rim's
  unsigned threads = 0;              // 0 = all hardware threads
};

struct PanelMeshStats {
  size_t gridCells = 0;         // grid cells kept (two triangles each)
  size_t bandTriangles = 0;     // triangles between the grid part and the rim
  size_t droppedComponents = 0; // grid parts not connected to the largest one (left to the band)
  size_t droppedCells = 0;      // cells in those parts
  size_t holes = 0;             // inner boundaries of the grid part (0 for a simple rim)
  size_t cutTriangles = 0;      // triangles of thin parts cut off the band and zipped alone
  size_t foldedTriangles = 0;   // band triangles that had to be emitted with wrong orientation
};

// A panel. Vertices: first the grid part's pixel centres in row-major order (index by a prefix
// sum over rows), then the rim vertices in rim order. rimVertices lists the mesh boundary as a
// loop, counter-clockwise in (x, y) whatever the side; rimSeam[k] is 1 when rimVertices[k] lies on
// a Seam piece (its end breakpoints included). uvs has one entry per vertex.
struct PanelMesh {
  TriangleMesh mesh;
  std::vector<glm::vec2> uvs;
  std::vector<uint32_t> rimVertices;
  std::vector<uint8_t> rimSeam;
  PanelSide side = PanelSide::Front;
  PanelMeshStats stats;
};

// The rim vertices of one piece (its polyline, metres, and a z per point): uniform arc-length
// samples at `spacing` metres (n = max(1, round(length / spacing)) intervals, both ends exact),
// then polyline points inserted recursively wherever some point lies farther than `tolerance`
// metres from the chord between neighbouring vertices. The result depends only on the piece's
// points, z, spacing and tolerance, and not on the direction it is walked in (it is computed from
// the lexicographically smaller end and reversed if needed), so two panels sharing a seam get
// bit-identical vertices. Output: (x, y, z), in piece order.
std::vector<glm::vec3> sampleRimPiece(const Polyline2& piece, const std::vector<float>& z,
                                      float spacing, float tolerance);

// The panel mesh of figure 8. depth: z per pixel on `grid`, metres, read at every pixel centre
// inside the rim at least rimMargin pixels from it. The rim must lie inside the grid at least
// one pixel from its border (two leave room for the depth solver's stencils).
//
// Boundary rule (our version of the paper's "grid vertices outside the contour are moved onto
// it"): the rim is first replaced by its rim vertices (sampleRimPiece per piece), a polygon P.
// Grid cells (the squares between four pixel centres, split along the diagonal from (i, j) to
// (i + 1, j + 1)) are kept when their centre is inside P and the whole square is at least
// rimMargin pixels from P's edges; where two kept cells touch at a corner only, one is dropped,
// and only the largest edge-connected part is kept. No grid vertex is moved (moving them would
// make the rim depend on the grid); instead the band between the kept cells' boundary loop and P
// is triangulated:
//  - each grid boundary vertex gets the arc length of its closest point on P;
//  - a run of rim vertices that falls between two neighbouring grid boundary vertices and is much
//    longer than the gap between them (a strap or tip no kept cell reaches) is cut off by a chord
//    across its base, if that chord crosses no rim edge and leaves the nearby grid vertices
//    outside; its two sides are zipped together as below, and the chord stands in for the run;
//  - the two loops are zipped: one triangle per edge of either loop, along the monotone path of
//    least total rung length among those whose triangles all have the panel's orientation and
//    an area of at least 1e-3 pixel^2, searched in a corridor around the arc-length order;
//  - should no corridor hold such a path, the loops are merged in arc-length order and each
//    triangle that is flipped either way is counted in stats.foldedTriangles (0 in all tests).
// So the mesh boundary is exactly the rim-vertex loop.
//
// Front and back panels that share seams must use the same rimSpacing and rimTolerance (the
// defaults do when their pixels are the same size); their grids may differ otherwise.
//
// Throws InputError for a malformed rim (sizes, fewer than 3 points, non-finite values, pieces
// out of order or of zero length, clockwise), a rim outside the grid, or an outline too small
// for the pixel size (no cell).
PanelMesh buildPanelMesh(const PixelGrid& grid, const Image& depth, const PanelRim& rim,
                         const PanelMeshOptions& options = {});
// The same into `out`, whose arrays keep their storage and are overwritten (regenerating after
// each stroke then reuses memory instead of faulting in fresh pages). The result is identical to
// a fresh build's; after a throw `out` is left in an unspecified state.
void buildPanelMesh(const PixelGrid& grid, const Image& depth, const PanelRim& rim,
                    const PanelMeshOptions& options, PanelMesh& out);

struct StitchedGarment {
  TriangleMesh mesh;                // welded: seam vertices are shared by both panels
  std::vector<glm::vec3> normals;   // per vertex, area weighted, after welding
  std::vector<glm::vec2> uvs;       // front panel's uvs, then the back's
  std::vector<uint32_t> uvIndices;  // per triangle corner, like mesh.indices, into uvs
  size_t boundaryLoops = 0;         // open borders left (neck, hem, cuffs, waist)
  size_t unmatchedSeamVertices = 0; // seam rim vertices without a partner (0 when rims agree)
};

// Welds a front and a back panel along their seams: each back seam rim vertex is merged with the
// front seam rim vertex at the same (x, y) (bit-identical when both rims share the seam pieces,
// see sampleRimPiece); the merged z is their mean. The front's triangles come first, then the
// back's. Both panels must come from buildPanelMesh, `front` with PanelSide::Front and `back`
// with PanelSide::Back.
StitchedGarment stitchPanels(const PanelMesh& front, const PanelMesh& back);
// The same into `out`, reusing its arrays' storage (the result is identical to a fresh one's).
void stitchPanels(const PanelMesh& front, const PanelMesh& back, StitchedGarment& out);

// stitchPanels' weld on its own, for callers that assemble the garment's arrays themselves
// (buildOutlineGarment): the garment's vertices are the front's, in order, then the back's that
// are not welded, in order; its triangles the front's, then the back's through `remap`.
struct SeamWeld {
  std::vector<uint32_t> remap; // per back vertex: its garment vertex (a front vertex where welded)
  std::vector<std::pair<uint32_t, uint32_t>> welds; // (back vertex, front vertex), back rim order
  size_t keptBackVertices = 0;                      // back vertices not welded
  size_t unmatchedSeamVertices = 0;                 // as StitchedGarment's
};
// Fills `weld` (its arrays keep their storage) as stitchPanels welds. The welded z (the mean, in
// welds order) is left to the caller.
void weldSeams(const PanelMesh& front, const PanelMesh& back, SeamWeld& weld);
// StitchedGarment::boundaryLoops of the garment that `remap` (SeamWeld::remap) welds.
size_t stitchedBoundaryLoops(const PanelMesh& front, const PanelMesh& back,
                             const std::vector<uint32_t>& remap);

// Boundary loops of a mesh whose vertices are already welded (edges used by one triangle, chained
// by their vertices). Non-manifold boundary vertices count each outgoing edge once.
size_t countBoundaryLoops(const TriangleMesh& mesh);

} // namespace gs
