// peakcast — `peakcast tune`: the fastest settings of a scene that meet an error budget
// (#23 item 2): a coarse grid over mode × Δs × W × peak-opacity rule × Δt, then a bisection in
// Δt per family where the metric is monotone in Δt on the grid; every row timed and scored
// against the scene's ground truth (docs/algorithms.md §13) or feature truth (§13.1).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "eval/sweep/sweep.h"
#include "peakcast/status.h"

namespace peakcast::eval {

/// "METRIC<=X" or "METRIC>=X". Metrics: against the ground truth rmse, max_abs, psnr, ssim,
/// frac_above (pixels erring by more than 1e-2), flip (LDR-FLIP of the previews); against
/// the feature truth f1, recall, precision, hole_rate, false_rate.
struct TuneBudget {
  std::string metric;
  bool atMost = true;  ///< "<=" (else ">=")
  double value = 0.0;
  bool feature() const;  ///< scored against the feature truth
  bool met(double v) const { return atMost ? v <= value : v >= value; }
  std::string text() const;
};

/// Parses "--budget" (bad input naming it: unknown metric, missing comparison, not a number).
Expected<TuneBudget> parseTuneBudget(const std::string& text);

struct TuneOptions {
  std::string scene;                 ///< the scene file
  TuneBudget budget;
  std::vector<std::string> modes;    ///< default: postclass and peak-chord
  std::vector<double> dtFactors{4.0, 2.0, 1.0, 0.5, 0.25, 0.125};  ///< coarse Δt = factor × the scene's Δt
  std::vector<double> ds{1.0, 2.0, 4.0};  ///< coarse Δs (modes that step in TF space)
  std::vector<int> tfRes;            ///< empty: the scene's W only
  std::vector<std::string> peakOpacity{"constant", "corrected"};
  int bisections = 4;                ///< per monotone family; Δt brackets narrow by √ each time
  double timeLimit = 0.0;            ///< seconds; 0: none. No new row starts past it.
  int repeats = 3, warmup = 1, threads = 0;
  std::optional<std::array<int, 2>> size;
  GroundTruthOptions groundTruth;    ///< cacheDir default OUT/gt_cache
  std::string outDir;
};

/// One scored configuration.
struct TuneRow {
  std::string key, family, mode;
  double dt = 0.0;
  std::optional<double> ds;
  std::optional<int> tfRes;
  std::optional<std::string> peakOpacity;
  double seconds = 0.0;  ///< median render time
  double value = 0.0;    ///< the budget's metric
  bool meets = false;
  bool pareto = false;   ///< no other row is both faster and better
  std::string stage;     ///< "grid" or "bisect"
};

struct TuneFamily {
  std::string family;
  bool monotone = true;  ///< the metric improves (weakly) as Δt shrinks on the coarse grid
  bool bisected = false;  ///< Δt was bisected between a failing and a passing grid Δt
  std::string notApplicable;  ///< why the mode cannot render the scene (empty: it can)
  std::optional<std::size_t> best;  ///< the family's largest passing Δt (index into rows)
};

struct TuneResult {
  std::vector<TuneRow> rows;
  std::vector<TuneFamily> families;
  std::optional<std::size_t> winner;  ///< the fastest row meeting the budget
  bool timeLimitHit = false;
  io::Json bestScene;                 ///< the scene document with the winner's overrides
  std::string report;                 ///< tune.md
};

struct TuneProgress {
  std::size_t done = 0, total = 0;  ///< rows (the grid's; bisection rows add to both)
  double elapsedSeconds = 0.0, etaSeconds = 0.0;
  std::string what;
};

/// Runs (or resumes: rows already in OUT/tune.csv are not rendered again) the search; writes
/// OUT/tune.csv, OUT/tune.md (the Pareto table, every family, the winner), OUT/tune.json (the
/// same, machine-readable) and
/// OUT/best_scene.json (the scene with the winner's overrides, its paths made absolute).
Expected<TuneResult> runTune(const TuneOptions& options, const std::function<void(const TuneProgress&)>& progress);

}  // namespace peakcast::eval
