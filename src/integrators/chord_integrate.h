// peakcast — `chord-integrate`: colour and opacity integrated along the TF-space chord of a
// segment, on the fly ("dynamic" M-D preintegration, paper Fig. 7d; docs/algorithms.md §4, S8).
#pragma once

#include <string_view>

#include "integrators/mode_facts.h"
#include "integrators/segment.h"
#include "integrators/tf_quadrature.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast {

struct ChordIntegrate : NoTables {  // classifies on the fly: no tables
  static constexpr std::string_view kName = "chord-integrate";
  static constexpr std::string_view kGlsl = "chord_integrate.glsl";
  /// a at points of the chord: empty space only (§14.4).
  static SkipPolicy skipPolicy(const Scene&) { return SkipPolicy::emptyOnly(); }


  /// (S8): n = max(1, ⌈‖W ⊙ (f1 − f0)‖/Δs⌉) ≤ max_tf_samples midpoint samples of the chord,
  /// each with length ℓ/n, composited front to back (C4). Shading: one lighting factor at the
  /// segment midpoint for the chord midpoint, specular weighted by α_seg (§4). With M = 1 this
  /// is the same computation as `preint` variant `exact` (I3).
  template <class L, class Tf>
  static SegmentResult<L> integrate(Segment<L, Tf>& seg, const Tables&) {
    return integrateChordSegment(seg);  // shared with preint `exact` (I3)
  }
};

}  // namespace peakcast
