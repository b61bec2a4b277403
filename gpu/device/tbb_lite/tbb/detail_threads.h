// peakcast GPU bundle (gpu/device/README.md) — how tbb_lite runs a range: split into at most
// one contiguous chunk per hardware thread (never below the range's grain size), each on its
// own std::thread, the first on the caller's. The first exception a chunk throws is rethrown
// after every chunk has finished, as TBB does. Nested calls run serially on their thread, so
// a parallel body that calls parallel_for does not multiply the threads.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "tbb/blocked_range.h"

namespace tbb::lite {

inline thread_local bool tInsideParallel = false;

/// Threads a range may use: hardware_concurrency (1 when unknown), or 1 inside a parallel body.
inline std::size_t threadBudget() {
  if (tInsideParallel) return 1;
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : std::size_t(n);
}

/// Calls run(chunk_index, sub_range) for the chunks of `range`; returns the chunk count.
template <class Value, class Run>
std::size_t runChunks(const blocked_range<Value>& range, const Run& run) {
  const std::size_t n = range.size();
  if (n == 0) return 0;
  const std::size_t grain = std::max<std::size_t>(1, range.grainsize());
  const std::size_t chunks = std::max<std::size_t>(1, std::min(threadBudget(), (n + grain - 1) / grain));
  const auto sub = [&](std::size_t c) {
    const Value lo = Value(range.begin() + (n * c) / chunks);
    const Value hi = Value(range.begin() + (n * (c + 1)) / chunks);
    return blocked_range<Value>(lo, hi, range.grainsize());
  };
  if (chunks == 1) {
    run(std::size_t(0), range);
    return 1;
  }
  std::exception_ptr first;
  std::mutex m;
  const auto guarded = [&](std::size_t c) {
    const bool outer = tInsideParallel;
    tInsideParallel = true;
    try {
      run(c, sub(c));
    } catch (...) {
      std::lock_guard<std::mutex> lock(m);
      if (!first) first = std::current_exception();
    }
    tInsideParallel = outer;
  };
  std::vector<std::thread> workers;
  workers.reserve(chunks - 1);
  for (std::size_t c = 1; c < chunks; ++c) workers.emplace_back(guarded, c);
  guarded(0);
  for (std::thread& t : workers) t.join();
  if (first) std::rethrow_exception(first);
  return chunks;
}

}  // namespace tbb::lite
