#include "render/skipping.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace peakcast {

SkipContext::SkipContext(const Scene& scene, const SkipPolicy& policy, bool emptyOn, bool monotonicOn,
                         int macrocellSize)
    : policy_(policy),
      emptyOn_(emptyOn && policy.empty),
      monotonicOn_(monotonicOn && policy.monotonic),
      bound_(scene.tf, scene.render.precision == Precision::kDouble),
      origin_(scene.volume->origin),
      invSpacing_(1.0 / scene.volume->spacing) {
  if (!emptyOn_) return;
  cells_ = MacrocellGrid(*scene.volume, scene.tfSpace, macrocellSize);
  if (!cells_.informative()) {  // every axis analytic: no macrocell can be shown empty
    emptyOn_ = false;
    return;
  }
  ownZero_.assign(std::size_t(cells_.cellCount()), 0);
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, cells_.cellCount()),
                    [&](const tbb::blocked_range<std::int64_t>& r) {
                      for (std::int64_t c = r.begin(); c != r.end(); ++c)
                        ownZero_[std::size_t(c)] = zeroOver(cells_.lo(c), cells_.hi(c)) ? 1 : 0;
                    });
}

bool SkipContext::zeroOver(const double* lo, const double* hi) const {
  const int M = bound_.dims();
  double l[kMaxTfDims] = {}, h[kMaxTfDims] = {};
  for (int m = 0; m < M; ++m) {
    // peak-spline: the Hermite curve stays in the hull of its Bézier control points, whose
    // tangents are at most κr (S11, §14.4), so each axis widens by κr/3 (+1e-6 for rounding).
    const double spline = policy_.splineKappa > 0.0 ? policy_.splineKappa * (hi[m] - lo[m]) / 3.0 + 1e-6 : 0.0;
    l[m] = std::clamp(lo[m] - policy_.widen - spline, 0.0, 1.0);
    h[m] = std::clamp(hi[m] + policy_.widen + spline, 0.0, 1.0);
  }
  return bound_.maxOpacity(l, h, policy_.footprint) == 0.0;
}

EmptyRuns::EmptyRuns(const SkipContext& s, const glm::dvec3& o, const glm::dvec3& d, double tIn, double tOut)
    : s_(s), tOut_(tOut), tEnter_(tIn) {
  const glm::ivec3 n = s.cells().count();
  const glm::dvec3 m0 = s.toCell(o + d * tIn);
  const glm::dvec3 dm = d * s.cellScale();
  const double inf = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    cell_[a] = std::clamp(int(std::floor(m0[a])), 0, n[a] - 1);
    tDelta_[a] = dm[a] != 0.0 ? 1.0 / std::fabs(dm[a]) : inf;
    if (dm[a] > 0.0 && cell_[a] < n[a] - 1) {
      step_[a] = 1;
      tMax_[a] = tIn + (double(cell_[a] + 1) - m0[a]) / dm[a];
    } else if (dm[a] < 0.0 && cell_[a] > 0) {
      step_[a] = -1;
      tMax_[a] = tIn + (double(cell_[a]) - m0[a]) / dm[a];
    } else {
      step_[a] = dm[a] > 0.0 ? 1 : -1;
      tMax_[a] = inf;  // the last macrocell on this axis: the ray stays in it (clamp-to-edge)
    }
    tMax_[a] = std::max(tMax_[a], tIn);
  }
  done_ = !(tIn < tOut);
}

bool EmptyRuns::current(std::int64_t& c, double& enter, double& exit) const {
  if (done_) return false;
  c = s_.cells().index(cell_.x, cell_.y, cell_.z);
  enter = tEnter_;
  exit = std::min({tMax_.x, tMax_.y, tMax_.z, tOut_});
  return true;
}

void EmptyRuns::advance() {
  const int a = tMax_.x <= tMax_.y ? (tMax_.x <= tMax_.z ? 0 : 2) : (tMax_.y <= tMax_.z ? 1 : 2);
  tEnter_ = tMax_[a];
  if (!(tEnter_ < tOut_)) {
    done_ = true;
    return;
  }
  cell_[a] += step_[a];
  const int n = s_.cells().count()[a];
  if ((step_[a] > 0 && cell_[a] >= n - 1) || (step_[a] < 0 && cell_[a] <= 0))
    tMax_[a] = std::numeric_limits<double>::infinity();
  else
    tMax_[a] += tDelta_[a];
}

bool EmptyRuns::next(double& a, double& b) {
  const int M = s_.cells().dims();
  std::int64_t c;
  double enter, exit;
  for (;;) {
    if (!current(c, enter, exit)) return false;
    if (s_.cellZero(c)) break;
    advance();
  }
  double lo[kMaxTfDims] = {}, hi[kMaxTfDims] = {};
  for (int m = 0; m < M; ++m) {
    lo[m] = s_.cells().lo(c)[m];
    hi[m] = s_.cells().hi(c)[m];
  }
  a = enter;
  b = exit;
  advance();
  while (current(c, enter, exit) && s_.cellZero(c)) {
    double nl[kMaxTfDims] = {}, nh[kMaxTfDims] = {};
    bool grows = false;
    for (int m = 0; m < M; ++m) {
      nl[m] = std::min(lo[m], s_.cells().lo(c)[m]);
      nh[m] = std::max(hi[m], s_.cells().hi(c)[m]);
      grows = grows || nl[m] < lo[m] || nh[m] > hi[m];
    }
    if (grows && !s_.zeroOver(nl, nh)) break;  // that macrocell starts the next run
    std::copy(nl, nl + M, lo);
    std::copy(nh, nh + M, hi);
    b = exit;
    advance();
  }
  return true;
}

}  // namespace peakcast
