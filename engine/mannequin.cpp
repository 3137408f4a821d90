// The built-in mannequin. Proportions follow the usual anthropometric ratios of stature
// (Drillis & Contini 1966, as tabulated in Winter, "Biomechanics and Motor Control of Human
// Movement", 4th ed., fig. 4.1: shoulder 0.818 H, chest 0.72 H, knee 0.285 H, ankle 0.039 H,
// head 0.13 H, foot length 0.152 H), adjusted by the girth, width and limb-length parameters.
// Every shape is placed for the character's left (+x) and mirrored; the torso is one lofted
// shape on the midline.
#include "mannequin.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>

#include "convex_hull.h"
#include "error.h"
#include "grid.h"
#include "implicit_mesh.h"
#include "mannequin_field.h"

namespace gs {

namespace {

constexpr float kPi = 3.14159265358979f;

std::string formatNumber(float value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", double(value));
  return text;
}

void checkRange(const char* name, float value, float lo, float hi, const char* unit,
                const std::string& note = {}) {
  // The small slack lets a bound computed as a fraction of the height itself be accepted.
  float slack = 1e-6f * std::max(std::abs(lo), std::abs(hi));
  if (value >= lo - slack && value <= hi + slack) // false for NaN
    return;
  throw InputError(std::string("mannequin: ") + name + " " + formatNumber(value) + unit +
                   " is outside [" + formatNumber(lo) + ", " + formatNumber(hi) + "]" + unit +
                   note);
}

void validate(const MannequinParams& p) {
  checkRange("height", p.height, 1.2f, 2.2f, " m");
  checkRange("shoulderWidth", p.shoulderWidth, 0.25f, 0.55f, " m");
  checkRange("bust", p.bust, 0.6f, 1.6f, " m");
  checkRange("waist", p.waist, 0.4f, 1.6f, " m");
  checkRange("hips", p.hips, 0.6f, 1.7f, " m");
  std::string ofHeight = " (a fraction of height " + formatNumber(p.height) + " m)";
  checkRange("armLength", p.armLength, 0.33f * p.height, 0.5f * p.height, " m", ofHeight);
  checkRange("legLength", p.legLength, 0.4f * p.height, 0.58f * p.height, " m", ofHeight);
  checkRange("armAngleDegrees", p.armAngleDegrees, -20.0f, 80.0f, " degrees");
  checkRange("meshResolution", p.meshResolution, 0.003f, 0.05f, " m");
  checkRange("bustProminence", p.bustProminence, 0.0f, 1.0f, "");
}

// Vertical and lateral layout, metres. `s` scales the sizes no parameter sets (head, hands,
// limb radii) with stature.
struct Layout {
  float height = 0, s = 0;
  float ankleY = 0, kneeY = 0, hipJointY = 0, crotchY = 0, hipY = 0, waistY = 0, bustY = 0;
  float armpitY = 0, shoulderY = 0, neckBaseY = 0, chinY = 0;
  float shoulderX = 0, hipJointX = 0, kneeX = 0, ankleX = 0;
  float armAngle = 0; // radians below horizontal
};

Layout makeLayout(const MannequinParams& p) {
  Layout l;
  l.height = p.height;
  l.s = p.height / 1.70f;
  l.shoulderY = 0.805f * p.height;
  l.hipJointY = p.legLength;
  float torso = l.shoulderY - l.hipJointY;
  l.ankleY = 0.045f * p.height;
  l.kneeY = l.ankleY + 0.5f * (l.hipJointY - l.ankleY) + 0.01f * l.s;
  l.crotchY = l.hipJointY - 0.085f * l.s;
  l.hipY = l.hipJointY - 0.015f * l.s;
  l.waistY = l.hipJointY + 0.42f * torso;
  l.bustY = l.hipJointY + 0.72f * torso;
  l.armpitY = l.shoulderY - 0.075f * l.s;
  l.neckBaseY = l.shoulderY + 0.065f * l.s;
  l.chinY = p.height - 0.225f * l.s;
  l.shoulderX = 0.5f * p.shoulderWidth;
  l.hipJointX = 0.092f * p.hips;
  l.kneeX = l.hipJointX + 0.008f * l.s;
  l.ankleX = l.hipJointX + 0.012f * l.s;
  float degrees = p.armAngleDegrees;
  if (p.pose == MannequinPose::APose && degrees == 0.0f)
    degrees = 45.0f;
  l.armAngle = degrees * kPi / 180.0f;
  return l;
}

// Half width and half depth of an ellipse of perimeter `girth` and width/depth ratio `aspect`
// (Ramanujan's first approximation of the perimeter).
std::pair<float, float> ellipseForGirth(float girth, float aspect) {
  float unit = kPi * (3.0f * (aspect + 1.0f) - std::sqrt((3.0f * aspect + 1.0f) * (aspect + 3.0f)));
  float b = girth / unit;
  return {aspect * b, b};
}

// Torso scale factors found by calibration: hips, waist, bust sections.
using GirthScales = std::array<float, 3>;

class BodyBuilder {
public:
  BodyBuilder(const MannequinParams& params, const Layout& layout)
      : p_(params), l_(layout), s_(layout.s) {}

