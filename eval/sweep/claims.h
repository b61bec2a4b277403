// peakcast — claims.md: the paper's claims (docs/algorithms.md §16, H1–H19) evaluated on a sweep's
// rows. Each claim is confirmed, refuted or not measurable, with the numbers and the reason.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "eval/sweep/ambiguity.h"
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
  /// Set when the verdict rests on errors against a ground truth that did not converge (#24):
  /// what did not converge, by how much; renderClaims shows it beside the verdict.
  std::string caveat;
};

/// One frame of a rendered figure (eval/sweep/figure.h) as the claims read it (H7, H16).
struct FigureFrameEvidence {
  std::string label, mode;
  double dt = 0.0;
  std::optional<double> ds;
  bool tfPatched = false;          ///< the frame's patch replaces the transfer function (e.g. rasterised)
  double timeMedian = 0.0;         ///< seconds, rays only
  double rmseVsReference = 0.0;    ///< RMSE over RGBA against the figure's reference frame
  std::vector<std::uint8_t> mask;  ///< per pixel, row-major: alpha > 0.05 (H16's feature mask)
};

/// A figure the sweep rendered: its scene (the file name, as results.csv's scene column), the
/// reference frame's label and the frames.
struct FigureEvidence {
  std::string scene, reference;
  std::vector<FigureFrameEvidence> frames;
};

/// H18's prediction for a scene from its feature truth (oracle::FeatureStep): the composite
/// bandwidth ν = ν(ρ)·max|f'| (cycles per world unit), ν(ρ) (cycles per unit u), max|f'| (u per
/// world unit) and the voxel size; the knee is predicted at Δt = 1/(2ν).
struct SceneBandwidth {
  std::string scene;
  double bandwidth = 0.0, tfBandwidth = 0.0, maxSlope = 0.0, voxel = 1.0;
};

/// H18's measured knee of E(Δt) (errors at ascending Δt): the largest swept Δt_i such that the
/// log-log slope of E between every consecutive pair at or below Δt_i is ≥ `minSlope` (the
/// converging regime, first order for postclass with tag rule back, reaches up to there). `below`
/// when even the two smallest Δt converge slower (the knee lies under the swept range), `above`
/// when every pair converges (over it).
struct ErrorKnee {
  enum class Where { kInside, kBelow, kAbove, kUnknown } where = Where::kUnknown;
  double dt = 0.0;                 ///< Δt_i (kInside, kAbove: the largest swept Δt)
  std::vector<double> slopes;      ///< per consecutive pair, ascending Δt
};
ErrorKnee errorKnee(const std::vector<double>& dt, const std::vector<double>& error, double minSlope = 0.75);

/// Evaluates every hypothesis of §16 that results.csv rows can decide (H1, H2, H3, H5, H14;
/// the figure claims H8, H10, H11, H13, H15 from the rows of the scenes that stand for the
/// paper's figures, matched by scene stem: ftle_pair, cosmo_pair, vortex_jet, ct_phantom,
/// combustion4), and, with per-segment statistics (segment_stats.h), H6, H12 and H17; the
/// others are listed as not measurable from a sweep, with what they need. H2, H3, H8, H10 and
/// H11 get one verdict per metric and peak-opacity rule (docs/algorithms.md §13.1).
/// With figures (H7 on the Fig. 5 scene's analytic chord vs rasterised DDA frames, H16 on any
/// figure with two frames of one mode and Δt at Δs and Δs/2) and bandwidths (H18 on the
/// postclass rows of ftle_pair); H4 from the rows of the H4 grid (peak-chord, W 1024, Δt 2,
/// Δs 2 against every row of equal or lower time on its scene); H9 from the one-channel
/// scene's peak-separable and peak1d rows (time) and the ambiguity statistics (where the
/// separable and chord images differ).
/// What the claims read besides the rows; each part may be empty (its claims are then not
/// measurable, with what they need).
struct ClaimEvidence {
  std::vector<SegmentStats> segments;      ///< per-segment statistics (H6, H12, H17)
  std::vector<FigureEvidence> figures;     ///< rendered figures (H7, H16)
  std::vector<SceneBandwidth> bandwidths;  ///< feature-truth bandwidths (H18)
  std::vector<AmbiguityStats> ambiguity;   ///< separable double crossings (H9)
};

std::vector<ClaimResult> evaluateClaims(const std::vector<ResultRow>& rows, const ClaimEvidence& evidence = {});
std::string renderClaims(const std::vector<ClaimResult>& claims);

}  // namespace peakcast::eval
