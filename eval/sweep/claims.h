// peakcast — claims.md: the paper's claims (docs/algorithms.md §16, H1–H19) evaluated on a sweep's
// rows. Each claim is confirmed, refuted or not measurable, with the numbers and the reason.
#pragma once

#include <string>
#include <vector>

#include "eval/sweep/results_table.h"
#include "eval/sweep/segment_stats.h"

namespace peakcast::eval {

enum class Verdict { kConfirmed, kRefuted, kNotMeasurable };
const char* verdictName(Verdict v);

struct ClaimResult {
  std::string id, hypothesis, measured, why;
  Verdict verdict = Verdict::kNotMeasurable;
  /// The metric the verdict rests on (docs/algorithms.md §13.1: every verdict names one), e.g.
  /// "feature F1", "FLIP vs gt", "RMSE vs gt", "median frame time".
  std::string metric;
};

/// Evaluates every hypothesis of §16 that results.csv rows can decide (H1, H2, H3, H5, H14;
/// the figure claims H8, H10, H11, H13, H15 from the rows of the scenes that stand for the
/// paper's figures, matched by scene stem: ftle_pair, cosmo_pair, vortex_jet, ct_phantom,
/// combustion4), and, with per-segment statistics (segment_stats.h), H6, H12 and H17; the
/// others are listed as not measurable from a sweep, with what they need. H2, H3, H8, H10 and
/// H11 get one verdict per metric and peak-opacity rule (docs/algorithms.md §13.1).
std::vector<ClaimResult> evaluateClaims(const std::vector<ResultRow>& rows,
                                        const std::vector<SegmentStats>& segments = {});
std::string renderClaims(const std::vector<ClaimResult>& claims);

}  // namespace peakcast::eval
