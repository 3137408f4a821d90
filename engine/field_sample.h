#pragma once
// ScalarField::sample (engine/grid.h) as an inline function (grid.cpp's sample calls it), for loops
// that sample the field hundreds of thousands of times per regeneration (pushing a garment out of
// the body, tension's re-derived distances): it inlines into their kernels, which are also compiled
// for AVX2, where the out-of-line sample with the baseline build's float floor costs dozens of
// instructions more. The same shared arithmetic (engine/shared/gs_shared.h) in the same order: the
// same bits. Private to engine/.
#include <cstddef>

#include <glm/common.hpp>

#include "avx2_clone.h" // GS_AVX2_CLONE, for the kernels that inline this
#include "grid.h"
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

} // namespace gs