  MannequinField build(const GirthScales& scales);
  std::vector<Joint> joints() const;

private:
  void addLoft(const GirthScales& scales);
  void addHead();
  void addArm();
  void addLeg();

  MannequinPrimitive& add(MannequinPrimitive primitive, float blend, float pairBlend = 0.0f) {
    primitive.blend = blend;
    primitive.pairBlend = pairBlend;
    primitive.arm = addingArm_;
    finishPrimitive(primitive, field_.loft);
    field_.primitives.push_back(primitive);
    return field_.primitives.back();
  }
  // A left-side shape followed by its mirror image, blended with each other by `pairBlend`.
  void addPair(MannequinPrimitive left, float blend, float pairBlend = 0.0f) {
    MannequinPrimitive placed = add(left, blend, pairBlend > 0.0f ? pairBlend : 1e-6f);
    MannequinPrimitive mirrored = mirrorPrimitive(placed);
    field_.primitives.push_back(mirrored);
  }
  static MannequinPrimitive ellipsoid(glm::vec3 centre, glm::vec3 radii,
                                      glm::mat3 toLocal = glm::mat3(1.0f)) {
    MannequinPrimitive e;
    e.shape = MannequinShape::Ellipsoid;
    e.centre = centre;
    e.size = radii;
    e.toLocal = toLocal;
    return e;
  }
  static MannequinPrimitive cone(glm::vec3 a, float ra, glm::vec3 b, float rb) {
    MannequinPrimitive c;
    c.shape = MannequinShape::RoundCone;
    c.centre = a;
    c.radius = ra;
    c.end = b;
    c.endRadius = rb;
    return c;
  }
  static MannequinPrimitive roundBox(glm::vec3 centre, glm::vec3 halfExtent, float rounding,
                                     glm::mat3 toLocal = glm::mat3(1.0f)) {
    MannequinPrimitive b;
    b.shape = MannequinShape::RoundBox;
    b.centre = centre;
    b.size = halfExtent;
    b.radius = rounding;
    b.toLocal = toLocal;
    return b;
  }

  // The left arm is laid out in the T-pose along +x and turned down about the shoulder joint.
  glm::vec3 shoulderJoint() const { return {l_.shoulderX, l_.shoulderY, -0.02f * s_}; }
  glm::vec3 armPoint(glm::vec3 tPose) const {
    glm::vec3 j = shoulderJoint(), d = tPose - j;
    float c = std::cos(l_.armAngle), sn = std::sin(l_.armAngle);
    return j + glm::vec3(c * d.x + sn * d.y, -sn * d.x + c * d.y, d.z);
  }
  glm::mat3 armToLocal() const { // inverse of the arm's rotation
    float c = std::cos(l_.armAngle), sn = std::sin(l_.armAngle);
    return glm::mat3(glm::vec3(c, sn, 0.0f), glm::vec3(-sn, c, 0.0f), glm::vec3(0, 0, 1));
  }
  float upperArm() const { return 0.42f * p_.armLength; }
  float forearm() const { return 0.33f * p_.armLength; }
  float hand() const { return 0.25f * p_.armLength; }

