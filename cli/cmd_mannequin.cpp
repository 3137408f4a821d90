// garmentsketch mannequin: builds the built-in mannequin and exports it.
#include <cstdio>

#include "body_io.h"
#include "body_report.h"
#include "commands.h"
#include "error.h"
#include "file_util.h"
#include "mannequin.h"

namespace gs::cli {

int runMannequin(const std::vector<std::string>& argv) {
  CommandSpec spec{"mannequin",
                   "Builds the built-in mannequin (closed, manifold, with a named skeleton) and "
                   "writes it as .glb, .gltf or .obj.",
                   {{"--out", "FILE", "output body (.glb, .gltf, .obj); required"},
                    {"--preset", "NAME", "female or male (default: neutral proportions)"},
                    {"--pose", "POSE", "tpose (default) or apose"},
                    {"--height", "M", "soles to top of head, metres"},
                    {"--shoulder-width", "M", "between the shoulder joints, metres"},
                    {"--bust", "M", "chest girth, metres"},
                    {"--waist", "M", "waist girth, metres"},
                    {"--hips", "M", "hip girth, metres"},
                    {"--arm-length", "M", "shoulder joint to fingertip, metres"},
                    {"--leg-length", "M", "hip joint to sole, metres"},
                    {"--arm-angle", "DEG", "arms below horizontal, degrees (apose: 45)"},
                    {"--mesh-step", "M", "surface sampling step, metres (default 0.008)"}}};
  Args args(spec, argv);
  if (args.helpRequested()) {
    std::fputs(helpText(spec).c_str(), stdout);
    return 0;
  }
  auto out = args.value("--out");
  if (!out)
    throw UsageError("mannequin: --out FILE is required");
  MannequinParams params;
  if (auto preset = args.value("--preset"))
    params = mannequinPreset(*preset);
  std::string pose = args.valueOr("--pose", "tpose");
  if (pose == "apose") {
    params.pose = MannequinPose::APose;
  } else if (pose != "tpose") {
    throw UsageError("mannequin: --pose: '" + pose + "' is not tpose or apose");
  }
  // Range checks on the values themselves belong to buildMannequin, which names the limits.
  const float big = 1e6f;
  auto set = [&](const char* name, float& field) {
    if (auto v = args.floatValue(name, -big, big))
      field = *v;
  };
  set("--height", params.height);
  set("--shoulder-width", params.shoulderWidth);
  set("--bust", params.bust);
  set("--waist", params.waist);
  set("--hips", params.hips);
  set("--arm-length", params.armLength);
  set("--leg-length", params.legLength);
  set("--arm-angle", params.armAngleDegrees);
  set("--mesh-step", params.meshResolution);

  Body body = buildMannequin(params);
  body.name = args.valueOr("--preset", "mannequin");
  ExportScene scene;
  ExportMesh mesh;
  mesh.name = body.name;
  mesh.positions = body.mesh.positions;
  mesh.indices = body.mesh.indices;
  mesh.normals = computeVertexNormals(body.mesh);
  mesh.baseColor = {0.80f, 0.62f, 0.52f, 1.0f};
  mesh.roughness = 0.6f;
  scene.meshes.push_back(std::move(mesh));
  scene.joints = body.joints;
  if (lowerExtension(*out) == ".obj")
    saveObj(scene, *out);
  else
    saveGltf(scene, *out);
  std::printf("%s\nwrote %s\n", describeBody(body).c_str(), out->c_str());
  return 0;
}

} // namespace gs::cli
