// Design files of the profile method ("Garment Design System Based on Body Model"): garments as
// (t, d) strokes along the body's axes. JSON reading and validation; docs/design-format.md is the
// format's reference.
#include "design.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "error.h"
#include "file_util.h"
#include "json_input.h"

namespace gs {

using json = json_input::Json;
using json_input::checkFields;
using json_input::readNumber;
using json_input::showNumber;
using json_input::typeOf;

namespace {

constexpr const char* kFormat = "garmentsketch-design";
constexpr int kVersion = 1;

// A float limit as written in the source ("0.05", not "0.0500000007").
std::string showLimit(float v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", double(v));
  return buffer;
}

glm::vec3 readPoint3(const json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 3)
    throw InputError(where + " is " + typeOf(value) + ", expected [x, y, z]");
  glm::vec3 p;
  for (int i = 0; i < 3; ++i) {
    double v = readNumber(value[size_t(i)], where + "[" + std::to_string(i) + "]");
    if (!(std::abs(v) <= 100.0))
      throw InputError(where + "[" + std::to_string(i) + "] = " + showNumber(v) +
                       " is outside +-100 m");
    p[i] = float(v);
  }
  return p;
}

Axis readAxis(const json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 2)
    throw InputError(where + " is " + typeOf(value) + ", expected [[x, y, z], [x, y, z]]");
  return Axis{readPoint3(value[0], where + " start"), readPoint3(value[1], where + " end")};
}

BodyAxes readAxes(const json& value, const std::string& source) {
  std::string where = source + ": axes: ";
  if (!value.is_object())
    throw InputError(source + ": axes is " + typeOf(value) + ", expected an object");
  checkFields(value, {"body", "left_arm", "right_arm", "hip_t"}, where);
  BodyAxes axes;
  auto body = value.find("body");
  if (body == value.end())
    throw InputError(where + "missing field \"body\"");
  axes.body = readAxis(*body, where + "body");
  if (auto it = value.find("left_arm"); it != value.end())
    axes.arms[0] = readAxis(*it, where + "left_arm");
  if (auto it = value.find("right_arm"); it != value.end())
    axes.arms[1] = readAxis(*it, where + "right_arm");
  if (auto it = value.find("hip_t"); it != value.end())
    axes.hipT = float(readNumber(*it, where + "hip_t"));
  axes.source = "the design file";
  validateAxes(axes, where);
  return axes;
}

float srgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

glm::vec4 readColor(const json& value, const std::string& where) {
  if (value.is_string()) {
    std::string s = value.get<std::string>();
    unsigned r = 0, g = 0, b = 0;
    int used = 0;
    if (s.size() != 7 || s[0] != '#' ||
        std::sscanf(s.c_str() + 1, "%2x%2x%2x%n", &r, &g, &b, &used) != 3 || used != 6)
      throw InputError(where + " \"" + s + "\" is not a colour \"#rrggbb\"");
    return {srgbToLinear(float(r) / 255.0f), srgbToLinear(float(g) / 255.0f),
            srgbToLinear(float(b) / 255.0f), 1.0f};
  }
  if (!value.is_array() || (value.size() != 3 && value.size() != 4))
    throw InputError(where + " is " + typeOf(value) +
                     ", expected \"#rrggbb\" or [r, g, b] (linear, 0 to 1)");
  glm::vec4 c{1.0f};
  for (size_t i = 0; i < value.size(); ++i) {
    double v = readNumber(value[i], where + "[" + std::to_string(i) + "]");
    if (!(v >= 0.0 && v <= 1.0))
      throw InputError(where + "[" + std::to_string(i) + "] = " + showNumber(v) +
                       " is outside [0, 1]");
    c[int(i)] = float(v);
  }
  return c;
}

