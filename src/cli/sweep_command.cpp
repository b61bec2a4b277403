#include "cli/sweep_command.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli/backend.h"
#include "cli/report.h"
#include "eval/sweep/sweep.h"

namespace peakcast::cli {

namespace {

std::string clock(double s) {
  char b[32];
  const long t = long(s + 0.5);
  std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return b;
}

}  // namespace

CLI::App* addSweepCommand(CLI::App& app, SweepArgs& args) {
  CLI::App* s = app.add_subcommand("sweep", "Render scenes × modes × Δt × Δs × W, score them against a converged "
                                            "ground truth, and write results.csv + report.md (resumable)");
  s->footer("Rows are appended as each configuration finishes; rerunning the same command resumes, skipping "
            "finished rows. Ground truths are cached by key under DIR/gt_cache (or ground_truth.cache). Progress "
            "with an ETA goes to stderr. Exit 2 on a bad spec.");
  s->add_option("spec", args.spec, "Sweep spec (JSON, \"peakcast_sweep\": 1)")->required();
  s->add_option("-o,--output", args.output, "Output directory (created if missing)")->required();
  s->add_flag("-q,--quiet", args.quiet, "No progress on stderr");
  s->add_flag("--progress", args.progress, "Progress on stderr even with -q (one line per configuration with an ETA)");
  return s;
}

int runSweep(const SweepArgs& args) {
  Expected<eval::SweepSpec> spec = eval::loadSweepSpec(args.spec);
  if (!spec) return fail(spec.status());
  eval::SweepRunOptions options;
  options.warning = [](const std::string& w) { std::cerr << "peakcast: warning: " << w << "\n"; };
  if (!args.quiet || args.progress) {
    const bool tty = ::isatty(STDERR_FILENO) != 0;
    options.progress = [tty](const eval::SweepProgress& p) {
      std::cerr << (tty ? "\r\033[K" : "") << "peakcast sweep: [" << p.done << "/" << p.total << "] "
                << (p.skipped ? std::to_string(p.skipped) + " resumed, " : std::string()) << "elapsed "
                << clock(p.elapsedSeconds) << ", ETA " << (p.done > p.skipped || p.what == "done" ? clock(p.etaSeconds) : "?")
                << "  " << p.what << (tty && p.what != "done" ? "" : "\n") << std::flush;
    };
  }
  // Backend "gpu": one GL context for the whole sweep, created only if a row needs it.
  Expected<std::unique_ptr<Backend>> gpuBackend = Backend::create({"gpu", "auto", false});
  if (gpuBackend)
    options.gpuRender = [&gpuBackend](const Scene& scene, RenderStats* stats) { return (*gpuBackend)->render(scene, stats); };
  Expected<eval::SweepSummary> s = eval::runSweep(*spec, args.output, options);
  if (!s && s.status().code() == ErrorCode::kInterrupted)
    return fail(interruptedStatus("every finished row of " + args.output +
                                  "/results.csv is kept; the same command resumes the sweep"));
  if (!s) return fail(s.status());
  if (!args.quiet)
    std::cout << "results: " << args.output << "/results.csv (" << s->rowsWritten << " new rows, " << s->rowsSkipped
              << " resumed, " << s->rowsTotal << " in all)\nreport: " << args.output << "/report.md\n"
              << "ground truths: " << s->groundTruths << " (" << s->groundTruthsCached << " from the cache)\n";
  return 0;
}

}  // namespace peakcast::cli
