#include "eval/sweep/tune.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/format.h"
#include "core/interrupt.h"
#include "core/paths.h"
#include "eval/sweep/feature_truth.h"
#include "eval/sweep/flip.h"
#include "eval/sweep/ground_truth.h"
#include "eval/sweep/results_table.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/scene_io.h"
#include "peakcast/metrics.h"
#include "peakcast/renderer.h"

namespace peakcast::eval {

namespace fs = std::filesystem;
using io::Json;

namespace {

constexpr const char* kTruthMetrics[] = {"rmse", "max_abs", "psnr", "ssim", "frac_above", "flip"};
constexpr const char* kFeatureMetrics[] = {"f1", "recall", "precision", "hole_rate", "false_rate"};

std::string metricList() {
  std::string s;
  for (const char* m : kTruthMetrics) s += (s.empty() ? "" : ", ") + std::string(m);
  for (const char* m : kFeatureMetrics) s += ", " + std::string(m);
  return s;
}

/// A family: everything but Δt.
struct Family {
  std::string mode;
  std::optional<double> ds;
  std::optional<int> tfRes;
  std::optional<std::string> peakOpacity;
  std::string key() const {
    std::string k = mode;
    if (ds) k += " ds=" + shortestNumber(*ds);
    if (tfRes) k += " W=" + std::to_string(*tfRes);
    if (peakOpacity) k += " " + *peakOpacity;
    return k;
  }
};

Json patchOf(const Family& f, double dt) {
  Json p = Json::object();
  p["render"]["mode"] = f.mode;
  p["render"]["dt"] = dt;
  if (f.ds) p["render"]["ds"] = *f.ds;
  if (f.tfRes) p["render"]["tf_res"] = *f.tfRes;
  if (f.peakOpacity) p["render"]["peak_opacity"] = *f.peakOpacity;
  return p;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

/// Quality order of the budget's metric: a better than b.
bool better(const TuneBudget& b, double x, double y) { return b.atMost ? x < y : x > y; }

const char* kCsvHeader = "key,family,mode,dt,ds,tf_res,peak_opacity,seconds,value,stage";


/// The scene document with its file paths made absolute (so best_scene.json renders anywhere).
void absolutePaths(Json& doc, const fs::path& baseDir) {
  for (const char* section : {"volume", "transfer_function"})
    if (doc.contains(section) && doc[section].is_object() && doc[section].contains("file") &&
        doc[section]["file"].is_string()) {
      const fs::path f(doc[section]["file"].get<std::string>());
      if (f.is_relative()) doc[section]["file"] = fs::absolute(baseDir / f).lexically_normal().string();
    }
}

}  // namespace

bool TuneBudget::feature() const {
  return std::find_if(std::begin(kFeatureMetrics), std::end(kFeatureMetrics),
                      [&](const char* m) { return metric == m; }) != std::end(kFeatureMetrics);
}

std::string TuneBudget::text() const { return metric + (atMost ? "<=" : ">=") + shortestNumber(value); }

Expected<TuneBudget> parseTuneBudget(const std::string& text) {
  TuneBudget b;
  std::size_t at = text.find("<=");
  if (at == std::string::npos) {
    at = text.find(">=");
    b.atMost = false;
  }
  if (at == std::string::npos)
    return Status::badInput("--budget '" + text + "': write METRIC<=X or METRIC>=X (e.g. rmse<=0.01, f1>=0.95)");
  b.metric = text.substr(0, at);
  const std::string number = text.substr(at + 2);
  const bool known = std::find_if(std::begin(kTruthMetrics), std::end(kTruthMetrics), [&](const char* m) {
                       return b.metric == m;
                     }) != std::end(kTruthMetrics) || b.feature();
  if (!known) return Status::badInput("--budget '" + text + "': unknown metric '" + b.metric + "' (one of " + metricList() + ")");
  char* end = nullptr;
  b.value = std::strtod(number.c_str(), &end);
  if (number.empty() || end != number.c_str() + number.size() || !std::isfinite(b.value))
    return Status::badInput("--budget '" + text + "': '" + number + "' is not a number");
  return b;
}

Expected<TuneResult> runTune(const TuneOptions& opt, const std::function<void(const TuneProgress&)>& progress) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  std::error_code ec;
  if (pathExists(opt.outDir) && !isDirectory(opt.outDir))
    return Status::badInput("-o " + opt.outDir + ": is a file, not a directory");
  fs::create_directories(opt.outDir, ec);
  if (!isDirectory(opt.outDir)) return Status::failure(opt.outDir + ": cannot create the output directory");
  Json sizePatch = Json::object();
  if (opt.size) sizePatch["camera"]["size"] = {(*opt.size)[0], (*opt.size)[1]};
  io::VolumeCache volumes;
  Expected<io::LoadedScene> base = io::loadScene(opt.scene, sizePatch, &volumes);
  if (!base) return base.status();
  const double dt0 = base->scene.render.dt;
  std::vector<std::string> modes = opt.modes.empty() ? std::vector<std::string>{"postclass", "peak-chord"} : opt.modes;
  for (const std::string& m : modes)
    if (!parseMode(m)) return Status::badInput("--modes: unknown mode '" + m + "' (" + renderModeNameList() + ")");

