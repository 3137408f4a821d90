#pragma once
// Profile garments ("Garment Design System Based on Body Model"): each garment is the surface
// where the distance to the body equals a threshold that varies over space, taken from the
// design's (t, d) strokes along the body and arm axes (engine/design.h, engine/axes.h) and
// extracted by marching cubes (engine/marching_cubes.h); this is the CPU reference.
//
// Threshold field. Every grid node p is assigned to the body axis or to one arm:
// - arm a's "arm side" value is g_a(p) = min(s_a, r_body - r_a): s_a is p's signed distance past
//   the plane through the shoulder joint perpendicular to the arm axis, r_body and r_a its
//   distances from the body-axis and arm-axis lines. p belongs to the arm with the largest g when
//   that is positive (beyond the shoulder plane and nearer the arm than the body's centre line),
//   else to the body. Around the shoulder and armpit this boundary is where the torso's
//   threshold hands over to the sleeve's.
// - The sleeve meets the torso without a step: within blendWidth of the boundary (|g| <
//   blendWidth) the threshold is the smoothstep blend (1 - w) d_body(t_body) + w d_arm(t_arm),
//   w = smoothstep(-blendWidth, blendWidth, g), so the threshold, and with it the surface, is
//   continuous and smooth across the armhole; both surfaces are level sets of one field, so they
//   join into one surface with no gap or fold.
// - d_axis(t) is the stroke's linear interpolation at p's projection t onto that axis (the
//   largest d where several strokes of one axis cover t). Beyond a stroke's range the node has no
//   threshold (NaN: no surface) except within kClipMarginVoxels of the range's end, where the end
//   value is held so that the surface extends past the end and can be cut there exactly. The
//   start of an arm stroke at t = 0 is the sleeve's join, not an opening: it is held inwards.
// - Sleeveless: an arm without strokes has no threshold on its side (no tube along the arm); the
//   body's surface is cut where g = 0 (the shoulder plane above the armpit).
//
// Distance measure: the body's signed distance field; in skirt mode, below the hip line
// (BodyAxes::hipT) it fades within skirtBlend into min(body distance, distance to the prism
// extruded downwards from the convex hull of the body's section at the hip line), so sections
// below the hips are one convex loop around both legs.
//
// Layers: garment k's field is min(D - threshold, F_j - gap) over the garments j < k wherever
// both are defined (F_j their final fields), so it encloses every inner layer grown by the gap:
// this is the paper's clamp of the outer stroke to the inner one plus gap, per node and in 3D.
// Garments beneath the design that are not its own (outline garments, given as their ground:
// engine/layers.h, the body and their solids grown by the gap) are one more term of the min,
// min(..., ground), wherever the threshold is defined, so every garment of the design encloses
// them too; `far` then grows to every node within 3 voxels of the ground (profileBandOver).
//
// Surface: marching cubes of F = D - threshold (iso 0; normals from F's gradient), then each
// opening is cut exactly: every vertex gets the clip value c (metres past the nearest range end,
// measured along the axis of its region; negative inside the range), triangles are clipped at
// c = 0, so each opening lies on the plane perpendicular to its axis at the range's end t, and
// split edges are shared, keeping the mesh welded. The result is manifold and closed except at
// the openings, as long as the surface stays inside the grid.
//
// Bounded work (ProfileOptions::bound, engine/profile.cpp profileBounds): a node can only get a
// threshold where its body-axis projection lies within a body stroke's range grown by the clip
// margin, or where it is past -margin beyond a shoulder plane and short of a sleeve's end plus
// the margin; and F is only evaluated where the measure is within `far` and the body distance
// above `deep`. From a per-brick (kProfileBrick^3 nodes) minimum and maximum of the body field,
// kept with the field, the bricks that can hold such a node are listed for each regeneration;
// elsewhere F is the value the full evaluation gives there (far, deep or NaN) by one cheap pass,
// and marching cubes runs over the bounding box of the listed bricks grown by two nodes (every
// crossing edge has a node in a listed brick, and its gradient stencil one more). The result is
// the same as the full-grid evaluation's, bit for bit (tests/test_profile.cpp checks it).
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "axes.h"
#include "body_io.h"
#include "design.h"
#include "grid.h"
#include "marching_cubes.h"
#include "mesh.h"

