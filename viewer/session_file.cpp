// Session files (session_file.h): the document as the sketch and design files the command line
// reads, named by a small session.json; or all of it inline in one file for the autosave.
#include "session_file.h"

#include <cctype>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "error.h"
#include "file_util.h"
#include "json_input.h"

namespace gs::viewer {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "garmentsketch-session";
constexpr size_t kMaxSessionBytes = 64u << 20;
constexpr int kMaxSessionNesting = 64;

json strokesJson(const std::vector<ProfileStroke>& strokes) {
  json out = json::array();
  for (const ProfileStroke& stroke : strokes) {
    json points = json::array();
    for (const ProfilePoint& p : stroke)
      points.push_back({p.t, p.d});
    out.push_back(std::move(points));
  }
  return out;
}

bool sameStrokes(const std::vector<ProfileStroke>& a, const std::vector<ProfileStroke>& b) {
  if (a.size() != b.size())
    return false;
  for (size_t s = 0; s < a.size(); ++s) {
    if (a[s].size() != b[s].size())
      return false;
    for (size_t i = 0; i < a[s].size(); ++i)
      if (a[s][i].t != b[s][i].t || a[s][i].d != b[s][i].d)
        return false;
  }
  return true;
}

json materialJson(const Material& m) {
  return {{"preset", m.preset}, {"color", {m.baseColor.x, m.baseColor.y, m.baseColor.z}}};
}

// A layer's file name in the folder: its index (so the list order is visible) and its name with
// anything but letters, digits and '-' made '_'.
std::string layerFileName(size_t index, const std::string& name) {
  std::string safe;
  for (char c : name)
    safe += std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_';
  char prefix[16];
  std::snprintf(prefix, sizeof prefix, "%02zu-", index);
  return prefix + safe + ".json";
}

// session.json's object; `inlineFiles` puts each sketch and the design in it instead of naming
// files (which writeSessionFolder then writes).
json sessionJson(const Session& session, bool inlineFiles) {
  json layers = json::array();
  for (size_t i = 0; i < session.layers().size(); ++i) {
    const Layer& layer = session.layers()[i];
    json l = {{"name", layer.name},
              {"kind", layer.kind == LayerKind::Outline ? "outline" : "profile"},
              {"visible", layer.visible}};
    if (layer.material)
      l["material"] = materialJson(*layer.material);
    if (layer.kind == LayerKind::Outline) {
      if (inlineFiles)
        l["sketch"] = json::parse(formatSketch(layerSketch(layer, session.settings())));
      else
        l["sketch"] = layerFileName(i, layer.name);
    } else {
      l["arms_linked"] = layer.armsLinked;
      l["mode"] = layer.mode == LowerMode::Skirt ? "skirt" : "pants";
    }
    layers.push_back(std::move(l));
  }
  json out = {{"format", kFormat},
              {"version", 1},
              {"active", session.activeIndex()},
              {"layers", std::move(layers)}};
  Design design = session.design();
  if (!design.garments.empty()) {
    if (inlineFiles)
      out["design"] = json::parse(formatDesign(design));
    else
      out["design"] = "design.json";
  }
  return out;
}

// The file's text, nested at most kMaxSessionNesting deep (nlohmann's parser recurses).
std::string readText(const std::string& path) {
  std::string text = readTextFile(path, kMaxSessionBytes);
  json_input::checkNesting(text, kMaxSessionNesting, path);
  return text;
}

std::string sessionPathOf(const std::string& path) {
  return std::filesystem::is_directory(path)
             ? (std::filesystem::path(path) / "session.json").string()
             : path;
}

template <typename T>
T field(const json& object, const char* name, const std::string& where) {
  auto it = object.find(name);
  if (it == object.end())
    throw InputError(where + ": \"" + name + "\" is missing");
  try {
    return it->get<T>();
  } catch (const json::exception&) {
    throw InputError(where + ": \"" + name + "\" has the wrong type");
  }
}

Material readMaterial(const json& value, const std::string& where) {
  std::string preset = field<std::string>(value, "preset", where + ": material");
  std::optional<Material> m = materialPreset(preset);
  if (!m)
    throw InputError(where + ": material: unknown preset \"" + preset + "\"");
  if (value.contains("color")) {
    std::vector<float> c = field<std::vector<float>>(value, "color", where + ": material");
    if (c.size() != 3)
      throw InputError(where + ": material: color needs 3 values, not " + std::to_string(c.size()));
    for (int k = 0; k < 3; ++k) {
      if (!(c[size_t(k)] >= 0.0f && c[size_t(k)] <= 1.0f))
        throw InputError(where + ": material: color[" + std::to_string(k) + "] is outside [0, 1]");
      m->baseColor[k] = c[size_t(k)];
    }
  }
  return *m;
}

} // namespace

std::string formatDesign(const Design& design) {
  json garments = json::array();
  for (const GarmentDesign& g : design.garments) {
    json strokes = json::object();
    if (!g.strokes[int(AxisId::Body)].empty())
      strokes["body"] = strokesJson(g.strokes[int(AxisId::Body)]);
    const auto& left = g.strokes[int(AxisId::LeftArm)];
    const auto& right = g.strokes[int(AxisId::RightArm)];
    if (!left.empty() && sameStrokes(left, right)) {
      strokes["arms"] = strokesJson(left);
    } else {
      if (!left.empty())
        strokes["left_arm"] = strokesJson(left);
      if (!right.empty())
        strokes["right_arm"] = strokesJson(right);
    }
    garments.push_back({{"name", g.name},
                        {"mode", g.mode == LowerMode::Skirt ? "skirt" : "pants"},
                        {"material", materialJson(g.material)},
                        {"strokes", std::move(strokes)}});
  }
  json out = {{"format", "garmentsketch-design"},
              {"version", 1},
              {"name", "garmentsketch-viewer layers"},
              {"gap", design.gap},
              {"garments", std::move(garments)}};
  return out.dump(2) + "\n";
}

