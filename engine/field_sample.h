#pragma once
// ScalarField::sample (engine/grid.h) as an inline function (grid.cpp's sample calls it), for loops
// that sample the field hundreds of thousands of times per regeneration (pushing a garment out of
// the body, tension's re-derived distances): it inlines into their kernels, which are also compiled
// for AVX2, where the out-of-line sample with the baseline build's float floor costs dozens of
// instructions more. The same shared arithmetic (engine/shared/gs_shared.h) in the same order: the
// same bits. Private to engine/.
#include <cstddef>

#include <glm/common.hpp>

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define GS_FIELD_SAMPLE_AVX2 1
#endif

#include "avx2_clone.h" // GS_AVX2_CLONE, for the kernels that inline this
#include "grid.h"
#include "pixel_grid.h"
#include "shared/gs_shared.h"

namespace gs {

// field.sample(p), bit for bit.
[[gnu::always_inline]] inline float sampleFieldInline(const ScalarField& field, glm::vec3 p) {
  const GridSpec& g = field.grid;
  glm::ivec3 c;
  glm::vec3 t;
  shared::trilinearSetup(p, g.origin, g.voxel, g.dims, c, t);
  const glm::ivec3 c1 = glm::min(c + 1, g.dims - 1);
  const size_t x0 = size_t(c.x), x1 = size_t(c1.x);
  const size_t row = size_t(g.dims.x), layer = row * size_t(g.dims.y);
  const float* v0 = field.values.data() + size_t(c.y) * row + size_t(c.z) * layer;
  const float* v1 = field.values.data() + size_t(c1.y) * row + size_t(c.z) * layer;
  const float* v2 = field.values.data() + size_t(c.y) * row + size_t(c1.z) * layer;
  const float* v3 = field.values.data() + size_t(c1.y) * row + size_t(c1.z) * layer;
  return shared::trilinearBlend(v0[x0], v0[x1], v1[x0], v1[x1], v2[x0], v2[x1], v3[x0], v3[x1], t);
}

#if GS_FIELD_SAMPLE_AVX2
// (y < x) ? y : x and (x < y) ? y : x, as glm::min(x, y) / std::min and glm::max(x, y) /
// std::max give them (MINPS / MAXPS return their second operand unless the first wins strictly),
// so that -0 and NaN come out as in the scalar code.
__attribute__((target("avx2"))) inline __m256 minOf(__m256 x, __m256 y) {
  return _mm256_min_ps(y, x);
}
__attribute__((target("avx2"))) inline __m256 maxOf(__m256 x, __m256 y) {
  return _mm256_max_ps(y, x);
}

// All ones in lane q where bit q of `bits` is set, else zero (a mask for blends and masked
// stores).
__attribute__((target("avx2"))) inline __m256i laneMask(int bits) {
  return _mm256_cmpgt_epi32(
      _mm256_and_si256(_mm256_set1_epi32(bits), _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128)),
      _mm256_setzero_si256());
}

// Pixel centres x = origin.x + pixel * i of columns i .. i + 7 (PixelGrid::centre, bit for bit).
__attribute__((target("avx2"))) inline __m256 centresX(const PixelGrid& grid, int i) {
  const __m256 columns = _mm256_cvtepi32_ps(
      _mm256_add_epi32(_mm256_set1_epi32(i), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)));
  return _mm256_add_ps(_mm256_set1_ps(grid.origin.x),
                       _mm256_mul_ps(_mm256_set1_ps(grid.pixel), columns));
}

// glm::mix(a, b, s) = a * (1 - s) + b * s, lane by lane.
__attribute__((target("avx2"))) inline __m256 mix8(__m256 a, __m256 b, __m256 s) {
  return _mm256_add_ps(_mm256_mul_ps(a, _mm256_sub_ps(_mm256_set1_ps(1.0f), s)),
                       _mm256_mul_ps(b, s));
}
// values[x + y + z] per lane (y and z already scaled to rows and layers).
__attribute__((target("avx2"))) inline __m256 gather8(const float* values, __m256i x, __m256i y,
                                                      __m256i z) {
  return _mm256_i32gather_ps(values, _mm256_add_epi32(x, _mm256_add_epi32(y, z)), 4);
}

// sampleFieldInline at 8 points (x, y, z lanes) at once, each lane's bits those of the scalar
// sample: trilinearSetup's and trilinearBlend's IEEE operations in the same order (AVX2 without
// FMA contracts nothing). Needs fewer than 2^31 samples (32-bit gather offsets) and an AVX2 CPU.
__attribute__((target("avx2"))) inline __m256 sampleField8(const ScalarField& field, __m256 x,
                                                           __m256 y, __m256 z) {
  const GridSpec& g = field.grid;
  const __m256 zero = _mm256_setzero_ps();
  const __m256 voxel = _mm256_set1_ps(g.voxel);
  const __m256i oneI = _mm256_set1_epi32(1);
  __m256i c[3], c1[3];
  __m256 t[3];
  const __m256 p[3] = {x, y, z};
  for (int a = 0; a < 3; ++a) {
    const __m256 gp =
        minOf(maxOf(_mm256_div_ps(_mm256_sub_ps(p[a], _mm256_set1_ps(g.origin[a])), voxel), zero),
              _mm256_set1_ps(float(g.dims[a] - 1)));
    c[a] = _mm256_min_epi32(_mm256_cvttps_epi32(_mm256_floor_ps(gp)),
                            _mm256_set1_epi32(glm::max(g.dims[a] - 2, 0)));
    t[a] = _mm256_sub_ps(gp, _mm256_cvtepi32_ps(c[a]));
    c1[a] = _mm256_min_epi32(_mm256_add_epi32(c[a], oneI), _mm256_set1_epi32(g.dims[a] - 1));
  }
  const __m256i row = _mm256_set1_epi32(g.dims.x), layer = _mm256_set1_epi32(g.dims.x * g.dims.y);
  const __m256i y0 = _mm256_mullo_epi32(c[1], row), y1 = _mm256_mullo_epi32(c1[1], row);
  const __m256i z0 = _mm256_mullo_epi32(c[2], layer), z1 = _mm256_mullo_epi32(c1[2], layer);
  const float* v = field.values.data();
  const __m256 x00 = mix8(gather8(v, c[0], y0, z0), gather8(v, c1[0], y0, z0), t[0]);
  const __m256 x10 = mix8(gather8(v, c[0], y1, z0), gather8(v, c1[0], y1, z0), t[0]);
  const __m256 x01 = mix8(gather8(v, c[0], y0, z1), gather8(v, c1[0], y0, z1), t[0]);
  const __m256 x11 = mix8(gather8(v, c[0], y1, z1), gather8(v, c1[0], y1, z1), t[0]);
  return mix8(mix8(x00, x10, t[1]), mix8(x01, x11, t[1]), t[2]);
}
#endif

} // namespace gs
