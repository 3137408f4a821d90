#pragma once
// Inference of the 3D position of the outline and of its distance to the body (Turquin, Cani,
// Hughes, SBIM 2004, section 4). Per point of a closed outline: its depth z and its distance d
// to the body.
//  - A breakpoint over the body (its mask pixel set) lies on the body: d = 0, z = the front-most
//    z where the field is 0.
//  - Any other breakpoint is where its view ray passes closest to the body: d = the smallest
//    field value along the ray (at least 0), z where it is reached.
//  - Silhouette points: z linear in arc length between the segment's end breakpoints, d the field
//    at (x, y, z) (at least 0).
//  - Border points: d linear in arc length between the end breakpoints, z the front-most depth
//    where the field equals d (as solveDepth does for pixels; where the ray never reaches d, the
//    z minimising |field - d|).
//
// Frames and units: metres, body frame, front view looking along -Z (engine/sketch.h,
// engine/grid.h). For the back view pass the z-mirrored field and view (mirrorFieldZ,
// mirrorViewZ) and negate the z obtained.
#include <span>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "body_view.h"
#include "classify.h"
#include "grid.h"
#include "sketch.h"

namespace gs {

struct InferOptions {
  float tolerance = 1e-3f; // voxels: the root bisection stops under this bracket
  float minStep = 0.1f;    // voxels: smallest step of the root march (as SolveDepthOptions)
};

struct InferredOutline {
  std::vector<glm::vec4> points;     // (x, y, z, d) per point of the ClosedOutline, metres
  std::vector<SegmentClass> classes; // per segment, as given
};

// Throws InputError as segmentSpans does, when classes.size() differs from the segment count, or
// when the field has fewer than 2 samples along any axis.
InferredOutline inferOutline(const ClosedOutline& outline, std::span<const SegmentClass> classes,
                             const ScalarField& field, const BodyView& view,
                             const InferOptions& options = {});

// The front-most z on the ray through p where field = level, marching down from the top of the
// field's grid (steps of max(field - level, minStep voxels), then bisection); where the field
// stays above the level all along the ray, closestApproach's z (which minimises |field - level|).
float frontDepthAtLevel(const ScalarField& field, glm::vec2 p, float level,
                        const InferOptions& options = {});

// The z where the ray through p passes closest to the body and the smallest field value on it,
// searched over the field's node layers; z is refined between layers by a parabola through the
// smallest layer sample and its two neighbours (the smooth distance's minimum), identically for the
// mirrored field.
glm::vec2 closestApproach(const ScalarField& field, glm::vec2 p, const InferOptions& options = {});

// The field mirrored in z: mirrored.sample(x, y, z) == field.sample(x, y, -z).
ScalarField mirrorFieldZ(const ScalarField& field);
// The view from -Z in body (x, y): same mask, front = -back, back = -front.
BodyView mirrorViewZ(const BodyView& view);

} // namespace gs
