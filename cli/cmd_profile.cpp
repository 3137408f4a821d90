// garmentsketch profile: garments from profile strokes along the body's axes ("Garment Design
// System Based on Body Model"), extracted by marching cubes from the body's distance field with
// a per-node threshold (engine/profile.h), written as glTF with one node per garment. On the GPU
// path (compute/profile_gpu.h) the threshold field and marching cubes run on the device and only
// the meshes come back; the choice of path is chooseComputePath's (cli/commands.h). With --over
// every garment also encloses earlier garment files (their ground, engine/layers.h, built on the
// CPU and then taken by either path).
#include <chrono>
#include <cstdio>
#include <optional>

#include <glm/common.hpp>

#include "axes.h"
#include "body_report.h"
#include "commands.h"
#include "design.h"
#include "error.h"
#include "file_util.h"
#include "layers.h"
#include "outline_garment.h"
#include "profile.h"
#include "profile_gpu.h"
#include "vk_context.h"

namespace gs::cli {

namespace {

// Host bytes a sample the profile stages keep beyond the distance field's own 9 (commands.h,
// checkedGridSpec): peak memory grew by 9.1 bytes a sample in all between voxel 12 and 6 mm
// (t_shirt, CPU path), as the stages reuse what the field's scratch arrays freed; 1 more covers
// the garments' meshes.
constexpr double kProfileBytesPerSample = 1.0;

} // namespace

int runProfile(const std::vector<std::string>& argv) {
  std::vector<OptionSpec> options = {
      {"--design", "FILE.json", "the design (docs/design-format.md); required"},
      bodyOption(),
      {"--voxel", "M", "marching-cubes grid spacing, metres (default 0.02)"},
      {"--over", "GARMENT.glb",
       "an earlier garment (glTF or OBJ, e.g. an outline output) that every garment of the "
       "design encloses, at least the design's gap outside it; repeatable (CPU path)",
       true},
      {"--with-body", "", "also write the body into the glTF"},
      {"--out", "OUT.glb", "output glTF (.glb or .gltf); required"},
      {"--obj", "OUT.obj", "also write OBJ"},
      {"--png", "PREVIEW.png", "also write a shaded front and side view"}};
  for (const OptionSpec& o : pathOptions())
    options.push_back(o);
  CommandSpec spec{"profile",
                   "Builds the garments of a profile design: each is where the distance to the "
                   "body equals the threshold its strokes give along the body and arm axes, cut "
                   "exactly at its openings; written as glTF, one node per garment.",
                   options};
  Args args(spec, argv);
  if (args.helpRequested()) {
    std::fputs(helpText(spec).c_str(), stdout);
    return 0;
  }
  auto designFile = args.value("--design");
  auto out = args.value("--out");
  if (!designFile)
    throw UsageError("profile: --design FILE.json is required");
  if (!out)
    throw UsageError("profile: --out OUT.glb is required");
  float voxel = args.floatValue("--voxel", 1e-6f, 0.1f).value_or(0.02f);
  std::vector<std::string> overFiles = args.values("--over");
  std::vector<std::string> inputs = {*designFile, args.valueOr("--body", "")};
  inputs.insert(inputs.end(), overFiles.begin(), overFiles.end());
  checkOutputPaths({*out, args.valueOr("--obj", ""), args.valueOr("--png", "")}, inputs);
  checkGarmentOutputs(args, *out);
  ComputePath path = chooseComputePath(args);
  Design design = readDesign(*designFile);
  Body body = loadBodyOrMannequin(args);
  // The garments beneath, each file's meshes merged (loadBody names the file in every fault).
  std::vector<TriangleMesh> beneath;
  for (const std::string& file : overFiles)
    beneath.push_back(loadBody(file).mesh);

  std::string bodySource = args.valueOr("--body", "mannequin");
  std::printf("%s\n", describeBody(body).c_str());
  BodyAxes axes = design.axes ? *design.axes : fitAxes(body, bodySource);
  std::printf("%s\n", describeAxes(axes).c_str());
  checkDesignAgainstAxes(design, axes, *designFile);

  GridOptions gridOptions;
  gridOptions.voxel = voxel;
  gridOptions.margin = profileGridMargin(design, voxel);
  // Beyond the field, the profile stages keep a threshold and a class per sample
  // (engine/profile.cpp), kProfileBytesPerSample in all, measured (see limits.h).
  // The grid covers the garments beneath as well, so that their ground is whole.
  Bounds bounds = computeBounds(body.mesh);
  for (const TriangleMesh& mesh : beneath) {
    Bounds b = computeBounds(mesh);
    bounds.min = glm::min(bounds.min, b.min);
    bounds.max = glm::max(bounds.max, b.max);
  }
  GridSpec grid =
      checkedGridSpec("grid", bounds, gridOptions, path, kProfileBytesPerSample, "--voxel");
  std::printf("%s\npath: %s (distance field and profile stages)\n", describeGrid(grid).c_str(),
              path.description.c_str());
  std::fflush(stdout);
  SdfRun sdf = computeSdfOnPath(path, body.mesh, grid);
  std::printf("distance field: %.0f ms (%s)\n", sdf.wallMs, sdf.stages.c_str());

  // The ground of the garments beneath (engine/layers.h; on the CPU), which every garment of the
  // design encloses on either path.
  std::optional<ScalarField> ground;
  if (!beneath.empty()) {
    auto start = std::chrono::steady_clock::now();
    std::vector<const TriangleMesh*> meshes;
    for (const TriangleMesh& mesh : beneath)
      meshes.push_back(&mesh);
    LayerOptions layerOptions;
    layerOptions.gap = design.gap;
    ground = buildGround(body.mesh, sdf.field, meshes, layerOptions).field;
    std::printf("over %zu garment%s, %.1f mm gap (the design's): ground built in %.0f ms\n",
                beneath.size(), beneath.size() == 1 ? "" : "s", double(design.gap) * 1000.0,
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count());
  }
  const ScalarField* over = ground ? &*ground : nullptr;
  std::vector<ProfileGarment> garments;
  bool onGpu =
      path.gpu && runGpuStage(path, "profile", [&] {
        gpu::ProfileGpuSolver solver(*path.gpu, sdf.field);
        gpu::ProfileGpuTimings t;
        solver.build(axes, design, *designFile, garments, &t, over);
        std::printf(
            "time on the gpu: threshold %.1f ms, marching cubes %.1f ms (GPU timestamps); "
            "upload %.1f ms, readback %.1f ms, openings on the CPU %.1f ms; %.1f ms in all\n",
            t.thresholdMs, t.marchMs, t.uploadMs, t.readbackMs, t.clipMs, t.wallMs);
      });
  if (!onGpu) {
    garments.clear();
    ProfileTimings t;
    garments = buildProfileGarments(sdf.field, axes, design, *designFile, {}, &t, over);
    std::printf("time: threshold %.1f ms, marching cubes %.1f ms, openings %.1f ms\n",
                t.thresholdMs + t.prismMs, t.marchMs, t.clipMs);
  }
  ExportScene scene;
  for (size_t i = 0; i < garments.size(); ++i) {
    const ProfileGarment& g = garments[i];
    MeshTopology topology = analyzeTopology(g.mesh);
    std::printf("garment '%s': %s triangles, %zu openings, %s\n", g.name.c_str(),
                withThousands(g.mesh.triangleCount()).c_str(), g.openings,
                topology.nonManifoldEdges ? "NOT manifold" : "manifold");
    scene.meshes.push_back(profileExportMesh(g, design.garments[i].material));
  }
  writeGarmentFiles(args, std::move(scene), body, *out);
  return 0;
}

} // namespace gs::cli
