#pragma once
// Sizing large output arrays. A fresh allocation of many megabytes is mapped page by page on
// first touch, and on virtual machines each 4 KiB page fault is costly: filling a 100 MB array
// for the first time can take longer than the meshing that writes it. Asking the kernel for
// transparent huge pages on such an allocation (before it is touched) makes that 512 times fewer
// faults. The advice is only a hint: contents and behaviour are the same without it.
#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace gs {

// v.resize(count), with a huge-page hint on the new storage when it is large and fresh.
template <typename T>
void resizeLarge(std::vector<T>& v, size_t count) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr size_t kHugePage = size_t(2) << 20, kWorthIt = size_t(4) << 20;
  if (v.empty() && count * sizeof(T) >= kWorthIt) {
    v.reserve(count);
    uintptr_t begin = reinterpret_cast<uintptr_t>(v.data());
    uintptr_t end = begin + count * sizeof(T);
    uintptr_t first = (begin + kHugePage - 1) & ~uintptr_t(kHugePage - 1);
    uintptr_t last = end & ~uintptr_t(kHugePage - 1);
    if (last > first)
      madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
  }
#endif
  v.resize(count);
}

} // namespace gs
