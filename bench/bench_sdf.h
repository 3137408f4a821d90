#pragma once
#include <string>
#include <vector>

namespace gs::bench {

// garmentsketch-bench sdf [--body FILE]... [--sizes 64,128,256,512] [--runs 5] [--json FILE]
//   [--no-gpu] [--no-cpu] [--device NAME|INDEX] [--accuracy-samples N]
int runSdfBench(const std::vector<std::string>& args);

} // namespace gs::bench
