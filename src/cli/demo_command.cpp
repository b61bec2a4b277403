#include "cli/demo_command.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli/progress.h"
#include "cli/report.h"
#include "core/format.h"
#include "core/paths.h"
#include "eval/sweep/feature_truth.h"
#include "eval/sweep/mosaic.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/scene_io.h"
#include "peakcast/metrics.h"
#include "peakcast/modes.h"
#include "peakcast/renderer.h"
#include "render/work_estimate.h"

namespace peakcast::cli {

namespace fs = std::filesystem;
using io::Json;

namespace {

struct Panel {
  std::string name;  ///< "reference", "postclass", "peak-chord"
  Scene scene;
  Film film;
  RenderStats stats;
  std::optional<ImageMetrics> metrics;  ///< vs the reference (not for the reference itself)
  std::optional<oracle::FeatureScore> features;  ///< vs the feature truth (§13.1)
};

std::string withExt(const std::string& path, const std::string& ext) {
  fs::path p(path);
  p.replace_extension(ext);
  return p.string();
}

/// The three films side by side, one row (RGBA, depth, samples).
Film sideBySide(const std::vector<Panel>& panels) {
  const int w = panels[0].film.width, h = panels[0].film.height, n = int(panels.size());
  Film out;
  out.resize(w * n, h);
  for (int k = 0; k < n; ++k)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t src = std::size_t(y) * std::size_t(w) + std::size_t(x);
        const std::size_t dst = std::size_t(y) * std::size_t(w * n) + std::size_t(k * w + x);
        for (int c = 0; c < 4; ++c) out.rgba[4 * dst + std::size_t(c)] = panels[std::size_t(k)].film.rgba[4 * src + std::size_t(c)];
        out.depth[dst] = panels[std::size_t(k)].film.depth[src];
        out.samples[dst] = panels[std::size_t(k)].film.samples[src];
      }
  return out;
}

}  // namespace

