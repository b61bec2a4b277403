// peakcast — per-segment peak statistics for docs/algorithms.md §16 H6 and H12: on a grid of probed
// rays (include/peakcast/probe.h), each segment's composited peak opacity ρ̄ under a mode is
// compared with the supremum found by a dense peak-chord march over the same segment.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast::eval {

struct SegmentStatsOptions {
  int raysPerAxis = 16;      ///< rays probed: an evenly spaced raysPerAxis² grid of pixel centres
  double denseDs = 0.25;     ///< Δs of the dense peak-chord reference, texels
  double recallFactor = 0.9; ///< recalled: ρ̄ ≥ recallFactor · dense supremum (§16 H6)
  double falseMargin = 1e-6; ///< a false peak: ρ̄ > dense supremum + falseMargin (§16 H12)
  double floor = 1e-3;       ///< segments whose dense supremum is below this are not counted for recall
  /// false: only the tested mode is probed (H17's sample counts); no recall, no false peaks.
  bool dense = true;
};

/// One mode's statistics on one scene at its Δt (and Δs where the mode uses it).
struct SegmentStats {
  std::string scene, mode;
  double dt = 0.0;
  std::optional<double> ds;
  int tfRes = 0;                   ///< the largest texture resolution of the TF (0: analytic)
  std::size_t rays = 0;            ///< probed rays that hit the volume
  std::size_t segments = 0;        ///< segments compared (present in both traces)
  /// Of those, dense supremum ≥ floor at an interior sample of the dense chord (0 < j < n − 1):
  /// a maximum at either end of the segment belongs to a monotone tail, whose maximum the
  /// neighbouring segment's first sample holds (the back end is excluded, C5), so it is not a
  /// miss of this segment.
  std::size_t featureSegments = 0;
  std::size_t boundarySegments = 0; ///< dense supremum ≥ floor at an end sample: not counted
  std::size_t recalled = 0;         ///< feature segments with ρ̄ ≥ recallFactor · supremum
  std::size_t falsePeaks = 0;       ///< segments with ρ̄ > supremum + falseMargin
  bool dense = true;                ///< the dense reference was probed (recall and false peaks exist)
  // §16 H17, over the tested mode's segments (peak-chord, chord-integrate: modes with Δs):
  // n = max(1, ⌈‖W ⊙ Δf‖/Δs⌉) (S8), the texel length ‖W ⊙ Δf‖, the TF classifications the
  // probe counted (fewer than n where monotonic skipping applies) and E|f'| = ‖Δf‖/ℓ.
  std::size_t chordSegments = 0;
  double meanN = 0.0, meanTexels = 0.0, meanClassifications = 0.0, meanSlope = 0.0;
  double recall() const { return featureSegments ? double(recalled) / double(featureSegments) : 1.0; }
  double falseRate() const { return segments ? double(falsePeaks) / double(segments) : 0.0; }
  /// H17's prediction 1 + W E|f'| Δt/Δs, here 1 + E‖W ⊙ Δf‖/Δs (NaN without Δs).
  double predictedN() const { return ds && chordSegments ? 1.0 + meanTexels / *ds : std::nan(""); }
};

/// Probes `scene` (its camera, volume, TF and render options) under `mode` at `dt`/`ds` and
/// under peak-chord at `dt` with Δs = options.denseDs, and compares the traces segment by
/// segment. `sceneName` labels the result. Fails on a mode the scene cannot render.
Expected<SegmentStats> segmentPeakStats(const Scene& scene, const std::string& sceneName, const std::string& mode,
                                        double dt, std::optional<double> ds, const SegmentStatsOptions& options = {});

io::Json segmentStatsJson(const SegmentStats& s, const SegmentStatsOptions& options);

}  // namespace peakcast::eval
