// peakcast compare: image-quality metrics of a test EXR against a reference EXR (docs/algorithms.md
// §13; include/peakcast/metrics.h), an error heat map, and a pass/fail exit code.
#pragma once

#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace peakcast::cli {

struct CompareArgs {
  std::string test, reference;  ///< EXR paths: the image judged, and the one it is judged against
  double threshold = 1e-2;      ///< per-value |difference| above which a pixel is "above"
  std::optional<double> allowFraction;  ///< pass iff fracAbove ≤ this (default: no pixel above)
  std::optional<double> ssimMin;        ///< pass also needs SSIM ≥ this
  std::optional<double> heatScale;      ///< error at the top of the heat map (default: threshold)
  std::string output;  ///< heat map, .exr or .png; empty: none
  std::string json;    ///< metrics JSON; empty: none
  /// docs/algorithms.md §13.1: a feature truth (ft_<key>.features from a sweep's truth cache) to
  /// score the test image's Z_hit against, with τ_z and the voxel size (world units).
  std::string featureTruth;
  std::optional<double> tauZ;
  double voxel = 1.0;
  bool noFlip = false;  ///< skip FLIP (it runs a Python process)
  bool quiet = false;
};

/// Registers the `compare` subcommand on `app`, filling `args` when it is parsed.
CLI::App* addCompareCommand(CLI::App& app, CompareArgs& args);

/// Runs it; returns the exit code: 0 within the thresholds, 1 outside them (or an output could
/// not be written), 2 bad input (missing or non-EXR file, sizes differ, bad option; nothing is
/// written).
int runCompare(const CompareArgs& args);

}  // namespace peakcast::cli
