// peakcast — sharded sweeps (docs/sweeps.md "Sharded sweeps"): a sweep's configurations split
// into N shards balanced by estimated cost, each run as its own process (`--shard I/N`, a
// Slurm array task, an MPI rank) into its own directory, then merged into the one-process
// sweep's outputs (`peakcast sweep merge`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "eval/sweep/sweep.h"
#include "io/scene_io.h"
#include "peakcast/status.h"

namespace peakcast::eval {

/// The largest shard count `--shard` takes.
inline constexpr int kMaxShards = 100000;

/// Parses `--shard I/N` ("2/3"): whole numbers, 1 ≤ I ≤ N ≤ kMaxShards. Bad input naming
/// `--shard` and the text otherwise.
Expected<SweepShard> parseShard(const std::string& text);

/// The estimated cost of each configuration (same order), in TF samples: the work estimate of
/// its render (src/render/work_estimate.h: max(TF samples, segments), independent of threads and
/// timing) × its renders (1 scored + warmup + repeats), plus one per pixel for the scoring
/// (metrics, previews, feature matching). A configuration whose scene does not load costs 1.
/// The truths are not counted: each is computed once, by whichever shard needs it first. Fails
/// only when interrupted (SIGINT/SIGTERM while a scene loads): then there are no costs at all.
Expected<std::vector<std::uint64_t>> estimateSweepCosts(const SweepSpec& spec, const std::vector<SweepConfig>& configs,
                                                        io::VolumeCache* volumes);

struct ShardAssignment {
  std::vector<int> shardOf;          ///< per configuration: its shard, 0-based
  std::vector<std::uint64_t> load;   ///< per shard: the sum of its configurations' costs
};

/// Greedy longest-processing-time: configurations by cost, largest first (equal costs by key),
/// each to the least-loaded shard (equal loads: the lowest index). Deterministic, so every shard
/// process computes the same assignment; max load ≤ min load + the largest single cost.
ShardAssignment assignShards(const std::vector<std::string>& keys, const std::vector<std::uint64_t>& cost, int count);

/// FNV-1a 64 (hex) of the spec as read (SweepSpec::document, compact dump): shard.json's spec_hash.
std::string specHash(const SweepSpec& spec);

/// For runSweep with options.shard: the shard's configurations (expansion order). Estimates and
/// assigns, then writes DIR/shard.json {peakcast_shard, index, count, spec_path, spec_hash,
/// gt_cache, resume, keys, cost, cost_per_shard, configurations}. An existing shard.json must be
/// the same shard of the same spec (its keys are kept, so a resumed shard keeps its rows); a
/// directory with a results.csv and no shard.json is refused. Bad input names `-o DIR`.
Expected<std::vector<SweepConfig>> prepareShard(const SweepSpec& spec, const std::vector<SweepConfig>& configs,
                                                const std::string& outDir, const SweepRunOptions& options,
                                                const std::string& gtCache, io::VolumeCache* volumes);

struct MergeSummary {
  int shards = 0;
  std::size_t rows = 0, notApplicable = 0, images = 0, records = 0;
  double seconds = 0.0;  ///< the whole merge, the post-row phase included
};

/// Merges the shard directories `dirs` (each a runSweep with options.shard) into `outDir` as the
/// one-process sweep would have written it: results.csv in expansion order, images/,
/// ground_truth/, spec.json, merged.json (the shards merged) and the post-row phase
/// (finishSweep). Refused as bad input, naming the directory and what differs, unless every
/// shard has the same spec.json and N, shards 1..N are all present exactly once, their keys
/// partition the expansion, rows of one truth name the same gt_key / ft_key in every shard,
/// ground_truth records of one name are equal apart from timing fields, and every shard has
/// every assigned row (else: how many are missing and the command that resumes it). `outDir`
/// may be new or the shards' parent; never a shard's own directory or one inside it, nor a
/// directory that holds a sweep of its own (results.csv without merged.json).
Expected<MergeSummary> mergeShards(const std::vector<std::string>& dirs, const std::string& outDir,
                                   const SweepRunOptions& options);

/// A ground_truth record without its timing fields (every "seconds", at any depth): what two
/// shards' records of one truth must agree on.
io::Json withoutTimings(const io::Json& record);

}  // namespace peakcast::eval
