// peakcast — the CPU renderer: tiles over TBB, one ray per pixel, the shared march loop.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>
#include <string>

#include "peakcast/image.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast {

struct RenderStats {
  std::uint64_t rays = 0;         ///< pixels traced
  std::uint64_t raysHit = 0;      ///< rays whose segment range is not empty
  std::uint64_t segments = 0;     ///< segments marched
  std::uint64_t samples = 0;      ///< TF classifications
  std::uint64_t terminatedEarly = 0;  ///< rays stopped by ERT (T ≤ ε) before t_out
  std::uint64_t tfSampleCapHits = 0;  ///< segments whose TF-space samples hit max_tf_samples
  std::uint64_t raysCapped = 0;       ///< rays with at least one such segment
  int firstCappedX = -1, firstCappedY = -1;  ///< the first such pixel in row-major order (probe it)
  std::uint64_t solverIterations = 0;  ///< root-solver iterations (peak1d secant, peak-separable bisection)
  /// Segments passed over as empty space, and peak searches replaced by their first sample
  /// (monotonic segments), §14.4. Both are counted in `segments` too; neither changes a pixel.
  std::uint64_t segmentsSkippedEmpty = 0;
  std::uint64_t segmentsSkippedMonotonic = 0;
  /// The skipping that ran (render.skipping as the mode allows it; §14.4) and the macrocell size.
  bool skipEmptyActive = false, skipMonotonicActive = false;
  int macrocellSize = 0;
  /// The packet lane's ISA (Highway's name, e.g. "AVX2"); empty for the scalar lanes or when
  /// the volume has no grid channel (the packet lane then runs as `float`).
  std::string simdTarget;
  /// Whether the packet lane classified in SIMD (render.packet_math `simd` where it applies:
  /// postclass, tag rule back, a texture TF; tf/classify_packet.h).
  bool simdClassify = false;
  /// The storage order of the volume's grid channels (render.channel_layout; work only).
  ChannelLayout channelLayout = ChannelLayout::kLinear;
  /// Adaptive postclass (render.postclass): the largest per-pixel error estimate (Σ over the
  /// ray's pieces, max over RGBA), and the pieces that stopped at min_piece unrefined.
  double maxErrorEstimate = 0.0;
  std::uint64_t piecesAtMinimum = 0;
  double wallSeconds = 0.0;       ///< rays only (no loading, no tables, no writing)
  double tableSeconds = 0.0;      ///< building the mode's tables
  double samplesPerSecond = 0.0;
  int threads = 0;                ///< threads actually used
};

/// Progress of a render, counted in finished tiles. `report(done, total, fraction)` is called
/// from one thread at a time, at most every `intervalSeconds` while tiles finish, and once more
/// with done = total at the end; it never changes a pixel. `fraction` is the share of the work
/// done: weighted by `tileWork` (estimated work per tile, row-major tiles of
/// render.tile_size, e.g. WorkEstimate::tileWork) when it holds one entry per tile, else
/// done / total.
struct RenderProgress {
  std::function<void(std::uint64_t done, std::uint64_t total, double fraction)> report;
  double intervalSeconds = 0.25;
  std::vector<double> tileWork;
};

/// Renders `scene` into a film. Deterministic: a pixel depends only on the scene and its
/// options, never on threads, tile size or scheduling (I8). Fails with kBadInput when the
/// scene does not validate; a ray with more than 2^31 segments fails with kBadInput (§14.1).
/// Before allocating, the volume, the mode's tables and the film (44 bytes per pixel) are
/// checked against the memory budget (src/core/memory_budget.h; kBadInput naming the parts).
/// Polls the interrupt flag (src/core/interrupt.h) per row of pixels and every
/// kInterruptPollSegments segments of a ray: once it is set, the rest is skipped and the
/// render fails with kInterrupted.
Expected<Film> render(const Scene& scene, RenderStats* stats = nullptr, const RenderProgress* progress = nullptr);

/// A distributed rank's partial image (#22, src/dist/distributed.h): only the segments
/// `owner` owns, composited front to back from T = 1 with no background. RGB is the
/// premultiplied colour C of the rank's run, A holds its transmittance T (not 1 − T); depth is
/// the first contribution within the run; there is no Z_hit AOV. ε_ert applies to the run's
/// own T. dist::compositeSlabs joins the ranks' partials in visibility order.
Expected<Film> renderPartial(const Scene& scene, const SegmentOwner& owner, RenderStats* stats = nullptr,
                             const RenderProgress* progress = nullptr);

}  // namespace peakcast
