// peakcast render — the work a render will do, estimated before any table is built (#24):
// rays, segments and TF-space samples from the camera, the box and Δt (and, for the modes that
// step in TF space, the field's variation along a subsample of the rays). One estimate serves
// the CLI's refusal and warning, `--dry-run`, and the progress line's ETA (docs/cli.md "Work
// estimate").
#pragma once

#include <cstdint>
#include <vector>

#include "peakcast/scene.h"

namespace peakcast {

struct WorkEstimate {
  /// The reference rate the time is quoted at: TF samples per second per thread (postclass,
  /// packet lane, on the 2-core build machine). Modes run 0.3–3× this; it is an estimate.
  static constexpr double kReferenceSamplesPerSecond = 2.0e7;

  std::uint64_t rays = 0;       ///< camera pixels
  double raysHit = 0.0;         ///< of them, estimated to cross the box
  double segments = 0.0;        ///< Σ over the rays of the lattice segments (§1.3)
  double tfSamples = 0.0;       ///< TF evaluations: breakpoints, or (S8)'s n per segment
  std::uint64_t sampledRays = 0;  ///< rays actually traced for the estimate
  bool exact = false;           ///< every pixel was sampled (rays and segments are counts)
  int threads = 1;
  /// Estimated TF samples per tile (row-major tiles of `tileSize`), for the progress ETA.
  std::vector<double> tileWork;
  int tileSize = 0;

  /// The larger of segments and TF samples: what the time is quoted on.
  double work() const { return tfSamples > segments ? tfSamples : segments; }
  double seconds() const { return work() / (kReferenceSamplesPerSecond * double(threads > 0 ? threads : 1)); }
};

/// Traces the rays of an even subsample of at most 128 × 128 pixels (every pixel when the
/// image is that small) through the box; for modes that step in TF space (render.ds applies)
/// it reads the field at 64 points of each sampled ray and adds ‖W ⊙ Δu‖/Δs per stretch,
/// capped at max_tf_samples per segment. Deterministic; reads no table. `threads` as
/// render.threads (0: the machine's cores).
WorkEstimate estimateWork(const Scene& scene);

}  // namespace peakcast
