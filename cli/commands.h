#pragma once
// The subcommands of garmentsketch. Each takes the arguments after its name, prints its report on
// stdout and returns the exit code: 0 success, 1 bad input (InputError), 2 usage (UsageError).
// Faults propagate as exceptions to main(), which prints them on one stderr line.
#include <memory>
#include <string>
#include <vector>

#include "args.h"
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

// --body FILE, or the built-in mannequin (T-pose, default proportions) when absent.
OptionSpec bodyOption();
Body loadBodyOrMannequin(const Args& args);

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
std::vector<OptionSpec> gridOptions();

} // namespace gs::cli
