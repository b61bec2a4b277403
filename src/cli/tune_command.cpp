#include "cli/tune_command.h"

#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "cli/report.h"
#include "core/format.h"
#include "eval/sweep/tune.h"

namespace peakcast::cli {

CLI::App* addTuneCommand(CLI::App& app, TuneArgs& args) {
  CLI::App* t = app.add_subcommand(
      "tune", "The fastest mode, dt, ds, W and peak-opacity rule of a scene that meet an error budget against its "
              "ground truth (or feature truth): a coarse grid, then bisection in dt where the metric is monotone");
  t->footer("Writes DIR/tune.csv (every row; rerunning the same command resumes), DIR/tune.md (the families, the "
            "Pareto front, the winner) and DIR/best_scene.json (the scene with the winner's options). Metrics: rmse, "
            "max_abs, psnr, ssim, frac_above, flip (vs the ground truth); f1, recall, precision, hole_rate, false_rate "
            "(vs the feature truth). Exit 2 on bad input, 1 when nothing meets the budget.");
  t->add_option("scene", args.scene, "Scene file")->required();
  t->add_option("--budget", args.budget, "METRIC<=X or METRIC>=X, e.g. rmse<=0.01 or f1>=0.9")->required();
  t->add_option("-o,--output", args.output, "Output directory (default: tune_<scene stem>)");
  t->add_option("--modes", args.modes, "Modes to try (default: postclass,peak-chord)")->delimiter(',');
  t->add_option("--dt-factors", args.dtFactors, "Coarse dt grid as factors of the scene's dt (default 4,2,1,0.5,0.25,0.125)")
      ->delimiter(',');
  t->add_option("--ds", args.ds, "Coarse ds for modes that step in TF space (default 1,2,4)")->delimiter(',');
  t->add_option("--tf-res", args.tfRes, "TF resolutions W to try (default: the scene's)")->delimiter(',');
  t->add_option("--peak-opacity", args.peakOpacity, "Peak-opacity rules for peak modes (default constant,corrected)")
      ->delimiter(',');
  t->add_option("--bisections", args.bisections, "Bisection steps in dt per monotone family (default 4)")
      ->check(CLI::Range(0, 30));
  t->add_option("--time-limit", args.timeLimit, "Seconds; no new render starts past it (default: none)")
      ->check(CLI::NonNegativeNumber);
  t->add_option("--repeats", args.repeats, "Timed renders per row (default 3)")->check(CLI::Range(1, 100));
  t->add_option("--warmup", args.warmup, "Untimed renders before them (default 1)")->check(CLI::Range(0, 100));
  t->add_option("--threads", args.threads, "Worker threads, 0 = all (default 0)")->check(CLI::Range(0, 4096));
  t->add_option("--size", args.size, "Image size WxH (default: the scene's)");
  t->add_option("--gt-bound", args.gtBound, "Per-pixel bound of the adaptive ground truth (default 1e-6)");
  t->add_flag("-q,--quiet", args.quiet, "Only errors");
  return t;
}

int runTune(const TuneArgs& args) {
  eval::TuneOptions o;
  o.scene = args.scene;
  Expected<eval::TuneBudget> b = eval::parseTuneBudget(args.budget);
  if (!b) return fail(b.status());
  o.budget = *b;
  o.modes = args.modes;
  if (!args.dtFactors.empty()) o.dtFactors = args.dtFactors;
  for (double f : o.dtFactors)
    if (!(f > 0.0) || !std::isfinite(f)) return badInput("--dt-factors: " + shortestNumber(f) + " must be a positive number");
  if (!args.ds.empty()) o.ds = args.ds;
  for (double d : o.ds)
    if (!(d > 0.0) || !std::isfinite(d)) return badInput("--ds: " + shortestNumber(d) + " must be a positive number");
  o.tfRes = args.tfRes;
  if (!args.peakOpacity.empty()) o.peakOpacity = args.peakOpacity;
  for (const std::string& r : o.peakOpacity)
    if (r != "constant" && r != "corrected") return badInput("--peak-opacity: '" + r + "' (constant or corrected)");
  o.bisections = args.bisections;
  o.timeLimit = args.timeLimit;
  o.repeats = args.repeats;
  o.warmup = args.warmup;
  o.threads = args.threads;
  if (args.gtBound) {
    if (!(*args.gtBound > 0.0 && *args.gtBound < 1.0)) return badInput("--gt-bound: must lie in (0, 1)");
    o.groundTruth.bound = *args.gtBound;
  }
  if (args.size) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    std::istringstream s(*args.size);
    if (!(s >> w >> x >> h) || (x != 'x' && x != 'X') || (s >> extra) || w < 1 || h < 1)
      return badInput("--size: '" + *args.size + "' is not WxH with W, H ≥ 1 (e.g. 256x256)");
    o.size = std::array<int, 2>{w, h};
  }
  o.outDir = args.output.empty() ? "tune_" + std::filesystem::path(args.scene).stem().string() : args.output;
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  auto progress = [&](const eval::TuneProgress& p) {
    if (args.quiet) return;
    std::cerr << (tty ? "\r\033[K" : "") << "peakcast tune: [" << p.done << "/" << p.total << "] ETA "
              << (p.etaSeconds > 0.0 ? threeDigits(p.etaSeconds) + " s" : std::string("?")) << "  " << p.what
              << (tty ? "" : "\n") << std::flush;
  };
  Expected<eval::TuneResult> r = eval::runTune(o, progress);
  if (!args.quiet && tty) std::cerr << "\n";
  if (!r) return fail(r.status());
  if (!args.quiet) std::cout << r->report << "\nwritten: " << o.outDir << "/tune.md, tune.csv"
                             << (r->winner ? ", best_scene.json" : "") << "\n";
  return r->winner ? 0 : 1;
}

}  // namespace peakcast::cli
