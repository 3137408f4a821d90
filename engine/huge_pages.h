#pragma once
// Large arrays backed by transparent huge pages. On the virtual machines this engine is developed
// and tested on, faulting in fresh memory 4 KiB at a time costs about 10 ms per MiB (measured:
// 64 MiB first touched in 650 ms, against 20-30 ms with 2 MiB pages), more than most stages
// spend computing; the kernel's THP mode there is `madvise`, so it has to be asked per range.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <memory>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "parallel.h"

namespace gs {

// Asks the kernel to back [data, data + bytes) with huge pages. A hint: ignored where unsupported.
inline void adviseHugePages(const void* data, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr uintptr_t kPage = 4096;
  uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kPage - 1) & ~(kPage - 1);
  uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kPage - 1);
  if (bytes >= (size_t(2) << 20) && end > begin)
    madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

// v.resize(count), with new storage advised onto huge pages before it is touched when v has to
// grow (its contents are moved over).
template <typename T>
void resizeHuge(std::vector<T>& v, size_t count) {
  if (v.capacity() < count) {
    std::vector<T> grown;
    grown.reserve(count);
    adviseHugePages(grown.data(), count * sizeof(T));
    grown.insert(grown.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
    v.swap(grown);
  }
  v.resize(count);
}

// Makes v hold count copies of value, reusing v's storage when it is large enough. Fresh storage
// is advised onto huge pages and then faulted in from `threads` threads at once
// (MADV_POPULATE_WRITE, Linux 5.14; older kernels refuse it and the fill faults the pages in on
// one thread): for a 512^3 field, half a gigabyte, the faults cost more than computing it.
template <typename T>
void allocateHuge(std::vector<T>& v, size_t count, const T& value, unsigned threads = 1) {
  if (v.capacity() < count) {
    v = std::vector<T>();
    v.reserve(count);
    adviseHugePages(v.data(), count * sizeof(T));
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
    constexpr uintptr_t kPage = 4096;
    constexpr size_t kChunk = size_t(16) << 20; // a multiple of the 2 MiB huge page
    uintptr_t begin = (reinterpret_cast<uintptr_t>(v.data()) + kPage - 1) & ~(kPage - 1);
    uintptr_t end = reinterpret_cast<uintptr_t>(v.data() + count) & ~(kPage - 1);
    if (threads != 1 && end > begin)
      parallelFor((end - begin + kChunk - 1) / kChunk, 1, threads, [&](size_t c) {
        uintptr_t from = begin + c * kChunk;
        madvise(reinterpret_cast<void*>(from), std::min<size_t>(kChunk, end - from),
                MADV_POPULATE_WRITE); // a hint too
      });
#endif
  }
  v.assign(count, value);
}

// A fixed-size array of trivially constructible T left uninitialised (for scratch that is
// written before it is read), advised onto huge pages.
template <typename T>
class HugeArray {
public:
  HugeArray() = default;
  explicit HugeArray(size_t count) : data_(new T[count]), size_(count) {
    adviseHugePages(data_.get(), count * sizeof(T));
  }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  size_t size() const { return size_; }

private:
  std::unique_ptr<T[]> data_;
  size_t size_ = 0;
};

} // namespace gs
