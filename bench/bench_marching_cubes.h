#pragma once
#include <string>
#include <vector>

namespace gs::bench {

// garmentsketch-bench marching_cubes [--body FILE] [--sizes 128,256,512] [--offset 0.02]
//   [--runs 5] [--json FILE] [--no-gpu] [--no-cpu] [--no-peer] [--no-normals] [--device NAME|INDEX]
int runMarchingCubesBench(const std::vector<std::string>& args);

} // namespace gs::bench
