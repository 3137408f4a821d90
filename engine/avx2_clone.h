#pragma once
// GS_AVX2_CLONE compiles a function also for AVX2, chosen at load time (GCC / Clang function
// multiversioning, glibc ifunc) when the build targets baseline x86-64: twice the SSE2 lanes.
// AVX2 without FMA runs the same IEEE operations in the same order (no contraction is possible
// without FMA), so both versions give the same bits, and the GPU comparison tests see the same
// CPU results on every machine. Private to engine/.
#if defined(__GNUC__) && defined(__x86_64__) && defined(__linux__) && !defined(__AVX2__)
#define GS_AVX2_CLONE __attribute__((target_clones("avx2", "default")))
#else
#define GS_AVX2_CLONE
#endif

#include <bit>
#include <cstdint>

namespace gs {

// keep ? a : b for floats, as bit masks. GCC (with its default trapping math) keeps a float
// select, or an operation guarded by one, as control flow and then does not vectorise the loop;
// this form it does. The result is a or b bit for bit.
inline float selectBits(bool keep, float a, float b) {
  const uint32_t mask = 0u - uint32_t(keep);
  return std::bit_cast<float>((std::bit_cast<uint32_t>(a) & mask) |
                              (std::bit_cast<uint32_t>(b) & ~mask));
}

} // namespace gs
