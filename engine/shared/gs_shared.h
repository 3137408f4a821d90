// Definitions shared by C++ and GLSL: written once, compiled by both. Include from C++ as
// "shared/gs_shared.h" (inside namespace gs via the macros below) and from GLSL with
// `#include "gs_shared.h"` after `#extension GL_GOOGLE_include_directive : require`.
// Only 32-bit scalars, vec/ivec/uvec 2-4 and functions of them belong here.
#ifndef GS_SHARED_H
#define GS_SHARED_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
#define GS_INOUT(T) T&
#define GS_OUT(T) T&
#define GS_INLINE inline
namespace gs::shared {
using namespace glm;
using uint = uint32_t;
#else
#define GS_INOUT(T) inout T
#define GS_OUT(T) out T
#define GS_INLINE
#endif

// ---- Dense sample grids ------------------------------------------------------------------------
// A grid has dims (nx, ny, nz) samples at nodes: sample (i, j, k) sits at
// origin + voxel * (i, j, k) metres, flat index i + nx * (j + ny * k).

// Trilinear set-up for world point p: the lower corner `cell` of the cell holding p (clamped so
// that cell + 1 is inside the grid) and the fractional position `t` in [0, 1]^3 inside it.
// Points outside the grid clamp to its border.
GS_INLINE void trilinearSetup(vec3 p, vec3 origin, float voxel, ivec3 dims, GS_OUT(ivec3) cell,
                              GS_OUT(vec3) t) {
  vec3 g = clamp((p - origin) / voxel, vec3(0.0), vec3(dims - ivec3(1)));
  cell = min(ivec3(floor(g)), max(dims - ivec3(2), ivec3(0)));
  t = g - vec3(cell);
}

// Blends the eight corner samples c[ijk] (bit 0 = +x, bit 1 = +y, bit 2 = +z) at fraction t.
GS_INLINE float trilinearBlend(float c000, float c100, float c010, float c110, float c001,
                               float c101, float c011, float c111, vec3 t) {
  float x00 = mix(c000, c100, t.x), x10 = mix(c010, c110, t.x);
  float x01 = mix(c001, c101, t.x), x11 = mix(c011, c111, t.x);
  return mix(mix(x00, x10, t.y), mix(x01, x11, t.y), t.z);
}

GS_INLINE uint gridIndex(ivec3 c, ivec3 dims) {
  return uint(c.x) + uint(dims.x) * (uint(c.y) + uint(dims.y) * uint(c.z));
}

// ---- Point-triangle distance -------------------------------------------------------------------
// Squared distance from p to triangle (a, b, c), by Ericson's region test (Real-Time Collision
// Detection 5.1.5). Exact up to float rounding; degenerate triangles reduce to their edges.
GS_INLINE float pointTriangleDistanceSquared(vec3 p, vec3 a, vec3 b, vec3 c) {
  vec3 ab = b - a, ac = c - a, ap = p - a;
  float d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0)
    return dot(ap, ap);
  vec3 bp = p - b;
  float d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3)
    return dot(bp, bp);
  float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    vec3 q = ap - ab * (d1 / (d1 - d3));
    return dot(q, q);
  }
  vec3 cp = p - c;
  float d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6)
    return dot(cp, cp);
  float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    vec3 q = ap - ac * (d2 / (d2 - d6));
    return dot(q, q);
  }
  float va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    vec3 q = bp - (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    return dot(q, q);
  }
  float denom = va + vb + vc;
  if (!(abs(denom) > 0.0)) { // degenerate triangle that failed every edge region
    vec3 q = ap - ab * clamp(d1 / max(dot(ab, ab), 1e-30f), 0.0f, 1.0f);
    return dot(q, q);
  }
  vec3 q = ap - ab * (vb / denom) - ac * (vc / denom);
  return dot(q, q);
}

// ---- Solid angle -------------------------------------------------------------------------------
// Signed solid angle (steradians, in [-2 pi, 2 pi]) that triangle (a, b, c) subtends at p, by
// Van Oosterom and Strackee (IEEE Trans. Biomed. Eng. 30(2), 1983). Positive when p is on the
// side the counter-clockwise winding faces away from, so that summed over a closed mesh wound
// counter-clockwise seen from outside it is 4 pi inside and 0 outside: the generalized winding
// number (Jacobson et al. 2013) is the sum over triangles divided by 4 pi.
GS_INLINE float triangleSolidAngle(vec3 p, vec3 a, vec3 b, vec3 c) {
  vec3 x = a - p, y = b - p, z = c - p;
  float lx = length(x), ly = length(y), lz = length(z);
  float det = dot(x, cross(y, z));
  float den = lx * ly * lz + dot(x, y) * lz + dot(y, z) * lx + dot(z, x) * ly;
  return 2.0f * atan(det, den);
}