  // The truths: the scene's own W (every row is judged against one reference).
  GroundTruthOptions gto = opt.groundTruth;
  if (gto.cacheDir.empty()) gto.cacheDir = (fs::path(opt.outDir) / "gt_cache").string();
  const double smallestDt = dt0 * *std::min_element(opt.dtFactors.begin(), opt.dtFactors.end());
  if (progress) progress({0, 0, 0.0, 0.0, "ground truth (" + std::string(enumName(gto.method)) + ")"});
  Expected<GroundTruth> gt = groundTruth(opt.scene, sizePatch, smallestDt, gto, opt.threads, &volumes);
  if (!gt) return gt.status();
  std::optional<CachedFeatureTruth> ft;
  if (opt.budget.feature()) {
    if (progress) progress({0, 0, 0.0, 0.0, "feature truth"});
    oracle::FeatureOracleOptions fo;
    fo.threads = opt.threads;
    Expected<CachedFeatureTruth> f = featureTruthFor(opt.scene, sizePatch, fo, gto.cacheDir, &volumes);
    if (!f) return f.status();
    ft = std::move(*f);
  }
  if (opt.budget.metric == "flip")
    if (Status s = flipAvailable(); !s) return Status::badInput("--budget flip: " + s.message());
  const fs::path images = fs::path(opt.outDir) / "images";
  fs::create_directories(images, ec);
  const std::string gtPng = (images / "ground_truth.png").string();
  if (opt.budget.metric == "flip")
    if (Status s = io::writePng(gt->image, gtPng); !s) return s;

  // Rows of an earlier run (resumed), by key.
  const std::string csvPath = (fs::path(opt.outDir) / "tune.csv").string();
  std::map<std::string, TuneRow> earlier;
  if (pathExists(csvPath)) {
    std::ifstream in(csvPath);
    std::string line;
    std::getline(in, line);
    if (line != kCsvHeader) return Status::badInput(csvPath + ": not a tune.csv of this version (header differs); use another -o");
    while (std::getline(in, line)) {
      const std::vector<std::string> f = splitCsv(line);
      if (f.size() != 10) continue;  // a torn last line: rendered again
      TuneRow r;
      try {
        r.key = f[0];
        r.family = f[1];
        r.mode = f[2];
        r.dt = std::stod(f[3]);
        if (!f[4].empty()) r.ds = std::stod(f[4]);
        if (!f[5].empty()) r.tfRes = std::stoi(f[5]);
        if (!f[6].empty()) r.peakOpacity = f[6];
        r.seconds = std::stod(f[7]);
        r.value = std::stod(f[8]);
        r.stage = f[9];
      } catch (const std::exception&) {
        continue;  // a damaged row: rendered again
      }
      earlier[r.key] = r;
    }
  }
  std::ofstream csv(csvPath, std::ios::app);
  if (!csv) return Status::failure(csvPath + ": cannot write");
  if (earlier.empty()) csv << kCsvHeader << "\n" << std::flush;

  std::vector<Family> families;
  for (const std::string& m : modes) {
    std::vector<std::optional<double>> dsList{std::nullopt};
    if (modeUsesDs(m)) dsList.assign(opt.ds.begin(), opt.ds.end());
    std::vector<std::optional<int>> wList{std::nullopt};
    if (!opt.tfRes.empty()) wList.assign(opt.tfRes.begin(), opt.tfRes.end());
    std::vector<std::optional<std::string>> rules{std::nullopt};
    if (modeUsesPeakOpacity(m)) rules.assign(opt.peakOpacity.begin(), opt.peakOpacity.end());
    for (const auto& ds : dsList)
      for (const auto& w : wList)
        for (const auto& rule : rules) families.push_back({m, ds, w, rule});
  }

