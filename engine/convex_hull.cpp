#include "convex_hull.h"

#include <algorithm>

#include <glm/geometric.hpp>

namespace gs {

std::vector<glm::vec2> convexHull(std::vector<glm::vec2> points) {
  std::sort(points.begin(), points.end(),
            [](glm::vec2 a, glm::vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  if (points.size() < 3)
    return {};
  auto cross = [](glm::vec2 o, glm::vec2 a, glm::vec2 b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<glm::vec2> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) { // lower chain
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0f)
      --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) { // upper chain
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0f)
      --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1); // the last point repeats the first
  return hull;
}

float closedPerimeter(const std::vector<glm::vec2>& corners) {
  if (corners.size() < 2)
    return 0.0f;
  float perimeter = 0.0f;
  for (size_t i = 0; i < corners.size(); ++i)
    perimeter += glm::distance(corners[i], corners[(i + 1) % corners.size()]);
  return perimeter;
}

} // namespace gs
