// peakcast — report.md of a sweep: tables grouped by scene as in the paper, the ground-truth
// convergence records, and the equal-quality speedup of every mode over postclass (H2, H3).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "eval/sweep/results_table.h"
#include "eval/sweep/sweep.h"
#include "io/json_reader.h"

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

std::string renderReport(const SweepSpec& spec, const std::vector<ResultRow>& rows,
                         const std::vector<io::Json>& groundTruths, const io::Json& notApplicable);

}  // namespace peakcast::eval
