// peakcast sweep: scenes × modes × Δt × Δs × W against a converged ground truth, into a
// resumable results.csv and a report (eval/sweep/sweep.h).
#pragma once

#include <string>

namespace CLI {
class App;
}

namespace peakcast::cli {

struct SweepArgs {
  std::string spec;
  std::string output;
  bool quiet = false;
  bool progress = false;  ///< --progress: progress lines even with -q
};

CLI::App* addSweepCommand(CLI::App& app, SweepArgs& args);
int runSweep(const SweepArgs& args);

}  // namespace peakcast::cli
