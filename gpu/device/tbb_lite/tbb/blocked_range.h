// peakcast GPU bundle (gpu/device/README.md) — tbb::blocked_range for the sources the bundle
// compiles, without oneTBB: a half-open range [begin, end) and its grain size. Only what
// peakcast's own sources call.
#pragma once

#include <cstddef>

namespace tbb {

template <class Value>
class blocked_range {
 public:
  using const_iterator = Value;
  using size_type = std::size_t;

  blocked_range(Value begin, Value end, size_type grainsize = 1) : begin_(begin), end_(end), grainsize_(grainsize) {}

  const_iterator begin() const { return begin_; }
  const_iterator end() const { return end_; }
  size_type size() const { return end_ > begin_ ? size_type(end_ - begin_) : 0; }
  size_type grainsize() const { return grainsize_; }
  bool empty() const { return !(begin_ < end_); }

 private:
  Value begin_, end_;
  size_type grainsize_;
};

}  // namespace tbb
