// peakcast — `peak-spline`: peak finding along a Catmull–Rom curve through the 4-sample
// stencil f−1, f0, f1, f2 (paper Sec. 4.4; docs/algorithms.md §9, §17 item 8).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "integrators/mode_facts.h"
#include "integrators/peak_chord.h"
#include "integrators/segment.h"
#include "integrators/tf_quadrature.h"
#include "peakcast/render_options.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast {

struct PeakSpline : NoTables {  // classifies on the fly: no tables
  static constexpr std::string_view kName = "peak-spline";
  static constexpr std::string_view kGlsl = "peak_spline.glsl";
  /// The footprint is the 4-point stencil, and the curve may leave the chord's box by κr/3.
  static SkipPolicy skipPolicy(const Scene& scene) {
    SkipPolicy p = SkipPolicy::peakSearch();
    p.stencil = true;
    p.splineKappa = scene.render.splineTangents == SplineTangents::kCatmullRom ? 1.0 : 2.0;
    return p;
  }
  /// Reads the 4-point stencil (fm1()/f2()): the march loop sets it only for such modes.
  static constexpr bool kUsesStencil = true;

  /// §9: tangents (S11) m0 = κℓ(f1 − f−1)/(t1 − t−1), m1 = κℓ(f2 − f0)/(t2 − t0) (linear ghosts
  /// at the ray's ends, Segment::fm1()/f2()); κ = 1 (`catmull-rom`) or 2 (`paper-literal`).
  /// The Hermite curve F(s) = h00 f0 + h10 m0 + h01 f1 + h11 m1 is sampled at s_j as in
  /// peak-chord (n from the chord length (S10), or `polygon-length`: the Bézier control
  /// polygon f0, f0 + m0/3, f1 − m1/3, f1), each sample clamped into [0,1]^M before lookup;
  /// peak selection, (S9) and the opacity rules as in §8 (peakSearch).
  template <class L, class Tf>
  static SegmentResult<L> integrate(Segment<L, Tf>& seg, const Tables&) {
    auto& ctx = seg.ctx();
    const int M = ctx.tf.dims;
    const L* f0 = seg.f0();
    const L* f1 = seg.f1();
    const L* fm = seg.fm1();
    const L* f2 = seg.f2();
    const L kappa = ctx.options.splineTangents == SplineTangents::kCatmullRom ? L(1) : L(2);
    const L w0 = kappa * seg.ell / (seg.t1 - seg.tm1());
    const L w1 = kappa * seg.ell / (seg.t2() - seg.t0);
    L m0[kMaxTfDims], m1[kMaxTfDims];
    for (int m = 0; m < M; ++m) {
      m0[m] = w0 * (f1[m] - fm[m]);
      m1[m] = w1 * (f2[m] - f0[m]);
    }
    auto curve = [&](L s, std::int64_t, L* F) {
      const L s2 = s * s, s3 = s2 * s;
      const L h00 = L(2) * s3 - L(3) * s2 + L(1);
      const L h10 = s3 - L(2) * s2 + s;
      const L h01 = L(-2) * s3 + L(3) * s2;
      const L h11 = s3 - s2;
      for (int m = 0; m < M; ++m) {
        const L v = h00 * f0[m] + h10 * m0[m] + h01 * f1[m] + h11 * m1[m];
        F[m] = std::clamp(v, L(0), L(1));  // the curve can overshoot (§9, §14.3)
      }
    };
    // Monotonic skipping (§14.4): the curve stays in the hull of its Bézier control points
    // f0, f0 + m0/3, f1 − m1/3, f1, clamped into [0,1]^M like every sample.
    FirstSample<L> first;
    if (ctx.peakBound != nullptr) {
      L lo[kMaxTfDims], hi[kMaxTfDims], F0[kMaxTfDims];
      for (int m = 0; m < M; ++m) {
        const L b = f0[m] + m0[m] / L(3), c = f1[m] - m1[m] / L(3);
        lo[m] = std::clamp(std::min({f0[m], b, c, f1[m]}), L(0), L(1));
        hi[m] = std::clamp(std::max({f0[m], b, c, f1[m]}), L(0), L(1));
      }
      curve(L(0), 0, F0);
      SegmentResult<L> r;
      if (monotonicFirstSample(seg, lo, hi, F0, first, r)) return r;
    }
    PeakStepping st;
    if (ctx.options.splineLength == SplineLength::kChord) {
      st = peakStepping(ctx, f0, f1);
    } else {
      // Control polygon p0 = f0, p1 = f0 + m0/3, p2 = f1 − m1/3, p3 = f1, length in texels.
      L p[4][kMaxTfDims];
      for (int m = 0; m < M; ++m) {
        p[0][m] = f0[m];
        p[1][m] = f0[m] + m0[m] / L(3);
        p[2][m] = f1[m] - m1[m] / L(3);
        p[3][m] = f1[m];
      }
      using std::sqrt;
      L length = L(0);
      for (int k = 0; k < 3; ++k) {
        L sq = L(0);
        for (int m = 0; m < M; ++m) {
          const L d = L(tfObjectResolution(ctx.tf, m)) * (p[k + 1][m] - p[k][m]);
          sq = sq + d * d;
        }
        length = length + sqrt(sq);
      }
      const L x = length / L(ctx.options.ds);
      const std::uint64_t hitsBefore = ctx.capHits;
      st.n = ctx.tfSampleCount(x);
      st.denom = double(st.n);
      if (ctx.options.chordStepping == ChordStepping::kLiteral && ctx.capHits == hitsBefore && x > L(0))
        st.denom = double(x);
    }
    return peakSearch(seg, st, curve, &first);
  }
};

}  // namespace peakcast
