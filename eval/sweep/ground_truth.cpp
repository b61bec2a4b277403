#include "eval/sweep/ground_truth.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "core/format.h"
#include "core/paths.h"
#include "eval/sweep/cache_lock.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "peakcast/metrics.h"
#include "peakcast/renderer.h"

namespace peakcast::eval {

namespace fs = std::filesystem;
using io::Json;

namespace {

/// Max-abs RGBA difference and the per-pixel maxima (for the non-converged mask).
double maxAbsDiff(const Film& a, const Film& b, std::vector<double>* perPixel) {
  double worst = 0.0;
  if (perPixel) perPixel->assign(a.pixelCount(), 0.0);
  for (std::size_t i = 0; i < a.pixelCount(); ++i) {
    double m = 0.0;
    for (int c = 0; c < 4; ++c) m = std::max(m, std::abs(a.rgba[4 * i + c] - b.rgba[4 * i + c]));
    if (perPixel) (*perPixel)[i] = m;
    worst = std::max(worst, m);
  }
  return worst;
}

/// The image as the cache stores it (EXR float), so a fresh and a cached truth score alike.
void roundToFloat(Film& f) {
  for (double& v : f.rgba) v = double(float(v));
  for (double& v : f.depth) v = double(float(v));
}

}  // namespace

Json GroundTruth::record() const {
  Json levelsJson = Json::array();
  for (const GtLevel& l : levels)
    levelsJson.push_back({{"dt", l.dt},
                          {"max_abs_diff_to_previous", io::finiteOrNull(l.diffToPrevious)},
                          {"seconds", l.seconds}});
  const bool adaptive = method == GtMethod::kAdaptive;
  Json r{{"key", key},
         {"method", enumName(method)},
         {"method_text",
          adaptive ? "postclass, double, ert 0, the lattice at dt, every segment split at the grid planes it crosses "
                     "and each piece refined by halving until |halves - whole| <= bound * length / D (D the box "
                     "diagonal plus a voxel); the per-pixel estimate sums the pieces' |halves - whole| "
                     "(docs/algorithms.md §13 gt, render.postclass)"
                   : "postclass, tag_rule mid, double, ert 0, dt halved until two consecutive max-abs RGBA "
                     "differences are <= tolerance (docs/algorithms.md §13 gt; no grid-plane splitting)"},
         {"converged", converged},
         {"final_dt", finalDt},
         {"last_max_abs_diff", lastDiff},
         {"richardson_max_abs", richardsonMaxAbs},
         {"non_converged_pixels", nonConvergedPixels},
         {"levels", levelsJson}};
  if (adaptive) {
    r["bound"] = bound;
    r["achieved_bound"] = achievedBound;
    r["pieces_at_min_piece"] = piecesAtMinimum;
    r["samples"] = samples;
  }
  return r;
}

Expected<GroundTruth> groundTruth(const std::string& sceneFile, const Json& patch, double smallestDt,
                                  const GroundTruthOptions& options, int threads, io::VolumeCache* cache,
                                  const CacheLockOptions& lockOptions) {
  // The truth's own options: every image-changing render option fixed (§13 step 4).
  Json gtPatch = patch.is_null() ? Json::object() : patch;
  gtPatch["render"]["mode"] = "postclass";
  gtPatch["render"]["precision"] = "double";
  gtPatch["render"]["tag_rule"] = "mid";
  gtPatch["render"]["ert"] = 0.0;
  gtPatch["render"]["threads"] = 0;
  gtPatch["render"]["tile"] = 16;
  Expected<io::LoadedScene> probe = io::loadScene(sceneFile, gtPatch, cache);
  if (!probe) return probe.status();
  const double dtRef = probe->scene.dtRef();
  const double dt0 = options.dt0 ? *options.dt0 : std::min(0.5 * dtRef, 0.5 * smallestDt);
  const double minDt = options.minDt ? *options.minDt : dtRef / 4096.0;
  gtPatch["render"]["dt"] = dt0;
  Expected<io::LoadedScene> first = io::loadScene(sceneFile, gtPatch, cache);
  if (!first) return first.status();

  GroundTruth gt;
  // The key: the scene at δ0 (its hash covers the resolved scene and the channel data) and
  // every option that changes the truth.
  {
    std::uint64_t h = 1469598103934665603ull;
    std::string text = first->hash + "|" + exactNumber(options.tolerance) + "|" + exactNumber(minDt) + "|" +
                       std::to_string(options.maxLevels) + "|" + exactNumber(dt0);
    if (options.method == GtMethod::kAdaptive) text = first->hash + "|adaptive|" + exactNumber(options.bound) + "|" +
                                                      exactNumber(minDt) + "|" + exactNumber(dt0);
    for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
    std::ostringstream s;
    s << std::hex << h;
    gt.key = s.str();
  }
  const std::string dir = options.cacheDir;
  const std::string imagePath = (fs::path(dir) / ("gt_" + gt.key + ".exr")).string();
  const std::string recordPath = (fs::path(dir) / ("gt_" + gt.key + ".json")).string();
  const int width = first->scene.camera.width, height = first->scene.camera.height;
  // The cached entry, if there is a readable one of this size (else gt is left as it was).
  const auto readCached = [&]() -> bool {
    if (!pathExists(imagePath) || !pathExists(recordPath)) return false;
    Expected<Film> f = io::readExr(imagePath);
    if (!f) return false;
    GroundTruth c;
    c.key = gt.key;
    try {
      const Json r = io::parseJsonFile(recordPath);
      c.image = std::move(*f);
      c.cached = true;
      c.converged = r.at("converged").get<bool>();
      c.finalDt = r.at("final_dt").get<double>();
      c.lastDiff = r.at("last_max_abs_diff").get<double>();
      c.richardsonMaxAbs = r.at("richardson_max_abs").get<double>();
      c.nonConvergedPixels = r.at("non_converged_pixels").get<std::size_t>();
      c.method = parseEnumName<GtMethod>(r.value("method", std::string("halving"))).value_or(GtMethod::kHalving);
      c.bound = r.value("bound", 0.0);
      c.achievedBound = r.value("achieved_bound", 0.0);
      c.piecesAtMinimum = r.value("pieces_at_min_piece", std::uint64_t(0));
      c.samples = r.value("samples", std::uint64_t(0));
      for (const Json& l : r.at("levels"))
        c.levels.push_back({l.at("dt").get<double>(),
                            l.at("max_abs_diff_to_previous").is_null() ? std::numeric_limits<double>::quiet_NaN()
                                                                       : l.at("max_abs_diff_to_previous").get<double>(),
                            l.at("seconds").get<double>()});
    } catch (...) {
      return false;  // an unreadable record is recomputed (and rewritten) below
    }
    if (c.image.width != width || c.image.height != height) return false;
    gt = std::move(c);
    return true;
  };
  if (readCached()) return gt;
  // Computed once among the processes sharing the folder (cache_lock.h): another's lock is
  // waited for, then its entry read.
  Expected<std::optional<CacheLock>> lock = lockCacheEntry(
      (fs::path(dir) / ("gt_" + gt.key + ".lock")).string(), [&] { return readCached(); }, lockOptions);
  if (!lock) return lock.status();
  if (!lock->has_value()) return gt;

  Scene scene = first->scene;
  scene.render.threads = threads;
  gt.method = options.method;
  if (options.method == GtMethod::kAdaptive) {
    // One render: the δ0 lattice (adaptivity never replaces it, §13), split and refined per ray.
    if (scene.render.opacityLaw != OpacityLawKind::kNative || scene.render.correction != OpacityCorrection::kExact)
      return Status::badInput(sceneFile + ": render.opacity_law / opacity_correction: the adaptive ground truth "
                              "integrates the native emission–absorption law; use ground_truth.method \"halving\" "
                              "for this scene's law");
    scene.render.postclass.adaptiveTolerance = options.bound;
    // Pieces may shrink far below the halving's δ_min: refinement concentrates on the TF's
    // kinks, where each level adds two samples, and only there.
    scene.render.postclass.minPiece = options.minDt ? *options.minDt : dtRef * 0x1p-30;
    RenderStats stats;
    const auto t0 = std::chrono::steady_clock::now();
    Expected<Film> f = render(scene, &stats);
    if (!f) return f.status();
    GtLevel l;
    l.dt = dt0;
    l.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    l.diffToPrevious = std::numeric_limits<double>::quiet_NaN();
    gt.levels.push_back(l);
    gt.bound = options.bound;
    gt.achievedBound = stats.maxErrorEstimate;
    gt.piecesAtMinimum = stats.piecesAtMinimum;
    gt.samples = stats.samples;
    gt.converged = stats.maxErrorEstimate <= options.bound;
    gt.finalDt = dt0;
    gt.lastDiff = stats.maxErrorEstimate;
    gt.image = std::move(*f);
  } else {
    Film previous;
    bool havePrevious = false;
    int below = 0;
    double dt = dt0;
    std::vector<double> perPixel;
    for (int level = 0; level <= options.maxLevels; ++level) {
      scene.render.dt = dt;
      const auto t0 = std::chrono::steady_clock::now();
      Expected<Film> f = render(scene);
      if (!f) return f.status();
      GtLevel l;
      l.dt = dt;
      l.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      l.diffToPrevious = std::numeric_limits<double>::quiet_NaN();
      if (havePrevious) {
        l.diffToPrevious = maxAbsDiff(*f, previous, &perPixel);
        below = l.diffToPrevious <= options.tolerance ? below + 1 : 0;
        // Richardson (midpoint rule, second order): (4 I_{δ/2} − I_δ)/3 − I_{δ/2} = (I_{δ/2} − I_δ)/3.
        gt.richardsonMaxAbs = l.diffToPrevious / 3.0;
        gt.lastDiff = l.diffToPrevious;
      }
      gt.levels.push_back(l);
      previous = std::move(*f);
      havePrevious = true;
      gt.finalDt = dt;
      if (below >= 2) {
        gt.converged = true;
        break;
      }
      if (dt / 2.0 < minDt) break;
      dt /= 2.0;
    }
    gt.nonConvergedPixels = 0;
    for (double d : perPixel)
      if (d > options.tolerance) ++gt.nonConvergedPixels;
    gt.image = std::move(previous);
  }
  roundToFloat(gt.image);

  std::error_code ec;
  fs::create_directories(dir, ec);
  io::AtomicOutputs out;
  if (Status s = io::writeExr(gt.image, out.add(imagePath), {{"ground_truth", gt.record().dump()}}); !s) return s;
  if (Status s = io::writeFileAtomic(recordPath, gt.record().dump(2) + "\n"); !s) return s;
  if (Status s = out.commit(); !s) return s;
  return gt;
}

}  // namespace peakcast::eval
