#include "io/render_stats_json.h"

namespace peakcast::io {

Json renderStatsJson(const RenderStats& s) {
  Json j{{"rays", s.rays},
         {"rays_hit", s.raysHit},
         {"segments", s.segments},
         {"samples", s.samples},
         {"rays_terminated_early", s.terminatedEarly},
         {"tf_sample_cap_hits", s.tfSampleCapHits},
         {"rays_capped", s.raysCapped},
         {"first_capped_pixel", s.raysCapped ? Json{s.firstCappedX, s.firstCappedY} : Json()},
         {"solver_iterations", s.solverIterations},
         {"segments_skipped_empty", s.segmentsSkippedEmpty},
         {"segments_skipped_monotonic", s.segmentsSkippedMonotonic},
         {"skipping", {{"empty", s.skipEmptyActive}, {"monotonic", s.skipMonotonicActive}, {"macrocell", s.macrocellSize}}},
         {"simd_target", s.simdTarget.empty() ? Json() : Json(s.simdTarget)},
         {"simd_classify", s.simdClassify},
         {"channel_layout", channelLayoutName(s.channelLayout)},
         {"table_seconds", s.tableSeconds},
         {"wall_seconds", s.wallSeconds},
         {"samples_per_second", s.samplesPerSecond},
         {"threads", s.threads}};
  if (s.maxErrorEstimate > 0.0 || s.piecesAtMinimum > 0) {  // adaptive postclass (render.postclass)
    j["max_error_estimate"] = s.maxErrorEstimate;
    j["pieces_at_min_piece"] = s.piecesAtMinimum;
  }
  return j;
}

}  // namespace peakcast::io
