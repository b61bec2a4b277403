// peakcast — exact empty-space skipping and monotonic-segment skipping (docs/algorithms.md §14.4).
//
// Empty space: the ray walks the macrocell grid (src/volume/macrocells.h) and collects runs
// of consecutive macrocells over whose union box of TF ranges the function the mode evaluates
// is zero (TfBound, src/tf/tf_bound.h, with the mode's lookup rule and widening). A segment
// whose whole footprint — [t0, t1], or peak-spline's stencil [t_{i−1}, t_{i+2}] — lies inside
// one run would have had α = 0, an exact no-op (§1.5), so the march loop skips it without
// evaluating anything. Samples stay anchored (t_k = kΔt), so skipping never moves one, and
// images are bit-identical with skipping on and off (I7).
//
// Monotonic segments (the paper's future work, made exact): a peak search on a segment whose
// TF-space hull has max a ≤ a(f0) returns its first sample s = 0 (strict '>' keeps the first
// maximum, C5), so the search is replaced by that one sample. The mirror case a ≤ a(f1) is
// not exact: an interior segment never samples s = 1 (C5 half-open) and a plateau can tie.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include <glm/vec3.hpp>

#include "integrators/mode_facts.h"
#include "peakcast/scene.h"
#include "tf/preint_table.h"
#include "tf/tf_bound.h"
#include "volume/macrocells.h"

namespace peakcast {

/// Everything skipping needs for one render, built once before any ray (§14.5).
class SkipContext {
 public:
  SkipContext(const Scene& scene, const SkipPolicy& policy, bool emptyOn, bool monotonicOn, int macrocellSize);

  const SkipPolicy& policy() const { return policy_; }
  const TfBound& bound() const { return bound_; }
  bool emptyEnabled() const { return emptyOn_; }
  bool monotonicEnabled() const { return monotonicOn_; }
  const MacrocellGrid& cells() const { return cells_; }

  /// True when the mode's function is zero over the box [lo, hi] after the policy's widening.
  bool zeroOver(const double* lo, const double* hi) const;
  bool cellZero(std::int64_t c) const { return ownZero_[std::size_t(c)] != 0; }

  /// World point → macrocell coordinate (index space / B), for the traversal.
  glm::dvec3 toCell(const glm::dvec3& p) const { return (p - origin_) * invSpacing_ / double(cells_.size()); }
  glm::dvec3 cellScale() const { return invSpacing_ / double(cells_.size()); }
  std::uint64_t bytes() const { return cells_.bytes() + ownZero_.size(); }

 private:
  SkipPolicy policy_;
  bool emptyOn_, monotonicOn_;
  TfBound bound_;
  MacrocellGrid cells_;
  std::vector<std::uint8_t> ownZero_;
  glm::dvec3 origin_, invSpacing_;
};

/// The runs of skippable macrocells along one ray, in increasing t, from a 3-D DDA over the
/// macrocell grid in double. Each run [a, b] is maximal: the union of its macrocells' boxes
/// is zero for the mode, and adding the next macrocell would break that.
class EmptyRuns {
 public:
  EmptyRuns(const SkipContext& s, const glm::dvec3& o, const glm::dvec3& d, double tIn, double tOut);
  /// The next run, or false when the ray has none left.
  bool next(double& a, double& b);

 private:
  /// Current macrocell's [enter, exit]; false past t_out.
  bool current(std::int64_t& c, double& enter, double& exit) const;
  void advance();

  const SkipContext& s_;
  double tOut_;
  glm::ivec3 cell_{0}, step_{0};
  glm::dvec3 tMax_{0.0}, tDelta_{0.0};
  double tEnter_ = 0.0;
  bool done_ = false;
};

/// Per-ray skipping state for the march loop: the current run and the counters.
struct RaySkip {
  const SkipContext* ctx = nullptr;
  EmptyRuns* runs = nullptr;
  double runA = 0.0, runB = -std::numeric_limits<double>::infinity();
  bool haveRun = true;  ///< until runs->next() says there are no more
  std::uint64_t skippedEmpty = 0, skippedMonotonic = 0;

  /// True when a segment with footprint [lo, hi] lies in one empty run.
  bool skips(double lo, double hi) {
    while (haveRun && runB <= lo) haveRun = runs->next(runA, runB);
    return haveRun && runA <= lo && hi <= runB;
  }
};

}  // namespace peakcast
