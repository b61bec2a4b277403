// peakcast — `postclass`: postclassified Riemann sum with opacity correction
// (docs/algorithms.md §2, S4).
#pragma once

#include <string_view>
#include <type_traits>

#include "integrators/mode_facts.h"
#include "core/opacity.h"
#include "integrators/segment.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast {

struct Postclass : NoTables {  // classifies on the fly: no tables
  static constexpr std::string_view kName = "postclass";
  static constexpr std::string_view kGlsl = "postclass.glsl";
  /// a at points of the segment: empty space only (§14.4).
  static SkipPolicy skipPolicy(const Scene&) { return SkipPolicy::emptyOnly(); }
  /// With tag rule `back` it classifies exactly the breakpoints, so the packet lane can
  /// classify them a packet at a time (packet_math `simd`, tf/classify_packet.h).
  static constexpr bool kClassifiesBreakpoints = true;


  /// (S4): tag point t* = t1 (`back`, first order) or (t0 + t1)/2 (`mid`, second order);
  /// α_seg = corr(a(f(R(t*))), ℓ), C_seg = α_seg·c, shaded at R(t*). With `back` the sample is
  /// the segment's back breakpoint, shared with the next segment's front.
  template <class L, class Tf>
  static SegmentResult<L> integrate(Segment<L, Tf>& seg, const Tables&) {
    auto& ctx = seg.ctx();
    if constexpr (std::is_same_v<L, float> && std::is_same_v<Tf, TextureTf>) {
      if (ctx.simdClassify) {  // packet_math simd, tag rule back: classified with its packet
        const auto& c = seg.classified1();
        ++ctx.samples;
        SegmentResult<L> r;
        r.alpha = c.alpha;
        if (r.alpha == L(0)) return r;
        r.color = ctx.shade(seg.t1, seg.f1(), c.color) * r.alpha;
        r.tShade = seg.t1;
        return r;
      }
    }
    L tStar;
    L mid[kMaxTfDims];
    const L* u;
    if (ctx.options.tagRule == TagRule::kBack) {
      tStar = seg.t1;
      u = seg.f1();
    } else {
      tStar = (seg.t0 + seg.t1) * L(0.5);
      ctx.point(tStar, mid);
      u = mid;
    }
    const TfSample<L> s = ctx.classify(u);
    SegmentResult<L> r;
    r.alpha = ctx.segmentAlpha(s.kappa, seg.ell);
    if (r.alpha == L(0)) return r;  // zero-opacity no-op (§1.5): no shading
    r.color = ctx.shade(tStar, u, s.color) * r.alpha;
    r.tShade = tStar;
    return r;
  }
};

}  // namespace peakcast
