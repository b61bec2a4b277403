#include "cli/histogram_command.h"

#include "cli/report.h"

#include <filesystem>
#include <iostream>
#include <map>

#include <CLI/CLI.hpp>

#include "core/format.h"
#include "core/paths.h"
#include "io/atomic_file.h"
#include "io/histogram.h"
#include "io/scene_io.h"

namespace peakcast::cli {

namespace fs = std::filesystem;
using io::Json;

namespace {


}  // namespace

CLI::App* addHistogramCommand(CLI::App& app, HistogramArgs& args) {
  CLI::App* h = app.add_subcommand(
      "histogram", "Write a joint histogram of two TF-space axes as a 2-D TF image, to paint a TF over");
  h->footer(
      "One sample per grid node (its TF-space point, normalised as rendering does). Column i = texel i of "
      "axis A, bottom row = texel 0 of axis B, exactly as a {\"type\": \"image\"} TF is read; grey RGB = "
      "alpha = log(1 + count) / log(1 + max count). Exit 2 on bad input (nothing is written).");
  h->add_option("scene", args.scene, "Scene file (JSON, \"peakcast\": 1)")->required();
  h->add_option("--axes", args.axes, "Two TF-space axes A,B: 0-based indices or channel names (e.g. 0,1)")->required();
  h->add_option("-o,--output", args.output, "Output image: .exr (32-bit float) or .png (8-bit, linear, no sRGB)")->required();
  h->add_option("--res", args.res, "Bins per axis (default: the TF's texture resolution on those axes, else 256)");
  h->add_option("--res-x", args.resX, "Bins on axis A (image width; overrides --res)");
  h->add_option("--res-y", args.resY, "Bins on axis B (image height; overrides --res)");
  h->add_option("--range", args.range,
                 "data (the scene's tf_space ranges, default; the image lines up with the TF's texels) or auto (each "
                 "axis over its 0.5-99.5 % node quantiles; prints the ranges to put in tf_space for a TF painted on it)")
      ->check(CLI::IsMember({"data", "auto"}));
  h->add_flag("-q,--quiet", args.quiet, "Print only errors");
  return h;
}

int runHistogram(const HistogramArgs& args) {
  const std::string& out = args.output;
  const std::string ext = fs::path(out).extension().string();
  if (ext != ".exr" && ext != ".png") return badInput("-o " + out + ": the output must be an .exr or .png path");
  const fs::path outDir = fs::path(out).parent_path();
  if (!outDir.empty() && !isDirectory(outDir))
    return badInput("-o " + out + ": directory " + outDir.string() + " does not exist");
  {
    std::error_code ec;
    if (fs::absolute(out) == fs::absolute(args.scene) || fs::equivalent(out, args.scene, ec))
      return badInput("-o " + out + ": would overwrite the scene file " + args.scene);
  }
  for (const auto& [flag, value] : {std::pair{"--res", args.res}, std::pair{"--res-x", args.resX},
                                    std::pair{"--res-y", args.resY}})
    if (value && *value < 1) return badInput(std::string(flag) + ": must be ≥ 1");
  const std::size_t comma = args.axes.find(',');
  const std::string specA = args.axes.substr(0, comma);
  const std::string specB = comma == std::string::npos ? std::string() : args.axes.substr(comma + 1);
  if (comma == std::string::npos || specA.empty() || specB.empty() || specB.find(',') != std::string::npos)
    return badInput("--axes '" + args.axes + "': give exactly two axes A,B (indices or channel names)");

  Expected<io::LoadedScene> loaded = io::loadScene(args.scene);
  if (!loaded) return fail(loaded.status());
  Scene scene = loaded->scene;
  Expected<int> a = io::resolveHistogramAxis(scene.tfSpace, specA, "--axes");
  if (!a) return fail(a.status());
  Expected<int> b = io::resolveHistogramAxis(scene.tfSpace, specB, "--axes");
  if (!b) return fail(b.status());
  if (*a == *b) return badInput("--axes '" + args.axes + "': A and B are the same axis (" + std::to_string(*a) + ")");

  std::array<int, 2> res = io::defaultHistogramResolution(scene, *a, *b);
  if (args.res) res = {*args.res, *args.res};
  if (args.resX) res[0] = *args.resX;
  if (args.resY) res[1] = *args.resY;
  // Where the nodes lie on each axis (#24): a gradient-magnitude axis normalised by g_norm
  // (its largest node value) often holds most nodes in its lowest texels.
  std::array<io::AxisSpread, 2> spread;
  for (int k = 0; k < 2; ++k) {
    Expected<io::AxisSpread> sp = io::axisSpread(scene, k == 0 ? *a : *b);
    if (!sp) return fail(sp.status());
    spread[std::size_t(k)] = *sp;
  }
  const bool autoRange = args.range == "auto";
  // A channel axis that normalises a derived axis (§11.3: f̂ by the first channel axis of its
  // base) keeps its range under auto: changing it would change what the derived axis measures,
  // and the ranges printed would not give this image back.
  std::array<bool, 2> kept{false, false};
  if (autoRange)
    for (int k = 0; k < 2; ++k) {
      const int m = k == 0 ? *a : *b;
      TfAxis& axis = scene.tfSpace.axes[std::size_t(m)];
      if (!axis.derived())
        for (const TfAxis& d : scene.tfSpace.axes)
          if (d.derived() && d.channelIndex == axis.channelIndex) kept[std::size_t(k)] = true;
      const io::AxisSpread& sp = spread[std::size_t(k)];
      if (sp.hi > sp.lo && !kept[std::size_t(k)]) {
        axis.lo = sp.lo;
        axis.hi = sp.hi;
      }
    }
  Expected<io::JointHistogram> h = io::computeJointHistogram(scene, *a, *b, res);
  if (!h) return fail(h.status());

  Json axes = Json::array();
  for (int k = 0; k < 2; ++k) {
    const int m = k == 0 ? *a : *b;
    Json ax = loaded->resolved["tf_space"][m];
    ax["binned_range"] = {scene.tfSpace.axes[std::size_t(m)].lo, scene.tfSpace.axes[std::size_t(m)].hi};
    ax["quantiles"] = {{"q", {spread[std::size_t(k)].quantileLo, spread[std::size_t(k)].quantileHi}},
                       {"values", {spread[std::size_t(k)].lo, spread[std::size_t(k)].hi}}};
    axes.push_back(ax);
  }
  const Json info{{"axes", {*a, *b}},
                  {"tf_space", axes},
                  {"resolution", {res[0], res[1]}},
                  {"nodes", h->total},
                  {"max_count", h->maxCount},
                  {"value", "log(1 + count) / log(1 + max_count)"},
                  {"orientation", "column i = texel i of axis A; bottom row = texel 0 of axis B"}};
  const std::map<std::string, std::string> meta{{"histogram", info.dump()},
                                                {"scene", loaded->resolved.dump()},
                                                {"scene_hash", loaded->hash},
                                                {"version", PEAKCAST_VERSION}};
  io::AtomicOutputs outputs;
  if (Status s = io::writeHistogramImage(*h, outputs.add(out), meta); !s) return fail(s);
  if (int code = 0; interruptedBeforeCommit(code)) return code;
  if (Status s = outputs.commit(); !s) return fail(s);
  if (!args.quiet) {
    std::cout << "histogram: " << fs::absolute(out).string() << "\n"
              << "axes: " << *a << " (" << tfAxisKindName(scene.tfSpace.axes[*a].kind) << " '"
              << scene.tfSpace.axes[*a].channel << "') x " << *b << " ("
              << tfAxisKindName(scene.tfSpace.axes[*b].kind) << " '" << scene.tfSpace.axes[*b].channel << "')\n"
              << "bins: " << res[0] << " x " << res[1] << ", nodes: " << h->total << ", max count: " << h->maxCount
              << "\n";
    for (int k = 0; k < 2; ++k) {
      const int m = k == 0 ? *a : *b;
      const TfAxis& axis = loaded->scene.tfSpace.axes[std::size_t(m)];
      const io::AxisSpread& sp = spread[std::size_t(k)];
      std::cout << "axis " << m << ": range [" << shortestNumber(axis.lo) << ", " << shortestNumber(axis.hi) << "]";
      if (axis.derived()) std::cout << " (g_norm " << shortestNumber(axis.gNorm) << ")";
      const double span = axis.hi - axis.lo;
      std::cout << "; 99 % of the nodes in [" << shortestNumber(sp.lo) << ", " << shortestNumber(sp.hi) << "]";
      if (span > 0.0)
        std::cout << " (u " << shortestNumber((sp.lo - axis.lo) / span) << " to " << shortestNumber((sp.hi - axis.lo) / span) << ")";
      std::cout << "\n";
      if (autoRange && kept[std::size_t(k)])
        std::cout << "  kept at its range: it normalises the gradient of a derived axis (changing it would change "
                     "that axis)\n";
      else if (autoRange)
        std::cout << "  binned over [" << shortestNumber(scene.tfSpace.axes[std::size_t(m)].lo) << ", "
                  << shortestNumber(scene.tfSpace.axes[std::size_t(m)].hi) << "]: put \"range\": ["
                  << shortestNumber(scene.tfSpace.axes[std::size_t(m)].lo) << ", " << shortestNumber(scene.tfSpace.axes[std::size_t(m)].hi)
                  << "] in tf_space[" << m << "] so that a TF painted on this image lines up\n";
      else if (span > 0.0 && (sp.hi - sp.lo) < 0.5 * span)
        std::cout << "  most nodes fill " << int(std::lround(100.0 * (sp.hi - sp.lo) / span))
                  << " % of the axis: --range auto bins over [" << shortestNumber(sp.lo) << ", " << shortestNumber(sp.hi)
                  << "] (or set tf_space[" << m << "].range)\n";
    }
  }
  return 0;
}

}  // namespace peakcast::cli