  TuneResult result;
  std::vector<double> dts;
  for (double f : opt.dtFactors) dts.push_back(dt0 * f);
  std::sort(dts.begin(), dts.end(), std::greater<>());
  TuneProgress prog;
  prog.total = families.size() * (dts.size() + std::size_t(std::max(0, opt.bisections)));
  double workSeconds = 0.0;
  std::size_t worked = 0;
  std::map<std::string, std::string> notApplicable;

  // Renders one configuration (or takes it from the earlier run); nullopt when the mode
  // cannot render the scene or the time limit stopped the search.
  auto evaluate = [&](const Family& fam, double dt, const std::string& stage) -> Expected<std::optional<std::size_t>> {
    TuneRow row;
    row.family = fam.key();
    row.key = opt.budget.metric + " " + row.family + " dt=" + exactNumber(dt);  // rows of another metric are not reused
    if (auto it = earlier.find(row.key); it != earlier.end()) {
      row = it->second;
      row.meets = opt.budget.met(row.value);
      result.rows.push_back(row);
      ++prog.done;
      return std::optional<std::size_t>(result.rows.size() - 1);
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (opt.timeLimit > 0.0 && elapsed > opt.timeLimit) {
      result.timeLimitHit = true;
      return std::optional<std::size_t>();
    }
    if (interruptRequested()) return interruptedStatus("every finished row of " + csvPath + " is kept; the same command resumes");
    prog.what = row.key;
    prog.elapsedSeconds = elapsed;
    prog.etaSeconds = worked ? workSeconds / double(worked) * double(prog.total - prog.done) : 0.0;
    if (progress) progress(prog);
    const auto rowStart = Clock::now();
    Json patch = sizePatch;
    patch.merge_patch(patchOf(fam, dt));
    patch["render"]["threads"] = opt.threads;
    Expected<io::LoadedScene> l = io::loadScene(opt.scene, patch, &volumes);
    if (!l) {
      if (l.status().code() != ErrorCode::kBadInput) return l.status();
      notApplicable[row.family] = l.status().message();
      return std::optional<std::size_t>();
    }
    Film film;
    std::vector<double> times;
    for (int w = 0; w < opt.warmup + opt.repeats; ++w) {
      RenderStats st;
      Expected<Film> f = render(l->scene, &st);
      if (!f) {
        if (f.status().code() != ErrorCode::kBadInput) return f.status();
        notApplicable[row.family] = f.status().message();
        return std::optional<std::size_t>();
      }
      if (w >= opt.warmup) times.push_back(st.wallSeconds);
      film = std::move(*f);
    }
    row.mode = fam.mode;
    row.dt = dt;
    row.ds = fam.ds;
    row.tfRes = fam.tfRes;
    row.peakOpacity = fam.peakOpacity;
    row.seconds = median(times);
    row.stage = stage;
    const std::string& m = opt.budget.metric;
    if (opt.budget.feature()) {
      Expected<oracle::FeatureScore> sc =
          oracle::scoreFeatures(film, ft->rays, ft->width, ft->height, std::max(dt, ft->voxel), ft->voxel);
      if (!sc) return sc.status();
      row.value = m == "f1" ? sc->f1 : m == "recall" ? sc->recall : m == "precision" ? sc->precision
                : m == "hole_rate" ? sc->holeRate : sc->falseRate;
    } else if (m == "flip") {
      const std::string png = (images / (std::to_string(result.rows.size()) + ".png")).string();
      if (Status s = io::writePng(film, png); !s) return s;
      Expected<std::vector<double>> f = meanFlip({{gtPng, png}});
      if (!f) return f.status();
      row.value = (*f)[0];
    } else {
      Expected<ImageMetrics> mt = computeMetrics(film, gt->image);
      if (!mt) return mt.status();
      row.value = m == "rmse" ? mt->rmse : m == "max_abs" ? mt->maxAbs : m == "psnr" ? mt->psnr
                : m == "ssim" ? mt->ssim : mt->fracAbove;
    }
    row.meets = opt.budget.met(row.value);
    csv << row.key << "," << row.family << "," << row.mode << "," << exactNumber(row.dt) << ","
        << (row.ds ? exactNumber(*row.ds) : "") << "," << (row.tfRes ? std::to_string(*row.tfRes) : "") << ","
        << row.peakOpacity.value_or("") << "," << exactNumber(row.seconds) << "," << exactNumber(row.value) << ","
        << row.stage << "\n"
        << std::flush;
    if (!csv) return Status::failure(csvPath + ": cannot write");
    workSeconds += std::chrono::duration<double>(Clock::now() - rowStart).count();
    ++worked;
    ++prog.done;
    result.rows.push_back(row);
    return std::optional<std::size_t>(result.rows.size() - 1);
  };

  for (const Family& fam : families) {
    TuneFamily tf;
    tf.family = fam.key();
    std::vector<std::size_t> grid;  // by descending Δt
    for (double dt : dts) {
      Expected<std::optional<std::size_t>> r = evaluate(fam, dt, "grid");
      if (!r) return r.status();
      if (!*r) break;
      grid.push_back(**r);
    }
    if (notApplicable.count(tf.family) || grid.empty()) {
      if (notApplicable.count(tf.family)) tf.notApplicable = notApplicable[tf.family];
      result.families.push_back(tf);
      continue;
    }
    // Monotone: the metric never gets worse as Δt shrinks (1e-12 relative slack).
    for (std::size_t i = 1; i < grid.size(); ++i) {
      const double a = result.rows[grid[i - 1]].value, b = result.rows[grid[i]].value;
      if (better(opt.budget, a, b) && std::fabs(a - b) > 1e-12 * std::max(std::fabs(a), std::fabs(b))) tf.monotone = false;
    }
    // The largest passing grid Δt.
    std::optional<std::size_t> pass;
    for (std::size_t i = 0; i < grid.size() && !pass; ++i)
      if (result.rows[grid[i]].meets) pass = i;
    if (pass && *pass > 0 && tf.monotone && grid.size() == dts.size()) {
      // Bisect (geometrically) between the failing Δt above and the passing one.
      double lo = result.rows[grid[*pass]].dt, hi = result.rows[grid[*pass - 1]].dt;
      std::size_t bestRow = grid[*pass];
      for (int k = 0; k < opt.bisections; ++k) {
        const double mid = std::sqrt(lo * hi);
        Expected<std::optional<std::size_t>> r = evaluate(fam, mid, "bisect");
        if (!r) return r.status();
        if (!*r) break;
        if (result.rows[**r].meets) {
          lo = mid;
          bestRow = **r;
        } else {
          hi = mid;
        }
      }
      tf.best = bestRow;
      tf.bisected = true;
    } else if (pass) {
      tf.best = grid[*pass];
    }
    result.families.push_back(tf);
  }

  // The winner: the fastest row meeting the budget; the Pareto front over time and metric.
  for (std::size_t i = 0; i < result.rows.size(); ++i) {
    TuneRow& r = result.rows[i];
    r.meets = opt.budget.met(r.value);
    if (r.meets && (!result.winner || r.seconds < result.rows[*result.winner].seconds)) result.winner = i;
    r.pareto = true;
    for (const TuneRow& s : result.rows)
      if (&s != &r && s.seconds <= r.seconds && !better(opt.budget, r.value, s.value) &&
          (s.seconds < r.seconds || better(opt.budget, s.value, r.value)))
        r.pareto = false;
  }

  // best_scene.json: the scene with the winner's overrides (paths absolute).
  std::ostringstream md;
  md << "# peakcast tune: " << opt.scene << "\n\n"
     << "Budget **" << opt.budget.text() << "** against the "
     << (opt.budget.feature() ? "feature truth (§13.1, τ_z = max(Δt, 1 voxel))" : "ground truth") << "; ground truth "
     << enumName(gt->method) << (gt->method == GtMethod::kAdaptive ? ", bound " + threeDigits(gt->bound) +
                                                                         ", achieved " + threeDigits(gt->achievedBound)
                                                                   : std::string())
     << (gt->converged ? "" : ", **not converged**") << ". Times: median of " << opt.repeats << " renders after "
     << opt.warmup << " warm-up, " << (opt.threads ? std::to_string(opt.threads) : std::string("all")) << " threads.\n\n";
  if (result.timeLimitHit) md << "**The time limit (" << threeDigits(opt.timeLimit) << " s) stopped the search**: the answer is the best found so far.\n\n";
  if (result.winner) {
    const TuneRow& w = result.rows[*result.winner];
    Json doc = io::parseJsonFile(opt.scene);
    Json patch = patchOf(Family{w.mode, w.ds, w.tfRes, w.peakOpacity}, w.dt);
    doc.merge_patch(patch);
    absolutePaths(doc, fs::path(opt.scene).parent_path());
    result.bestScene = doc;
    if (Status s = io::writeFileAtomic((fs::path(opt.outDir) / "best_scene.json").string(), doc.dump(2) + "\n"); !s) return s;
    md << "**Fastest within the budget:** " << w.family << ", Δt " << shortestNumber(w.dt) << ": "
       << threeDigits(w.seconds) << " s, " << opt.budget.metric << " " << threeDigits(w.value)
       << ". Ready scene: `best_scene.json`; the same as options: `peakcast render " << opt.scene << " --mode " << w.mode
       << " --dt " << shortestNumber(w.dt) << (w.ds ? " --ds " + shortestNumber(*w.ds) : "")
       << (w.tfRes ? " --tf-res " + std::to_string(*w.tfRes) : "") << "`"
       << (w.peakOpacity ? " with render.peak_opacity \"" + *w.peakOpacity + "\"" : "") << ".\n\n";
  } else {
    md << "**No configuration met the budget** (the smallest Δt tried: " << shortestNumber(dts.back())
       << "; widen the search with --dt-factors or relax the budget).\n\n";
  }
  md << "## Families\n\n| family | monotone in Δt on the grid | largest Δt meeting the budget | time (s) | "
     << opt.budget.metric << " |\n| --- | --- | --- | --- | --- |\n";
  for (const TuneFamily& f : result.families) {
    if (notApplicable.count(f.family)) {
      md << "| " << f.family << " | not applicable: " << notApplicable[f.family] << " | | | |\n";
      continue;
    }
    md << "| " << f.family << " | "
       << (!f.monotone ? "**no**: the grid's result is kept" : f.bisected ? "yes (bisected)" : "yes") << " | ";
    if (f.best) {
      const TuneRow& r = result.rows[*f.best];
      md << shortestNumber(r.dt) << (r.dt == dts.front() ? " (the largest tried: try larger --dt-factors)" : "") << " | "
         << threeDigits(r.seconds) << " | " << threeDigits(r.value) << " |\n";
    } else {
      md << "none | | |\n";
    }
  }
  md << "\n## Pareto front (time against " << opt.budget.metric << ")\n\n| family | Δt | time (s) | " << opt.budget.metric
     << " | meets | stage |\n| --- | --- | --- | --- | --- | --- |\n";
  std::vector<std::size_t> front;
  for (std::size_t i = 0; i < result.rows.size(); ++i)
    if (result.rows[i].pareto) front.push_back(i);
  std::sort(front.begin(), front.end(), [&](std::size_t a, std::size_t b) { return result.rows[a].seconds < result.rows[b].seconds; });
  for (std::size_t i : front) {
    const TuneRow& r = result.rows[i];
    md << "| " << r.family << " | " << shortestNumber(r.dt) << " | " << threeDigits(r.seconds) << " | " << threeDigits(r.value)
       << " | " << (r.meets ? "yes" : "no") << (result.winner && *result.winner == i ? " (winner)" : "") << " | " << r.stage
       << " |\n";
  }
  md << "\nEvery row: `tune.csv` (" << result.rows.size() << " rows).\n";
  result.report = md.str();
  if (Status s = io::writeFileAtomic((fs::path(opt.outDir) / "tune.md").string(), result.report); !s) return s;
  const auto rowJson = [&](std::size_t i) {
    const TuneRow& r = result.rows[i];
    Json j{{"family", r.family}, {"mode", r.mode}, {"dt", r.dt}, {"seconds", r.seconds}, {"value", r.value},
           {"meets", r.meets}, {"pareto", r.pareto}, {"stage", r.stage}};
    if (r.ds) j["ds"] = *r.ds;
    if (r.tfRes) j["tf_res"] = *r.tfRes;
    if (r.peakOpacity) j["peak_opacity"] = *r.peakOpacity;
    return j;
  };
  Json fams = Json::array();
  for (const TuneFamily& f : result.families) {
    Json j{{"family", f.family}, {"monotone", f.monotone}, {"bisected", f.bisected}};
    if (!f.notApplicable.empty()) j["not_applicable"] = f.notApplicable;
    j["best"] = f.best ? rowJson(*f.best) : Json();
    fams.push_back(j);
  }
  Json rowsJson = Json::array();
  for (std::size_t i = 0; i < result.rows.size(); ++i) rowsJson.push_back(rowJson(i));
  const Json record{{"scene", opt.scene},
                    {"budget", {{"metric", opt.budget.metric}, {"at_most", opt.budget.atMost}, {"value", opt.budget.value}}},
                    {"ground_truth", gt->record()},
                    {"families", fams},
                    {"winner", result.winner ? rowJson(*result.winner) : Json()},
                    {"time_limit_hit", result.timeLimitHit},
                    {"rows", rowsJson}};
  if (Status s = io::writeFileAtomic((fs::path(opt.outDir) / "tune.json").string(), record.dump(2) + "\n"); !s) return s;
  return result;
}

}  // namespace peakcast::eval
