// garmentsketch axes: the body and arm axes that profile garments are drawn along
// (engine/axes.h), fitted from the body's skeleton or its T-posed mesh.
#include <cstdio>

#include "axes.h"
#include "body_report.h"
#include "commands.h"

namespace gs::cli {

int runAxes(const std::vector<std::string>& argv) {
  CommandSpec spec{"axes",
                   "Prints the body axis (soles t = 0 to head top t = 1) and the arm axes "
                   "(shoulder joint t = 0 to hand tip t = 1) that profile garments use; refuses a "
                   "body that is not T-posed.",
                   {bodyOption()}};
  Args args(spec, argv);
  if (args.helpRequested()) {
    std::fputs(helpText(spec).c_str(), stdout);
    return 0;
  }
  Body body = loadBodyOrMannequin(args);
  std::printf("%s\n", describeBody(body).c_str());
  BodyAxes axes = fitAxes(body, args.valueOr("--body", "mannequin"));
  std::printf("%s\n", describeAxes(axes).c_str());
  return 0;
}

} // namespace gs::cli
