// Signed distances of the mannequin's shapes and their blend. The smooth minimum is the cubic
// polynomial one (C2; it lowers the minimum by at most k / 6 and leaves it exact once the two
// distances differ by more than k), so a shape farther than its blend radius from a point has no
// effect there: that is what lets the mesher evaluate only the shapes near each block.
#include "mannequin_field.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

namespace gs {

namespace {

float smoothMin(float a, float b, float k) {
  if (k <= 0.0f)
    return std::min(a, b);
  float h = std::max(k - std::abs(a - b), 0.0f) / k;
  return std::min(a, b) - h * h * h * k * (1.0f / 6.0f);
}

// First-order distance to an ellipsoid: (|q| - 1) over the gradient's length, q = p / radii.
float ellipsoidDistance(glm::vec3 local, glm::vec3 radii) {
  float k0 = glm::length(local / radii);
  float k1 = glm::length(local / (radii * radii));
  if (k1 < 1e-12f)
    return -std::min(radii.x, std::min(radii.y, radii.z));
  return k0 * (k0 - 1.0f) / k1;
}

// Exact distance to the convex hull of two spheres: in the plane of the axis, the side is the
// line tangent to both circles, with unit normal (sin phi, cos phi), sin phi = (ra - rb) / length.
float roundConeDistance(glm::vec3 p, glm::vec3 a, glm::vec3 b, float ra, float rb) {
  glm::vec3 ab = b - a, ap = p - a;
  float length = glm::length(ab);
  float sinPhi = length > 1e-9f ? (ra - rb) / length : 2.0f;
  if (std::abs(sinPhi) >= 1.0f) // one sphere holds the other
    return std::min(glm::length(ap) - ra, glm::distance(p, b) - rb);
  glm::vec3 axis = ab / length;
  float x = glm::dot(ap, axis);
  float y = std::sqrt(std::max(glm::dot(ap, ap) - x * x, 0.0f));
  float cosPhi = std::sqrt(1.0f - sinPhi * sinPhi);
  float along = x * cosPhi - y * sinPhi; // position of p's foot along the tangent line
  if (along < 0.0f)
    return glm::length(ap) - ra;
  if (along > length * cosPhi)
    return glm::distance(p, b) - rb;
  return x * sinPhi + y * cosPhi - ra;
}

float roundBoxDistance(glm::vec3 local, glm::vec3 halfExtent, float rounding) {
  glm::vec3 q = glm::abs(local) - (halfExtent - rounding);
  float outside = glm::length(glm::max(q, glm::vec3(0.0f)));
  float inside = std::min(std::max(q.x, std::max(q.y, q.z)), 0.0f);
  return outside + inside - rounding;
}

float stationValue(const LoftStation& s, int attribute) {
  switch (attribute) {
  case 0:
    return s.halfWidth;
  case 1:
    return s.front;
  case 2:
    return s.back;
  default:
    return s.centreZ;
  }
}

struct SplineValue {
  float value, slope;
};

// Natural cubic spline through the stations (second derivatives from finish()).
SplineValue interpolate(const std::vector<LoftStation>& loft, size_t i, float t, int attribute) {
  const LoftStation &s0 = loft[i], &s1 = loft[i + 1];
  float h = s1.y - s0.y;
  float v0 = stationValue(s0, attribute), v1 = stationValue(s1, attribute);
  float c0 = s0.curvature[attribute], c1 = s1.curvature[attribute];
  float u = 1.0f - t;
  float value = u * v0 + t * v1 + h * h / 6.0f * ((u * u * u - u) * c0 + (t * t * t - t) * c1);
  float slope = (v1 - v0) / h + h / 6.0f * (-(3 * u * u - 1) * c0 + (3 * t * t - 1) * c1);
  return {value, slope};
}

// Distance to the lofted torso: the radial gap to the section's ellipse at the point's height,
// divided by the length of the implicit's gradient (radial, angular and vertical parts), with
// the ends closed flat.
float loftDistance(const std::vector<LoftStation>& loft, glm::vec3 p) {
  float y0 = loft.front().y, y1 = loft.back().y;
  float yc = std::clamp(p.y, y0, y1);
  size_t i = 0;
  while (i + 2 < loft.size() && loft[i + 1].y < yc)
    ++i;
  float t = (yc - loft[i].y) / (loft[i + 1].y - loft[i].y);
  SplineValue a = interpolate(loft, i, t, 0), front = interpolate(loft, i, t, 1),
              back = interpolate(loft, i, t, 2), zc = interpolate(loft, i, t, 3);
  bool clamped = p.y != yc;
  float x = p.x, z = p.z - zc.value;
  SplineValue b = z >= 0.0f ? front : back;
  float rho = std::sqrt(x * x + z * z);
  float c = rho > 1e-9f ? x / rho : 1.0f, s = rho > 1e-9f ? z / rho : 0.0f;
  float aa = a.value, bb = b.value;
  float dd = std::sqrt(bb * bb * c * c + aa * aa * s * s);
  float r = aa * bb / dd;
  float d3 = dd * dd * dd;
  float drdy = (bb * bb * bb * c * c * a.slope + aa * aa * aa * s * s * b.slope) / d3;
  float drdTheta = -aa * bb * c * s * (aa * aa - bb * bb) / d3;
  float gy = -s * zc.slope - drdy;
  float gTheta = drdTheta / std::max(rho, 0.5f * r);
  float side = (rho - r) / std::sqrt(1.0f + gy * gy + gTheta * gTheta);
  if (clamped) { // beyond an end: continuous with the side's estimate at the end section
    float dy = p.y < y0 ? y0 - p.y : p.y - y1;
    return side > 0.0f ? std::sqrt(side * side + dy * dy) : dy;
  }
  return std::max(side, std::max(y0 - p.y, p.y - y1));
}

bool overlaps(const Bounds& a, const Bounds& b, float grow) {
  for (int axis = 0; axis < 3; ++axis)
    if (a.min[axis] - grow > b.max[axis] || a.max[axis] + grow < b.min[axis])
      return false;
  return true;
}

// How far beyond its true distance a shape's estimate may fall short: exact for cones and boxes;
// the ellipsoid's first-order estimate is off by at most its radius ratio.
float distanceSlack(const MannequinPrimitive& primitive) {
  switch (primitive.shape) {
  case MannequinShape::Ellipsoid: {
    glm::vec3 r = primitive.size;
    return std::max(r.x, std::max(r.y, r.z)) / std::min(r.x, std::min(r.y, r.z));
  }
  case MannequinShape::Loft:
    return 1.5f;
  default:
    return 1.0f;
  }
}

} // namespace

void MannequinField::finish() {
  // Natural cubic spline: tridiagonal system for the second derivatives, zero at both ends.
  size_t n = loft.size();
  for (int attribute = 0; attribute < 4 && n >= 3; ++attribute) {
    std::vector<float> diag(n, 1.0f), rhs(n, 0.0f), upper(n, 0.0f), lower(n, 0.0f);
    for (size_t i = 1; i + 1 < n; ++i) {
      float h0 = loft[i].y - loft[i - 1].y, h1 = loft[i + 1].y - loft[i].y;
      lower[i] = h0 / 6.0f;
      diag[i] = (h0 + h1) / 3.0f;
      upper[i] = h1 / 6.0f;
      rhs[i] = (stationValue(loft[i + 1], attribute) - stationValue(loft[i], attribute)) / h1 -
               (stationValue(loft[i], attribute) - stationValue(loft[i - 1], attribute)) / h0;
    }
    for (size_t i = 1; i < n; ++i) { // Thomas algorithm
      float w = lower[i] / diag[i - 1];
      diag[i] -= w * upper[i - 1];
      rhs[i] -= w * rhs[i - 1];
    }
    for (size_t i = n; i-- > 0;)
      loft[i].curvature[attribute] =
          (rhs[i] - (i + 1 < n ? upper[i] * loft[i + 1].curvature[attribute] : 0.0f)) / diag[i];
  }
  // A shape left out at a point must change neither its own blend nor a later one there, so its
  // reach is the largest blend radius of itself and of the later shapes that can come near it,
  // stretched by how far its distance estimate may fall short.
  float largest = 0.0f;
  for (const MannequinPrimitive& primitive : primitives)
    largest = std::max(largest, std::max(primitive.blend, primitive.pairBlend));
  for (size_t i = 0; i < primitives.size(); ++i) {
    MannequinPrimitive& primitive = primitives[i];
    float radius = std::max(primitive.blend, primitive.pairBlend);
    if (i > 0)
      radius = std::max(radius, primitives[i - 1].pairBlend);
    for (size_t j = i + 1; j < primitives.size(); ++j)
      if (overlaps(primitive.bounds, primitives[j].bounds, 2.0f * largest))
        radius = std::max(radius, primitives[j].blend);
    primitive.reach = radius * distanceSlack(primitive);
  }
}

void finishPrimitive(MannequinPrimitive& primitive, const std::vector<LoftStation>& loft) {
  Bounds bounds;
  switch (primitive.shape) {
  case MannequinShape::Ellipsoid:
  case MannequinShape::RoundBox: {
    // World extent of the rotated box: |R| * half extents, R = local-to-world = toLocal^T.
    glm::mat3 toWorld = glm::transpose(primitive.toLocal);
    glm::vec3 extent{0.0f};
    for (int col = 0; col < 3; ++col)
      extent += glm::abs(toWorld[col]) * primitive.size[col];
    bounds.extend(primitive.centre - extent);
    bounds.extend(primitive.centre + extent);
    break;
  }
  case MannequinShape::RoundCone:
    bounds.extend(primitive.centre - primitive.radius);
    bounds.extend(primitive.centre + primitive.radius);
    bounds.extend(primitive.end - primitive.endRadius);
    bounds.extend(primitive.end + primitive.endRadius);
    break;
  case MannequinShape::Loft:
    for (const LoftStation& s : loft) {
      bounds.extend({-s.halfWidth, s.y, s.centreZ - s.back});
      bounds.extend({s.halfWidth, s.y, s.centreZ + s.front});
    }
    break;
  }
  primitive.bounds = bounds;
}

MannequinPrimitive mirrorPrimitive(const MannequinPrimitive& primitive) {
  // The mirror M p of a shape S holds p when M p is in S: local = toLocal (M p - c)
  // = (toLocal M) (p - M c), so the centre's x and the rotation's first column change sign.
  MannequinPrimitive mirrored = primitive;
  mirrored.centre.x = -primitive.centre.x;
  mirrored.end.x = -primitive.end.x;
  mirrored.toLocal[0] = -primitive.toLocal[0];
  mirrored.pairBlend = 0.0f;
  mirrored.bounds.min.x = -primitive.bounds.max.x;
  mirrored.bounds.max.x = -primitive.bounds.min.x;
  return mirrored;
}

float MannequinField::primitiveDistance(const MannequinPrimitive& primitive, glm::vec3 p) const {
  switch (primitive.shape) {
  case MannequinShape::Ellipsoid:
    return ellipsoidDistance(primitive.toLocal * (p - primitive.centre), primitive.size);
  case MannequinShape::RoundCone:
    return roundConeDistance(p, primitive.centre, primitive.end, primitive.radius,
                             primitive.endRadius);
  case MannequinShape::RoundBox:
    return roundBoxDistance(primitive.toLocal * (p - primitive.centre), primitive.size,
                            primitive.radius);
  case MannequinShape::Loft:
    return loftDistance(loft, p);
  }
  return 1.0f;
}

bool MannequinField::gatherParts(const Bounds& box, std::vector<uint32_t>& parts) const {
  parts.clear();
  if (box.max.y < 0.0f) // below the floor everything is outside
    return false;
  for (size_t i = 0; i < primitives.size(); ++i)
    if (overlaps(primitives[i].bounds, box, primitives[i].reach))
      parts.push_back(uint32_t(i));
  return !parts.empty();
}

float MannequinField::evaluate(glm::vec3 p, const std::vector<uint32_t>& parts) const {
  float d = 1e3f;
  for (size_t n = 0; n < parts.size(); ++n) {
    const MannequinPrimitive& primitive = primitives[parts[n]];
    float di = primitiveDistance(primitive, p);
    // A mirror pair is blended with itself first, so the sum is exactly symmetric in x.
    if (primitive.pairBlend > 0.0f && n + 1 < parts.size() && parts[n + 1] == parts[n] + 1) {
      di = smoothMin(di, primitiveDistance(primitives[parts[n + 1]], p), primitive.pairBlend);
      ++n;
    }
    d = smoothMin(d, di, primitive.blend);
  }
  return std::max(d, -p.y); // the floor: flat soles on y = 0
}

Bounds MannequinField::bounds() const {
  Bounds all;
  for (size_t i = 0; i < primitives.size(); ++i) {
    float grow = primitives[i].reach;
    all.extend(primitives[i].bounds.min - grow);
    all.extend(primitives[i].bounds.max + grow);
  }
  return all;
}

} // namespace gs
