#include "cli/sweep_command.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "cli/backend.h"
#include "cli/report.h"
#include "dist/comm.h"
#include "eval/sweep/shard.h"
#include "eval/sweep/sweep.h"

namespace peakcast::cli {

namespace fs = std::filesystem;

namespace {

std::string clock(double s) {
  char b[32];
  const long t = long(s + 0.5);
  std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return b;
}

/// Progress and warnings on stderr, each line led by `who` ("" or "[rank 2/3] ").
eval::SweepRunOptions runOptions(const SweepArgs& args, const std::string& who) {
  eval::SweepRunOptions options;
  options.warning = [who](const std::string& w) { std::cerr << "peakcast: " << who << "warning: " << w << "\n"; };
  if (!args.quiet || args.progress) {
    const bool tty = ::isatty(STDERR_FILENO) != 0 && who.empty();
    options.progress = [tty, who](const eval::SweepProgress& p) {
      // One write per line, so the lines of ranks sharing a terminal do not interleave.
      std::ostringstream line;
      line << (tty ? "\r\033[K" : "") << "peakcast sweep: " << who << "[" << p.done << "/" << p.total << "] "
           << (p.skipped ? std::to_string(p.skipped) + " resumed, " : std::string()) << "elapsed "
           << clock(p.elapsedSeconds) << ", ETA " << (p.done > p.skipped || p.what == "done" ? clock(p.etaSeconds) : "?")
           << "  " << p.what << (tty && p.what != "done" ? "" : "\n");
      std::cerr << line.str() << std::flush;
    };
  }
  return options;
}

/// One sweep or shard into `output`; prints its summary unless `quiet`.
int sweepInto(const SweepArgs& args, const eval::SweepSpec& spec, const std::string& output,
              eval::SweepRunOptions options, bool quiet) {
  // Backend "gpu": one GL context for the whole sweep, created only if a row needs it.
  Expected<std::unique_ptr<Backend>> gpuBackend = Backend::create({"gpu", "auto", false});
  if (gpuBackend)
    options.gpuRender = [&gpuBackend](const Scene& scene, RenderStats* stats) { return (*gpuBackend)->render(scene, stats); };
  Expected<eval::SweepSummary> s = eval::runSweep(spec, output, options);
  if (!s && s.status().code() == ErrorCode::kInterrupted)
    return fail(interruptedStatus("every finished row of " + output +
                                  "/results.csv is kept; the same command resumes the sweep"));
  if (!s) return fail(s.status());
  if (!quiet) {
    std::cout << "results: " << output << "/results.csv (" << s->rowsWritten << " new rows, " << s->rowsSkipped
              << " resumed, " << s->rowsTotal << " in all";
    if (options.shard)
      std::cout << " of shard " << options.shard->index << "/" << options.shard->count << ")\nshard: " << output
                << "/shard.json; when every shard is done: peakcast sweep merge DIR1 ... DIRN -o OUT\n";
    else
      std::cout << ")\nreport: " << output << "/report.md\n";
    std::cout << "ground truths: " << s->groundTruths << " (" << s->groundTruthsCached << " from the cache)\n";
  }
  return 0;
}

/// Under mpirun with K > 1 ranks: rank r runs shard r+1/K into DIR/shards/<r+1>-of-<K> with
/// the truth cache DIR/gt_cache (unless --gt-cache or ground_truth.cache name one), every rank
/// waits, and rank 0 merges into DIR. Every rank exits with the worst rank's code.
int sweepUnderMpi(const SweepArgs& args) {
  const int rank = dist::rank(), ranks = dist::size();
  const std::string who = "[rank " + std::to_string(rank + 1) + "/" + std::to_string(ranks) + "] ";
  const std::string shardDir =
      (fs::path(args.output) / "shards" / (std::to_string(rank + 1) + "-of-" + std::to_string(ranks))).string();
  int code = 0;
  try {
    if (!args.shard.empty()) {
      code = badInput("--shard " + args.shard + ": not under mpirun, where rank r runs shard r+1/" +
                      std::to_string(ranks) + " itself");
    } else if (Expected<eval::SweepSpec> spec = eval::loadSweepSpec(args.spec); !spec) {
      code = fail(spec.status());
    } else {
      eval::SweepRunOptions options = runOptions(args, who);
      options.shard = eval::SweepShard{rank + 1, ranks};
      options.gtCache = !args.gtCache.empty()                  ? args.gtCache
                        : !spec->groundTruth.cacheDir.empty() ? spec->groundTruth.cacheDir
                                                               : (fs::path(args.output) / "gt_cache").string();
      code = sweepInto(args, *spec, shardDir, options, true);
    }
  } catch (const std::exception& e) {
    std::cerr << "peakcast: " << who << "internal error: " << e.what() << "\n";
    code = 1;
  }
  dist::barrier();
  const int worst = int(dist::allMax((long long)code));
  if (worst != 0) {
    if (rank == 0)
      std::cerr << "peakcast: a rank failed (worst exit code " << worst << "); every finished row is kept in "
                << args.output << "/shards/*; the same mpirun command resumes them\n";
    return worst;
  }
  int merged = 0;
  if (rank == 0) {
    SweepArgs m = args;
    m.mergeOutput = args.output;
    m.mergeDirs.clear();
    for (int r = 1; r <= ranks; ++r)
      m.mergeDirs.push_back((fs::path(args.output) / "shards" / (std::to_string(r) + "-of-" + std::to_string(ranks))).string());
    try {
      merged = runSweepMerge(m);
    } catch (const std::exception& e) {
      std::cerr << "peakcast: " << who << "internal error: " << e.what() << "\n";
      merged = 1;
    }
  }
  return int(dist::allMax((long long)merged));
}

}  // namespace

SweepCommands addSweepCommand(CLI::App& app, SweepArgs& args) {
  SweepCommands cmds;
  CLI::App* s = app.add_subcommand("sweep", "Render scenes × modes × Δt × Δs × W, score them against a converged "
                                            "ground truth, and write results.csv + report.md (resumable)");
  s->footer("Rows are appended as each configuration finishes; rerunning the same command resumes, skipping "
            "finished rows. Ground truths are cached by key under DIR/gt_cache (or ground_truth.cache, or --gt-cache); "
            "processes sharing the cache compute each truth once. Under mpirun with K ranks, rank r runs shard "
            "r+1/K into DIR/shards/<r+1>-of-<K> (cache DIR/gt_cache) and rank 0 merges into DIR. Progress with an "
            "ETA goes to stderr. Exit 2 on a bad spec. docs/sweeps.md \"Sharded sweeps\".");
  s->add_option("spec", args.spec, "Sweep spec (JSON, \"peakcast_sweep\": 1); required");
  s->add_option("-o,--output", args.output, "Output directory (created if missing); required");
  s->add_flag("-q,--quiet", args.quiet, "No progress on stderr");
  s->add_flag("--progress", args.progress, "Progress on stderr even with -q (one line per configuration with an ETA)");
  s->add_option("--shard", args.shard,
                "Run only shard I of N (I/N, e.g. 2/3): a deterministic 1/N of the configurations balanced by "
                "estimated cost, into DIR with DIR/shard.json and without the report (default: every configuration)");
  s->add_option("--gt-cache", args.gtCache,
                "Truth cache folder shared by shards (default: the spec's ground_truth.cache, else DIR/gt_cache)");
  s->require_subcommand(0, 1);
  CLI::App* m = s->add_subcommand("merge", "Merge the shards of one sweep (each `sweep SPEC -o DIR --shard I/N`) into "
                                           "the outputs of the one-process sweep: results.csv, report.md, claims.md, ...");
  m->footer("Refuses (exit 2) shards of different specs or N, a missing or repeated shard, an unfinished one (naming "
            "the command that resumes it) and truths that disagree. OUT may be new or the shards' parent.");
  m->add_option("dirs", args.mergeDirs, "The shards' output directories, all N of them")->required();
  m->add_option("-o,--output", args.mergeOutput, "Output directory (created if missing)")->required();
  m->add_flag("-q,--quiet", args.quiet, "No progress on stderr");
  m->add_flag("--progress", args.progress, "Progress on stderr even with -q");
  cmds.sweep = s;
  cmds.merge = m;
  return cmds;
}

int runSweep(const SweepArgs& args) {
  if (args.spec.empty() || args.output.empty())
    return badInput("sweep: SPEC and -o DIR are required (peakcast sweep SPEC -o DIR [--shard I/N]; or peakcast "
                    "sweep merge DIR1 ... -o OUT)");
  if (dist::active() && dist::size() > 1) return sweepUnderMpi(args);
  // --shard first: a bad value writes nothing.
  std::optional<eval::SweepShard> shard;
  if (!args.shard.empty()) {
    Expected<eval::SweepShard> s = eval::parseShard(args.shard);
    if (!s) return fail(s.status());
    shard = *s;
  }
  Expected<eval::SweepSpec> spec = eval::loadSweepSpec(args.spec);
  if (!spec) return fail(spec.status());
  eval::SweepRunOptions options = runOptions(args, "");
  options.shard = shard;
  options.gtCache = args.gtCache;
  return sweepInto(args, *spec, args.output, options, args.quiet);
}

int runSweepMerge(const SweepArgs& args) {
  eval::SweepRunOptions options = runOptions(args, "");
  options.progress = {};
  if (!args.quiet || args.progress)
    options.progress = [](const eval::SweepProgress& p) {
      if (p.what != "done") std::cerr << "peakcast sweep merge: " << p.what << "\n";
    };
  Expected<eval::MergeSummary> m = eval::mergeShards(args.mergeDirs, args.mergeOutput, options);
  if (!m && m.status().code() == ErrorCode::kInterrupted)
    return fail(interruptedStatus("the shards are untouched; the same command merges them again"));
  if (!m) return fail(m.status());
  if (!args.quiet) {
    char secs[32];
    std::snprintf(secs, sizeof secs, "%.1f", m->seconds);
    std::cout << "merged " << m->shards << " shards in " << secs << " s: " << args.mergeOutput << "/results.csv ("
              << m->rows << " rows, " << m->notApplicable << " not applicable)\nreport: " << args.mergeOutput
              << "/report.md\n";
  }
  return 0;
}

}  // namespace peakcast::cli
