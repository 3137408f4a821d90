#pragma once
// The subcommands of garmentsketch. Each takes the arguments after its name, prints its report on
// stdout and returns the exit code: 0 success, 1 bad input (InputError), 2 usage (UsageError).
// Faults propagate as exceptions to main(), which prints them on one stderr line.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "args.h"
#include "body_io.h"
#include "mesh.h"

namespace gs::gpu {
class Context;
}

namespace gs::cli {

int runInfo(const std::vector<std::string>& argv);
int runMannequin(const std::vector<std::string>& argv);
int runSdf(const std::vector<std::string>& argv);
int runDemo(const std::vector<std::string>& argv);
int runOutline(const std::vector<std::string>& argv);
int runAxes(const std::vector<std::string>& argv);
int runProfile(const std::vector<std::string>& argv);

// The options every command that computes shares: --gpu, --cpu, --device.
std::vector<OptionSpec> pathOptions();

// Which path a command runs: a Vulkan context, or none for the CPU path, with the one-line reason
// (printed as "path: ..."). Throws UsageError for --gpu with --cpu, InputError when --gpu or
// --device was given and no usable Vulkan device exists.
struct ComputePath {
  std::unique_ptr<gpu::Context> gpu;
  std::string description;
  ComputePath();
  ComputePath(ComputePath&&) noexcept;
  ~ComputePath();
};
ComputePath chooseComputePath(const Args& args);

// Runs one GPU stage. When it fails with VK_ERROR_DEVICE_LOST or VK_ERROR_OUT_OF_DEVICE_MEMORY,
// prints one warning line on stderr ("warning: the GPU stage 'sdf' failed (...); running it on
// the CPU instead"), drops the Vulkan context so later stages take the CPU path too, and
// returns false: the caller then runs the CPU path. Other failures propagate. For tests, the
// environment variable GARMENTSKETCH_FAKE_GPU_ERROR=device-lost (or out-of-device-memory)
// makes every GPU stage fail that way as it starts, before any Vulkan work.
bool runGpuStage(ComputePath& path, const char* stage, const std::function<void()>& work);

// --body FILE, or the built-in mannequin (T-pose, default proportions) when absent.
OptionSpec bodyOption();
Body loadBodyOrMannequin(const Args& args);

// Checks the paths writeGarmentFiles will write, before any work (checkOutputFile): `out` a
// .glb or .gltf, --obj an .obj, --png a .png, each in a folder that exists.
void checkGarmentOutputs(const Args& args, const std::string& out);

// Writes a command's garments: the glTF `out` (with the body when --with-body), the same scene
// as OBJ with --obj, and with --png a shaded front and side view that always shows the body.
// Prints "wrote <path>" for each file.
void writeGarmentFiles(const Args& args, ExportScene scene, const Body& body,
                       const std::string& out);

// Prints a progress line on stderr when it is a terminal: "\r<label> 42%".
class Progress {
public:
  explicit Progress(std::string label);
  ~Progress();
  void operator()(float fraction);

private:
  std::string label_;
  int last_ = -1;
  bool tty_;
};

} // namespace gs::cli

#include "grid.h"

namespace gs::cli {

// The body's signed distance field on the chosen path, with its time in ms and a detail line
// (per-stage times).
struct SdfRun {
  ScalarField field;
  double wallMs = 0.0;
  std::string stages;
};
SdfRun computeSdfOnPath(ComputePath& path, const TriangleMesh& mesh, const GridSpec& grid);

GridSpec gridFromArgs(const Args& args, const Bounds& bounds);
// --res (2 to 1000000: makeGridSpec caps it at 4096 after the memory check, which names what
// fits), --voxel and --margin.
GridOptions gridOptionsFromArgs(const Args& args);

// makeGridSpec after checking (limits.h) that the distance field on `path` fits the host's and
// the device's memory, with extraHostBytesPerSample for what the command keeps per sample
// beyond the field's own buffers. `option` ("--res" or "--voxel") is the one the advice names.
GridSpec checkedGridSpec(const std::string& what, const Bounds& bounds, const GridOptions& options,
                         const ComputePath& path, double extraHostBytesPerSample,
                         const std::string& option);
std::vector<OptionSpec> gridOptions();

} // namespace gs::cli
