#pragma once
#include <string>
#include <vector>

namespace gs::bench {

// garmentsketch-bench outline [--examples a,b] [--pixels-mm 4,2,1,0.5] [--runs 5] [--json FILE]
int runOutlineBench(const std::vector<std::string>& args);

} // namespace gs::bench