Material readMaterial(const json& value, const std::string& where) {
  if (value.is_string()) {
    std::optional<Material> m = materialPreset(value.get<std::string>());
    if (!m)
      throw InputError(where + "unknown material \"" + value.get<std::string>() +
                       "\" (expected cotton, denim, silk, wool or leather)");
    return *m;
  }
  if (!value.is_object())
    throw InputError(where + "material is " + typeOf(value) +
                     ", expected a preset name or {\"preset\": ..., \"color\": ...}");
  checkFields(value, {"preset", "color"}, where + "material: ");
  Material m = *materialPreset("cotton");
  if (auto it = value.find("preset"); it != value.end()) {
    if (!it->is_string())
      throw InputError(where + "material: preset is " + typeOf(*it) + ", expected a string");
    std::optional<Material> p = materialPreset(it->get<std::string>());
    if (!p)
      throw InputError(where + "material: unknown preset \"" + it->get<std::string>() +
                       "\" (expected cotton, denim, silk, wool or leather)");
    m = *p;
  }
  if (auto it = value.find("color"); it != value.end())
    m.baseColor = readColor(*it, where + "material: color");
  return m;
}

std::vector<ProfileStroke> readStrokes(const json& value, const std::string& where) {
  if (!value.is_array())
    throw InputError(where + " is " + typeOf(value) + ", expected an array of strokes");
  if (value.empty())
    throw InputError(where + " has no strokes (leave the axis out instead)");
  if (value.size() > DesignLimits::kMaxStrokesPerAxis)
    throw InputError(where + " has " + std::to_string(value.size()) + " strokes; the limit is " +
                     std::to_string(DesignLimits::kMaxStrokesPerAxis));
  std::vector<ProfileStroke> strokes;
  for (size_t s = 0; s < value.size(); ++s) {
    const json& stroke = value[s];
    std::string label = where + " stroke " + std::to_string(s);
    if (!stroke.is_array())
      throw InputError(label + " is " + typeOf(stroke) + ", expected an array of [t, d] points");
    if (stroke.empty())
      throw InputError(label + " is empty");
    if (stroke.size() == 1)
      throw InputError(label + " has a single point; a stroke needs at least 2");
    if (stroke.size() > DesignLimits::kMaxPointsPerStroke)
      throw InputError(label + " has " + std::to_string(stroke.size()) + " points; the limit is " +
                       std::to_string(DesignLimits::kMaxPointsPerStroke));
    std::vector<ProfilePoint> drawn;
    for (size_t p = 0; p < stroke.size(); ++p) {
      std::string at = label + ", point " + std::to_string(p);
      const json& point = stroke[p];
      if (!point.is_array() || point.size() != 2)
        throw InputError(at + " is " + typeOf(point) + ", expected [t, d]");
      double t = readNumber(point[0], at + ": t");
      double d = readNumber(point[1], at + ": d");
      if (!(t >= 0.0 && t <= 1.0))
        throw InputError(at + ": t = " + showNumber(t) + " is outside [0, 1]");
      if (!(d >= 0.0))
        throw InputError(at + ": d = " + showNumber(d) + " m is negative");
      if (!(d <= double(DesignLimits::kMaxDistance)))
        throw InputError(at + ": d = " + showNumber(d) + " m is above the limit " +
                         showLimit(DesignLimits::kMaxDistance) + " m");
      drawn.push_back({float(t), float(d)});
    }
    strokes.push_back(makeFunctionOfT(drawn, label));
  }
  return strokes;
}