// ---- Distance-field propagation ----------------------------------------------------------------
// Closest-triangle propagation (engine/sdf.cpp, compute/sdf_gpu.cpp) replaces a node's triangle
// only by one whose squared distance is below kSdfKeep times the node's: closer by more than
// float rounding. Triangles that share the node's nearest vertex or edge are at the same
// distance up to a few ulps; without the margin they take each other's nodes on rounding noise,
// and each node so changed is offered to its neighbours again in the later sweeps. The kept
// distance is at most 5e-6 of itself above the best offered (5 um at 1 m).
const float kSdfKeep = 0.99999f;

GS_INLINE bool sdfCloser(float offeredSquared, float heldSquared) {
  return offeredSquared < heldSquared * kSdfKeep;
}

// ---- Outline propagation (Turquin et al. 2004, section 5) --------------------------------------
// One step of the 3x3 weighted neighbour averaging that spreads contour distances inside the
// outline. Edge neighbours weigh kPropagateEdgeWeight, diagonal ones kPropagateCornerWeight (the
// isotropic "Mehrstellen" 9-point Laplacian 4:1, whose fixed point is a discrete harmonic
// function exact for harmonic polynomials up to degree 3). Neighbours outside the domain are left
// out and the weights renormalised: inverseWeight = 1 / (sum of the weights of the neighbours
// inside), 0 for a pixel that is not free. edgeSum and cornerSum add the neighbours' values with
// outside neighbours read as 0. rhs is 0 on the finest grid and the restricted residual on the
// coarse grids of the multigrid correction; damping 1 is the paper's plain averaging.
const float kPropagateEdgeWeight = 4.0f;
const float kPropagateCornerWeight = 1.0f;

GS_INLINE float propagateInverseWeight(float edgeNeighbours, float cornerNeighbours) {
  float w = kPropagateEdgeWeight * edgeNeighbours + kPropagateCornerWeight * cornerNeighbours;
  return w > 0.0f ? 1.0f / w : 0.0f;
}

// The neighbour sums, in the one order every propagation sweep adds them on the CPU and the GPU
// (float addition is not associative: one definition keeps both paths' rounding alike). Opposite
// neighbours in pairs; south is row j - 1.
GS_INLINE float propagateEdgeSum(float west, float east, float south, float north) {
  return (west + east) + (south + north);
}
GS_INLINE float propagateCornerSum(float southWest, float southEast, float northWest,
                                   float northEast) {
  return (southWest + southEast) + (northWest + northEast);
}
// Tension's z smoothing and its weights add them in scan order instead (dy, then dx).
GS_INLINE float scanOrderEdgeSum(float south, float west, float east, float north) {
  return ((south + west) + east) + north;
}
GS_INLINE float scanOrderCornerSum(float southWest, float southEast, float northWest,
                                   float northEast) {
  return ((southWest + southEast) + northWest) + northEast;
}

GS_INLINE float propagateUpdate(float centre, float edgeSum, float cornerSum, float inverseWeight,
                                float rhs, float damping) {
  float mean =
      (kPropagateEdgeWeight * edgeSum + kPropagateCornerWeight * cornerSum) * inverseWeight;
  return centre + damping * (mean + rhs - centre);
}

// The residual (weighted mean + rhs - centre) of the same stencil, from the neighbours'
// differences to the centre (edge and corner sums of (neighbour - centre) over the neighbours
// inside the domain). Equal to the mean form in exact arithmetic, but free of its cancellation: in
// float the mean form loses residuals below the rounding of the values themselves, which the
// multigrid's coarse grids must see (see engine/propagate.cpp, residual).
GS_INLINE float propagateResidual(float edgeDifferenceSum, float cornerDifferenceSum,
                                  float inverseWeight, float rhs) {
  return (kPropagateEdgeWeight * edgeDifferenceSum + kPropagateCornerWeight * cornerDifferenceSum) *
             inverseWeight +
         rhs;
}

// ---- Orthographic body view: exact rasterisation -----------------------------------------------
// The fill rule for a pixel centre exactly on an edge of a triangle wound counter-clockwise in the
// image (y up), where the edge function (b - a) x (p - a) is zero: the point belongs
// to the triangle when the edge is a "left" edge (going down, dy < 0) or a "top" edge (horizontal,
// going left). Two triangles sharing the edge see it in opposite directions, so exactly one owns
// the point.
// a and b are the edge's end points in fixed point (1/256 pixel, see body_view.cpp).
GS_INLINE bool edgeOwnsBoundary(ivec2 a, ivec2 b) {
  return (b.y < a.y) || (b.y == a.y && b.x < a.x);
}

