#include "eval/sweep/sweep.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <variant>

#include <glm/geometric.hpp>

#include "core/format.h"
#include "core/interrupt.h"
#include "core/paths.h"
#include "eval/sweep/claims.h"
#include "eval/sweep/feature_truth.h"
#include "eval/sweep/figure.h"
#include "eval/sweep/flip.h"
#include "eval/sweep/ground_truth.h"
#include "eval/sweep/mosaic.h"
#include "eval/sweep/report.h"
#include "eval/sweep/results_table.h"
#include "eval/sweep/ambiguity.h"
#include "eval/sweep/segment_stats.h"
#include "eval/sweep/shard.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/scene_io.h"
#include "peakcast/metrics.h"
#include "peakcast/modes.h"
#include "peakcast/renderer.h"

namespace peakcast::eval {

namespace fs = std::filesystem;
using io::Json;
using io::JsonObject;

namespace {

/// A list key that may also be given as a single value.
Json listOf(JsonObject& o, const std::string& key, const Json& fallback) {
  if (!o.has(key)) {
    o.resolve(key, fallback);
    return fallback;
  }
  Json v = o.raw(key);
  if (!v.is_array()) v = Json::array({v});
  if (v.empty()) o.fail(key, "must not be empty");
  o.resolve(key, v);
  return v;
}

}  // namespace

bool modeUsesDs(const std::string& mode) {
  const std::optional<Mode> m = parseMode(mode);
  return m && modeInfo(*m).has(kUsesDs);
}
bool modeUsesPeakOpacity(const std::string& mode) {
  const std::optional<Mode> m = parseMode(mode);
  return m && modeInfo(*m).has(kPeaks);
}

std::string SweepConfig::key() const {
  return sceneName + "|" + mode + "|" + precision + "|dt=" + exactNumber(dt) + "|ds=" + (ds ? exactNumber(*ds) : std::string("-")) +
         "|W=" + (tfRes ? std::to_string(*tfRes) : std::string("-")) + "|opacity=" + (peakOpacity ? *peakOpacity : "-") +
         (backend == "gpu" ? "|backend=gpu" : "");
}

Expected<SweepSpec> loadSweepSpec(const std::string& path) {
  try {
    SweepSpec spec;
    spec.path = path;
    spec.document = io::parseJsonFile(path);
    Json resolved;
    JsonObject o(spec.document, path, "", &resolved);
    o.integer("peakcast_sweep", std::nullopt, 1, 1);
    spec.name = o.string("name", fs::path(path).stem().string());
    const fs::path base = fs::path(path).parent_path();
    for (const std::string& s : o.strings("scenes")) {
      const fs::path p = fs::path(s).is_absolute() ? fs::path(s) : base / s;
      if (!pathExists(p)) o.fail("scenes", "'" + s + "' does not exist (relative paths are relative to the spec)");
      spec.scenes.push_back(p.lexically_normal().string());
      spec.sceneNames.push_back(s);
    }
    if (spec.scenes.empty()) o.fail("scenes", "must name at least one scene file");
    spec.mainScenes = spec.scenes.size();
    if (o.has("size")) {
      const std::vector<double> sz = o.numbers("size", 2, 2);
      if (!(sz[0] >= 1 && sz[1] >= 1 && sz[0] <= 16384 && sz[1] <= 16384 && sz[0] == std::floor(sz[0]) &&
            sz[1] == std::floor(sz[1])))
        o.fail("size", "must be [W, H], whole numbers in [1, 16384]");
      spec.size = std::array<int, 2>{int(sz[0]), int(sz[1])};
    }
    // The lists a product is made of, parsed alike for the main product and each grid.
    const auto modesOf = [](JsonObject& obj) {
      std::vector<std::string> out;
      for (const std::string& m : obj.strings("modes")) {
        if (!parseMode(m))
          obj.fail("modes", "'" + m + "' is not a DVR mode (implemented: " + modeNameList() + ")" +
                                (m == kIsosurfaceMeshName ? ": the isosurface-mesh oracle has no sweep rows" : ""));
        out.push_back(m);
      }
      if (out.empty()) obj.fail("modes", "must name at least one mode");
      return out;
    };
    const auto dtOf = [](JsonObject& obj) {
      std::vector<double> out;
      for (const Json& v : listOf(obj, "dt", Json())) {
        if (!v.is_number() || !(v.get<double>() > 0.0) || !std::isfinite(v.get<double>()))
          obj.fail("dt", "every Δt must be a finite number > 0");
        out.push_back(v.get<double>());
      }
      if (out.empty()) obj.fail("dt", "must list at least one Δt");
      return out;
    };
    const auto dsOf = [](JsonObject& obj) {
      std::vector<std::optional<double>> out;
      for (const Json& v : listOf(obj, "ds", Json::array({nullptr}))) {
        if (v.is_null()) {
          out.push_back(std::nullopt);
          continue;
        }
        if (!v.is_number() || !(v.get<double>() > 0.0) || !std::isfinite(v.get<double>()))
          obj.fail("ds", "every Δs must be a finite number > 0 (or null: the scene's)");
        out.push_back(v.get<double>());
      }
      return out;
    };
    const auto tfResOf = [](JsonObject& obj) {
      std::vector<std::optional<int>> out;
      for (const Json& v : listOf(obj, "tf_res", Json::array({nullptr}))) {
        if (v.is_null()) {
          out.push_back(std::nullopt);
          continue;
        }
        if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > 65536)
          obj.fail("tf_res", "every W must be a whole number in [1, 65536] (or null: the scene's)");
        out.push_back(int(v.get<long long>()));
      }
      return out;
    };
    const auto peakOpacityOf = [](JsonObject& obj) {
      std::vector<std::string> out;
      for (const Json& v : listOf(obj, "peak_opacity", Json::array({"constant"}))) {
        if (!v.is_string() || (v != "constant" && v != "corrected"))
          obj.fail("peak_opacity", "must be \"constant\" or \"corrected\"");
        out.push_back(v.get<std::string>());
      }
      return out;
    };
    spec.modes = modesOf(o);
    spec.dt = dtOf(o);
    if (o.has("dt_by_mode")) {
      const Json& byMode = o.raw("dt_by_mode");
      if (!byMode.is_object()) o.fail("dt_by_mode", "must be an object {\"MODE\": [Δt, ...]}");
      for (const auto& [mode, list] : byMode.items()) {
        if (std::find(spec.modes.begin(), spec.modes.end(), mode) == spec.modes.end())
          o.fail("dt_by_mode", "'" + mode + "' is not one of the spec's modes");
        const Json values = list.is_array() ? list : Json::array({list});
        if (values.empty()) o.fail("dt_by_mode", "'" + mode + "': must list at least one Δt");
        for (const Json& v : values) {
          if (!v.is_number() || !(v.get<double>() > 0.0) || !std::isfinite(v.get<double>()))
            o.fail("dt_by_mode", "'" + mode + "': every Δt must be a finite number > 0");
          spec.dtByMode[mode].push_back(v.get<double>());
        }
      }
    }
    spec.ds = dsOf(o);
    spec.tfRes = tfResOf(o);
    for (const Json& v : listOf(o, "precision", Json::array({"double"}))) {
      if (!v.is_string() || (v != "double" && v != "float" && v != "packet"))
        o.fail("precision", "must be \"double\", \"float\" or \"packet\"");
      spec.precision.push_back(v.get<std::string>());
    }
    spec.peakOpacity = peakOpacityOf(o);
    for (const Json& v : listOf(o, "backend", Json::array({"cpu"}))) {
      if (!v.is_string() || (v != "cpu" && v != "gpu")) o.fail("backend", "must be \"cpu\" or \"gpu\"");
      spec.backend.push_back(v.get<std::string>());
    }
    spec.repeats = int(o.integer("repeats", 3, 1, 1000));
    spec.warmup = int(o.integer("warmup", 1, 0, 1000));
    spec.threads = int(o.integer("threads", 0, 0, 4096));
    spec.threshold = o.number("threshold", 1e-2);
    if (!(spec.threshold > 0.0 && spec.threshold < 1.0)) o.fail("threshold", "must lie in (0, 1)");
    if (o.has("ground_truth")) {
      JsonObject g = o.object("ground_truth");
      GroundTruthOptions& gt = spec.groundTruth;
      gt.method = g.enumChoice("method", GtMethod::kAdaptive);
      gt.dt0 = g.optionalNumber("dt0");
      if (gt.dt0 && !(*gt.dt0 > 0.0)) g.fail("dt0", "must be > 0");
      gt.minDt = g.optionalNumber("min_dt");
      if (gt.minDt && !(*gt.minDt > 0.0)) g.fail("min_dt", "must be > 0");
      if (gt.method == GtMethod::kAdaptive) {
        for (const char* k : {"tolerance", "max_levels"})
          if (g.has(k)) g.fail(k, "belongs to method \"halving\"; the adaptive truth takes \"bound\" (per pixel, default 1e-6)");
        gt.bound = g.number("bound", 1e-6);
        if (!(std::isfinite(gt.bound) && gt.bound > 0.0)) g.fail("bound", "must be finite and > 0");
      } else {
        if (g.has("bound")) g.fail("bound", "belongs to method \"adaptive\"; halving takes \"tolerance\"");
        gt.tolerance = g.number("tolerance", 1.0 / 4096.0);
        if (!(gt.tolerance > 0.0)) g.fail("tolerance", "must be > 0");
        gt.maxLevels = int(g.integer("max_levels", 16, 1, 40));
      }
      if (g.has("cache")) {
        const fs::path c = g.string("cache");
        spec.groundTruth.cacheDir = (c.is_absolute() ? c : base / c).lexically_normal().string();
      }
      g.finish();
    }
    if (o.has("feature_truth")) {
      JsonObject g = o.object("feature_truth");
      oracle::FeatureOracleOptions& f = spec.featureTruth;
      f.floor = g.number("floor", f.floor);
      if (!(f.floor > 0.0 && f.floor <= 1.0)) g.fail("floor", "must lie in (0, 1]");
      f.prominence = g.number("prominence", f.prominence);
      if (!(f.prominence >= 0.0 && f.prominence <= 1.0)) g.fail("prominence", "must lie in [0, 1]");
      f.step = g.optionalNumber("step");
      if (f.step && !(*f.step > 0.0)) g.fail("step", "must be > 0 (world units)");
      f.selfCheckRays = int(g.integer("self_check_rays", f.selfCheckRays, 0, 4096));
      spec.tauZRule = g.choice("tau_z", {"max-dt-voxel", "voxel"}, spec.tauZRule);
      g.finish();
    }
    if (o.has("figures")) {
      const Json& fj = o.raw("figures");
      if (fj.is_boolean()) {
        spec.figures = fj.get<bool>();
        o.resolve("figures", fj);
      } else {
        JsonObject g = o.object("figures");
        spec.figures = true;
        spec.figureRepeats = int(g.integer("repeats", spec.figureRepeats, 1, 1000));
        spec.figureWarmup = int(g.integer("warmup", spec.figureWarmup, 0, 1000));
        g.finish();
      }
    }
    if (o.has("grids")) {
      const Json& gj = o.raw("grids");
      if (!gj.is_array() || gj.empty()) o.fail("grids", "must be a non-empty list of grid objects");
      for (std::size_t gi = 0; gi < gj.size(); ++gi) {
        const std::string where = "grids[" + std::to_string(gi) + "]";
        if (!gj[gi].is_object()) o.fail(where, "must be an object {\"scenes\", \"modes\", \"dt\", ...}");
        Json gResolved;
        JsonObject g(gj[gi], path, where, &gResolved);
        SweepGrid grid;
        grid.name = g.string("name", where);
        for (const std::string& s : g.strings("scenes")) {
          // One of the spec's scenes (named as "scenes" names it), or a scene file only the
          // grids render (appended after the main product's scenes).
          auto it = std::find(spec.sceneNames.begin(), spec.sceneNames.end(), s);
          if (it == spec.sceneNames.end()) {
            const fs::path p = fs::path(s).is_absolute() ? fs::path(s) : base / s;
            if (!pathExists(p))
              g.fail("scenes", "'" + s + "' is neither one of the spec's scenes nor a file (relative paths are "
                               "relative to the spec)");
            spec.scenes.push_back(p.lexically_normal().string());
            spec.sceneNames.push_back(s);
            it = spec.sceneNames.end() - 1;
          }
          grid.scenes.push_back(std::size_t(it - spec.sceneNames.begin()));
        }
        if (grid.scenes.empty()) g.fail("scenes", "must name at least one of the spec's scenes");
        grid.modes = modesOf(g);
        grid.dt = dtOf(g);
        grid.ds = dsOf(g);
        grid.tfRes = tfResOf(g);
        grid.peakOpacity = peakOpacityOf(g);
        g.finish();
        spec.grids.push_back(std::move(grid));
      }
      o.resolve("grids", gj);
    }
    o.finish();
    return spec;
  } catch (const InputError& e) {
    return Status::badInput(e.message);
  }
}

