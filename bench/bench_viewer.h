#pragma once
#include <string>
#include <vector>

namespace gs::bench {

// garmentsketch-bench viewer [--examples skirt] [--pixels-mm 1] [--edits 5] [--json FILE]
int runViewerBench(const std::vector<std::string>& args);

} // namespace gs::bench
