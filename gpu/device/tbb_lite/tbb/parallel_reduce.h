// peakcast GPU bundle (gpu/device/README.md) — tbb::parallel_reduce (the functional form:
// identity, body(range, value) → value, reduction(a, b) → value) on std::threads: one partial
// per chunk, joined left to right in range order.
#pragma once

#include <vector>

#include "tbb/blocked_range.h"
#include "tbb/detail_threads.h"

namespace tbb {

template <class Value, class T, class Body, class Reduction>
T parallel_reduce(const blocked_range<Value>& range, const T& identity, const Body& body, const Reduction& reduction) {
  std::vector<T> partial(lite::threadBudget(), identity);
  const std::size_t chunks =
      lite::runChunks(range, [&](std::size_t c, const blocked_range<Value>& r) { partial[c] = body(r, identity); });
  T result = identity;
  for (std::size_t c = 0; c < chunks; ++c) result = reduction(result, partial[c]);
  return result;
}

}  // namespace tbb
