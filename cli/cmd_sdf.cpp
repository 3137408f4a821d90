// garmentsketch sdf: a body's signed distance field, written as NRRD.
#include <algorithm>
#include <cstdio>

#include "body_report.h"
#include "commands.h"
#include "error.h"
#include "file_util.h"

namespace gs::cli {

int runSdf(const std::vector<std::string>& argv) {
  CommandSpec spec{"sdf",
                   "Computes the signed distance (metres, negative inside) from every grid sample "
                   "to the body's surface and writes it as NRRD (float, raw, little endian, node "
                   "centred, with space origin and directions).",
                   {bodyOption(), {"--out", "FIELD.nrrd", "output field; required"}}};
  for (auto& o : gridOptions())
    spec.options.push_back(o);
  for (auto& o : pathOptions())
    spec.options.push_back(o);
  Args args(spec, argv);
  if (args.helpRequested()) {
    std::fputs(helpText(spec).c_str(), stdout);
    return 0;
  }
  auto out = args.value("--out");
  if (!out)
    throw UsageError("sdf: --out FIELD.nrrd is required");
  std::string bodyFile = args.valueOr("--body", "");
  checkOutputPaths({*out}, {bodyFile});
  checkOutputFile(*out, "NRRD", {".nrrd"});
  GridOptions gridOptions = gridOptionsFromArgs(args);
  Body body = loadBodyOrMannequin(args);
  ComputePath path = chooseComputePath(args);
  // writeNrrd streams the field, so nothing is kept beyond the field's own buffers.
  GridSpec grid = checkedGridSpec("grid", computeBounds(body.mesh), gridOptions, path, 0.0,
                                  args.value("--voxel") ? "--voxel" : "--res");
  std::printf("%s\n%s\npath: %s\n", describeBody(body).c_str(), describeGrid(grid).c_str(),
              path.description.c_str());
  std::fflush(stdout);
  SdfRun run = computeSdfOnPath(path, body.mesh, grid);
  auto [lo, hi] = std::minmax_element(run.field.values.begin(), run.field.values.end());
  std::printf("time: %.1f ms (%s)\nrange: %.4f to %.4f m\n", run.wallMs, run.stages.c_str(), *lo,
              *hi);
  writeNrrd(run.field, *out);
  std::printf("wrote %s\n", out->c_str());
  return 0;
}

} // namespace gs::cli