std::string writeSessionFolder(const Session& session, const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error)
    throw InputError(dir + ": cannot create the folder: " + error.message());
  std::filesystem::path folder(dir);
  for (size_t i = 0; i < session.layers().size(); ++i) {
    const Layer& layer = session.layers()[i];
    if (layer.kind != LayerKind::Outline)
      continue;
    writeSketch(layerSketch(layer, session.settings()),
                (folder / layerFileName(i, layer.name)).string());
  }
  Design design = session.design();
  if (!design.garments.empty()) {
    std::string text = formatDesign(design);
    writeFileAtomically((folder / "design.json").string(), [&](std::ostream& out) { out << text; });
  }
  std::string path = (folder / "session.json").string();
  std::string text = sessionJson(session, false).dump(2) + "\n";
  writeFileAtomically(path, [&](std::ostream& out) { out << text; });
  return path;
}

std::string formatSessionInline(const Session& session) {
  return sessionJson(session, true).dump() + "\n";
}

bool isSessionFile(const std::string& path) {
  try {
    std::string file = sessionPathOf(path);
    if (!std::filesystem::is_regular_file(file))
      return false;
    json j = json::parse(readText(file), nullptr, false);
    return j.is_object() && j.value("format", std::string()) == kFormat;
  } catch (const std::exception&) {
    return false;
  }
}

Document readSession(const std::string& path) {
  std::string file = sessionPathOf(path);
  std::filesystem::path folder = std::filesystem::path(file).parent_path();
  json j = json::parse(readText(file), nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw InputError(file + ": not a JSON object");
  if (j.value("format", std::string()) != kFormat)
    throw InputError(file + ": \"format\" is not \"" + kFormat + "\"");
  if (field<int>(j, "version", file) != 1)
    throw InputError(file + ": unsupported version (expected 1)");
  Design design;
  if (j.contains("design")) {
    const json& d = j["design"];
    if (d.is_string()) {
      std::filesystem::path p = folder / d.get<std::string>();
      design = readDesign(p.string());
    } else {
      design = parseDesign(d.dump(), file + ": design");
    }
  }
  const json& layers = j.contains("layers") ? j["layers"] : json();
  if (!layers.is_array() || layers.empty())
    throw InputError(file + ": \"layers\" must be a non-empty array");
  if (layers.size() > kMaxLayers)
    throw InputError(file + ": " + std::to_string(layers.size()) + " layers; the limit is " +
                     std::to_string(kMaxLayers));
  Document doc;
  for (size_t i = 0; i < layers.size(); ++i) {
    const json& l = layers[i];
    std::string where = file + ": layer " + std::to_string(i);
    if (!l.is_object())
      throw InputError(where + " is not an object");
    Layer layer;
    layer.name = field<std::string>(l, "name", where);
    where += " '" + layer.name + "'";
    if (layer.name.empty())
      throw InputError(where + ": the name is empty");
    for (const Layer& other : doc.layers)
      if (other.name == layer.name)
        throw InputError(where + ": the name is used by an earlier layer");
    std::string kind = field<std::string>(l, "kind", where);
    if (kind != "outline" && kind != "profile")
      throw InputError(where + ": kind \"" + kind + "\" (expected outline or profile)");
    layer.kind = kind == "outline" ? LayerKind::Outline : LayerKind::Profile;
    layer.visible = l.contains("visible") ? field<bool>(l, "visible", where) : true;
    if (l.contains("material"))
      layer.material = readMaterial(l["material"], where);
    if (layer.kind == LayerKind::Outline) {
      const json& s = l.contains("sketch") ? l["sketch"] : json();
      Sketch sketch;
      if (s.is_string())
        sketch = readSketch((folder / s.get<std::string>()).string());
      else if (s.is_object())
        sketch = parseSketch(s.dump(), where + ": sketch");
      else
        throw InputError(where + ": \"sketch\" must be a file name or a sketch object");
      layer.strokes = std::move(sketch.front.strokes);
      if (sketch.back)
        layer.backStrokes = std::move(sketch.back->strokes);
    } else {
      if (!layer.material)
        layer.material = materialPreset("cotton");
      layer.armsLinked = l.contains("arms_linked") ? field<bool>(l, "arms_linked", where) : true;
      std::string mode = l.contains("mode") ? field<std::string>(l, "mode", where) : "pants";
      layer.mode = mode == "skirt" ? LowerMode::Skirt : LowerMode::Pants;
      // The design holds the strokes (and, for the command line, the mode and material; the
      // design's win where both are given).
      for (const GarmentDesign& g : design.garments)
        if (g.name == layer.name) {
          layer.mode = g.mode;
          layer.material = g.material;
          for (int a = 0; a < kAxisCount; ++a)
            layer.profile[a] = g.strokes[a];
        }
    }
    doc.layers.push_back(std::move(layer));
  }
  size_t active = j.contains("active") ? field<size_t>(j, "active", file) : 0;
  doc.active = std::min(active, doc.layers.size() - 1);
  return doc;
}

} // namespace gs::viewer
