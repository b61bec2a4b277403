// peakcast sweep: scenes × modes × Δt × Δs × W against a converged ground truth, into a
// resumable results.csv and a report (eval/sweep/sweep.h); `--shard I/N` runs one shard and
// `sweep merge` joins the shards (eval/sweep/shard.h); under mpirun every rank runs one shard
// and rank 0 merges.
#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace peakcast::cli {

struct SweepArgs {
  std::string spec;
  std::string output;
  bool quiet = false;
  bool progress = false;  ///< --progress: progress lines even with -q
  std::string shard;      ///< --shard I/N ("": the whole sweep)
  std::string gtCache;    ///< --gt-cache DIR ("": ground_truth.cache, else DIR/gt_cache)
  std::vector<std::string> mergeDirs;  ///< sweep merge DIR1 DIR2 ...
  std::string mergeOutput;             ///< sweep merge -o OUT
};

struct SweepCommands {
  CLI::App* sweep = nullptr;
  CLI::App* merge = nullptr;  ///< `sweep merge`
};

SweepCommands addSweepCommand(CLI::App& app, SweepArgs& args);
/// The sweep (or one shard of it; under mpirun with more than one rank, every rank's shard and
/// rank 0's merge): 0 success, 2 bad input, 1 other failure, 128 + signal when interrupted.
int runSweep(const SweepArgs& args);
/// `sweep merge`: 0 merged, 2 bad input (a shard missing, unfinished or of another spec), 1
/// other failure.
int runSweepMerge(const SweepArgs& args);

}  // namespace peakcast::cli
