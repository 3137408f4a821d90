#include "primitives.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/common.hpp>

namespace gs {

TriangleMesh makeIcosphere(glm::vec3 centre, float radius, int subdivisions) {
  const float t = (1.0f + std::sqrt(5.0f)) * 0.5f;
  std::vector<glm::vec3> unit = {{-1, t, 0}, {1, t, 0},  {-1, -t, 0}, {1, -t, 0},
                                 {0, -1, t}, {0, 1, t},  {0, -1, -t}, {0, 1, -t},
                                 {t, 0, -1}, {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (glm::vec3& p : unit)
    p = glm::normalize(p);
  std::vector<uint32_t> tris = {0, 11, 5, 0, 5,  1,  0, 1, 7, 0, 7,  10, 0, 10, 11,
                                1, 5,  9, 5, 11, 4,  11, 10, 2, 10, 7, 6,  7, 1,  8,
                                3, 9,  4, 3, 4,  2,  3, 2, 6, 3, 6,  8,  3, 8,  9,
                                4, 9,  5, 2, 4,  11, 6, 2, 10, 8, 6, 7,  9, 8,  1};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto [it, inserted] = midpoints.try_emplace(key, uint32_t(unit.size()));
      if (inserted)
        unit.push_back(glm::normalize(unit[a] + unit[b]));
      return it->second;
    };
    std::vector<uint32_t> next;
    next.reserve(tris.size() * 4);
    for (size_t i = 0; i < tris.size(); i += 3) {
      uint32_t a = tris[i], b = tris[i + 1], c = tris[i + 2];
      uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    tris.swap(next);
  }
  TriangleMesh mesh;
  mesh.positions.reserve(unit.size());
  for (glm::vec3 p : unit)
    mesh.positions.push_back(centre + radius * p);
  mesh.indices = std::move(tris);
  return mesh;
}

TriangleMesh makeBox(glm::vec3 lo, glm::vec3 hi) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i)
    mesh.positions.push_back({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
  // Corner index bits: 1 = +x, 2 = +y, 4 = +z. Each face as a quad wound CCW from outside.
  const uint32_t quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads)
    mesh.indices.insert(mesh.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
  return mesh;
}

float boxSignedDistance(glm::vec3 p, glm::vec3 lo, glm::vec3 hi) {
  glm::vec3 c = (lo + hi) * 0.5f, h = (hi - lo) * 0.5f;
  glm::vec3 q = glm::abs(p - c) - h;
  float outside = glm::length(glm::max(q, glm::vec3(0.0f)));
  float inside = std::min(std::max(q.x, std::max(q.y, q.z)), 0.0f);
  return outside + inside;
}

} // namespace gs