  MannequinParams p_;
  Layout l_;
  float s_;
  bool addingArm_ = false;
  MannequinField field_;
};

void BodyBuilder::addLoft(const GirthScales& scales) {
  float femininity = p_.bustProminence;
  auto [hipA, hipB] = ellipseForGirth(p_.hips * scales[0], 1.4f + 0.25f * femininity);
  auto [waistA, waistB] = ellipseForGirth(p_.waist * scales[1], 1.3f + 0.08f * femininity);
  auto [bustA, bustB] = ellipseForGirth(p_.bust * scales[2], 1.4f);
  float zc = -0.015f * s_;
  std::vector<LoftStation>& loft = field_.loft;
  // The chest under the arms: as wide as the ribs, or for broad shoulders a V to them.
  float chestA = std::max(1.02f * bustA, l_.shoulderX - (0.02f + 0.02f * femininity) * s_);
  float highHip = 0.5f;
  loft = {
      {l_.crotchY - 0.01f * s_, 0.2f * hipA, 0.2f * hipB, 0.2f * hipB, zc},
      {l_.crotchY + 0.01f * s_, 0.62f * hipA, 0.55f * hipB, 0.6f * hipB, zc},
      {l_.crotchY + 0.035f * s_, 0.9f * hipA, 0.8f * hipB, 0.9f * hipB, zc},
      {l_.hipY, hipA, 0.92f * hipB, 1.05f * hipB, zc},
      {l_.hipY + highHip * (l_.waistY - l_.hipY), waistA + 0.6f * (hipA - waistA),
       waistB + 0.5f * (0.95f * hipB - waistB), waistB + 0.5f * (hipB - waistB), 0.5f * zc},
      {l_.waistY, waistA, 1.08f * waistB, 0.92f * waistB, 0.005f * s_},
      {l_.bustY, bustA, bustB, bustB, 0.005f * s_},
      {l_.armpitY, chestA, 0.95f * bustB, bustB, -0.008f * s_},
      {l_.shoulderY, 0.85f * chestA, 0.078f * s_, 0.085f * s_, -0.02f * s_},
      {l_.shoulderY + 0.045f * s_, 0.1f * s_, 0.06f * s_, 0.068f * s_, -0.025f * s_},
      {l_.neckBaseY + 0.02f * s_, 0.05f * s_, 0.05f * s_, 0.05f * s_, -0.025f * s_},
  };
  MannequinPrimitive torso;
  torso.shape = MannequinShape::Loft;
  add(torso, 0.0f);

  // Bust: breasts for a prominent bust, flatter pectorals towards 0.
  float protrusion = (0.01f + 0.036f * femininity) * s_;
  glm::vec3 breastRadii = glm::vec3(0.08f - 0.01f * femininity, 0.055f + 0.013f * femininity,
                                    0.035f + 0.025f * femininity) *
                          s_;
  glm::vec3 breast{0.42f * bustA + 0.01f * s_, l_.bustY + (0.03f - 0.035f * femininity) * s_,
                   bustB + protrusion - breastRadii.z};
  addPair(ellipsoid(breast, breastRadii), 0.09f * s_, 0.04f * s_);

  // Buttocks.
  glm::vec3 gluteRadii = glm::vec3(0.08f + 0.005f * femininity, 0.1f, 0.075f) * s_;
  glm::vec3 glute{0.4f * hipA, l_.hipY - 0.01f * s_,
                  zc - 1.05f * hipB - (0.005f + 0.01f * femininity) * s_ + gluteRadii.z};
  addPair(ellipsoid(glute, gluteRadii), 0.09f * s_, 0.04f * s_);

  // Trapezius and collarbone line from the neck to each shoulder.
  addPair(cone({0.035f * s_, l_.neckBaseY - 0.01f * s_, -0.03f * s_}, 0.035f * s_,
               {l_.shoulderX - 0.02f * s_, l_.shoulderY + 0.015f * s_, -0.02f * s_}, 0.04f * s_),
          0.065f * s_, 0.03f * s_);
}

void BodyBuilder::addHead() {
  float neckR = (0.058f + 0.01f * (1.0f - p_.bustProminence)) * s_;
  add(cone({0, l_.neckBaseY - 0.04f * s_, -0.025f * s_}, neckR,
           {0, l_.chinY + 0.04f * s_, -0.015f * s_}, 0.95f * neckR),
      0.04f * s_);
  float top = l_.height;
  glm::vec3 craniumRadii = glm::vec3(0.077f, 0.105f, 0.1f) * s_;
  add(ellipsoid({0, top - craniumRadii.y, -0.005f * s_}, craniumRadii), 0.03f * s_);
  add(ellipsoid({0, top - 0.155f * s_, 0.02f * s_}, glm::vec3(0.062f, 0.068f, 0.074f) * s_),
      0.04f * s_);
  add(ellipsoid({0, top - 0.125f * s_, 0.094f * s_}, glm::vec3(0.012f, 0.024f, 0.016f) * s_),
      0.012f * s_);
  add(ellipsoid({0, l_.chinY + 0.022f * s_, 0.06f * s_}, glm::vec3(0.03f, 0.02f, 0.018f) * s_),
      0.03f * s_);
  // Jaw and cheekbones widen the lower face; a brow ridge overhangs the eyes.
  float jaw = 0.026f + 0.006f * (1.0f - p_.bustProminence);
  addPair(ellipsoid({0.034f * s_, l_.chinY + 0.045f * s_, 0.022f * s_},
                    glm::vec3(jaw, 0.03f, 0.042f) * s_),
          0.03f * s_, 0.03f * s_);
  addPair(
      ellipsoid({0.04f * s_, top - 0.13f * s_, 0.055f * s_}, glm::vec3(0.025f, 0.02f, 0.028f) * s_),
      0.03f * s_, 0.03f * s_);
  add(ellipsoid({0, top - 0.088f * s_, 0.07f * s_}, glm::vec3(0.058f, 0.022f, 0.028f) * s_),
      0.03f * s_);
  addPair(ellipsoid({0.074f * s_, top - 0.115f * s_, -0.01f * s_},
                    glm::vec3(0.012f, 0.03f, 0.02f) * s_),
          0.012f * s_);
}

void BodyBuilder::addArm() {
  addingArm_ = true;
  float m = s_ * (0.7f + 0.15f * p_.bust / 0.92f + 0.15f * p_.shoulderWidth / 0.40f);
  glm::vec3 j = shoulderJoint();
  glm::vec3 elbow = j + glm::vec3(upperArm(), 0, 0), wrist = elbow + glm::vec3(forearm(), 0, 0);
  float hand = this->hand() / (0.185f * s_); // hand parts are drawn for a 0.185 m hand
  glm::mat3 toLocal = armToLocal();
  auto at = [&](glm::vec3 tPose) { return armPoint(tPose); };

  addPair(ellipsoid(at(j + glm::vec3(0.015f, 0.005f, 0) * s_), glm::vec3(0.058f, 0.05f, 0.052f) * m,
                    toLocal),
          0.035f * s_);
  addPair(cone(at(j), 0.046f * m, at(elbow), 0.034f * m), 0.03f * s_);
  addPair(ellipsoid(at(j + glm::vec3(0.5f * upperArm(), -0.004f * s_, 0.004f * s_)),
                    glm::vec3(0.3f * upperArm(), 0.04f * m, 0.042f * m), toLocal),
          0.03f * s_);
  addPair(cone(at(elbow), 0.035f * m, at(wrist), 0.024f * m), 0.025f * s_);
  addPair(ellipsoid(at(elbow + glm::vec3(0.3f * forearm(), 0, 0)),
                    glm::vec3(0.33f * forearm(), 0.034f * m, 0.04f * m), toLocal),
          0.03f * s_);
  // Mitten hand, palm down: palm, fingers, thumb towards +z.
  float hs = s_ * hand;
  addPair(roundBox(at(wrist + glm::vec3(0.045f, -0.003f, 0) * hs),
                   glm::vec3(0.045f, 0.015f, 0.04f) * hs, 0.013f * hs, toLocal),
          0.02f * s_);
  // Four fingers side by side, index (towards the thumb, +z) to little finger.
  const float fingerLength[4] = {0.075f, 0.085f, 0.08f, 0.065f};
  for (int finger = 0; finger < 4; ++finger) {
    float z = (0.0255f - 0.017f * float(finger)) * hs;
    addPair(
        cone(at(wrist + glm::vec3(0.085f * hs, -0.004f * hs, z)), 0.0105f * hs,
             at(wrist + glm::vec3((0.085f + fingerLength[finger]) * hs, -0.006f * hs, z * 1.05f)),
             0.0085f * hs),
        0.012f * s_);
  }
  addPair(cone(at(wrist + glm::vec3(0.022f, -0.008f, 0.028f) * hs), 0.016f * hs,
               at(wrist + glm::vec3(0.075f, -0.016f, 0.06f) * hs), 0.011f * hs),
          0.015f * s_);
  addingArm_ = false;
}

void BodyBuilder::addLeg() {
  float thighR = 0.086f * s_ * std::sqrt(p_.hips / 0.98f);
  glm::vec3 hip{l_.hipJointX, l_.hipJointY, 0};
  glm::vec3 knee{l_.kneeX, l_.kneeY, 0.005f * s_};
  glm::vec3 ankle{l_.ankleX, l_.ankleY, -0.01f * s_};
  float kneeR = 0.05f * s_;
  addPair(cone(hip + glm::vec3(-0.004f, -0.045f, -0.005f) * s_, thighR,
               knee + glm::vec3(0, 0.03f * s_, 0), kneeR),
          0.05f * s_, 0.012f * s_);
  addPair(ellipsoid(knee, glm::vec3(0.043f, 0.052f, 0.048f) * s_), 0.03f * s_);
  addPair(cone(knee, 0.045f * s_, ankle, 0.029f * s_), 0.03f * s_);
  addPair(ellipsoid(knee + glm::vec3(0.002f, -0.12f, -0.02f) * s_,
                    glm::vec3(0.043f, 0.1f, 0.045f) * s_),
          0.04f * s_);
  addPair(ellipsoid(ankle, glm::vec3(0.034f, 0.03f, 0.032f) * s_), 0.025f * s_);
  // Foot, flattened on the floor by the field's clip at y = 0.
  float footLength = 0.152f * l_.height;
  float f = footLength / (0.26f * s_); // the parts are drawn for a 0.26 m foot
  float fs = s_ * f;
  glm::vec3 heel{l_.ankleX, 0, ankle.z - 0.035f * fs};
  addPair(ellipsoid(heel + glm::vec3(0, 0.038f, 0) * s_, glm::vec3(0.033f, 0.04f, 0.045f) * s_),
          0.03f * s_);
  addPair(ellipsoid(heel + glm::vec3(0.004f, 0.022f, 0.1f) * fs,
                    glm::vec3(0.044f, 0.032f, 0.115f) * fs),
          0.035f * s_);
  addPair(cone(ankle + glm::vec3(0, -0.005f, 0.01f) * s_, 0.034f * s_,
               heel + glm::vec3(0.006f * fs, 0.024f * s_, 0.16f * fs), 0.024f * s_),
          0.03f * s_);
  addPair(
      ellipsoid(heel + glm::vec3(0.008f, 0.018f, 0.2f) * fs, glm::vec3(0.044f, 0.021f, 0.04f) * fs),
      0.025f * s_);
}

MannequinField BodyBuilder::build(const GirthScales& scales) {
  field_ = MannequinField();
  addLoft(scales);
  addLeg();
  addHead();
  addArm();
  field_.finish();
  return field_;
}

std::vector<Joint> BodyBuilder::joints() const {
  glm::vec3 j = shoulderJoint();
  glm::vec3 elbow = armPoint(j + glm::vec3(upperArm(), 0, 0));
  glm::vec3 wrist = armPoint(j + glm::vec3(upperArm() + forearm(), 0, 0));
  glm::vec3 hip{l_.hipJointX, l_.hipJointY, 0};
  glm::vec3 knee{l_.kneeX, l_.kneeY, 0.005f * s_};
  glm::vec3 ankle{l_.ankleX, l_.ankleY, -0.01f * s_};
  auto mirror = [](glm::vec3 v) { return glm::vec3(-v.x, v.y, v.z); };
  std::vector<Joint> joints = {
      {"pelvis", {0, l_.hipJointY + 0.03f * s_, -0.01f * s_}, -1},
      {"spine", {0, l_.waistY, -0.02f * s_}, 0},
      {"chest", {0, l_.bustY + 0.03f * s_, -0.02f * s_}, 1},
      {"neck", {0, l_.neckBaseY, -0.025f * s_}, 2},
      {"head", {0, l_.chinY + 0.045f * s_, -0.01f * s_}, 3},
      {"shoulder.L", j, 2},
      {"shoulder.R", mirror(j), 2},
      {"elbow.L", elbow, 5},
      {"elbow.R", mirror(elbow), 6},
      {"wrist.L", wrist, 7},
      {"wrist.R", mirror(wrist), 8},
      {"hip.L", hip, 0},
      {"hip.R", mirror(hip), 0},
      {"knee.L", knee, 11},
      {"knee.R", mirror(knee), 12},
      {"ankle.L", ankle, 13},
      {"ankle.R", mirror(ankle), 14},
  };
  return joints;
}

// Girth of the body's horizontal section at height y, arms left out: rays from the midline
// march inwards from outside (by the distance estimate) to the outermost surface crossing.
float measureGirth(const MannequinField& field, float y) {
  Bounds slab;
  slab.extend({-2.0f, y - 0.01f, -2.0f});
  slab.extend({2.0f, y + 0.01f, 2.0f});
  std::vector<uint32_t> parts;
  field.gatherParts(slab, parts);
  std::erase_if(parts, [&](uint32_t i) { return field.primitives[i].arm; });
  constexpr int kRays = 180;
  constexpr float kStart = 0.8f;
  std::vector<glm::vec2> boundary;
  for (int r = 0; r < kRays; ++r) {
    float angle = 2.0f * kPi * float(r) / kRays;
    glm::vec3 dir{std::cos(angle), 0.0f, std::sin(angle)};
    glm::vec3 origin{0.0f, y, 0.0f};
    float outer = kStart, t = kStart;
    float f = field.evaluate(origin + dir * t, parts);
    while (f > 0.0f && t > 0.0f) {
      outer = t;
      t -= std::max(0.8f * f, 0.0005f);
      f = field.evaluate(origin + dir * std::max(t, 0.0f), parts);
    }
    if (f > 0.0f)
      continue; // the ray missed the body
    float inner = std::max(t, 0.0f);
    for (int i = 0; i < 20; ++i) {
      float mid = 0.5f * (inner + outer);
      (field.evaluate(origin + dir * mid, parts) < 0.0f ? inner : outer) = mid;
    }
    boundary.push_back({dir.x * inner, dir.z * inner});
  }
  return closedPerimeter(convexHull(std::move(boundary)));
}

MannequinField calibratedField(const MannequinParams& params, const Layout& layout) {
  BodyBuilder builder(params, layout);
  const std::array<float, 3> targets = {params.hips, params.waist, params.bust};
  const std::array<float, 3> heights = {layout.hipY, layout.waistY, layout.bustY};
  GirthScales scales = {1.0f, 1.0f, 1.0f};
  // Each section's girth is nearly proportional to its scale, plus what the blended parts
  // nearby add, so the fixed-point update converges by a factor of ~5 per round.
  for (int round = 0; round < 8; ++round) {
    MannequinField field = builder.build(scales);
    float worst = 0.0f;
    for (size_t i = 0; i < 3; ++i) {
      float ratio = targets[i] / measureGirth(field, heights[i]);
      worst = std::max(worst, std::abs(ratio - 1.0f));
      scales[i] *= std::clamp(ratio, 0.7f, 1.4f);
    }
    if (worst < 0.001f)
      return field;
  }
  return builder.build(scales);
}

} // namespace

MannequinLandmarks mannequinLandmarks(const MannequinParams& params) {
  validate(params);
  Layout layout = makeLayout(params);
  return {layout.bustY, layout.waistY, layout.hipY, layout.crotchY};
}

MannequinParams mannequinPreset(const std::string& name) {
  MannequinParams p;
  if (name == "female") {
    p.height = 1.65f;
    p.shoulderWidth = 0.36f;
    p.bust = 0.90f;
    p.waist = 0.72f;
    p.hips = 0.98f;
    p.armLength = 0.71f;
    p.legLength = 0.84f;
    p.bustProminence = 1.0f;
  } else if (name == "male") {
    p.height = 1.78f;
    p.shoulderWidth = 0.44f;
    p.bust = 1.00f;
    p.waist = 0.85f;
    p.hips = 0.98f;
    p.armLength = 0.78f;
    p.legLength = 0.90f;
    p.bustProminence = 0.0f;
  } else {
    throw InputError("mannequin: preset \"" + name + "\" is unknown; use \"female\" or \"male\"");
  }
  return p;
}

Body buildMannequin(const MannequinParams& params) {
  validate(params);
  Layout layout = makeLayout(params);
  MannequinField field = calibratedField(params, layout);

  // Node grid: symmetric about x = 0 so both sides sample alike, and with y = 0 half-way between
  // two rows of nodes so no sample sits on the floor plane.
  const float h = params.meshResolution;
  Bounds bounds = field.bounds();
  GridSpec grid;
  grid.voxel = h;
  float halfX = std::max(-bounds.min.x, bounds.max.x) + 2.0f * h;
  int halfCount = int(std::ceil(halfX / h));
  grid.origin = {-float(halfCount) * h, -2.5f * h, bounds.min.z - 2.0f * h};
  grid.dims = {2 * halfCount + 1, int(std::ceil((bounds.max.y + 2.0f * h - grid.origin.y) / h)) + 1,
               int(std::ceil((bounds.max.z + 2.0f * h - grid.origin.z) / h)) + 1};

  Body body;
  body.name = "mannequin";
  ImplicitMeshOptions options;
  // The blend and the distance estimates steepen the field a little beyond 1; 2 leaves room.
  options.lipschitz = 2.0f;
  body.mesh = meshImplicit(field, grid, options);
  body.joints = BodyBuilder(params, layout).joints();
  return body;
}

} // namespace gs