std::vector<SweepConfig> expandSweep(const SweepSpec& spec) {
  std::vector<SweepConfig> out;
  std::set<std::string> seen;
  // One product: without the parameters a mode ignores, and a configuration already listed
  // (by the main product, for a grid) keeps its row.
  const auto product = [&](const std::vector<std::size_t>& scenes, const std::vector<std::string>& modes,
                           const std::vector<std::optional<int>>& tfRes, const auto& dtOf,
                           const std::vector<std::optional<double>>& dsList, const std::vector<std::string>& rules,
                           bool truthAtRowTfRes) {
    for (std::size_t si : scenes)
      for (const std::string& mode : modes)
        for (const std::string& precision : spec.precision)
          for (const std::optional<int>& w : tfRes)
            for (double dt : dtOf(mode))
              for (const std::optional<double>& ds : dsList)
                for (const std::string& rule : rules)
                  for (const std::string& backend : spec.backend) {
                    SweepConfig c;
                    c.scene = spec.scenes[si];
                    c.sceneName = spec.sceneNames[si];
                    c.mode = mode;
                    c.precision = backend == "gpu" ? "float" : precision;  // the GLSL path is float
                    c.backend = backend;
                    c.dt = dt;
                    c.tfRes = w;
                    c.truthAtRowTfRes = truthAtRowTfRes;
                    if (modeUsesDs(mode)) c.ds = ds;
                    if (modeUsesPeakOpacity(mode)) c.peakOpacity = rule;
                    if (seen.insert(c.key()).second) out.push_back(c);
                  }
  };
  std::vector<std::size_t> all(spec.mainScenes);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  product(all, spec.modes, spec.tfRes,
          [&](const std::string& mode) -> const std::vector<double>& {
            return spec.dtByMode.count(mode) ? spec.dtByMode.at(mode) : spec.dt;
          },
          spec.ds, spec.peakOpacity, true);
  for (const SweepGrid& g : spec.grids)
    product(g.scenes, g.modes, g.tfRes, [&](const std::string&) -> const std::vector<double>& { return g.dt; }, g.ds,
            g.peakOpacity, false);
  return out;
}

