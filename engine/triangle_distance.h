#pragma once
// Squared point-triangle distances to PreparedTriangle (engine/prepared_triangle.h) on the CPU:
// one pair, and four pairs at once in SSE2 (lane l: point l, triangle *t[l]). Both perform the
// same float operations in the same order and agree bit for bit (engine/sdf.cpp's eight-lane
// AVX2 kernel does too), so a field does not depend on which one evaluated a node.
#include <algorithm>

#include <glm/vec3.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "prepared_triangle.h"

namespace gs {

inline float clamp01(float x) {
  return std::min(std::max(x, 0.0f), 1.0f);
}

inline float triangleDistanceSquared(glm::vec3 p, const PreparedTriangle& t) {
  float apx = p.x - t.a.x, apy = p.y - t.a.y, apz = p.z - t.a.z;
  float s = apx * t.u.x + apy * t.u.y + apz * t.u.z + t.uBias;
  float w = apx * t.v.x + apy * t.v.y + apz * t.v.z;
  bool inside = (s >= 0.0f) & (w >= 0.0f) & (s + w <= 1.0f);
  float qx = apx - s * t.ab.x - w * t.ac.x;
  float qy = apy - s * t.ab.y - w * t.ac.y;
  float qz = apz - s * t.ab.z - w * t.ac.z;
  float plane = qx * qx + qy * qy + qz * qz;
  float f = clamp01((apx * t.ab.x + apy * t.ab.y + apz * t.ab.z) * t.invAb2);
  float ex = apx - f * t.ab.x, ey = apy - f * t.ab.y, ez = apz - f * t.ab.z;
  float edge = ex * ex + ey * ey + ez * ez;
  f = clamp01((apx * t.ac.x + apy * t.ac.y + apz * t.ac.z) * t.invAc2);
  ex = apx - f * t.ac.x, ey = apy - f * t.ac.y, ez = apz - f * t.ac.z;
  edge = std::min(edge, ex * ex + ey * ey + ez * ez);
  float bpx = apx - t.ab.x, bpy = apy - t.ab.y, bpz = apz - t.ab.z;
  float bcx = t.ac.x - t.ab.x, bcy = t.ac.y - t.ab.y, bcz = t.ac.z - t.ab.z;
  f = clamp01((bpx * bcx + bpy * bcy + bpz * bcz) * t.invBc2);
  ex = bpx - f * bcx, ey = bpy - f * bcy, ez = bpz - f * bcz;
  edge = std::min(edge, ex * ex + ey * ey + ez * ez);
  return inside ? std::min(plane, edge) : edge;
}

// Squared distances from four points to four triangles (lane l: point l, triangle *t[l]), the
// same operations as triangleDistanceSquared in SSE2, which every x86-64 CPU has.
struct Points4 {
  alignas(16) float x[4], y[4], z[4];
};

#if defined(__SSE2__)
inline void triangleDistanceSquared4(const Points4& p, const PreparedTriangle* const t[4],
                                     float* out) {
  __m128 r[5][4];
  for (int row = 0; row < 5; ++row)
    for (int l = 0; l < 4; ++l)
      r[row][l] = _mm_load_ps(&t[l]->a.x + 4 * row);
  for (int row = 0; row < 5; ++row)
    _MM_TRANSPOSE4_PS(r[row][0], r[row][1], r[row][2], r[row][3]);
  // r[row][c] now holds component c of that row for the four lanes.
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
  auto dot3 = [](__m128 ax, __m128 ay, __m128 az, __m128 bx, __m128 by, __m128 bz) {
    return _mm_add_ps(_mm_add_ps(_mm_mul_ps(ax, bx), _mm_mul_ps(ay, by)), _mm_mul_ps(az, bz));
  };
  auto clamp = [&](__m128 x) { return _mm_min_ps(_mm_max_ps(x, zero), one); };
  __m128 abx = r[1][0], aby = r[1][1], abz = r[1][2];
  __m128 acx = r[2][0], acy = r[2][1], acz = r[2][2];
  __m128 apx = _mm_sub_ps(_mm_load_ps(p.x), r[0][0]);
  __m128 apy = _mm_sub_ps(_mm_load_ps(p.y), r[0][1]);
  __m128 apz = _mm_sub_ps(_mm_load_ps(p.z), r[0][2]);
  __m128 s = _mm_add_ps(dot3(apx, apy, apz, r[3][0], r[3][1], r[3][2]), r[3][3]);
  __m128 w = dot3(apx, apy, apz, r[4][0], r[4][1], r[4][2]);
  __m128 inside = _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(s, zero), _mm_cmpge_ps(w, zero)),
                             _mm_cmple_ps(_mm_add_ps(s, w), one));
  auto residual = [](__m128 x, __m128 f, __m128 e) { return _mm_sub_ps(x, _mm_mul_ps(f, e)); };
  __m128 qx = residual(residual(apx, s, abx), w, acx);
  __m128 qy = residual(residual(apy, s, aby), w, acy);
  __m128 qz = residual(residual(apz, s, abz), w, acz);
  __m128 plane = dot3(qx, qy, qz, qx, qy, qz);
  auto segment = [&](__m128 x, __m128 y, __m128 z, __m128 ex, __m128 ey, __m128 ez, __m128 inv) {
    __m128 f = clamp(_mm_mul_ps(dot3(x, y, z, ex, ey, ez), inv));
    __m128 dx = residual(x, f, ex), dy = residual(y, f, ey), dz = residual(z, f, ez);
    return dot3(dx, dy, dz, dx, dy, dz);
  };
  __m128 edge = segment(apx, apy, apz, abx, aby, abz, r[0][3]);
  edge = _mm_min_ps(edge, segment(apx, apy, apz, acx, acy, acz, r[1][3]));
  __m128 bpx = _mm_sub_ps(apx, abx), bpy = _mm_sub_ps(apy, aby), bpz = _mm_sub_ps(apz, abz);
  __m128 bcx = _mm_sub_ps(acx, abx), bcy = _mm_sub_ps(acy, aby), bcz = _mm_sub_ps(acz, abz);
  edge = _mm_min_ps(edge, segment(bpx, bpy, bpz, bcx, bcy, bcz, r[2][3]));
  __m128 result =
      _mm_or_ps(_mm_and_ps(inside, _mm_min_ps(plane, edge)), _mm_andnot_ps(inside, edge));
  _mm_storeu_ps(out, result);
}
#else
inline void triangleDistanceSquared4(const Points4& p, const PreparedTriangle* const t[4],
                                     float* out) {
  for (int l = 0; l < 4; ++l)
    out[l] = triangleDistanceSquared(glm::vec3(p.x[l], p.y[l], p.z[l]), *t[l]);
}
#endif

} // namespace gs
