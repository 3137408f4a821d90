#pragma once
// Profile garment designs ("Garment Design System Based on Body Model"): garments defined by
// strokes of (t, d) points along the body's axes (engine/axes.h): t the axis parameter, d the
// distance in metres the garment floats from the body there. The JSON file format is in
// docs/design-format.md; readDesign/parseDesign check every value and throw InputError naming the
// file, the garment, the axis, the stroke and the point.
#include <optional>
#include <string>
#include <vector>

#include <glm/vec4.hpp>

#include "axes.h"

namespace gs {

// How the lower part of a garment (below the hip line) is measured: to the legs (pants), or to a
// cylinder extruded down from the hip contour (skirt).
enum class LowerMode { Pants, Skirt };

struct ProfilePoint {
  float t = 0.0f; // axis parameter, [0, 1]
  float d = 0.0f; // distance from the body, metres, >= 0
};

// A stroke as used by the profile stage: t strictly increasing (parseDesign makes a drawn stroke
// so, see makeFunctionOfT), at least 2 points.
using ProfileStroke = std::vector<ProfilePoint>;

enum class AxisId { Body = 0, LeftArm = 1, RightArm = 2 };
constexpr int kAxisCount = 3;
const char* axisName(AxisId axis); // "body", "left arm", "right arm"

struct Material {
  std::string preset = "cotton";               // cotton, denim, silk, wool, leather
  glm::vec4 baseColor{0.8f, 0.8f, 0.8f, 1.0f}; // linear RGBA
  float metallic = 0.0f;
  float roughness = 0.9f;
};

// The presets materialPreset knows, in the order the viewer offers them.
inline constexpr const char* kMaterialPresets[] = {"cotton", "denim", "silk", "wool", "leather"};
// The glTF PBR values of a preset, with its default colour; nullopt for an unknown name.
std::optional<Material> materialPreset(const std::string& name);

struct GarmentDesign {
  std::string name;
  LowerMode mode = LowerMode::Pants;
  Material material;
  // strokes[axis]: the strokes along each axis (empty: the garment does not cover that axis).
  // Where a garment's file gives one "arms" stroke list it is copied to both arms.
  std::vector<ProfileStroke> strokes[kAxisCount];
};

struct Design {
  std::vector<GarmentDesign> garments; // innermost first
  float gap = 0.003f;                  // minimum distance between layers, metres
  std::optional<BodyAxes> axes;        // given in the file, else fitted from the body
};

struct DesignLimits {
  static constexpr size_t kMaxFileBytes = 4u << 20;
  static constexpr size_t kMaxGarments = 32;
  static constexpr size_t kMaxStrokesPerAxis = 64;
  static constexpr size_t kMaxPointsPerStroke = 10000;
  static constexpr float kMaxDistance = 0.5f; // metres
  static constexpr float kMaxGap = 0.05f;
  static constexpr int kMaxNesting = 16;
};

// A drawn stroke as a function of t, as the paper requires: a stroke drawn from its high-t end
// is reversed first (its last point has the smaller t); then, walking the points in order, a
// point that does not advance t beyond every point before it (the pen went back) is dropped, so
// the stroke follows the outermost extent it reached in t. Throws InputError "<where>: ..." when
// fewer than 2 points with distinct t remain.
ProfileStroke makeFunctionOfT(const std::vector<ProfilePoint>& drawn, const std::string& where);

// Oversketching: `drawn` (a function of t, as makeFunctionOfT makes it) redraws the strokes of one
// axis over its own range [t0, t1] and is appended to them. A stroke that overlaps (t0, t1) is cut
// there: its parts below t0 and above t1 stay, each ending at t0 or t1 with the stroke's value
// interpolated there, so the range it covered beside the new stroke stays covered; a stroke
// wholly inside the range goes. Strokes beside the range (touching it at an end included) stay
// as they are. The result holds at most two more strokes than before. Returns whether a stroke
// was cut or dropped (false: `drawn` was only added).
bool redrawStrokes(std::vector<ProfileStroke>& strokes, const ProfileStroke& drawn);

// Parses and validates a design. `source` starts every message: "shirt.json: garment 1 'jacket':
// arms stroke 0, point 3: t = 1.2 is outside [0, 1]".
Design parseDesign(const std::string& text, const std::string& source);
Design readDesign(const std::string& path);

} // namespace gs
