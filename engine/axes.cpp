// Body and arm axes of "Garment Design System Based on Body Model" (the profile method): fitted
// from a skeleton through a joint-name table, or estimated from the mesh of a T-posed body.
// engine/axes.h states the rules; this file implements them.
#include "axes.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <glm/geometric.hpp>

#include "error.h"

namespace gs {

namespace {

constexpr float kPi = 3.14159265358979f;

enum Role { kPelvis, kLegL, kLegR, kShoulderL, kShoulderR, kElbowL, kElbowR, kWristL, kWristR };
constexpr int kRoles = 9;

struct NameSet {
  const char* label;
  std::array<const char*, kRoles> names;
};

// The documented joint-name table (engine/axes.h), one row per naming convention.
constexpr NameSet kNameSets[] = {
    {"mannequin names",
     {"pelvis", "hip.L", "hip.R", "shoulder.L", "shoulder.R", "elbow.L", "elbow.R", "wrist.L",
      "wrist.R"}},
    {"MakeHuman names",
     {"root", "upperleg01.L", "upperleg01.R", "upperarm01.L", "upperarm01.R", "lowerarm01.L",
      "lowerarm01.R", "wrist.L", "wrist.R"}},
    {"Mixamo names",
     {"Hips", "LeftUpLeg", "RightUpLeg", "LeftArm", "RightArm", "LeftForeArm", "RightForeArm",
      "LeftHand", "RightHand"}},
    {"VRM humanoid names",
     {"hips", "leftUpperLeg", "rightUpperLeg", "leftUpperArm", "rightUpperArm", "leftLowerArm",
      "rightLowerArm", "leftHand", "rightHand"}},
    {"VRoid names",
     {"J_Bip_C_Hips", "J_Bip_L_UpperLeg", "J_Bip_R_UpperLeg", "J_Bip_L_UpperArm",
      "J_Bip_R_UpperArm", "J_Bip_L_LowerArm", "J_Bip_R_LowerArm", "J_Bip_L_Hand", "J_Bip_R_Hand"}},
};

std::string lower(std::string s) {
  for (char& c : s)
    c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A joint's name as the table matches it: lower case, without any "prefix:".
std::string matchName(const std::string& name) {
  size_t colon = name.rfind(':');
  return lower(colon == std::string::npos ? name : name.substr(colon + 1));
}

struct SkeletonRoles {
  std::array<const Joint*, kRoles> joint{};
  const char* label = nullptr;
  int found = 0;
};

// The naming convention matching the most roles, and its joints.
SkeletonRoles findRoles(const Body& body) {
  SkeletonRoles best;
  for (const NameSet& set : kNameSets) {
    SkeletonRoles roles;
    roles.label = set.label;
    for (int r = 0; r < kRoles; ++r)
      for (const Joint& joint : body.joints)
        if (!roles.joint[r] && matchName(joint.name) == lower(set.names[r])) {
          roles.joint[r] = &joint;
          ++roles.found;
        }
    if (roles.found > best.found)
      best = roles;
  }
  return best;
}

std::string degrees(float v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", double(v));
  return text;
}

void checkTPose(const Axis& arm, const char* side, const std::string& source) {
  float angle = degreesFromHorizontal(arm);
  if (!(angle <= kMaxArmDegrees))
    throw InputError(source + ": the " + side + " arm is " + degrees(angle) +
                     " degrees from horizontal; profile garments need a T-pose (at most " +
                     degrees(kMaxArmDegrees) + " degrees)");
}

// Lowest y at which the vertical line through (x, z) enters the mesh from below, or NaN.
float lowestHitAbove(const TriangleMesh& mesh, float x, float z) {
  float best = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    glm::vec3 a = mesh.positions[mesh.indices[i]];
    glm::vec3 b = mesh.positions[mesh.indices[i + 1]];
    glm::vec3 c = mesh.positions[mesh.indices[i + 2]];
    // Barycentric coordinates of (x, z) in the triangle's xz projection.
    float d = (b.x - a.x) * (c.z - a.z) - (c.x - a.x) * (b.z - a.z);
    if (std::abs(d) < 1e-12f)
      continue;
    float u = ((x - a.x) * (c.z - a.z) - (c.x - a.x) * (z - a.z)) / d;
    float v = ((b.x - a.x) * (z - a.z) - (x - a.x) * (b.z - a.z)) / d;
    if (u < 0.0f || v < 0.0f || u + v > 1.0f)
      continue;
    float y = a.y + u * (b.y - a.y) + v * (c.y - a.y);
    if (!(y >= best))
      best = y;
  }
  return best;
}

// Hip line from the mesh: 4% of the height above the crotch (the first surface above the body
// axis's foot, once past the soles' level); 50% of the height when the ray finds none.
float hipTFromMesh(const TriangleMesh& mesh, const Axis& body) {
  float height = body.end.y - body.start.y;
  float crotch = lowestHitAbove(mesh, body.start.x, body.start.z);
  if (!std::isfinite(crotch) || crotch < body.start.y + 0.2f * height ||
      crotch > body.start.y + 0.7f * height)
    return 0.5f;
  return std::clamp((crotch + 0.04f * height - body.start.y) / height, 0.2f, 0.8f);
}

// The hand tip: the vertex farthest along elbow->wrist among those beyond the wrist within
// `radius` of that line; the wrist itself when none.
glm::vec3 handTip(const TriangleMesh& mesh, glm::vec3 elbow, glm::vec3 wrist, float radius) {
  glm::vec3 dir = wrist - elbow;
  float len = glm::length(dir);
  if (!(len > 0.0f))
    return wrist;
  dir /= len;
  float far = 0.0f;
  for (glm::vec3 p : mesh.positions) {
    glm::vec3 q = p - wrist;
    float along = glm::dot(q, dir);
    if (along <= far)
      continue;
    if (glm::length(q - along * dir) <= radius)
      far = along;
  }
  return wrist + far * dir;
}

// Arm from the mesh of a T-posed body (engine/axes.h). side = +1 for +X, -1 for -X.
std::optional<Axis> armFromMesh(const TriangleMesh& mesh, const Bounds& bounds, float bodyX,
                                float side) {
  float height = bounds.extent().y;
  float bin = 0.01f * height;
  float minY = bounds.min.y + 0.5f * height;
  float outer = side > 0 ? bounds.max.x : -bounds.min.x; // distance outwards, in side's frame
  int bins = int(std::ceil((outer - side * bodyX) / bin)) + 1;
  if (bins < 2)
    return std::nullopt;
  struct Slab {
    float yMin = std::numeric_limits<float>::max(), yMax = -std::numeric_limits<float>::max();
    float zMin = std::numeric_limits<float>::max(), zMax = -std::numeric_limits<float>::max();
    bool empty() const { return yMin > yMax; }
  };
  std::vector<Slab> slabs(static_cast<size_t>(bins)); // slab 0 is outermost
  for (glm::vec3 p : mesh.positions) {
    if (p.y < minY)
      continue;
    float out = side * p.x;
    int b = int((outer - out) / bin);
    if (b < 0 || b >= bins)
      continue;
    Slab& s = slabs[size_t(b)];
    s.yMin = std::min(s.yMin, p.y);
    s.yMax = std::max(s.yMax, p.y);
    s.zMin = std::min(s.zMin, p.z);
    s.zMax = std::max(s.zMax, p.z);
  }
  int armpit = -1;
  for (int b = 0; b < bins; ++b) {
    const Slab& s = slabs[size_t(b)];
    if (!s.empty() && s.yMax - s.yMin >= 0.25f * height) {
      armpit = b;
      break;
    }
  }
  if (armpit < 0)
    return std::nullopt;
  // Least-squares lines y(x), z(x) through the arm slabs' centres.
  double n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, thickness = 0;
  for (int b = 0; b < armpit; ++b) {
    const Slab& s = slabs[size_t(b)];
    if (s.empty())
      continue;
    double x = double(side) * (double(outer) - (b + 0.5) * double(bin));
    double y = 0.5 * double(s.yMin + s.yMax), z = 0.5 * double(s.zMin + s.zMax);
    n += 1;
    sx += x;
    sy += y;
    sz += z;
    sxx += x * x;
    sxy += x * y;
    sxz += x * z;
    thickness += double(s.yMax - s.yMin);
  }
  float armLength = float(armpit) * bin;
  if (n < 3 || armLength < 0.15f * height)
    return std::nullopt;
  double den = n * sxx - sx * sx;
  if (std::abs(den) < 1e-12)
    return std::nullopt;
  double ky = (n * sxy - sx * sy) / den, kz = (n * sxz - sx * sz) / den;
  double cy = (sy - ky * sx) / n, cz = (sz - kz * sx) / n;
  auto onLine = [&](double x) {
    return glm::vec3(float(x), float(cy + ky * x), float(cz + kz * x));
  };
  double tipX = double(side) * double(outer);
  double armpitX = double(side) * (double(outer) - double(armpit) * double(bin));
  double shoulderX = armpitX - double(side) * 0.5 * (thickness / n);
  return Axis{onLine(shoulderX), onLine(tipX)};
}

} // namespace

float Axis::length() const {
  return glm::length(end - start);
}

float Axis::project(glm::vec3 p) const {
  glm::vec3 d = end - start;
  float l2 = glm::dot(d, d);
  return l2 > 0.0f ? glm::dot(p - start, d) / l2 : 0.0f;
}

float degreesFromHorizontal(const Axis& axis) {
  glm::vec3 d = axis.end - axis.start;
  float horizontal = std::sqrt(d.x * d.x + d.z * d.z);
  return std::atan2(std::abs(d.y), horizontal) * 180.0f / kPi;
}

BodyAxes fitAxes(const Body& body, const std::string& source) {
  if (body.mesh.indices.empty() || body.mesh.positions.empty())
    throw InputError(source + ": the body has no triangles");
  Bounds bounds = computeBounds(body.mesh);
  float height = bounds.extent().y;
  if (!(height > 0.0f))
    throw InputError(source + ": the body has no height");
  BodyAxes axes;
  SkeletonRoles roles = findRoles(body);
  auto at = [&](Role r) { return roles.joint[r]->position; };
  bool armJoints = roles.found > 0;
  for (Role r : {kShoulderL, kShoulderR, kElbowL, kElbowR, kWristL, kWristR})
    armJoints = armJoints && roles.joint[r];

  if (armJoints) {
    glm::vec3 centre =
        roles.joint[kPelvis] ? at(kPelvis) : 0.5f * (at(kShoulderL) + at(kShoulderR));
    axes.body = {{centre.x, bounds.min.y, centre.z}, {centre.x, bounds.max.y, centre.z}};
    axes.source = std::string("skeleton (") + roles.label + ")";
    // Which table side is +X is decided by position: arm 0 is the one on the +X side.
    bool swap = at(kShoulderL).x < at(kShoulderR).x;
    Role shoulder[2] = {kShoulderL, kShoulderR}, elbow[2] = {kElbowL, kElbowR},
         wrist[2] = {kWristL, kWristR};
    for (int a = 0; a < 2; ++a) {
      int s = swap ? 1 - a : a;
      Axis arm{at(shoulder[s]), at(wrist[s])};
      checkTPose(arm, a == 0 ? "left" : "right", source);
      arm.end = handTip(body.mesh, at(elbow[s]), at(wrist[s]), 0.1f * height);
      axes.arms[a] = arm;
    }
    if (roles.joint[kLegL] && roles.joint[kLegR]) {
      float hipY = 0.5f * (at(kLegL).y + at(kLegR).y);
      axes.hipT = std::clamp((hipY - bounds.min.y) / height, 0.05f, 0.95f);
    } else {
      axes.hipT = hipTFromMesh(body.mesh, axes.body);
    }
    return axes;
  }

  // No usable skeleton: the T-posed mesh. The thighs' band is below any T-posed hand.
  Bounds thighs;
  for (glm::vec3 p : body.mesh.positions)
    if (p.y >= bounds.min.y + 0.25f * height && p.y <= bounds.min.y + 0.45f * height)
      thighs.extend(p);
  glm::vec3 centre = thighs.empty() ? bounds.centre() : thighs.centre();
  axes.body = {{centre.x, bounds.min.y, centre.z}, {centre.x, bounds.max.y, centre.z}};
  axes.source = roles.found ? "mesh (the skeleton lacks shoulder, elbow or wrist joints)" : "mesh";
  std::optional<Axis> left = armFromMesh(body.mesh, bounds, centre.x, 1.0f);
  std::optional<Axis> right = armFromMesh(body.mesh, bounds, centre.x, -1.0f);
  if (left && right) {
    checkTPose(*left, "left", source);
    checkTPose(*right, "right", source);
    axes.arms[0] = left;
    axes.arms[1] = right;
  } else {
    axes.source += "; no arms found";
  }
  axes.hipT = hipTFromMesh(body.mesh, axes.body);
  return axes;
}

void validateAxes(const BodyAxes& axes, const std::string& where) {
  auto finite = [](glm::vec3 v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  };
  auto check = [&](const Axis& axis, const std::string& name) {
    if (!finite(axis.start) || !finite(axis.end))
      throw InputError(where + name + " axis has a non-finite end");
    if (!(axis.length() > 1e-3f))
      throw InputError(where + name + " axis is shorter than 1 mm");
  };
  check(axes.body, "body");
  if (!(axes.body.end.y > axes.body.start.y) || degreesFromHorizontal(axes.body) < 70.0f)
    throw InputError(where + "body axis must run upwards from the soles to the head (it is " +
                     degrees(degreesFromHorizontal(axes.body)) + " degrees from horizontal)");
  const char* names[2] = {"left", "right"};
  for (int a = 0; a < 2; ++a)
    if (axes.arms[a]) {
      check(*axes.arms[a], std::string(names[a]) + " arm");
      checkTPose(*axes.arms[a], names[a],
                 where.empty() ? "axes" : where.substr(0, where.size() - 2));
    }
  if (axes.arms[0].has_value() != axes.arms[1].has_value())
    throw InputError(where + "give both arm axes or neither");
  if (!(axes.hipT > 0.0f && axes.hipT < 1.0f))
    throw InputError(where + "hip_t = " + degrees(axes.hipT) + " is outside (0, 1)");
}

std::string describeAxes(const BodyAxes& axes) {
  char text[512];
  auto line = [&](const char* name, const Axis& a) {
    std::snprintf(text, sizeof text,
                  "%-10s (%.3f, %.3f, %.3f) to (%.3f, %.3f, %.3f) m, length %.3f m, %.1f degrees "
                  "from horizontal\n",
                  name, double(a.start.x), double(a.start.y), double(a.start.z), double(a.end.x),
                  double(a.end.y), double(a.end.z), double(a.length()),
                  double(degreesFromHorizontal(a)));
    return std::string(text);
  };
  std::string out = "axes from " + axes.source + "\n";
  out += line("body", axes.body);
  if (axes.arms[0])
    out += line("left arm", *axes.arms[0]);
  if (axes.arms[1])
    out += line("right arm", *axes.arms[1]);
  if (!axes.hasArms())
    out += "no arm axes\n";
  std::snprintf(text, sizeof text, "hip line t = %.3f (y = %.3f m)", double(axes.hipT),
                double(axes.body.at(axes.hipT).y));
  return out + text;
}

} // namespace gs
