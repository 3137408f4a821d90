#pragma once
// The built-in mannequin: a procedural human body made of smoothly blended primitives, closed and
// manifold, with a named skeleton. Metres, Y up, facing +Z, soles on y = 0. Default body of
// every command.
//
// The body is an implicit surface (engine/mannequin_field.h: ellipsoids, round cones, rounded
// boxes and a lofted torso joined by a smooth minimum) meshed on a grid of spacing
// meshResolution (engine/implicit_mesh.h). The torso's sections are scaled until the convex hull
// of the horizontal cross-section at each landmark height (mannequinLandmarks) has the requested
// girth, arms left out.
#include <string>

#include "mesh.h"

namespace gs {

enum class MannequinPose { TPose, APose };

// All lengths in metres. buildMannequin checks each against the range given in its comment.
struct MannequinParams {
  float height = 1.70f;         // soles to top of head, [1.2, 2.2]
  float shoulderWidth = 0.40f;  // between the shoulder joints, [0.25, 0.55]
  float bust = 0.92f;           // chest girth at mannequinLandmarks().bustY, [0.6, 1.6]
  float waist = 0.76f;          // waist girth at mannequinLandmarks().waistY, [0.4, 1.6]
  float hips = 0.96f;           // hip girth at mannequinLandmarks().hipY, [0.6, 1.7]
  float armLength = 0.74f;      // shoulder joint to fingertip, [0.33, 0.5] * height
  float legLength = 0.85f;      // hip joint to sole, [0.4, 0.58] * height
  float armAngleDegrees = 0.0f; // below horizontal, [-20, 80]; 0 = T-pose. APose sets 45
                                // unless given; a non-zero angle applies in either pose.
  MannequinPose pose = MannequinPose::TPose;
  float meshResolution = 0.008f; // surface sampling step in metres, [0.003, 0.05]
  float bustProminence = 0.5f;   // 0 = flat (male) chest, 1 = full bust, [0, 1]
};

// Heights above the soles (metres) that the girths are measured at, and where the legs part.
struct MannequinLandmarks {
  float bustY = 0.0f;
  float waistY = 0.0f;
  float hipY = 0.0f;
  float crotchY = 0.0f;
};

// Throws InputError like buildMannequin for parameters out of range.
MannequinLandmarks mannequinLandmarks(const MannequinParams& params);

// "female" (1.65 m, bust 0.90, waist 0.72, hips 0.98) or "male" (1.78 m, chest 1.00, waist 0.85,
// hips 0.98, broader shoulders); throws InputError for any other name.
MannequinParams mannequinPreset(const std::string& name);

// Throws InputError for parameters outside plausible human ranges, naming the parameter,
// its value and the range.
Body buildMannequin(const MannequinParams& params = {});

// Joint names of the mannequin's skeleton, in order: pelvis, spine, chest, neck, head,
// shoulder.L/R, elbow.L/R, wrist.L/R, hip.L/R, knee.L/R, ankle.L/R (L = the character's left, +X).

} // namespace gs
