#pragma once
// Minimal fork-join parallelism for the CPU reference stages. No pool is kept: on the 2-core
// machines this targets, a spawn costs ~20 us, far below any stage worth splitting.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace gs {

// Threads to use when an options struct says 0 ("all"): hardware concurrency, at least 1.
inline unsigned defaultThreadCount() { return std::max(1u, std::thread::hardware_concurrency()); }

// Calls body(begin, end) on disjoint chunks covering [0, count), `grain` items at a time, from up
// to `threads` threads (0 = all). Chunks are handed out dynamically, so uneven work balances.
// body must not throw.
template <typename Body>
void parallelForChunks(size_t count, size_t grain, unsigned threads, const Body& body) {
  if (count == 0)
    return;
  grain = std::max<size_t>(1, grain);
  unsigned workers = threads ? threads : defaultThreadCount();
  workers = unsigned(std::min<size_t>(workers, (count + grain - 1) / grain));
  if (workers <= 1) {
    body(size_t(0), count);
    return;
  }
  std::atomic<size_t> next{0};
  auto run = [&] {
    for (;;) {
      size_t begin = next.fetch_add(grain, std::memory_order_relaxed);
      if (begin >= count)
        return;
      body(begin, std::min(count, begin + grain));
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (unsigned i = 1; i < workers; ++i)
    pool.emplace_back(run);
  run();
  for (std::thread& t : pool)
    t.join();
}

// Calls body(i) for each i in [0, count).
template <typename Body>
void parallelFor(size_t count, size_t grain, unsigned threads, const Body& body) {
  parallelForChunks(count, grain, threads, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i)
      body(i);
  });
}

} // namespace gs
