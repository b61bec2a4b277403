// peakcast — converged reference images for sweeps (docs/algorithms.md §13 algorithm `gt`).
#pragma once

#include <string>
#include <vector>

#include "eval/sweep/cache_lock.h"
#include "eval/sweep/sweep.h"
#include "core/json_reader.h"
#include "io/scene_io.h"
#include "peakcast/image.h"
#include "peakcast/status.h"

namespace peakcast::eval {

/// One level of the Δt halving: its step, the max-abs RGBA difference to the previous level
/// (NaN for the first), and its render time.
struct GtLevel {
  double dt = 0.0;
  double diffToPrevious = 0.0;
  double seconds = 0.0;
};

struct GroundTruth {
  Film image;                 ///< the finest level rendered
  std::string key;            ///< cache key: scene hash (at δ0) + the gt options
  GtMethod method = GtMethod::kAdaptive;
  /// adaptive: the per-pixel bound asked for, and the largest per-pixel error estimate reached
  /// (its certificate); pieces that stopped at min_piece unrefined (counted in the estimate).
  double bound = 0.0;
  double achievedBound = 0.0;
  std::uint64_t piecesAtMinimum = 0;
  std::uint64_t samples = 0;
  bool converged = false;     ///< adaptive: achieved ≤ bound; halving: two differences ≤ tolerance
  bool cached = false;        ///< read from the cache rather than rendered
  double finalDt = 0.0;
  double lastDiff = 0.0;
  double richardsonMaxAbs = 0.0;   ///< max |(4 I_{δ/2} − I_δ)/3 − I_{δ/2}|: the estimated remaining error
  std::size_t nonConvergedPixels = 0;  ///< pixels whose last difference exceeds the tolerance
  std::vector<GtLevel> levels;
  io::Json record() const;    ///< the convergence record (levels, options, outcome)
};

/// The ground truth of `sceneFile` under `patch` (camera size, TF resolution — never the
/// mode or Δt, which the truth fixes): postclass, rule `mid`, double, ε_ert = 0, Δt halved
/// from δ0. `smallestDt` is the sweep's smallest Δt (for the default δ0). Cached under
/// options.cacheDir by key: the image as EXR (float; ε_gt ≫ float rounding) and the record.
/// Processes sharing the folder compute an entry once: the first takes gt_<key>.lock beside it
/// (lockCacheEntry, `lockOptions`), the others wait for the entry and read it.
Expected<GroundTruth> groundTruth(const std::string& sceneFile, const io::Json& patch, double smallestDt,
                                  const GroundTruthOptions& options, int threads, io::VolumeCache* cache,
                                  const CacheLockOptions& lockOptions = {});

}  // namespace peakcast::eval