namespace gs {

constexpr float kClipMarginVoxels = 3.0f;

struct ProfileOptions {
  float blendWidth = 0.03f; // metres each side of the body/arm boundary; > 0
  float skirtBlend = 0.05f; // metres below the hip line over which skirt mode fades in; > 0
  unsigned threads = 0;     // 0 = all hardware threads
  // false: evaluate every node and march the whole grid, the reference the bounded work is
  // tested against (same result, slower).
  bool bound = true;
};

struct ProfileTimings {
  double thresholdMs = 0.0; // threshold field and F, all garments
  double marchMs = 0.0;     // marching cubes
  double clipMs = 0.0;      // cutting the openings and compacting
  double prismMs = 0.0;     // skirt mode's hip prism (once per hip line with ProfileSolver)
};

struct ProfileGarment {
  std::string name;
  TriangleMesh mesh;              // welded, indexed, counter-clockwise seen from outside
  std::vector<glm::vec3> normals; // one per vertex, unit, outwards
  // F on the body field's grid: < 0 inside, NaN where no stroke covers the node; nodes more than
  // 4 voxels inside the body hold their (negative) body distance instead, as no surface or
  // gradient stencil can reach them. The GPU path (compute/profile_gpu.h) keeps F on the device
  // and leaves `values` empty.
  ScalarField field;
  size_t openings = 0; // boundary loops
};

// Where a node of the grid falls: the values the threshold field is built from (for tests and
// tools; the stage evaluates the same function).
struct ProfileSample {
  float threshold = 0.0f; // metres, NaN where no stroke covers p
  float clip = 0.0f;      // metres past the nearest range end (<= 0 keeps)
  int region = 0;         // 0 body, 1 left arm, 2 right arm (largest-g side when g > 0)
};
ProfileSample sampleProfile(const GarmentDesign& garment, const BodyAxes& axes, glm::vec3 p,
                            float voxel, const ProfileOptions& options = {});

// Builds every garment of the design, innermost first, on the grid of `bodyDistance` (the
// body's signed distance field, engine/sdf.h). With `over` (the ground of garments beneath the
// design, engine/layers.h groundField, on the same grid) every garment encloses those too (see
// Layers above); InputError for an `over` on another grid. Throws InputError "<source>: garment 1
// 'shirt':
// ..." for a garment with arm strokes on a body without arm axes, for bad options, or for a
// garment that makes no surface inside the grid (all its strokes miss the body).
std::vector<ProfileGarment>
buildProfileGarments(const ScalarField& bodyDistance, const BodyAxes& axes, const Design& design,
                     const std::string& source, const ProfileOptions& options = {},
                     ProfileTimings* timings = nullptr, const ScalarField* over = nullptr);

// The work bound (see the top of this file). Bricks of kProfileBrick^3 nodes, brick (bx, by, bz)
// holding nodes kProfileBrick * (bx, by, bz) + [0, kProfileBrick)^3 (clipped at the grid's end),
// indexed bx + nbx * (by + nby * bz).
constexpr int kProfileBrick = 8;
struct ProfileFieldSummary {
  glm::ivec3 bricks{0};    // bricks per axis, 0 until made
  std::vector<float> minD; // per brick, the smallest body distance of its nodes
  std::vector<float> maxD; // per brick, the largest
  bool empty() const { return minD.empty(); }
};
ProfileFieldSummary summarizeProfileField(const ScalarField& bodyDistance, unsigned threads = 0);

// buildProfileGarments for repeated regeneration on one cached body field (the viewer after each
// stroke change, the bench): keeps what depends only on the field (the skirt prism per hip line)
// and rebuilds into the caller's garments, whose field and mesh storage is reused when the grid is
// unchanged, so a regeneration faults in no fresh memory. The result is the same as
// buildProfileGarments's, bit for bit. `bodyDistance` must outlive the solver. Not thread-safe.
class ProfileSolver {
public:
  explicit ProfileSolver(const ScalarField& bodyDistance, const ProfileOptions& options = {});

  // Same contract and errors as buildProfileGarments; `garments` is resized to the design's
  // garment count. On error its contents are unspecified.
  void build(const BodyAxes& axes, const Design& design, const std::string& source,
             std::vector<ProfileGarment>& garments, ProfileTimings* timings = nullptr,
             const ScalarField* over = nullptr);