GarmentDesign readGarment(const json& value, size_t index, const std::string& source) {
  std::string label = source + ": garment " + std::to_string(index);
  if (!value.is_object())
    throw InputError(label + " is " + typeOf(value) + ", expected an object");
  GarmentDesign g;
  g.material = *materialPreset("cotton");
  if (auto it = value.find("name"); it != value.end()) {
    if (!it->is_string() || it->get<std::string>().empty())
      throw InputError(label + ": name is " + typeOf(*it) + ", expected a non-empty string");
    g.name = it->get<std::string>();
    label += " '" + g.name + "'";
  } else {
    throw InputError(label + ": missing field \"name\"");
  }
  std::string where = label + ": ";
  checkFields(value, {"name", "mode", "material", "strokes"}, where);
  if (auto it = value.find("mode"); it != value.end()) {
    std::string mode = it->is_string() ? it->get<std::string>() : it->dump();
    if (mode == "skirt")
      g.mode = LowerMode::Skirt;
    else if (mode == "pants")
      g.mode = LowerMode::Pants;
    else
      throw InputError(where + "unknown mode \"" + mode + "\" (expected skirt or pants)");
  }
  if (auto it = value.find("material"); it != value.end())
    g.material = readMaterial(*it, where);
  auto strokes = value.find("strokes");
  if (strokes == value.end())
    throw InputError(where + "missing field \"strokes\"");
  if (!strokes->is_object())
    throw InputError(where + "strokes is " + typeOf(*strokes) +
                     ", expected an object with body, arms, left_arm, right_arm");
  checkFields(*strokes, {"body", "arms", "left_arm", "right_arm"}, where + "strokes: ");
  if (auto it = strokes->find("body"); it != strokes->end())
    g.strokes[int(AxisId::Body)] = readStrokes(*it, where + "body");
  if (auto it = strokes->find("arms"); it != strokes->end()) {
    g.strokes[int(AxisId::LeftArm)] = readStrokes(*it, where + "arms");
    g.strokes[int(AxisId::RightArm)] = g.strokes[int(AxisId::LeftArm)];
  }
  if (auto it = strokes->find("left_arm"); it != strokes->end())
    g.strokes[int(AxisId::LeftArm)] = readStrokes(*it, where + "left_arm");
  if (auto it = strokes->find("right_arm"); it != strokes->end())
    g.strokes[int(AxisId::RightArm)] = readStrokes(*it, where + "right_arm");
  bool any = false;
  for (const auto& list : g.strokes)
    any = any || !list.empty();
  if (!any)
    throw InputError(where + "strokes has no stroke on any axis");
  return g;
}

} // namespace

const char* axisName(AxisId axis) {
  switch (axis) {
  case AxisId::Body:
    return "body";
  case AxisId::LeftArm:
    return "left arm";
  case AxisId::RightArm:
    return "right arm";
  }
  return "?";
}

std::optional<Material> materialPreset(const std::string& name) {
  // Linear base colours and metallic-roughness factors chosen to read as each cloth in a PBR
  // viewer: matte cotton and wool, slightly smoother denim, glossy silk, semi-gloss leather.
  Material m;
  m.preset = name;
  if (name == "cotton") {
    m.baseColor = {0.78f, 0.78f, 0.74f, 1.0f};
    m.roughness = 0.9f;
  } else if (name == "denim") {
    m.baseColor = {0.07f, 0.13f, 0.30f, 1.0f};
    m.roughness = 0.8f;
  } else if (name == "silk") {
    m.baseColor = {0.55f, 0.08f, 0.12f, 1.0f};
    m.roughness = 0.3f;
  } else if (name == "wool") {
    m.baseColor = {0.30f, 0.26f, 0.21f, 1.0f};
    m.roughness = 1.0f;
  } else if (name == "leather") {
    m.baseColor = {0.10f, 0.06f, 0.035f, 1.0f};
    m.roughness = 0.45f;
  } else {
    return std::nullopt;
  }
  return m;
}

ProfileStroke makeFunctionOfT(const std::vector<ProfilePoint>& drawn, const std::string& where) {
  std::vector<ProfilePoint> points = drawn;
  if (points.size() >= 2 && points.back().t < points.front().t)
    std::reverse(points.begin(), points.end());
  ProfileStroke stroke;
  for (const ProfilePoint& p : points)
    if (stroke.empty() || p.t > stroke.back().t)
      stroke.push_back(p);
  if (stroke.size() < 2)
    throw InputError(where + " does not advance in t (all its points have t = " +
                     showNumber(points.empty() ? 0.0 : double(points.front().t)) +
                     "); a stroke must span a range of t");
  return stroke;
}

namespace {

// The stroke's d at t, linear between its points (front().t <= t <= back().t).
float strokeValueAt(const ProfileStroke& stroke, float t) {
  auto above = std::lower_bound(stroke.begin(), stroke.end(), t,
                                [](const ProfilePoint& p, float value) { return p.t < value; });
  if (above == stroke.begin())
    return above->d;
  if (above == stroke.end())
    return stroke.back().d;
  const ProfilePoint& a = *(above - 1);
  const ProfilePoint& b = *above;
  return a.d + (b.d - a.d) * ((t - a.t) / (b.t - a.t));
}

} // namespace