Json sweepRenderPatch(const SweepSpec& spec, const SweepConfig& c) {
  Json patch = Json::object();
  Json& r = patch["render"];
  r["mode"] = c.mode;
  r["precision"] = c.precision;
  r["dt"] = c.dt;
  r["threads"] = spec.threads;
  if (c.ds) r["ds"] = *c.ds;
  if (c.tfRes) r["tf_res"] = *c.tfRes;
  if (c.peakOpacity) r["peak_opacity"] = *c.peakOpacity;
  if (spec.size) patch["camera"]["size"] = {(*spec.size)[0], (*spec.size)[1]};
  return patch;
}

/// The truth's patch: only what changes the reference image (size, W).
Json sweepTruthPatch(const SweepSpec& spec, const SweepConfig& c) {
  Json patch = Json::object();
  if (c.tfRes && c.truthAtRowTfRes) patch["render"]["tf_res"] = *c.tfRes;
  if (spec.size) patch["camera"]["size"] = {(*spec.size)[0], (*spec.size)[1]};
  return patch;
}

std::string sweepTruthId(const SweepSpec& spec, const SweepConfig& c) {
  return c.scene + "|" + sweepTruthPatch(spec, c).dump();
}

namespace {

/// A file-name-safe id of a row key (FNV-1a 64, hex).
std::string rowId(const std::string& key) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : key) h = (h ^ c) * 1099511628211ull;
  std::ostringstream s;
  s << std::hex << h;
  return s.str();
}

std::string tileLabel(const ResultRow& r) {
  std::ostringstream s;
  s.precision(3);
  s << r.mode << (r.backend == "gpu" ? " (GLSL)" : r.precision == "float" ? " (float)" : "") << "\ndt " << r.dt;
  if (r.ds) s << "  ds " << *r.ds;
  if (r.tfRes) s << "  W " << *r.tfRes;
  s << "  " << r.timeMedian * 1e3 << " ms";
  return s.str();
}

