// Body and arm axes (engine/axes.h): from the mannequin's skeleton and from its mesh alone, from
// renamed skeletons (Mixamo, VRM), refusal of A-posed bodies naming the arm, no arms on an
// armless body, and the MakeHuman test bodies when present.
#include <cmath>
#include <filesystem>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "axes.h"
#include "body_io.h"
#include "error.h"
#include "mannequin.h"
#include "primitives.h"

using namespace gs;

namespace {

const Body& mannequin() {
  static const Body body = [] {
    MannequinParams params;
    params.meshResolution = 0.015f;
    return buildMannequin(params);
  }();
  return body;
}

void checkMannequinAxes(const BodyAxes& axes, const Body& body, float shoulderTolerance) {
  Bounds bounds = computeBounds(body.mesh);
  CHECK(std::abs(axes.body.start.y - bounds.min.y) < 1e-5f);
  CHECK(std::abs(axes.body.end.y - bounds.max.y) < 1e-5f);
  CHECK(std::abs(axes.body.start.x) < 0.01f);
  REQUIRE(axes.hasArms());
  glm::vec3 shoulderL = body.joints[size_t(body.findJoint("shoulder.L"))].position;
  CHECK(glm::distance(axes.arms[0]->start, shoulderL) < shoulderTolerance);
  CHECK(axes.arms[0]->start.x > 0.0f); // arm 0 is the +X (left) arm
  CHECK(axes.arms[1]->start.x < 0.0f);
  // The hand tip is the body's outermost point.
  CHECK(std::abs(axes.arms[0]->end.x - bounds.max.x) < 0.02f);
  CHECK(std::abs(axes.arms[1]->end.x - bounds.min.x) < 0.02f);
  CHECK(degreesFromHorizontal(*axes.arms[0]) < 2.0f);
  CHECK(axes.hipT > 0.4f);
  CHECK(axes.hipT < 0.6f);
}

} // namespace

TEST_CASE("mannequin: axes from its skeleton") {
  BodyAxes axes = fitAxes(mannequin(), "mannequin");
  CHECK(axes.source == "skeleton (mannequin names)");
  checkMannequinAxes(axes, mannequin(), 1e-5f);
  CHECK(std::abs(axes.body.at(axes.hipT).y -
                 mannequin().joints[size_t(mannequin().findJoint("hip.L"))].position.y) < 1e-4f);
}

TEST_CASE("mannequin: axes estimated from the mesh alone are near the skeleton's") {
  Body body = mannequin();
  std::vector<Joint> joints = body.joints;
  body.joints.clear();
  BodyAxes axes = fitAxes(body, "mesh");
  CHECK(axes.source == "mesh");
  body.joints = joints;
  checkMannequinAxes(axes, body, 0.08f);
}

TEST_CASE("Mixamo and VRM joint names are recognised") {
  Body body = mannequin();
  const std::pair<const char*, const char*> mixamo[] = {
      {"pelvis", "mixamorig:Hips"},          {"hip.L", "mixamorig:LeftUpLeg"},
      {"hip.R", "mixamorig:RightUpLeg"},     {"shoulder.L", "mixamorig:LeftArm"},
      {"shoulder.R", "mixamorig:RightArm"},  {"elbow.L", "mixamorig:LeftForeArm"},
      {"elbow.R", "mixamorig:RightForeArm"}, {"wrist.L", "mixamorig:LeftHand"},
      {"wrist.R", "mixamorig:RightHand"}};
  for (auto [from, to] : mixamo)
    body.joints[size_t(body.findJoint(from))].name = to;
  BodyAxes axes = fitAxes(body, "mixamo");
  CHECK(axes.source == "skeleton (Mixamo names)");
  CHECK(axes.arms[0]->start ==
        mannequin().joints[size_t(mannequin().findJoint("shoulder.L"))].position);
  for (auto [from, to] : mixamo) {
    std::string vrm = std::string(to).substr(10);
    Joint& j = body.joints[size_t(body.findJoint(to))];
    // VRM humanoid bone names: leftUpperArm, leftLowerArm, leftHand, leftUpperLeg, hips.
    if (vrm == "Hips")
      j.name = "hips";
    if (vrm == "LeftUpLeg")
      j.name = "leftUpperLeg";
    if (vrm == "RightUpLeg")
      j.name = "rightUpperLeg";
    if (vrm == "LeftArm")
      j.name = "leftUpperArm";
    if (vrm == "RightArm")
      j.name = "rightUpperArm";
    if (vrm == "LeftForeArm")
      j.name = "leftLowerArm";
    if (vrm == "RightForeArm")
      j.name = "rightLowerArm";
    if (vrm == "LeftHand")
      j.name = "leftHand";
    if (vrm == "RightHand")
      j.name = "rightHand";
  }
  CHECK(fitAxes(body, "vrm").source == "skeleton (VRM humanoid names)");
}

TEST_CASE("an A-posed body is refused, naming the arm and its angle") {
  MannequinParams params;
  params.meshResolution = 0.015f;
  params.pose = MannequinPose::APose;
  Body body = buildMannequin(params);
  CHECK_THROWS_WITH(fitAxes(body, "a.glb"),
                    Catch::Matches("a\\.glb: the left arm is [0-9.]+ degrees from horizontal; "
                                   "profile garments need a T-pose \\(at most 20.0 degrees\\)"));
  body.joints.clear(); // the mesh estimate refuses it too
  CHECK_THROWS_WITH(fitAxes(body, "a.glb"), Catch::Contains("arm is"));
  params.armAngleDegrees = 15.0f; // within the limit
  params.pose = MannequinPose::TPose;
  CHECK(fitAxes(buildMannequin(params), "m").hasArms());
}

TEST_CASE("a body without arms gets no arm axes") {
  Body ball;
  ball.mesh = makeIcosphere({0, 0.5f, 0}, 0.4f, 3);
  BodyAxes axes = fitAxes(ball, "ball");
  CHECK(!axes.hasArms());
  CHECK(std::abs(axes.body.end.y - axes.body.start.y - 0.8f) < 0.01f);
}

TEST_CASE("MakeHuman test bodies: T-posed ones fit, the A-posed one is refused") {
  std::string dir = GS_SHARED_BODIES;
  if (!std::filesystem::exists(dir + "/makehuman_female_tpose.glb")) {
    WARN("test bodies not present in " << dir << ": skipped");
    return;
  }
  for (const char* name : {"makehuman_female_tpose.glb", "makehuman_male_tpose.glb"}) {
    Body body = loadBody(dir + "/" + name);
    BodyAxes axes = fitAxes(body, name);
    CAPTURE(name);
    CHECK(axes.source == "skeleton (MakeHuman names)");
    REQUIRE(axes.hasArms());
    Bounds bounds = computeBounds(body.mesh);
    CHECK(std::abs(axes.arms[0]->end.x - bounds.max.x) < 0.02f);
    CHECK(degreesFromHorizontal(*axes.arms[1]) < 5.0f);
  }
  Body apose = loadBody(dir + "/makehuman_female_apose.glb");
  CHECK_THROWS_WITH(fitAxes(apose, "apose.glb"), Catch::Contains("arm is"));
}
