#pragma once
// One place that formats what the CLI reports about a body and a grid.
#include <string>

#include "grid.h"
#include "mesh.h"

namespace gs::cli {

// "body: mannequin, 41,220 triangles, closed, bounds (-0.90, 0.00, -0.14) to (0.90, 1.70, 0.15) m,
//  17 joints: pelvis, spine, ..." (several lines).
std::string describeBody(const Body& body);
// "grid: 128 x 97 x 34 = 422,144 samples, voxel 14.6 mm, origin (-1.2, -0.3, -0.44) m"
std::string describeGrid(const GridSpec& grid);
// 1234567 -> "1,234,567"
std::string withThousands(size_t n);

} // namespace gs::cli