/// Per scene: figures/<scene>_mosaic.png (the truth, then every row's image) and
/// figures/<scene>_errors.png (every row's error heat map), for rows whose images exist.
Status writeMosaics(const std::string& outDir, const std::vector<ResultRow>& rows) {
  const fs::path images = fs::path(outDir) / "images", figures = fs::path(outDir) / "figures";
  std::map<std::string, std::vector<const ResultRow*>> byScene;
  for (const ResultRow& r : rows) byScene[r.scene].push_back(&r);
  std::error_code ec;
  fs::create_directories(figures, ec);
  for (auto& [scene, list] : byScene) {
    std::sort(list.begin(), list.end(), [](const ResultRow* a, const ResultRow* b) {
      return std::tie(a->mode, a->backend, a->precision, a->dt, a->ds, a->tfRes, a->peakOpacity) <
             std::tie(b->mode, b->backend, b->precision, b->dt, b->ds, b->tfRes, b->peakOpacity);
    });
    std::vector<MosaicTile> tiles, errors;
    for (const ResultRow* r : list) {
      const fs::path img = images / (rowId(r->key) + ".png"), err = images / (rowId(r->key) + "_error.png");
      const fs::path gt = images / ("gt_" + r->gtKey + ".png");
      if (!pathExists(img) || !pathExists(err)) continue;
      if (tiles.empty() && pathExists(gt)) {
        std::ostringstream s;
        s << "ground truth\npostclass dt " << r->gtDt;
        tiles.push_back({gt.string(), s.str()});
      }
      tiles.push_back({img.string(), tileLabel(*r)});
      std::ostringstream e;
      e.precision(3);
      e << r->mode << (r->backend == "gpu" ? " (GLSL)" : r->precision == "float" ? " (float)" : "") << "\ndt " << r->dt << "  RMSE " << r->rmse;
      errors.push_back({err.string(), e.str()});
    }
    if (tiles.empty()) continue;
    const std::string stem = fs::path(scene).stem().string();
    if (Status s = writeMosaic(tiles, 6, (figures / (stem + "_mosaic.png")).string()); !s) return s;
    if (Status s = writeMosaic(errors, 6, (figures / (stem + "_errors.png")).string()); !s) return s;
  }
  return Status();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

Expected<SweepSummary> runSweep(const SweepSpec& spec, const std::string& outDir, const SweepRunOptions& options) {
  std::error_code ec;
  // Bad input, not a failure (#24): an existing file, or a file in the way of the path.
  for (fs::path q = fs::path(outDir); !q.empty(); q = q.parent_path()) {
    if (fs::exists(q, ec) && !fs::is_directory(q, ec))
      return Status::badInput("-o " + outDir + ": " + q.string() + " is a file, not a directory");
    if (q == q.parent_path()) break;
  }
  fs::create_directories(outDir, ec);
  if (!isDirectory(outDir)) return Status::failure(outDir + ": cannot create the output directory");
  GroundTruthOptions gtOptions = spec.groundTruth;
  if (!options.gtCache.empty()) gtOptions.cacheDir = options.gtCache;
  if (gtOptions.cacheDir.empty()) gtOptions.cacheDir = (fs::path(outDir) / "gt_cache").string();
  const std::string csvPath = (fs::path(outDir) / "results.csv").string();

  if (std::count(spec.backend.begin(), spec.backend.end(), "gpu") > 0 && !options.gpuRender)
    return Status::badInput(spec.path + ": backend: \"gpu\" needs the GLSL path, and this peakcast has none (configure "
                            "with libosmesa6-dev or libegl-dev installed; gpu/README.md)");
  io::VolumeCache volumes;
  // A shard runs its share of the expansion (shard.h), recorded in DIR/shard.json.
  std::vector<SweepConfig> configs = expandSweep(spec);
  if (options.shard) {
    Expected<std::vector<SweepConfig>> mine = prepareShard(spec, configs, outDir, options, gtOptions.cacheDir, &volumes);
    if (!mine) return mine.status();
    configs = std::move(*mine);
  } else if (pathExists(fs::path(outDir) / "shard.json")) {
    return Status::badInput("-o " + outDir + ": holds one shard of a sweep (shard.json); resume it with its --shard "
                            "I/N, or write the whole sweep to another directory");
  }

  ResultsTable table;
  if (Status s = table.open(csvPath, options.warning); !s) return s;
  if (Status s = io::writeFileAtomic((fs::path(outDir) / "spec.json").string(), spec.document.dump(2) + "\n"); !s) return s;

  SweepSummary summary;
  summary.rowsTotal = configs.size();
  double smallestDt = *std::min_element(spec.dt.begin(), spec.dt.end());
  for (const auto& [mode, list] : spec.dtByMode) smallestDt = std::min(smallestDt, *std::min_element(list.begin(), list.end()));

  Json notApplicable = Json::array();
  std::map<std::string, GroundTruth> truths;  // by truth patch + scene
  std::map<std::string, CachedFeatureTruth> featureTruths;  // the same key
  oracle::FeatureOracleOptions ftOptions = spec.featureTruth;
  ftOptions.threads = spec.threads;
  const Status flip = flipAvailable();
  if (!flip && options.warning)
    options.warning("FLIP columns left empty: " + flip.message());
  const auto start = std::chrono::steady_clock::now();
  double workSeconds = 0.0;
  std::size_t worked = 0;
  SweepProgress progress;
  progress.total = configs.size();
  const fs::path gtDir = fs::path(outDir) / "ground_truth";
  fs::create_directories(gtDir, ec);
  // Waiting for another process's truth (a shard sharing the cache) is announced.
  CacheLockOptions lockOptions;
  if (options.progress)
    lockOptions.note = [&](const std::string& note) {
      SweepProgress p = progress;
      p.what = note;
      options.progress(p);
    };

  for (std::size_t k = 0; k < configs.size(); ++k) {
    if (interruptRequested()) return interruptedStatus();  // every appended row is whole
    const SweepConfig& c = configs[k];
    if (table.has(c.key())) {
      ++summary.rowsSkipped;
      ++progress.skipped;
      ++progress.done;
      continue;
    }
    if (options.stopAfterRows >= 0 && (long long)summary.rowsWritten >= options.stopAfterRows) break;
    const auto rowStart = std::chrono::steady_clock::now();
    progress.what = c.key();
    progress.elapsedSeconds = std::chrono::duration<double>(rowStart - start).count();
    const std::size_t remaining = configs.size() - progress.done;
    progress.etaSeconds = worked > 0 ? workSeconds / double(worked) * double(remaining) : 0.0;
    if (options.progress) options.progress(progress);

    Expected<io::LoadedScene> loaded = io::loadScene(c.scene, sweepRenderPatch(spec, c), &volumes);
    const auto renderRow = [&](const Scene& scene, RenderStats* st) -> Expected<Film> {
      return c.backend == "gpu" ? options.gpuRender(scene, st) : render(scene, st);
    };
    RenderStats stats;
    Expected<Film> film = loaded ? renderRow(loaded->scene, &stats) : Expected<Film>(loaded.status());
    if (!film && film.status().code() == ErrorCode::kBadInput) {
      // A mode that cannot render this scene (e.g. peak1d on a 2-D TF) is recorded, not fatal;
      // a scene that is bad whatever the mode is. No truth is computed for such a row.
      if (Expected<io::LoadedScene> plain = io::loadScene(c.scene, sweepTruthPatch(spec, c), &volumes); !plain)
        return plain.status();
      notApplicable.push_back({{"key", c.key()}, {"reason", film.status().message()}});
      ++summary.rowsNotApplicable;
      ++progress.done;
      continue;
    }
    if (!film) return film.status();
    // Ground truth, once per (scene, size, W); cached on disk by key across runs.
    const std::string truthId = sweepTruthId(spec, c);
    auto it = truths.find(truthId);
    double truthSeconds = 0.0;  // a truth's time is its own step, not the row's (the ETA counts rows)
    if (it == truths.end()) {
      const auto truthStart = std::chrono::steady_clock::now();
      if (options.progress) {  // announced: a truth can take most of a small sweep (#24)
        progress.what = "ground truth: " + c.sceneName + " (" + std::string(enumName(gtOptions.method)) +
                        (gtOptions.method == GtMethod::kAdaptive ? ", bound " + threeDigits(gtOptions.bound) : std::string()) +
                        "; read from " + gtOptions.cacheDir + " if rendered before)";
        options.progress(progress);
      }
      Expected<GroundTruth> gt =
          groundTruth(c.scene, sweepTruthPatch(spec, c), smallestDt, gtOptions, spec.threads, &volumes, lockOptions);
      if (!gt) return gt.status();
      truthSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - truthStart).count();
      if (options.progress) {
        progress.what = "ground truth: " + c.sceneName + (gt->cached ? " read from the cache" : " done") + " in " +
                        threeDigits(truthSeconds) + " s" +
                        (gt->converged ? std::string() : ", NOT converged (verdicts on it carry a caveat)");
        options.progress(progress);
        progress.what = c.key();
      }
      ++summary.groundTruths;
      summary.groundTruthsCached += gt->cached ? 1 : 0;
      if (Status s = io::writeFileAtomic((gtDir / (gt->key + ".json")).string(), gt->record().dump(2) + "\n"); !s)
        return s;
      it = truths.emplace(truthId, std::move(*gt)).first;
    }
    const GroundTruth& truth = it->second;
    // The feature truth (§13.1), once per (scene, size, W) too.
    auto ft = featureTruths.find(truthId);
    if (ft == featureTruths.end()) {
      const auto ftStart = std::chrono::steady_clock::now();
      if (options.progress) {
        progress.what = "feature truth: " + c.sceneName;
        options.progress(progress);
      }
      Expected<CachedFeatureTruth> f =
          featureTruthFor(c.scene, sweepTruthPatch(spec, c), ftOptions, gtOptions.cacheDir, &volumes, lockOptions);
      if (!f) return f.status();
      if (Status s = io::writeFileAtomic((gtDir / ("ft_" + f->key + ".json")).string(), f->record.dump(2) + "\n"); !s)
        return s;
      ft = featureTruths.emplace(truthId, std::move(*f)).first;
      progress.what = c.key();
      truthSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - ftStart).count();
    }
    const CachedFeatureTruth& features = ft->second;

    std::vector<double> times;
    for (int w = 0; w < spec.warmup; ++w)
      if (Expected<Film> f = renderRow(loaded->scene, nullptr); !f) return f.status();
    for (int r = 0; r < spec.repeats; ++r) {
      RenderStats s;
      if (Expected<Film> f = renderRow(loaded->scene, &s); !f) return f.status();
      times.push_back(s.wallSeconds);
    }
    double flipGt = kNaN, flipFeat = kNaN;
    MetricOptions mo;
    mo.threshold = spec.threshold;
    Expected<ImageMetrics> m = computeMetrics(*film, truth.image, mo);
    if (!m) return m.status();

    // The images of the mosaics: this row's preview and error heat map (viridis, full scale
    // at 10× the threshold), and the truth's preview once.
    {
      const fs::path images = fs::path(outDir) / "images";
      fs::create_directories(images, ec);
      const std::string id = rowId(c.key());
      if (Status s = io::writePng(*film, (images / (id + ".png")).string()); !s) return s;
      Expected<Film> heat = errorHeatMap(*film, truth.image, 10.0 * spec.threshold, nullptr);
      if (!heat) return heat.status();
      if (Status s = io::writePng(*heat, (images / (id + "_error.png")).string()); !s) return s;
      const fs::path gtPng = images / ("gt_" + truth.key + ".png");
      if (!pathExists(gtPng))
        if (Status s = io::writePng(truth.image, gtPng.string()); !s) return s;
      const fs::path ftPng = images / ("ft_" + features.key + ".png");
      if (!pathExists(ftPng))
        if (Status s = io::writePng(features.image, ftPng.string()); !s) return s;
      // §13.1 "Perceptual": LDR-FLIP of the sRGB previews against both truths.
      if (flip) {
        Expected<std::vector<double>> f =
            meanFlip({{gtPng.string(), (images / (id + ".png")).string()}, {ftPng.string(), (images / (id + ".png")).string()}});
        if (!f) return f.status();
        flipGt = (*f)[0];
        flipFeat = (*f)[1];
      }
    }
    // §13.1 feature metrics: the row's Z_hit against the feature truth, τ_z = max(Δt, 1 voxel)
    // (or 1 voxel with feature_truth.tau_z "voxel").
    std::optional<oracle::FeatureScore> score;
    if (film->depthHit.size() == film->pixelCount()) {
      const double tauZ = spec.tauZRule == "voxel" ? features.voxel : std::max(c.dt, features.voxel);
      Expected<oracle::FeatureScore> sc =
          oracle::scoreFeatures(*film, features.rays, features.width, features.height, tauZ, features.voxel);
      if (!sc) return sc.status();
      score = *sc;
    }

    ResultRow row;
    row.key = c.key();
    row.sweep = spec.name;
    row.scene = fs::path(c.scene).filename().string();
    row.sceneHash = loaded->hash;
    row.mode = c.mode;
    row.precision = c.precision;
    row.backend = c.backend;
    row.dt = c.dt;
    row.ds = c.ds;
    row.tfRes = c.tfRes;
    row.peakOpacity = c.peakOpacity;
    row.width = loaded->scene.camera.width;
    row.height = loaded->scene.camera.height;
    row.threads = stats.threads;
    row.repeats = spec.repeats;
    row.timeMedian = median(times);
    row.timeMin = *std::min_element(times.begin(), times.end());
    row.timeMax = *std::max_element(times.begin(), times.end());
    row.tableSeconds = stats.tableSeconds;
    row.samples = stats.samples;
    row.segments = stats.segments;
    row.capHits = stats.tfSampleCapHits;
    row.solverIterations = stats.solverIterations;
    row.samplesPerSecond = row.timeMedian > 0.0 ? double(stats.samples) / row.timeMedian : 0.0;
    row.rmse = m->rmse;
    row.psnr = m->psnr;
    row.maxAbs = m->maxAbs;
    row.ssim = m->ssim;
    row.fracAbove = m->fracAbove;
    row.threshold = spec.threshold;
    row.featureRecall = m->featureRecall;
    row.gtKey = truth.key;
    row.gtDt = truth.finalDt;
    row.gtConverged = truth.converged;
    row.gtLastDiff = truth.lastDiff;
    row.ftKey = features.key;
    row.ftSelfCheckChanged = features.record.value("self_check", Json::object()).value("changed", std::int64_t(-1));
    if (score) {
      row.featRecall = score->recall;
      row.featPrecision = score->precision;
      row.featF1 = score->f1;
      row.holeRate = score->holeRate;
      row.falseRate = score->falseRate;
      row.lateRate = score->lateRate;
      row.depthErrMean = score->depthErrorMean;
      row.depthErrMax = score->depthErrorMax;
      row.tauZ = score->tauZ;
    }
    row.flipGt = flipGt;
    row.flipFeat = flipFeat;
    if (Status s = table.append(row); !s) return s;
    ++summary.rowsWritten;
    ++worked;
    ++progress.done;
    workSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - rowStart).count() - truthSeconds;
  }
  if (interruptRequested()) return interruptedStatus();
  progress.what = "done";
  progress.elapsedSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress.etaSeconds = 0.0;
  if (options.progress) options.progress(progress);
  // A shard's not-applicable configurations, for the merge; the post-row phase is the merge's.
  if (options.shard) {
    if (Status s = io::writeFileAtomic((fs::path(outDir) / "not_applicable.json").string(), notApplicable.dump(2) + "\n");
        !s)
      return s;
    return summary;
  }
  if (Status s = finishSweep(spec, outDir, notApplicable, options, progress, &volumes); !s) return s;
  return summary;
}