// ---- Outline pixels (Turquin et al. 2004, figure 5) ---------------------------------------------
// Does the segment from a to b meet the closed square of side 1 centred on c (all in pixel
// units)? Liang-Barsky clipping against the square's two slabs; a border pixel is one whose
// square an outline edge meets (engine/outline_pixels.h).
GS_INLINE bool outlineSegmentMeetsPixel(vec2 a, vec2 b, vec2 c) {
  vec2 lo = c - vec2(0.5), hi = c + vec2(0.5), d = b - a;
  float t0 = 0.0, t1 = 1.0;
  for (int axis = 0; axis < 2; ++axis) {
    if (d[axis] == 0.0) {
      if (a[axis] < lo[axis] || a[axis] > hi[axis])
        return false;
      continue;
    }
    float ta = (lo[axis] - a[axis]) / d[axis], tb = (hi[axis] - a[axis]) / d[axis];
    t0 = max(t0, min(ta, tb));
    t1 = min(t1, max(ta, tb));
    if (t0 > t1)
      return false;
  }
  return true;
}

// ---- Tension bridges (Turquin et al. 2004, figure 7; engine/tension.h) --------------------------
// The bridge across a row gap is a cubic Bezier curve in (x, z) with x linear in t: z = the chord
// + length * (A t (1-t)^2 + B t^2 (1-t)), A and B the end slopes' excesses over the chord
// (slope at a = chord + A, slope at b = chord - B). Clamped to A, B >= 0 and each at most twice
// the other, the bulge is >= 0 and concave: no dip toward the back.
GS_INLINE vec2 tensionBridgeExcess(float slopeA, float slopeB, float chord) {
  float excessA = max(0.0f, slopeA - chord), excessB = max(0.0f, chord - slopeB);
  float a = min(excessA, 2.0f * excessB), b = min(excessB, 2.0f * excessA);
  return vec2(a, b);
}

GS_INLINE float tensionBridgeZ(float za, float chord, float length, vec2 excess, float t) {
  float s = 1.0f - t;
  return za + chord * (t * length) + length * (excess.x * t * s * s + excess.y * t * t * s);
}

// ---- Closest approach of a view ray (engine/infer.h) -------------------------------------------
// Offset, in voxels in [-0.5, 0.5], of the vertex of the parabola through three samples one voxel
// apart whose middle one is the smallest: the smooth distance's minimum between node layers.
GS_INLINE float parabolaVertexOffset(float below, float centre, float above) {
  float curvature = below - 2.0f * centre + above;
  return curvature > 0.0f ? clamp(0.5f * (below - above) / curvature, -0.5f, 0.5f) : 0.0f;
}

// ---- Profile strokes (engine/profile.h: engine/profile.cpp, profile_threshold.comp) -----------
// Metres standing for "no stroke reaches": the clip of a joined start, an arm's g with no arm.
const float kProfileFar = 1e6f;

// 0 below edge0, 1 above edge1, 3s^2 - 2s^3 between (s the linear ramp).
GS_INLINE float profileSmoothstep(float edge0, float edge1, float x) {
  float s = clamp((x - edge0) / (edge1 - edge0), 0.0f, 1.0f);
  return s * s * (3.0f - 2.0f * s);
}

// Metres from parameter t to a stroke's range [t0, t1] along an axis `length` long, past its
// nearer end (negative inside the range). joinedStart: a stroke starting at t = 0 is held inwards
// (a sleeve's join at the shoulder), so it has no start to be past.
GS_INLINE float profileStrokeClip(float t, float t0, float t1, float length, bool joinedStart) {
  float beyondEnd = (t - t1) * length;
  float beforeStart = (joinedStart && t0 <= 0.0f) ? -kProfileFar : (t0 - t) * length;
  return max(beyondEnd, beforeStart);
}

// A stroke's d at t between two of its points a and b, (t, d) each, with a.t <= t < b.t.
GS_INLINE float profileStrokeLerp(vec2 a, vec2 b, float t) {
  float s = (t - a.x) / (b.x - a.x);
  return a.y + s * (b.y - a.y);
}

// The threshold where the body's (b, when hasB) and an arm's (a, when hasA) meet: blended over
// |g| < blend, g the arm's signed distance past its shoulder plane and into its cylinder
// (engine/profile.h); one alone reaches `margin` past g = 0. has: whether the node has one.
GS_INLINE float profileBlend(bool hasB, float b, bool hasA, float a, float g, float blend,
                             float margin, GS_OUT(bool) has) {
  if (hasB && hasA) {
    has = true;
    float w = profileSmoothstep(-blend, blend, g);
    return (1.0f - w) * b + w * a;
  }
  if (hasB) {
    has = g < margin;
    return b;
  }
  has = hasA && g > -margin;
  return a;
}

// Skirt mode's measure: below the hips (depth > 0, metres) the body distance d blends into the
// lower of it and the hip prism's (`lowest`) over skirtBlend.
GS_INLINE float profileSkirtMeasure(float d, float lowest, float depth, float skirtBlend) {
  if (!(depth > 0.0f))
    return d;
  float w = profileSmoothstep(0.0f, skirtBlend, depth);
  return d + w * (lowest - d);
}

#ifdef __cplusplus
} // namespace gs::shared
#endif

#endif // GS_SHARED_H
