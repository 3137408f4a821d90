#pragma once
// A triangle as the exact distance queries read it (CPU: engine/sdf.cpp; GPU: the propagation
// shaders, sdfPreparedDistanceSquared in compute/shaders/sdf_common.glsl): five 16-byte rows, so
// that four of them transpose into SIMD lanes with aligned loads and a shader reads it as five
// vec4.
//
// The distance is branch-free, so that it evaluates several (point, triangle) pairs at once: the
// smallest of the three edge-segment distances and, when the point projects inside, the
// distance to its projection a + s ab + t ac, where (s, t) come from the dual basis (u, v) of
// (ab, ac) in the triangle's plane. Every candidate is the distance to a point of the triangle
// (up to float rounding: the edge points are clamped to their segments, and the projection is
// only used when 0 <= s, t and s + t <= 1), so the result is never below the exact distance by
// more than rounding; and the closest point is one of the candidates, so it is the exact
// distance to rounding. A degenerate triangle (zero area) has uBias = -1, so it is never
// "inside" and reduces to its edges, which cover it.
#include <algorithm>
#include <limits>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace gs {

struct alignas(16) PreparedTriangle {
  glm::vec3 a;
  float invAb2; // 1 / |b - a|^2, 0 for a zero-length edge
  glm::vec3 ab;
  float invAc2;
  glm::vec3 ac;
  float invBc2;
  glm::vec3 u;
  float uBias; // 0, or -1 for a degenerate triangle
  glm::vec3 v;
  float unused;
};
static_assert(sizeof(PreparedTriangle) == 80);

inline float inverseOrZero(double x) {
  return x > 0.0 ? float(std::min(1.0 / x, double(std::numeric_limits<float>::max()))) : 0.0f;
}

inline PreparedTriangle prepareTriangle(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
  PreparedTriangle p{};
  p.a = a;
  p.ab = b - a;
  p.ac = c - a;
  glm::dvec3 ab(p.ab), ac(p.ac), bc(p.ac - p.ab);
  p.invAb2 = inverseOrZero(glm::dot(ab, ab));
  p.invAc2 = inverseOrZero(glm::dot(ac, ac));
  p.invBc2 = inverseOrZero(glm::dot(bc, bc));
  double aa = glm::dot(ab, ab), cc = glm::dot(ac, ac), ac2 = glm::dot(ab, ac);
  double det = aa * cc - ac2 * ac2; // |ab x ac|^2
  if (det > 1e-12 * aa * cc && det > 0.0) {
    p.u = glm::vec3((cc * ab - ac2 * ac) / det);
    p.v = glm::vec3((aa * ac - ac2 * ab) / det);
  } else {
    p.uBias = -1.0f;
  }
  return p;
}

} // namespace gs