bool redrawStrokes(std::vector<ProfileStroke>& strokes, const ProfileStroke& drawn) {
  const float t0 = drawn.front().t, t1 = drawn.back().t;
  std::vector<ProfileStroke> kept;
  kept.reserve(strokes.size() + 3);
  bool redrew = false;
  for (ProfileStroke& stroke : strokes) {
    if (stroke.back().t <= t0 || stroke.front().t >= t1) {
      kept.push_back(std::move(stroke));
      continue;
    }
    redrew = true;
    if (stroke.front().t < t0) {
      ProfileStroke below;
      for (const ProfilePoint& p : stroke)
        if (p.t < t0)
          below.push_back(p);
      below.push_back({t0, strokeValueAt(stroke, t0)});
      kept.push_back(std::move(below));
    }
    if (stroke.back().t > t1) {
      ProfileStroke past{{t1, strokeValueAt(stroke, t1)}};
      for (const ProfilePoint& p : stroke)
        if (p.t > t1)
          past.push_back(p);
      kept.push_back(std::move(past));
    }
  }
  kept.push_back(drawn);
  strokes = std::move(kept);
  return redrew;
}

Design parseDesign(const std::string& text, const std::string& source) {
  json root =
      json_input::parse(text, source, DesignLimits::kMaxFileBytes, DesignLimits::kMaxNesting);
  std::string where = source + ": ";
  if (!root.is_object())
    throw InputError(where + "the top level is " + typeOf(root) + ", expected an object");
  checkFields(root, {"format", "version", "name", "units", "gap", "axes", "garments"}, where);
  auto format = root.find("format");
  if (format == root.end())
    throw InputError(where + "missing field \"format\"");
  if (!format->is_string() || format->get<std::string>() != kFormat)
    throw InputError(where + "format " + format->dump() + " is not \"" + kFormat + "\"");
  auto version = root.find("version");
  if (version == root.end())
    throw InputError(where + "missing field \"version\"");
  if (!version->is_number_integer() || version->get<int64_t>() != kVersion)
    throw InputError(where + "version " + version->dump() + " is not supported (this build reads " +
                     std::to_string(kVersion) + ")");
  if (auto it = root.find("units"); it != root.end())
    if (!it->is_string() || it->get<std::string>() != "m")
      throw InputError(where + "units " + it->dump() + " are not supported; only \"m\"");
  if (auto it = root.find("name"); it != root.end() && !it->is_string())
    throw InputError(where + "name is " + typeOf(*it) + ", expected a string");
  Design design;
  if (auto it = root.find("gap"); it != root.end()) {
    double gap = readNumber(*it, where + "gap");
    if (!(gap >= 0.0 && gap <= double(DesignLimits::kMaxGap)))
      throw InputError(where + "gap = " + showNumber(gap) + " m is outside [0, " +
                       showLimit(DesignLimits::kMaxGap) + "] m");
    design.gap = float(gap);
  }
  if (auto it = root.find("axes"); it != root.end())
    design.axes = readAxes(*it, source);
  auto garments = root.find("garments");
  if (garments == root.end())
    throw InputError(where + "missing field \"garments\"");
  if (!garments->is_array())
    throw InputError(where + "garments is " + typeOf(*garments) + ", expected an array");
  if (garments->empty())
    throw InputError(where + "garments is empty");
  if (garments->size() > DesignLimits::kMaxGarments)
    throw InputError(where + std::to_string(garments->size()) + " garments; the limit is " +
                     std::to_string(DesignLimits::kMaxGarments));
  for (size_t i = 0; i < garments->size(); ++i) {
    design.garments.push_back(readGarment((*garments)[i], i, source));
    for (size_t j = 0; j < i; ++j)
      if (design.garments[j].name == design.garments[i].name)
        throw InputError(where + "garments " + std::to_string(j) + " and " + std::to_string(i) +
                         " are both named '" + design.garments[i].name + "'");
  }
  return design;
}

Design readDesign(const std::string& path) {
  return parseDesign(readTextFile(path, DesignLimits::kMaxFileBytes), path);
}

} // namespace gs
