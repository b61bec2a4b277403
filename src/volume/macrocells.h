// peakcast — macrocells for exact empty-space skipping (docs/algorithms.md §14.4).
//
// A macrocell covers B×B×B grid cells. It stores, per TF axis, a closed interval of the
// normalised TF coordinate u_m that contains every value the sampler can return at any point
// of the macrocell, in either lane: the min/max over every node that can influence
// reconstruction there (the cell nodes plus an apron), normalised as the sampler normalises,
// widened by a margin that covers the float lane's rounding. The apron is 2 nodes for
// trilinear axes (1 for the trilinear stencil at the macrocell's upper faces, 1 for sample
// positions that float rounding moves across a face) and 3 for derived gradient-magnitude
// axes (§11.3: central differences reach one voxel further). An axis whose channel is
// analytic gets the whole range [0, 1]: no bound over a box is known for it.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "peakcast/transfer_function.h"
#include "peakcast/volume.h"

namespace peakcast {

class MacrocellGrid {
 public:
  static constexpr int kDefaultSize = 8;

  MacrocellGrid() = default;
  /// Builds the ranges of the axes of `space` over `volume` with macrocells of `size` cells
  /// (≥ 1). Deterministic; parallel over z slabs.
  MacrocellGrid(const Volume& volume, const TfSpace& space, int size);

  int size() const { return size_; }
  int dims() const { return dims_; }
  const glm::ivec3& count() const { return count_; }
  std::int64_t cellCount() const { return std::int64_t(count_.x) * count_.y * count_.z; }
  std::int64_t index(int cx, int cy, int cz) const {
    return cx + std::int64_t(count_.x) * (cy + std::int64_t(count_.y) * cz);
  }
  /// u range of axis m in macrocell c: [lo(c)[m], hi(c)[m]] ⊂ [0, 1].
  const double* lo(std::int64_t c) const { return &lo_[std::size_t(c) * dims_]; }
  const double* hi(std::int64_t c) const { return &hi_[std::size_t(c) * dims_]; }
  /// True when some axis has a bound narrower than [0, 1] somewhere (else skipping is moot).
  bool informative() const { return informative_; }
  /// Bytes held (the budget counts them).
  std::uint64_t bytes() const { return std::uint64_t(lo_.size() + hi_.size()) * sizeof(double); }

 private:
  int size_ = kDefaultSize, dims_ = 0;
  glm::ivec3 count_{0};
  std::vector<double> lo_, hi_;
  bool informative_ = false;
};

}  // namespace peakcast
