// peakcast histogram: a log-scaled joint histogram of two TF-space axes, written as a TF image
// (src/io/histogram.h).
#pragma once

#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace peakcast::cli {

struct HistogramArgs {
  std::string scene;
  std::string axes;    ///< "A,B": 0-based indices or channel names
  std::string output;  ///< .exr or .png
  std::optional<int> res, resX, resY;
  /// --range data (the scene's axis ranges, default) or auto (each axis binned over its
  /// 0.5–99.5 % node quantiles; the ranges used are printed, to copy into tf_space).
  std::string range = "data";
  bool quiet = false;
};

/// Registers the `histogram` subcommand on `app`, filling `args` when it is parsed.
CLI::App* addHistogramCommand(CLI::App& app, HistogramArgs& args);

/// Runs it; returns the exit code (0, 2 bad input, 1 other failure).
int runHistogram(const HistogramArgs& args);

}  // namespace peakcast::cli
