#pragma once
// The mannequin's implicit body: simple shapes (ellipsoids, round cones, rounded boxes and one
// lofted torso) joined by a smooth minimum, clipped to y >= 0 so the soles are flat. Metres, Y
// up, negative inside. Distances are exact for round cones and boxes and first-order estimates
// for ellipsoids and the loft, which is all the blend and the mesher's Newton steps need.
#include <cstdint>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "implicit_mesh.h"
#include "mesh.h"

namespace gs {

enum class MannequinShape { Ellipsoid, RoundCone, RoundBox, Loft };

struct MannequinPrimitive {
  MannequinShape shape = MannequinShape::Ellipsoid;
  glm::vec3 centre{0.0f};  // ellipsoid and box centre; first end of a round cone
  glm::vec3 end{0.0f};     // second end of a round cone
  glm::mat3 toLocal{1.0f}; // world-to-shape rotation (ellipsoid, box)
  glm::vec3 size{0.0f};    // ellipsoid radii; box half extents, rounding included
  float radius = 0.0f;     // round cone radius at `centre`; box rounding
  float endRadius = 0.0f;  // round cone radius at `end`
  float blend = 0.0f;      // smooth-minimum radius against everything before it, metres
  float pairBlend = 0.0f;  // > 0: this and the next primitive are a left/right mirror pair,
                           // blended with each other by this radius before joining the rest
  bool arm = false;        // left out when the torso's girths are measured
  Bounds bounds;           // of the shape itself, filled by finishPrimitive
  float reach = 0.0f;      // beyond bounds grown by this the shape changes nothing (finish())
};

// One horizontal section of the lofted torso: an ellipse of half width `halfWidth` (x) whose
// front half (z > centreZ) has half depth `front` and back half `back`. Sections are blended
// between stations by natural cubic splines (C2, so the shading shows no lines at stations).
struct LoftStation {
  float y = 0.0f;
  float halfWidth = 0.0f;
  float front = 0.0f;
  float back = 0.0f;
  float centreZ = 0.0f;
  float curvature[4] = {0, 0, 0, 0}; // d2/dy2 of the four values above, set by finish()
};

// Fills `bounds` from the shape's parameters; call after placing a primitive.
void finishPrimitive(MannequinPrimitive& primitive, const std::vector<LoftStation>& loft);

// The mirror image (x -> -x) of a finished primitive.
MannequinPrimitive mirrorPrimitive(const MannequinPrimitive& primitive);

class MannequinField final : public ImplicitField {
public:
  std::vector<MannequinPrimitive> primitives; // blended in order
  std::vector<LoftStation> loft;              // increasing y, at least two when a Loft is used

  // Call once all shapes are in: fits the loft's splines and sets each shape's reach.
  void finish();

  bool gatherParts(const Bounds& box, std::vector<uint32_t>& parts) const override;
  float evaluate(glm::vec3 p, const std::vector<uint32_t>& parts) const override;

  // Bounds of the whole body, each shape grown by its blend radius.
  Bounds bounds() const;
  // Signed distance of one primitive (no blend, no floor).
  float primitiveDistance(const MannequinPrimitive& primitive, glm::vec3 p) const;
};

} // namespace gs
