// peakcast — report.md of a sweep: tables grouped by scene as in the paper, the ground-truth
// convergence records, and the equal-quality speedup of every mode over postclass (H2, H3).
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "eval/sweep/results_table.h"
#include "eval/sweep/sweep.h"
#include "core/json_reader.h"

namespace peakcast::eval {

/// Equal-quality speedup of `row` over the postclass rows `post` of the same scene, precision
/// and W: the Δt at which postclass's RMSE equals the row's (log-log interpolation between the
/// bracketing postclass Δt), postclass's time there (log-log), and their ratio.
struct EqualQuality {
  enum class Kind { kInterpolated, kBeyondFinest, kBeyondCoarsest, kNoPostclass } kind = Kind::kNoPostclass;
  double postclassDt = 0.0;    ///< Δt* (or the finest/coarsest swept Δt when beyond)
  double postclassTime = 0.0;  ///< t_post(Δt*)
  double speedup = 0.0;        ///< t_post(Δt*) / t_row (a lower bound when kBeyondFinest)
};
EqualQuality equalQualitySpeedup(const ResultRow& row, const std::vector<ResultRow>& post);

/// The quality metrics an equal-quality comparison can be made under (docs/algorithms.md §13.1).
enum class QualityMetric { kRmse, kFlip, kF1 };
const char* qualityMetricName(QualityMetric m);  ///< "RMSE vs gt", "FLIP vs gt", "feature F1"
/// The row's value of `m` (NaN where the row has none).
double qualityOf(const ResultRow& r, QualityMetric m);

/// §13.1's equal quality under a metric: the smallest k ∈ {1, 2, 4, …, 64} such that postclass at
/// Δt/k (a row of the same scene, precision, backend, W and size) is at least as good as `row`
/// (≥ for F1, ≤ for RMSE and FLIP); speed-up = t(postclass at Δt/k) / t(row).
struct EqualQualityK {
  enum class Kind {
    kFound,         ///< k and speedup as defined
    kBeyondFinest,  ///< no swept Δt/k is as good: k > kMax, speedup ≥ the value (finest postclass)
    kNoPostclass,   ///< no postclass row at any Δt/k, or the metric is missing
  } kind = Kind::kNoPostclass;
  int k = 0;     ///< kFound: k_eq; kBeyondFinest: the largest k swept
  double postclassDt = 0.0, postclassTime = 0.0, speedup = 0.0;
};
EqualQualityK equalQualityK(const ResultRow& row, const std::vector<ResultRow>& rows, QualityMetric metric);

/// A ground truth's measured convergence (its record's levels, ground_truth.h): the order
/// p_k = log2(d_{k−1} / d_k) of consecutive max-abs differences, and the finest level's remaining
/// error at the last measured order, d_last / (2^p − 1) (NaN with fewer than two differences).
struct TruthConvergence {
  std::vector<double> orders;
  double remaining = std::nan("");
};
TruthConvergence truthConvergence(const io::Json& record);

/// The Δt-independent cost of a frame: t(Δt) = a + b/Δt fitted by least squares over the rows
/// of one scene, mode, backend, precision, Δs, W, peak opacity and size (≥ 3 Δt).
struct FixedCost {
  std::string scene, mode, peakOpacity;
  std::optional<double> ds;
  std::optional<int> tfRes;
  int points = 0;
  double a = 0.0, b = 0.0;            ///< seconds, seconds·Δt
  double shareAtLargestDt = 0.0;      ///< a / t at the largest swept Δt
  double maxRelResidual = 0.0;        ///< max |fit − t| / t over the rows
};
std::vector<FixedCost> fixedFrameCosts(const std::vector<ResultRow>& rows);

/// The Δt-independent cost measured directly: a frame of `mode` on `scene` with Δt longer than
/// every ray's path through the box (at most two segments per ray), median of the spec's
/// repeats, Δs and rule as the rows the fit groups (Δs the spec's first, rule `constant`).
/// Where the per-sample cost depends on Δt (cache locality), the fit's intercept a is not this.
struct OneSegmentCost {
  std::string scene, mode;
  std::optional<double> ds;
  double dt = 0.0, timeMedian = 0.0;
  std::uint64_t segments = 0, raysHit = 0;
};
io::Json oneSegmentJson(const OneSegmentCost& c);

std::string renderReport(const SweepSpec& spec, const std::vector<ResultRow>& rows,
                         const std::vector<io::Json>& groundTruths, const io::Json& notApplicable,
                         const std::vector<io::Json>& featureTruths = {},
                         const std::vector<OneSegmentCost>& oneSegment = {});

}  // namespace peakcast::eval
