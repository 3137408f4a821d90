#pragma once
// A small team of threads for the CPU stages that run many short parallel loops in a row
// (propagate's multigrid, tension's smoothing). Private to engine/: not part of any stage's API.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

#include "parallel.h"

namespace gs {

// Threads kept for a whole stage that runs many short parallel loops (a multigrid V-cycle is a few
// dozen loops of ~0.1 ms each at 600^2); spawning threads for each (parallel.h) would cost a
// sizeable part of them. Workers sleep on an atomic between loops (C++20 wait / notify) and claim
// chunks with a ticket that carries the loop's number, so the caller never waits for a worker that
// has not started: on a busy machine a descheduled worker costs nothing, the caller just does its
// chunks. Both sides spin briefly (kSpinPauses) before they sleep: the next loop, or the last
// chunk, usually comes within microseconds, and waking a sleeping thread costs tens of them on a
// VM (the skirt's propagation at 1 mm on 2 vCPUs: 10.5-11.8 ms with the spin, 12.4-13.3 without).
class ThreadTeam {
public:
  explicit ThreadTeam(unsigned threads) {
    unsigned n = threads ? threads : defaultThreadCount();
    for (unsigned t = 1; t < n; ++t)
      workers_.emplace_back([this] { work(); });
  }
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;
  ~ThreadTeam() {
    stop_.store(true, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
    for (std::thread& t : workers_)
      t.join();
  }

  // As parallelForChunks: body(begin, end) on chunks of `grain` items covering [0, count), handed
  // out dynamically. Runs inline when there is a single chunk. body must not throw.
  template <typename Body>
  void forChunks(size_t count, size_t grain, const Body& body) {
    grain = std::max<size_t>(1, grain);
    if (count == 0)
      return;
    const size_t chunks = (count + grain - 1) / grain;
    if (workers_.empty() || chunks <= 1 || chunks >= (uint64_t(1) << 31)) {
      body(size_t(0), count);
      return;
    }
    job_ = [](const void* context, size_t begin, size_t end) {
      (*static_cast<const Body*>(context))(begin, end);
    };
    context_ = &body;
    count_ = count;
    grain_ = grain;
    chunks_.store(uint32_t(chunks), std::memory_order_relaxed);
    pending_.store(uint32_t(chunks), std::memory_order_relaxed);
    const uint32_t generation = generation_.load(std::memory_order_relaxed) + 1;
    ticket_.store(uint64_t(generation) << 32, std::memory_order_release);
    generation_.store(generation, std::memory_order_release);
    generation_.notify_all();
    runChunks(generation);
    // Only chunks already claimed can still be running.
    for (int spin = 0; spin < kSpinPauses && pending_.load(std::memory_order_acquire) != 0; ++spin)
      pause();
    for (uint32_t left = pending_.load(std::memory_order_acquire); left != 0;
         left = pending_.load(std::memory_order_acquire))
      pending_.wait(left, std::memory_order_acquire);
  }
  template <typename Body>
  void forEach(size_t count, size_t grain, const Body& body) {
    forChunks(count, grain, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i)
        body(i);
    });
  }

private:
  // About 80 us on the 2-vCPU AMD EPYC machines (20 ns a pause), a bound on the CPU time a waiting
  // thread burns before it sleeps.
  static constexpr int kSpinPauses = 4096;
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    asm volatile("yield");
#endif
  }
  // Claims and runs chunks of loop `generation` until none is left (or a later loop started).
  void runChunks(uint32_t generation) {
    uint64_t ticket = ticket_.load(std::memory_order_acquire);
    for (;;) {
      if (uint32_t(ticket >> 32) != generation ||
          uint32_t(ticket) >= chunks_.load(std::memory_order_relaxed))
        return;
      if (!ticket_.compare_exchange_weak(ticket, ticket + 1, std::memory_order_acq_rel,
                                         std::memory_order_acquire))
        continue;
      // A claimed chunk keeps pending_ above 0, so the loop's fields stay as they are.
      const size_t begin = size_t(uint32_t(ticket)) * grain_;
      job_(context_, begin, std::min(count_, begin + grain_));
      if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1)
        pending_.notify_one();
      ticket = ticket_.load(std::memory_order_acquire);
    }
  }
  void work() {
    uint32_t seen = 0;
    for (;;) {
      for (int spin = 0; spin < kSpinPauses && generation_.load(std::memory_order_relaxed) == seen;
           ++spin)
        pause();
      generation_.wait(seen, std::memory_order_acquire);
      seen = generation_.load(std::memory_order_acquire);
      if (stop_.load(std::memory_order_relaxed))
        return;
      runChunks(seen);
    }
  }

  std::vector<std::thread> workers_;
  std::atomic<uint32_t> generation_{0};
  std::atomic<uint64_t> ticket_{0};  // loop number << 32 | next chunk
  std::atomic<uint32_t> chunks_{0};  // of the current loop
  std::atomic<uint32_t> pending_{0}; // its chunks not finished
  std::atomic<bool> stop_{false};
  void (*job_)(const void*, size_t, size_t) = nullptr;
  const void* context_ = nullptr;
  size_t count_ = 0, grain_ = 1;
};

} // namespace gs