int runDemo(const DemoArgs& args) {
  if (args.single || args.render.dryRun) return runRender(args.render);
  const RenderArgs& ra = args.render;
  const std::string out = ra.output;
  if (fs::path(out).extension() != ".exr") return badInput("-o " + out + ": the output must be an .exr path");
  const fs::path outDir = fs::path(out).parent_path();
  if (!outDir.empty() && !isDirectory(outDir))
    return badInput("-o " + out + ": directory " + outDir.string() + " does not exist");
  const std::string png = ra.noPng ? std::string() : (ra.png ? *ra.png : withExt(out, ".png"));
  const std::string side = withExt(out, ".json");
  if (!png.empty() && fs::absolute(png) == fs::absolute(out)) return badInput("--png " + png + ": is also the -o output");
  if (!(args.bound > 0.0 && args.bound < 1.0))
    return badInput("--reference-bound = " + threeDigits(args.bound) + ": must lie in (0, 1)");

  Expected<Json> patch = overridesToPatch(ra.overrides);
  if (!patch) return fail(patch.status());
  // 256² unless --size: the reference and the feature truth march far finer than the panels
  // (about 20 s for all of it on 2 cores; 512² takes about 70 s).
  if (!ra.overrides.size) (*patch)["camera"]["size"] = {kDemoSize, kDemoSize};
  Expected<io::LoadedScene> loaded = io::loadSceneText(io::demoSceneJson(), "<embedded demo scene>", "", *patch);
  if (!loaded) return fail(blameOverrides(loaded.status(), ra.overrides));
  const Scene& base = loaded->scene;

  // The compared mode: --mode when it is not postclass, else peak-chord (the paper's method).
  Mode compared = Mode::kPeakChord;
  if (ra.overrides.mode)
    if (std::optional<Mode> m = parseMode(*ra.overrides.mode); m && *m != Mode::kPostclass) compared = *m;
  std::vector<Panel> panels(3);
  panels[0].name = "reference";
  panels[0].scene = base;
  {  // §13's truth: postclass, rule mid, double, no ERT, adaptive to the bound from δ0 = Δt/2.
    RenderOptions& r = panels[0].scene.render;
    r.mode = Mode::kPostclass;
    r.precision = Precision::kDouble;
    r.tagRule = TagRule::kMid;
    r.ert = 0.0;
    r.dt = std::min(0.5 * base.dtRef(), 0.5 * base.render.dt);
    r.postclass.adaptiveTolerance = args.bound;
    r.postclass.minPiece = base.dtRef() * 0x1p-30;
  }
  panels[1].name = "postclass";
  panels[1].scene = base;
  panels[1].scene.render.mode = Mode::kPostclass;
  panels[2].name = std::string(modeName(compared));
  panels[2].scene = base;
  panels[2].scene.render.mode = compared;
  // The work estimate of the three (#24): above --max-work refused before any ray. The
  // reference's counts its δ0 lattice; its refinement adds to that.
  double estimated = 0.0, seconds = 0.0;
  for (const Panel& p : panels) {
    const WorkEstimate e = estimateWork(p.scene);
    estimated += e.work();
    seconds += e.seconds();
  }
  if (ra.maxWork > 0.0 && estimated > ra.maxWork)
    return fail(blameOverrides(
        Status::badInput("<embedded demo scene>: render.dt = " + threeDigits(base.render.dt) + ", camera.size = " +
                         std::to_string(base.camera.width) + "x" + std::to_string(base.camera.height) +
                         ": the demo's three panels are an estimated " + threeDigits(estimated) + " TF samples, about " +
                         threeDigits(seconds) + " s at the reference rate; above --max-work " + threeDigits(ra.maxWork) +
                         " (raise it, 0 for no limit, or a larger dt or smaller size)"),
        ra.overrides));
  for (Panel& p : panels) {
    if (!ra.quiet && !ra.progress) std::cerr << "peakcast demo: rendering " << p.name << "…\n";
    ProgressLine line("demo " + p.name, ra.progress, ra.quiet);
    const WorkEstimate e = estimateWork(p.scene);
    const RenderProgress progress = line.renderProgress(e.tileWork, e.seconds());
    Expected<Film> f = render(p.scene, &p.stats, &progress);
    if (!f) return fail(blameOverrides(f.status(), ra.overrides));
    p.film = std::move(*f);
  }
  for (std::size_t k = 1; k < panels.size(); ++k) {
    Expected<ImageMetrics> m = computeMetrics(panels[k].film, panels[0].film);
    if (!m) return fail(m.status());
    panels[k].metrics = *m;
  }
  // Each model judged on what it models (docs/algorithms.md §13.1): postclass's image against
  // the converged integral (RMSE), a peak mode's surfaces against the feature truth (F1 of
  // Z_hit, τ_z = max(Δt, 1 voxel)); both numbers for both panels.
  std::error_code ec;
  const fs::path work = fs::temp_directory_path(ec) / ("peakcast_demo_" + std::to_string(::getpid()));
  fs::create_directories(work, ec);
  struct Remove {
    fs::path dir;
    ~Remove() {
      std::error_code e;
      fs::remove_all(dir, e);
    }
  } removeWork{work};
  {
    const std::string sceneFile = (work / "demo_scene.json").string();
    std::ofstream(sceneFile) << io::demoSceneJson();
    if (!ra.quiet) std::cerr << "peakcast demo: the feature truth (oracle)…\n";
    oracle::FeatureOracleOptions fo;
    fo.threads = base.render.threads;
    fo.selfCheckRays = 0;  // the sweep's check that h0 suffices; the demo trusts the default step
    Expected<eval::CachedFeatureTruth> ft = eval::featureTruthFor(sceneFile, *patch, fo, work.string(), nullptr);
    if (!ft) return fail(ft.status());
    for (std::size_t k = 1; k < panels.size(); ++k) {
      Expected<oracle::FeatureScore> sc = oracle::scoreFeatures(panels[k].film, ft->rays, ft->width, ft->height,
                                                                std::max(panels[k].scene.render.dt, ft->voxel), ft->voxel);
      if (!sc) return fail(sc.status());
      panels[k].features = *sc;
    }
  }

  // The numbers.
  Json rows = Json::array();
  for (const Panel& p : panels) {
    Json j{{"panel", p.name},
           {"mode", std::string(modeName(p.scene.render.mode))},
           {"dt", p.scene.render.dt},
           {"precision", std::string(precisionName(p.scene.render.precision))},
           {"seconds", p.stats.wallSeconds},
           {"segments", p.stats.segments},
           {"samples", p.stats.samples}};
    if (modeInfo(p.scene.render.mode).has(kUsesDs)) j["ds"] = p.scene.render.ds;
    if (p.name == "reference") {
      j["adaptive_bound"] = args.bound;
      j["achieved_bound"] = p.stats.maxErrorEstimate;
    }
    if (p.metrics)
      j["vs_reference"] = {{"rmse", p.metrics->rmse}, {"max_abs", p.metrics->maxAbs}, {"psnr", p.metrics->psnr},
                           {"ssim", p.metrics->ssim}, {"frac_above_1e-2", p.metrics->fracAbove}};
    if (p.features)
      j["vs_feature_truth"] = {{"f1", p.features->f1}, {"recall", p.features->recall},
                               {"precision", p.features->precision}, {"hole_rate", p.features->holeRate},
                               {"false_rate", p.features->falseRate}, {"tau_z", p.features->tauZ}};
    j["judged_by"] = p.name == "reference" ? "its certified bound"
                     : modeInfo(p.scene.render.mode).has(kPeaks) ? "feature F1 (it models surfaces)"
                                                                 : "RMSE vs the reference (it models the integral)";
    rows.push_back(std::move(j));
  }
  const std::string exrPath = out;
  Json record{{"peakcast_version", PEAKCAST_VERSION},
              {"what", "the embedded demo scene three ways: a converged reference (adaptive postclass), postclass "
                       "and " + panels[2].name + " at the scene's dt; OUT.exr holds them side by side, left to right"},
              {"panels", rows},
              {"scene", loaded->resolved},
              {"outputs", {{"exr", exrPath}, {"png", png.empty() ? Json() : Json(png)}, {"stats", side}}}};

  io::AtomicOutputs outputs;
  const Film joined = sideBySide(panels);
  if (Status s = io::writeExr(joined, outputs.add(exrPath), {{"scene", loaded->resolved.dump()}, {"demo", rows.dump()}});
      !s)
    return fail(s);
  if (!png.empty()) {
    // Each panel's preview, then the labelled mosaic (DejaVu Sans); without the font, the
    // panels side by side unlabelled, with a warning.
    std::vector<eval::MosaicTile> tiles;
    const fs::path& tileDir = work;
    for (const Panel& p : panels) {
      const std::string t = (tileDir / (p.name + ".png")).string();
      if (Status s = io::writePng(p.film, t); !s) return fail(s);
      // ASCII only: the label font has no Greek.
      std::string label = p.name + (p.name == "reference" ? " (adaptive, bound " + threeDigits(args.bound) + ")" : "") +
                          "  dt " + shortestNumber(p.scene.render.dt) + "  " + threeDigits(p.stats.wallSeconds) + " s";
      label += p.metrics ? "\nRMSE " + threeDigits(p.metrics->rmse) + " vs reference, feature F1 " +
                               threeDigits(p.features ? p.features->f1 : 0.0)
                         : "\nthe converged integral";
      tiles.push_back({t, label});
    }
    const std::string target = outputs.add(png);
    if (Status s = eval::writeMosaic(tiles, 3, target); !s) {
      std::cerr << "peakcast: warning: " << s.message() << "; writing the panels unlabelled\n";
      if (Status w = io::writePng(joined, target); !w) return fail(w);
    }
  }
  if (Status s = outputs.addText(side, record.dump(2) + "\n"); !s) return fail(s);
  if (int code = 0; interruptedBeforeCommit(code)) return code;
  if (Status s = outputs.commit(); !s) return fail(s);
  if (!ra.quiet) {
    std::printf("%-11s %-11s %6s %9s %12s %9s %11s  %s\n", "panel", "mode", "dt", "seconds", "RMSE vs ref", "max abs",
                "feature F1", "judged by");
    for (const Panel& p : panels) {
      const Json& row = rows[std::size_t(&p - panels.data())];
      std::printf("%-11s %-11s %6s %9.3f %12s %9s %11s  %s\n", p.name.c_str(),
                  std::string(modeName(p.scene.render.mode)).c_str(), shortestNumber(p.scene.render.dt).c_str(),
                  p.stats.wallSeconds, p.metrics ? threeDigits(p.metrics->rmse).c_str() : "-",
                  p.metrics ? threeDigits(p.metrics->maxAbs).c_str() : "-",
                  p.features ? threeDigits(p.features->f1).c_str() : "-", row["judged_by"].get<std::string>().c_str());
    }
    std::cout << "image: " << fs::absolute(exrPath).string() << " (reference | postclass | " << panels[2].name << ")\n";
    if (!png.empty()) std::cout << "preview: " << png << "\n";
    std::cout << "stats: " << side << "\n";
  }
  return 0;
}

}  // namespace peakcast::cli
