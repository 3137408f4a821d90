#pragma once
// Convex hulls of 2D point sets (Andrew's monotone chain), for measuring body sections.
#include <vector>

#include <glm/vec2.hpp>

namespace gs {

// The hull's corners counter-clockwise from the lowest-x (then lowest-y) point, collinear points
// left out; empty for fewer than 3 points.
std::vector<glm::vec2> convexHull(std::vector<glm::vec2> points);

// Length of the closed polygon through `corners` (0 for fewer than 2).
float closedPerimeter(const std::vector<glm::vec2>& corners);

} // namespace gs