Status finishSweep(const SweepSpec& spec, const std::string& outDir, const Json& notApplicable,
                   const SweepRunOptions& options, SweepProgress progress, io::VolumeCache* volumeCache) {
  io::VolumeCache ownVolumes;
  io::VolumeCache& volumes = volumeCache ? *volumeCache : ownVolumes;
  const std::string csvPath = (fs::path(outDir) / "results.csv").string();
  const fs::path gtDir = fs::path(outDir) / "ground_truth";
  // The report covers every row in the table (this run's and earlier runs').
  Expected<std::vector<ResultRow>> rows = readResults(csvPath);
  if (!rows) return rows.status();
  if (Status s = writeMosaics(outDir, *rows); !s) return s;
  // §16 H6, H12: per-segment peak statistics at each scene's own Δt, when the spec has
  // peak-chord and a scanline mode (segment_stats.h).
  std::vector<SegmentStats> segStats;
  Json segJson = Json::array();
  const bool hasChord = std::count(spec.modes.begin(), spec.modes.end(), "peak-chord") > 0;
  for (std::size_t si = 0; hasChord && si < spec.mainScenes; ++si) {
    SweepConfig like;
    like.scene = spec.scenes[si];
    Expected<io::LoadedScene> loaded = io::loadScene(spec.scenes[si], sweepTruthPatch(spec, like), &volumes);
    if (!loaded) continue;  // already reported with the rows
    loaded->scene.render.threads = spec.threads;
    // peak-chord and every scanline mode of the spec.
    for (const std::string& mode : spec.modes) {
      const std::optional<Mode> m = parseMode(mode);
      if (!m || (*m != Mode::kPeakChord && !modeInfo(*m).has(kScanline))) continue;
      if (options.progress) {
        progress.what = std::string("segment statistics: ") + spec.sceneNames[si] + " " + mode;
        options.progress(progress);
      }
      const SegmentStatsOptions so;
      Expected<SegmentStats> st =
          segmentPeakStats(loaded->scene, fs::path(spec.scenes[si]).filename().string(), mode, loaded->scene.render.dt,
                           modeUsesDs(mode) ? std::optional<double>(2.0) : std::nullopt, so);
      if (!st) continue;  // the mode cannot render this scene (listed in not_applicable.json)
      segJson.push_back(segmentStatsJson(*st, so));
      segStats.push_back(*st);
    }
    // §16 H17: peak-chord's TF samples per segment at every swept Δt (Δs 2), the tested mode
    // only (no dense reference).
    const auto dtList = spec.dtByMode.count("peak-chord") ? spec.dtByMode.at("peak-chord") : spec.dt;
    for (double dt : dtList) {
      if (dt == loaded->scene.render.dt) continue;  // above, with the dense reference
      SegmentStatsOptions so;
      so.dense = false;
      Expected<SegmentStats> st =
          segmentPeakStats(loaded->scene, fs::path(spec.scenes[si]).filename().string(), "peak-chord", dt, 2.0, so);
      if (!st) continue;
      segJson.push_back(segmentStatsJson(*st, so));
      segStats.push_back(*st);
    }
  }
  if (Status s = io::writeFileAtomic((fs::path(outDir) / "segment_stats.json").string(), segJson.dump(2) + "\n"); !s)
    return s;
  // §16 H9: where peak-separable and peak-chord (Δs → 0) differ vs the double-crossing
  // segments, at every swept Δt of peak-separable, on the sup-gaussian scenes with M ≥ 2
  // (ambiguity.h).
  std::vector<AmbiguityStats> ambiguity;
  Json ambJson = Json::array();
  const auto inModes = [&](const char* m) { return std::count(spec.modes.begin(), spec.modes.end(), m) > 0; };
  for (std::size_t si = 0; inModes("peak-separable") && inModes("peak-chord") && si < spec.mainScenes; ++si) {
    SweepConfig like;
    like.scene = spec.scenes[si];
    Expected<io::LoadedScene> loaded = io::loadScene(spec.scenes[si], sweepTruthPatch(spec, like), &volumes);
    if (!loaded || !std::holds_alternative<SupGaussianTf>(loaded->scene.tf) || loaded->scene.tfSpace.dims() < 2) continue;
    loaded->scene.render.threads = spec.threads;
    const auto dtList = spec.dtByMode.count("peak-separable") ? spec.dtByMode.at("peak-separable") : spec.dt;
    for (double dt : dtList) {
      if (options.progress) {
        progress.what = "ambiguity: " + spec.sceneNames[si] + " dt " + exactNumber(dt);
        options.progress(progress);
      }
      Expected<AmbiguityStats> a =
          separableAmbiguity(loaded->scene, fs::path(spec.scenes[si]).filename().string(), dt);
      if (!a) return a.status();
      ambJson.push_back(ambiguityJson(*a));
      ambiguity.push_back(*a);
    }
  }
  if (Status s = io::writeFileAtomic((fs::path(outDir) / "ambiguity.json").string(), ambJson.dump(2) + "\n"); !s)
    return s;
  // The Δt-independent cost measured directly (report.h OneSegmentCost): every main scene and
  // CPU mode at one segment per ray, after the rows, so it never competes with their timings.
  std::vector<OneSegmentCost> oneSegment;
  Json oneJson = Json::array();
  for (std::size_t si = 0; si < spec.mainScenes; ++si) {
    SweepConfig like;
    like.scene = spec.scenes[si];
    Expected<io::LoadedScene> base = io::loadScene(spec.scenes[si], sweepTruthPatch(spec, like), &volumes);
    if (!base) continue;  // already reported with the rows
    // Δt = twice the distance from the eye to the farthest box corner: no ray has more than one
    // lattice point inside the box.
    const Volume& vol = *base->scene.volume;
    const glm::dvec3 lo = vol.boxLo(base->scene.render.volumeBox), hi = vol.boxHi(base->scene.render.volumeBox);
    double reach = glm::length(hi - lo);
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 corner((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
      reach = std::max(reach, glm::length(corner - base->scene.camera.eye));
    }
    for (const std::string& mode : spec.modes) {
      SweepConfig c = like;
      c.mode = mode;
      c.precision = "double";
      c.dt = 2.0 * reach;
      if (modeUsesDs(mode) && !spec.ds.empty()) c.ds = spec.ds.front();
      if (modeUsesPeakOpacity(mode)) c.peakOpacity = "constant";
      Expected<io::LoadedScene> loaded = io::loadScene(c.scene, sweepRenderPatch(spec, c), &volumes);
      if (!loaded) continue;
      if (options.progress) {
        progress.what = "one-segment cost: " + spec.sceneNames[si] + " " + mode;
        options.progress(progress);
      }
      std::vector<double> times;
      RenderStats st;
      bool ok = true;
      for (int w = 0; w < spec.warmup && ok; ++w) ok = bool(render(loaded->scene, nullptr));
      for (int r = 0; r < spec.repeats && ok; ++r) {
        ok = bool(render(loaded->scene, &st));
        times.push_back(st.wallSeconds);
      }
      if (!ok) continue;  // the mode refuses the scene (listed in not_applicable.json)
      OneSegmentCost o;
      o.scene = fs::path(c.scene).filename().string();
      o.mode = mode;
      o.ds = c.ds;
      o.dt = c.dt;
      o.timeMedian = median(times);
      o.segments = st.segments;
      o.raysHit = st.raysHit;
      oneJson.push_back(oneSegmentJson(o));
      oneSegment.push_back(o);
    }
  }
  if (Status s = io::writeFileAtomic((fs::path(outDir) / "one_segment.json").string(), oneJson.dump(2) + "\n"); !s)
    return s;
  // The paper's figures (spec key "figures"): every scene with a figure block, at the spec's size;
  // their frames' times, errors and alpha masks feed H7 and H16.
  std::vector<FigureEvidence> figureEvidence;
  for (std::size_t si = 0; spec.figures && si < spec.scenes.size(); ++si) {
    const Json doc = io::parseJsonFile(spec.scenes[si]);
    if (!doc.is_object() || !doc.contains("figure")) continue;
    if (options.progress) {
      progress.what = "figure: " + spec.sceneNames[si];
      options.progress(progress);
    }
    FigureOptions fo;
    fo.size = spec.size;
    fo.repeats = spec.figureRepeats;
    fo.warmup = spec.figureWarmup;
    fo.threads = spec.threads;
    const fs::path dir = fs::path(outDir) / "figures" / fs::path(spec.scenes[si]).stem();
    Expected<FigureResult> fr = renderFigure(spec.scenes[si], dir.string(), fo);
    if (!fr) return fr.status();
    FigureEvidence ev;
    ev.scene = fs::path(spec.scenes[si]).filename().string();
    ev.reference = fr->frames[std::size_t(fr->reference)].label;
    for (const FigureFrame& f : fr->frames) {
      FigureFrameEvidence fe;
      fe.label = f.label;
      fe.mode = f.mode;
      fe.dt = f.dt;
      fe.ds = f.ds;
      fe.tfPatched = f.patch.is_object() && f.patch.contains("transfer_function");
      fe.timeMedian = f.timeMedian;
      fe.rmseVsReference = f.rmseVsReference;
      Expected<Film> img = io::readExr(f.exr);
      if (!img) return img.status();
      fe.mask.resize(img->pixelCount());
      for (std::size_t p = 0; p < fe.mask.size(); ++p) fe.mask[p] = img->rgba[4 * p + 3] > 0.05;
      ev.frames.push_back(std::move(fe));
    }
    figureEvidence.push_back(std::move(ev));
  }
  // Every truth the table's rows rest on, from its record in DIR/ground_truth (so a resumed
  // sweep reports the truths of earlier runs too; every truth a run computes has a row).
  std::vector<Json> records, featureRecords;
  std::set<std::string> gtKeys, ftKeys;
  for (const ResultRow& r : *rows) {
    if (!r.gtKey.empty()) gtKeys.insert(r.gtKey);
    if (!r.ftKey.empty()) ftKeys.insert(r.ftKey);
  }
  const auto readRecord = [&](const fs::path& p) -> std::optional<Json> {
    if (!pathExists(p)) return std::nullopt;
    try {
      return io::parseJsonFile(p.string());
    } catch (const InputError&) {
      return std::nullopt;  // a damaged record is left out of the report, not fatal
    }
  };
  for (const std::string& k : gtKeys)
    if (auto j = readRecord(gtDir / (k + ".json"))) records.push_back(*j);
  std::map<std::string, Json> featureByKey;
  for (const std::string& k : ftKeys)
    if (auto j = readRecord(gtDir / ("ft_" + k + ".json"))) {
      featureRecords.push_back(*j);
      featureByKey[k] = *j;
    }
  // H18's predicted knee: each scene's composite bandwidth ν from the feature truth of its rows
  // at the scene's own W (oracle::featureStep's numbers, recorded with the truth).
  std::vector<SceneBandwidth> bandwidths;
  std::set<std::string> bandwidthScenes;
  for (const ResultRow& r : *rows) {
    const auto it = featureByKey.find(r.ftKey);
    if (r.tfRes || it == featureByKey.end() || !bandwidthScenes.insert(r.scene).second) continue;
    SceneBandwidth bw;
    bw.scene = r.scene;
    bw.bandwidth = it->second.value("bandwidth", 0.0);
    bw.tfBandwidth = it->second.value("tf_bandwidth", 0.0);
    bw.maxSlope = it->second.value("max_slope", 0.0);
    bw.voxel = it->second.value("voxel", 1.0);
    bandwidths.push_back(bw);
  }
  if (Status s = io::writeFileAtomic((fs::path(outDir) / "claims.md").string(),
                                     renderClaims(evaluateClaims(*rows, {.segments = segStats, .figures = figureEvidence, .bandwidths = bandwidths, .ambiguity = ambiguity})));
      !s)
    return s;
  if (Status s = io::writeFileAtomic((fs::path(outDir) / "not_applicable.json").string(), notApplicable.dump(2) + "\n"); !s)
    return s;
  if (Status s = io::writeFileAtomic((fs::path(outDir) / "report.md").string(),
                                     renderReport(spec, *rows, records, notApplicable, featureRecords, oneSegment));
      !s)
    return s;
  return Status();
}

}  // namespace peakcast::eval
