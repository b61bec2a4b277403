// peakcast — claims.md: the paper's claims (ALGORITHMS.md §16, H1–H19) evaluated on a sweep's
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
};

/// Evaluates every hypothesis of §16 that results.csv rows can decide (H1, H2, H3, H5, H14),
/// and, with per-segment statistics (segment_stats.h), H6 and H12; the others are listed as
/// not measurable from a sweep, with what they need.
std::vector<ClaimResult> evaluateClaims(const std::vector<ResultRow>& rows,
                                        const std::vector<SegmentStats>& segments = {});
std::string renderClaims(const std::vector<ClaimResult>& claims);

}  // namespace peakcast::eval
