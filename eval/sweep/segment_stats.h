// peakcast — per-segment peak statistics for ALGORITHMS.md §16 H6 and H12: on a grid of probed
// rays (include/peakcast/probe.h), each segment's composited peak opacity ρ̄ under a mode is
// compared with the supremum found by a dense peak-chord march over the same segment.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "io/json_reader.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast::eval {

struct SegmentStatsOptions {
  int raysPerAxis = 16;      ///< rays probed: an evenly spaced raysPerAxis² grid of pixel centres
  double denseDs = 0.25;     ///< Δs of the dense peak-chord reference, texels
  double recallFactor = 0.9; ///< recalled: ρ̄ ≥ recallFactor · dense supremum (§16 H6)
  double falseMargin = 1e-6; ///< a false peak: ρ̄ > dense supremum + falseMargin (§16 H12)
  double floor = 1e-3;       ///< segments whose dense supremum is below this are not counted for recall
};

/// One mode's statistics on one scene at its Δt (and Δs where the mode uses it).
struct SegmentStats {
  std::string scene, mode;
  double dt = 0.0;
  std::optional<double> ds;
  int tfRes = 0;                   ///< the largest texture resolution of the TF (0: analytic)
  std::size_t rays = 0;            ///< probed rays that hit the volume
  std::size_t segments = 0;        ///< segments compared (present in both traces)
  std::size_t featureSegments = 0; ///< of those, dense supremum ≥ floor
  std::size_t recalled = 0;        ///< feature segments with ρ̄ ≥ recallFactor · supremum
  std::size_t falsePeaks = 0;      ///< segments with ρ̄ > supremum + falseMargin
  double recall() const { return featureSegments ? double(recalled) / double(featureSegments) : 1.0; }
  double falseRate() const { return segments ? double(falsePeaks) / double(segments) : 0.0; }
};

/// Probes `scene` (its camera, volume, TF and render options) under `mode` at `dt`/`ds` and
/// under peak-chord at `dt` with Δs = options.denseDs, and compares the traces segment by
/// segment. `sceneName` labels the result. Fails on a mode the scene cannot render.
Expected<SegmentStats> segmentPeakStats(const Scene& scene, const std::string& sceneName, const std::string& mode,
                                        double dt, std::optional<double> ds, const SegmentStatsOptions& options = {});

io::Json segmentStatsJson(const SegmentStats& s, const SegmentStatsOptions& options);

}  // namespace peakcast::eval