  const ScalarField& bodyDistance() const { return field_; }

private:
  const ScalarField& field_;
  ProfileOptions options_;
  ProfileFieldSummary summary_; // made on the first bounded build
  float prismHipY_ = 0.0f;      // hip line the cached prism was made for
  std::vector<float> prism_;    // skirt mode: 2D distance per (i, k) column, empty until needed
};

// The checks buildProfileGarments makes before any work, for callers that want them before the
// distance field is computed: every garment with arm strokes needs arm axes. Throws InputError
// "<source>: garment 1 'shirt' has arm strokes, but the body has no arm axes (...)".
void checkDesignAgainstAxes(const Design& design, const BodyAxes& axes, const std::string& source);

// Pieces of the stage that the GPU path (compute/profile_gpu.h) shares, so both give the same
// garments.
//
// Node classes: a node whose distance measure is above `far` cannot be reached by any surface
// (F = measure - maxD there); one whose body distance is below `deep` is deep inside (F = d).
struct ProfileBand {
  float maxD = 0.0f; // the largest stroke distance of the design, metres
  float far = 0.0f;  // maxD + every layer's gap + 3 voxels
  float deep = 0.0f; // -4 voxels
  bool anySkirt = false;
};
ProfileBand profileBand(const Design& design, float voxel);
// The band of a design built over `over`, the ground of garments beneath it (engine/layers.h), on
// bodyDistance's grid: profileBand's with `far` grown to every node within 3 voxels of the
// ground's surface or inside it, where the surface may now lie (on the ground, farther out than
// any threshold). Throws InputError "<source>: ..." for a ground on another grid.
ProfileBand profileBandOver(const Design& design, const ScalarField& bodyDistance,
                            const ScalarField& over, const std::string& source);
struct ProfileBounds {
  glm::ivec3 bricks{0};
  std::vector<uint8_t> active; // per brick: 1 where a node may be evaluated and get a threshold
  glm::ivec3 lo{0}, hi{0};     // node box [lo, hi): the active bricks' nodes grown by 2, clamped
  bool empty() const { return !(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z); }
  bool brickActive(int bx, int by, int bz) const {
    return active[size_t(bx) + size_t(bricks.x) * (size_t(by) + size_t(bricks.y) * size_t(bz))] !=
           0;
  }
};
// The bound of garment `garment` of the design, or of all its garments together (garment < 0,
// what the GPU path uses so that the layers' envelope is exact over one box). `prism` is
// profileHipPrism's, needed (non-empty) when band.anySkirt.
ProfileBounds profileBounds(const ProfileFieldSummary& summary, const GridSpec& grid,
                            const BodyAxes& axes, const Design& design, const ProfileBand& band,
                            const std::vector<float>& prism, int garment);
// Skirt mode's prism: per (i, k) column of the field's grid (index i + nx * k), the signed 2D
// distance (x, z) to the convex hull of the body's section at height hipY. Throws InputError
// "<source>: skirt mode: the body has no section at the hip line ..." when there is none.
std::vector<float> profileHipPrism(const ScalarField& bodyDistance, float hipY,
                                   const std::string& source, unsigned threads = 0);
// The step after marching cubes: cuts `surface` (the marching cubes of garment's F) at the
// openings and counts them, into out.mesh, out.normals and out.openings (storage reused).
void cutProfileOpenings(const GarmentDesign& garment, const BodyAxes& axes, float voxel,
                        const ProfileOptions& options, const IsoSurface& surface,
                        ProfileGarment& out);

// Boundary loops of a welded mesh (edges used by one triangle, followed into loops).
std::vector<std::vector<uint32_t>> boundaryLoops(const TriangleMesh& mesh);

// The garment as an ExportMesh named as in the design, with its material's PBR values; double
// sided, since an open garment's inside is seen through its openings.
ExportMesh profileExportMesh(const ProfileGarment& garment, const Material& material);

// Grid margin (metres) that keeps every garment of the design inside a grid around the body:
// the largest stroke distance, every layer's gap, and room for the clip margin and blends.
float profileGridMargin(const Design& design, float voxel);

} // namespace gs
