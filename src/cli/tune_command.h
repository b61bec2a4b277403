// peakcast CLI — `peakcast tune`: the fastest settings within an error budget (eval/sweep/tune.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace peakcast::cli {

struct TuneArgs {
  std::string scene, budget, output;
  std::vector<std::string> modes;
  std::vector<double> dtFactors, ds;
  std::vector<int> tfRes;
  std::vector<std::string> peakOpacity;
  int bisections = 4, repeats = 3, warmup = 1, threads = 0;
  double timeLimit = 0.0;
  std::optional<double> gtBound;
  std::optional<std::string> size;
  bool quiet = false;
};

CLI::App* addTuneCommand(CLI::App& app, TuneArgs& args);
int runTune(const TuneArgs& args);

}  // namespace peakcast::cli
