#pragma once
#include <string>
#include <vector>

namespace gs::bench {

// garmentsketch-bench profile [--body FILE] [--examples a,b,...] [--voxels-mm 20,10,5,2.5]
//   [--runs 3] [--json FILE] [--no-gpu] [--no-cpu] [--no-peer] [--device NAME|INDEX]
int runProfileBench(const std::vector<std::string>& args);

} // namespace gs::bench
