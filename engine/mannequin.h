#pragma once
// The built-in mannequin: a procedural human body made of smoothly blended primitives, closed and
// manifold, with a named skeleton. Metres, Y up, facing +Z, soles on y = 0. Default body of
// every command.
#include <string>

#include "mesh.h"

namespace gs {

enum class MannequinPose { TPose, APose };

struct MannequinParams {
  float height = 1.70f;         // soles to top of head
  float shoulderWidth = 0.40f;  // between the shoulder joints
  float bust = 0.92f;           // chest girth
  float waist = 0.76f;          // waist girth
  float hips = 0.96f;           // hip girth
  float armLength = 0.74f;      // shoulder joint to fingertip
  float legLength = 0.80f;      // hip joint to sole
  float armAngleDegrees = 0.0f; // below horizontal; 0 = T-pose. APose sets 45 unless given.
  MannequinPose pose = MannequinPose::TPose;
  float meshResolution = 0.008f; // surface sampling step in metres
};

// "female" or "male"; throws InputError for any other name.
MannequinParams mannequinPreset(const std::string& name);

// Throws InputError for parameters outside plausible human ranges, naming the parameter,
// its value and the range.
Body buildMannequin(const MannequinParams& params = {});

// Joint names of the mannequin's skeleton, in order: pelvis, spine, chest, neck, head,
// shoulder.L/R, elbow.L/R, wrist.L/R, hip.L/R, knee.L/R, ankle.L/R (L = the character's left, +X).

} // namespace gs
