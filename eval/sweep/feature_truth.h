// peakcast — the feature truth of a sweep's scene (docs/algorithms.md §13.1, src/oracle/feature_oracle.h),
// computed once per (scene, size, W) and cached beside the postclass truth (ground_truth.h).
#pragma once

#include <string>
#include <vector>

#include "core/json_reader.h"
#include "eval/sweep/cache_lock.h"
#include "io/scene_io.h"
#include "oracle/feature_oracle.h"
#include "peakcast/image.h"
#include "peakcast/status.h"

namespace peakcast::eval {

struct CachedFeatureTruth {
  std::string key;  ///< scene hash + oracle options
  bool cached = false;
  int width = 0, height = 0;
  std::vector<std::vector<oracle::Feature>> rays;
  Film image;       ///< I_feat (colours as written; Z = first feature, Zhit)
  double voxel = 1.0;
  io::Json record;  ///< step, bandwidth, self-check, counts, options, seconds
};

/// The truth of `sceneFile` under `patch` (size and W only). Cached in `cacheDir` as
/// ft_<key>.exr (the feature image), ft_<key>.features (oracle::writeFeatureFile) and
/// ft_<key>.json (the record); a cache entry of another size is recomputed. Computed once among
/// processes sharing `cacheDir`, as the ground truth is: under the lock ft_<key>.lock.
Expected<CachedFeatureTruth> featureTruthFor(const std::string& sceneFile, const io::Json& patch,
                                             const oracle::FeatureOracleOptions& options, const std::string& cacheDir,
                                             io::VolumeCache* cache, const CacheLockOptions& lockOptions = {});

}  // namespace peakcast::eval
