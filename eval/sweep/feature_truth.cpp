#include "eval/sweep/feature_truth.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "core/format.h"
#include "core/paths.h"
#include "io/atomic_file.h"
#include "io/image_io.h"

namespace peakcast::eval {

namespace fs = std::filesystem;
using io::Json;

namespace {

Json recordOf(const oracle::FeatureTruth& t, const std::string& key) {
  const oracle::FeatureOracleOptions& o = t.options;
  return Json{{"key", key},
              {"method", "feature oracle (docs/algorithms.md §13.1): local maxima of A(t) = a(F(t)) per ray in double on the "
                         "exact field, pieces split at grid planes, golden-section refinement; plus Dirac crossings"},
              {"options",
               {{"floor", o.floor},
                {"prominence", o.prominence},
                {"t_tolerance", o.tTolerance},
                {"step", o.step ? Json(*o.step) : Json(nullptr)},
                {"min_step_voxels", o.minStepVoxels},
                {"self_check_rays", o.selfCheckRays}}},
              {"step", t.step.step},
              {"voxel", t.step.voxel},
              {"bandwidth", t.step.bandwidth},
              {"tf_bandwidth", t.step.tfBandwidth},
              {"max_slope", t.step.maxSlope},
              {"step_clamped", t.step.clamped},
              {"features", t.features},
              {"feature_rays", t.featureRays},
              {"self_check",
               {{"rays", t.selfCheckRays},
                {"changed", t.selfCheckChanged},
                {"max_shift", t.selfCheckMaxShift},
                {"tolerance", t.selfCheckTolerance}}},
              {"seconds", t.seconds}};
}

}  // namespace

Expected<CachedFeatureTruth> featureTruthFor(const std::string& sceneFile, const Json& patch,
                                             const oracle::FeatureOracleOptions& options, const std::string& cacheDir,
                                             io::VolumeCache* cache, const CacheLockOptions& lockOptions) {
  Expected<io::LoadedScene> loaded = io::loadScene(sceneFile, patch.is_null() ? Json::object() : patch, cache);
  if (!loaded) return loaded.status();
  const Scene& scene = loaded->scene;
  CachedFeatureTruth out;
  {
    std::uint64_t h = 1469598103934665603ull;
    const std::string text = "features|" + loaded->hash + "|" + exactNumber(options.floor) + "|" + exactNumber(options.prominence) + "|" +
                             exactNumber(options.tTolerance) + "|" + (options.step ? exactNumber(*options.step) : "-") + "|" +
                             exactNumber(options.minStepVoxels) + "|" + std::to_string(options.selfCheckRays);
    for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
    std::ostringstream s;
    s << std::hex << h;
    out.key = s.str();
  }
  const Volume& vol = *scene.volume;
  out.voxel = std::min({vol.spacing.x, vol.spacing.y, vol.spacing.z});
  const fs::path dir(cacheDir);
  const std::string imagePath = (dir / ("ft_" + out.key + ".exr")).string();
  const std::string listPath = (dir / ("ft_" + out.key + ".features")).string();
  const std::string recordPath = (dir / ("ft_" + out.key + ".json")).string();
  // The cached entry, if there is a readable one of this size.
  const auto readCached = [&]() -> bool {
    if (!pathExists(imagePath) || !pathExists(listPath) || !pathExists(recordPath)) return false;
    int w = 0, h = 0;
    Expected<std::vector<std::vector<oracle::Feature>>> rays = oracle::readFeatureFile(listPath, w, h);
    Expected<Film> image = io::readExr(imagePath);
    if (!rays || !image || w != scene.camera.width || h != scene.camera.height) return false;
    try {
      out.record = io::parseJsonFile(recordPath);
    } catch (...) {
      return false;  // an unreadable record: recomputed below
    }
    out.rays = std::move(*rays);
    out.image = std::move(*image);
    out.width = w;
    out.height = h;
    out.cached = true;
    return true;
  };
  if (readCached()) return out;
  // Computed once among the processes sharing the folder (cache_lock.h).
  Expected<std::optional<CacheLock>> lock =
      lockCacheEntry((dir / ("ft_" + out.key + ".lock")).string(), [&] { return readCached(); }, lockOptions);
  if (!lock) return lock.status();
  if (!lock->has_value()) return out;
  Expected<oracle::FeatureTruth> truth = oracle::featureTruth(scene, options);
  if (!truth) return truth.status();
  out.record = recordOf(*truth, out.key);
  out.width = truth->width;
  out.height = truth->height;
  std::error_code ec;
  fs::create_directories(dir, ec);
  io::AtomicOutputs files;
  if (Status s = io::writeExr(truth->image, files.add(imagePath), {{"feature_truth", out.record.dump()}}); !s) return s;
  if (Status s = files.commit(); !s) return s;
  if (Status s = oracle::writeFeatureFile(listPath, *truth); !s) return s;
  if (Status s = io::writeFileAtomic(recordPath, out.record.dump(2) + "\n"); !s) return s;
  // What the cache would give back (the EXR holds float): a fresh and a cached truth score alike.
  Expected<Film> image = io::readExr(imagePath);
  if (!image) return image.status();
  out.image = std::move(*image);
  out.rays = std::move(truth->rays);
  return out;
}

}  // namespace peakcast::eval
