#pragma once
#include <string>
#include <vector>

namespace gs::bench {

// garmentsketch-bench layers [--examples a,b] [--pixels-mm 2,1] [--runs 5] [--json FILE]
int runLayersBench(const std::vector<std::string>& args);

} // namespace gs::bench
