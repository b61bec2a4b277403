// peakcast — results.csv: one row per sweep configuration, fixed documented columns, rows
// appended whole (one write of one line, then fsync), so a killed sweep loses at most the row
// it was computing and a resumed one never duplicates a row.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "peakcast/status.h"

namespace peakcast::eval {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct ResultRow {
  std::string key, sweep, scene, sceneHash, mode, precision;
  double dt = 0.0;
  std::optional<double> ds;
  std::optional<int> tfRes;
  std::optional<std::string> peakOpacity;
  int width = 0, height = 0, threads = 0, repeats = 0;
  double timeMedian = 0.0, timeMin = 0.0, timeMax = 0.0, tableSeconds = 0.0;
  std::uint64_t samples = 0, segments = 0, capHits = 0, solverIterations = 0;
  double samplesPerSecond = 0.0;
  double rmse = 0.0, psnr = 0.0, maxAbs = 0.0, ssim = 0.0, fracAbove = 0.0, threshold = 0.0, featureRecall = 0.0;
  std::string gtKey;
  double gtDt = 0.0;
  bool gtConverged = false;
  double gtLastDiff = 0.0;
  std::string backend = "cpu";  ///< "cpu" or "gpu" (the GLSL path, float)
  // Against the feature truth (docs/algorithms.md §13.1, oracle::scoreFeatures); NaN where the row
  // has none (a GLSL row has no Z_hit; a table from an earlier peakcast).
  double featRecall = kNaN, featPrecision = kNaN, featF1 = kNaN, holeRate = kNaN, falseRate = kNaN,
         lateRate = kNaN, depthErrMean = kNaN, depthErrMax = kNaN, tauZ = kNaN;
  std::string ftKey;
  std::int64_t ftSelfCheckChanged = -1;  ///< rays the truth's self-check changed (−1: none)
  /// Mean LDR-FLIP of the row's sRGB preview against the postclass truth's and the feature
  /// image's (§13.1 "Perceptual"); NaN when flip-evaluator is not installed.
  double flipGt = kNaN, flipFeat = kNaN;
};

/// The column names, in order (docs/sweeps.md documents each).
const std::vector<std::string>& resultColumns();
std::string formatRow(const ResultRow& row);
/// Parses one CSV line written by formatRow; std::nullopt if it is not one.
std::optional<ResultRow> parseRow(const std::string& line);

class ResultsTable {
 public:
  /// Opens (creating with a header) `path`. An existing file must have the same header (a
  /// table from an earlier peakcast is upgraded in place: rows before the `backend` column are
  /// marked "cpu", rows before the feature and FLIP columns get them empty, read as NaN, and
  /// `warning` says so); a
  /// trailing partial line (a row cut off by a kill) is removed first, atomically.
  /// `warning` (if given) hears of a dropped partial row, naming the file and its bytes.
  Status open(const std::string& path, const std::function<void(const std::string&)>& warning = {});
  bool has(const std::string& key) const { return keys_.count(key) > 0; }
  Status append(const ResultRow& row);

 private:
  std::string path_;
  std::set<std::string> keys_;
};

/// Every row of a results.csv (for the report), in file order.
Expected<std::vector<ResultRow>> readResults(const std::string& path);

/// Writes `rows` as a whole results.csv (the header, then one line per row, in order),
/// atomically: the merge of a sharded sweep.
Status writeResults(const std::string& path, const std::vector<ResultRow>& rows);

/// One CSV line's fields (RFC 4180 quoting: "…" with "" for a quote), as results.csv writes them.
std::vector<std::string> splitCsv(const std::string& line);

}  // namespace peakcast::eval
