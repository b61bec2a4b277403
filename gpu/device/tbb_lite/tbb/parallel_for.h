// peakcast GPU bundle (gpu/device/README.md) — tbb::parallel_for over a blocked_range on
// std::threads (detail_threads.h). Bodies must be safe to run concurrently on disjoint
// sub-ranges, as under TBB; peakcast's are (I8: images do not depend on the thread count).
#pragma once

#include "tbb/blocked_range.h"
#include "tbb/detail_threads.h"

namespace tbb {

template <class Value, class Body>
void parallel_for(const blocked_range<Value>& range, const Body& body) {
  lite::runChunks(range, [&](std::size_t, const blocked_range<Value>& r) { body(r); });
}

}  // namespace tbb
