#pragma once
// The body's axes for profile garments ("Garment Design System Based on Body Model"): the body
// axis runs vertically through the body's centre from the soles (t = 0) to the top of the head
// (t = 1); each arm axis runs from the shoulder joint (t = 0) to the tip of the hand (t = 1).
// Metres, Y up, facing +Z; the character's left is +X, and arm 0 is always the arm on the +X
// side, whatever its joints are called.
//
// Fitting (fitAxes):
// - From the skeleton, by the joint-name table below (first match per role, case-insensitive; a
//   name with a "prefix:" such as Mixamo's "mixamorig:" or "mixamorig1:" is matched without it):
//     role           mannequin    MakeHuman       Mixamo        VRM humanoid / VRoid
//     pelvis         pelvis       root            Hips          hips / J_Bip_C_Hips
//     upper leg L/R  hip.L        upperleg01.L    LeftUpLeg     leftUpperLeg / J_Bip_L_UpperLeg
//     shoulder L/R   shoulder.L   upperarm01.L    LeftArm       leftUpperArm / J_Bip_L_UpperArm
//     elbow L/R      elbow.L      lowerarm01.L    LeftForeArm   leftLowerArm / J_Bip_L_LowerArm
//     wrist L/R      wrist.L      wrist.L         LeftHand      leftHand / J_Bip_L_Hand
//   (.R, Right..., right..., J_Bip_R_... for the right side). The body axis passes through the
//   pelvis joint's (x, z) (else the mid-point of the shoulders); it spans the mesh's lowest to
//   highest y. An arm axis starts at the shoulder joint and ends at the hand tip: the mesh vertex
//   farthest along the elbow-to-wrist direction among those beyond the wrist and within a tenth of
//   the body's height of that line. The hip line is the mean height of the upper-leg joints.
// - From the mesh (no skeleton, or one without the shoulder/elbow/wrist roles), for a T-posed
//   body: the upper half of the mesh is cut into vertical slabs along x, one per 1% of the height;
//   from each side's outermost slab inwards, slabs whose vertices span less than a quarter of the
//   height are the arm, and the first taller one is the torso at the armpit. The arm axis is the
//   least-squares line through the slabs' (y, z) centres; the hand tip is the outermost slab's
//   point on it, the shoulder joint its point half an arm thickness inside the armpit. An arm
//   shorter than 15% of the height is no arm. The body axis passes through the (x, z) centre of the
//   thighs' bounds (25-45% of the height, below any T-posed hand); the hip line is 4% of the height
//   above the crotch, the lowest mesh point above the body axis's foot.
// Each arm must be within kMaxArmDegrees of horizontal (shoulder to wrist, or the fitted line);
// otherwise fitAxes refuses the body, naming the arm and its angle.
#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include "mesh.h"

namespace gs {

constexpr float kMaxArmDegrees = 20.0f;

// A segment from start (t = 0) to end (t = 1).
struct Axis {
  glm::vec3 start{0.0f};
  glm::vec3 end{0.0f};

  float length() const;
  // Parameter of p's projection onto the axis line: 0 at start, 1 at end, unclamped.
  float project(glm::vec3 p) const;
  glm::vec3 at(float t) const { return start + t * (end - start); }
};

struct BodyAxes {
  Axis body;                   // vertical: start at the soles, end at the top of the head
  std::optional<Axis> arms[2]; // [0] = left (+X side), [1] = right; absent on a body without arms
  float hipT = 0.5f;           // body-axis t of the hip line (where skirt mode starts)
  std::string source;          // how they were found: "skeleton (MakeHuman names)", "mesh", ...

  bool hasArms() const { return arms[0].has_value() && arms[1].has_value(); }
};

// Degrees of the axis from the horizontal plane (0 = horizontal, 90 = vertical).
float degreesFromHorizontal(const Axis& axis);

// Fits the axes as described above. `source` names the body in messages. Throws InputError
// "<source>: the left arm is 38.5 degrees from horizontal; profile garments need a T-pose (at
// most 20 degrees)" for a non-T-posed body, or for a mesh with no triangles. A body in which no
// arms are found gets no arm axes (BodyAxes::source says so); garments with arm strokes are then
// refused by the profile stage.
BodyAxes fitAxes(const Body& body, const std::string& source);

// Checks axes given by hand (design files): finite, non-zero length, vertical body axis start
// below its end, arms within kMaxArmDegrees of horizontal, hipT in (0, 1). Throws InputError
// "<where>: <fault>".
void validateAxes(const BodyAxes& axes, const std::string& where);

// Several lines: each axis's ends, length, angle, and where it came from.
std::string describeAxes(const BodyAxes& axes);

} // namespace gs
