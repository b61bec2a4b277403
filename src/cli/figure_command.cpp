#include "cli/figure_command.h"

#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "cli/report.h"
#include "eval/sweep/figure.h"

namespace peakcast::cli {

namespace {

std::string fixed(double x, int digits) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", digits, x);
  return b;
}

}  // namespace

CLI::App* addFigureCommand(CLI::App& app, FigureArgs& args) {
  CLI::App* f = app.add_subcommand("figure", "Render the frames of a scene's \"figure\" block as its paper figure: "
                                             "panels, crops, heat maps, frames.csv, figure.json");
  f->footer("Every frame is the scene with its patch and its mode, dt, ds, tf_res, rendered --warmup times untimed and "
            "--repeats times timed (rays only). Writes DIR/<label>.exr|.png|_diff.png|_crop.png, figure.png, tf.png, "
            "crops.png, diffs.png, frames.csv and figure.json, all or nothing. Heat maps and RMSE are against the "
            "postclass frame with the smallest dt. Exit 2 on bad input (a scene without \"figure\" included), with "
            "nothing written.");
  f->add_option("scene", args.scene, "Scene file with a \"figure\" block (JSON, \"peakcast\": 1)")->required();
  f->add_option("-o,--output", args.output, "Output directory (created if missing)")->required();
  f->add_option("--size", args.size, "Image size WxH of every frame, e.g. 256x256 (default: the scene's camera.size)");
  f->add_option("--repeats", args.repeats, "Timed renders per frame (default: 5)")->check(CLI::Range(1, 1000));
  f->add_option("--warmup", args.warmup, "Untimed renders per frame before them (default: 1)")->check(CLI::Range(0, 1000));
  f->add_option("--threads", args.threads, "Worker threads, 0 = the scene's render.threads (default: 0, every core)")
      ->check(CLI::Range(0, 4096));
  f->add_option("--zoom", args.zoom, "Crops cover 1/zoom of each side, enlarged round(zoom) times (default: 4)")
      ->check(CLI::Range(1.0, 1024.0));
  f->add_flag("--no-crops", args.noCrops, "Do not write the zoomed crops (crops.png, <label>_crop.png)");
  f->add_flag("-q,--quiet", args.quiet, "Print only errors");
  return f;
}

int runFigure(const FigureArgs& args) {
  eval::FigureOptions options;
  if (args.size) {
    RenderOverrides o;
    o.size = args.size;
    Expected<io::Json> patch = overridesToPatch(o);
    if (!patch) return fail(patch.status());
    const io::Json& s = (*patch)["camera"]["size"];
    options.size = std::array<int, 2>{s[0].get<int>(), s[1].get<int>()};
  }
  options.repeats = args.repeats;
  options.warmup = args.warmup;
  options.threads = args.threads;
  options.zoom = args.zoom;
  options.crops = !args.noCrops;
  if (!args.quiet)
    options.onFrame = [](const eval::FigureFrame& f) {
      std::cout << "(" << f.label << ") " << f.mode << "  dt " << f.dt << "  " << f.width << "x" << f.height << "  "
                << fixed(f.timeMedian * 1e3, 1) << " ms (min " << fixed(f.timeMin * 1e3, 1) << ")  "
                << fixed(f.fps, 1) << " fps" << (f.paperFps ? "  (paper: " + fixed(*f.paperFps, 1) + " fps)" : "")
                << "\n"
                << std::flush;
    };
  Expected<eval::FigureResult> r = eval::renderFigure(args.scene, args.output, options);
  if (!r) return fail(r.status());
  if (!args.quiet) {
    std::cout << "figure: " << r->panel << "\n";
    if (!r->crops.empty()) std::cout << "crops: " << r->crops << "\n";
    std::cout << "heat maps: " << r->diffs << " (against (" << r->frames[std::size_t(r->reference)].label
              << "), full scale " << r->heatScale << ")\n"
              << "table: " << r->csv << "\nrecord: " << r->json << "\n";
  }
  return 0;
}

}  // namespace peakcast::cli
