// peakcast — `peak-chord`: peak finding by ray marching along the TF-space chord of a segment
// (paper Sec. 4.3, Eq. 8–10 as corrected in docs/algorithms.md §8 and §17 items 5–7, 9).
#pragma once

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <cstdint>
#include <string_view>

#include "integrators/mode_facts.h"
#include "integrators/segment.h"
#include "integrators/tf_quadrature.h"
#include "peakcast/render_options.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast {

/// The TF-space samples of one peak search: s_j = j/denom for j = 0..jmax (C5: jmax = n − 1,
/// or n on the ray's last segment, where s_n = 1 exactly).
struct PeakStepping {
  std::int64_t n = 1;      ///< samples in [0, 1)
  double denom = 1.0;      ///< s_j = j/denom (n for `corrected`, ‖W ⊙ Δf‖/Δs for `literal`)
};

/// (S10) n = max(1, ⌈‖W ⊙ (f1 − f0)‖/Δs⌉) through the max_tf_samples cap (counted). With
/// `chord_stepping` `corrected` the samples are s_j = j/n. With `literal` (§17 item 6, the
/// printed stepping with the corrected increment d_s = Δs/‖W ⊙ (f1 − f0)‖) they are
/// s_j = j·d_s while s_j < 1 — the same count n, but the last step before s = 1 is shorter;
/// f0 = f1 gives s = 0 only; a cap hit widens d_s to 1/n_max.
template <class L, class Tf>
PeakStepping peakStepping(RayContext<L, Tf>& ctx, const L* f0, const L* f1) {
  PeakStepping st;
  const std::uint64_t hitsBefore = ctx.capHits;
  st.n = chordSampleCount(ctx, f0, f1);  // the same n as chord-integrate (per-axis W)
  st.denom = double(st.n);
  if (ctx.options.chordStepping == ChordStepping::kLiteral && ctx.capHits == hitsBefore) {
    using std::sqrt;
    L sq = L(0);
    for (int m = 0; m < ctx.tf.dims; ++m) {
      const L d = L(tfObjectResolution(ctx.tf, m)) * (f1[m] - f0[m]);
      sq = sq + d * d;
    }
    const double x = double(sqrt(sq) / L(ctx.options.ds));  // 1/d_s
    if (x > 0.0) st.denom = x;  // n = ⌈x⌉ samples j/x < 1; x = 0 keeps n = 1 (s = 0 only)
  }
  return st;
}

/// Composites the one peak sample of a segment (§8, shared by every peak-marching mode): zero
/// ρ̄ → an exact no-op; otherwise t_ρ̄ = t0 + s_ρ̄·ℓ (S9), α = ρ̄ (`constant`) or corr(a, ℓ)
/// (`corrected`, from κ_ρ̄), colour c_ρ̄ shaded at R(t_ρ̄) with TF point u_ρ̄; tShade = t_ρ̄.
template <class L, class Tf>
SegmentResult<L> peakComposite(Segment<L, Tf>& seg, L best, L kappaBest, L sBest, const L* uBest,
                               const Vec3<L>& colorBest) {
  auto& ctx = seg.ctx();
  SegmentResult<L> r;
  if (!(best > L(0))) return r;  // nothing on this segment: an exact no-op
  const L tPeak = seg.t0 + sBest * seg.ell;
  ctx.notePeak(sBest, tPeak, best, uBest);
  r.alpha = ctx.options.peakOpacity == PeakOpacity::kConstant ? best : ctx.segmentAlpha(kappaBest, seg.ell);
  if (r.alpha == L(0)) return r;  // zero-opacity no-op (§1.5): no shading
  r.color = ctx.shade(tPeak, uBest, colorBest) * r.alpha;
  r.tShade = tPeak;
  return r;
}

/// The first sample of a peak search, F(0) = f0, classified once: monotonic skipping reads
/// it, and the search reuses it for j = 0, so a segment is classified the same number of
/// times with skipping on or off, and never twice.
template <class L>
struct FirstSample {
  bool have = false;
  L F[kMaxTfDims];
  TfSample<L> smp;
};

/// Monotonic-segment skipping (§14.4, render/skipping.h): when the TF's bound over the
/// curve's hull [lo, hi] is no larger than a(F(0)), the search's first sample s = 0 is its
/// first maximum, so the result is that sample's, exactly; the search is skipped. A zero
/// bound is the empty case: every sample is 0, an exact no-op. Returns true with `out` set;
/// otherwise `first` holds F(0) classified (when it was), for peakSearch.
template <class L, class Tf>
bool monotonicFirstSample(Segment<L, Tf>& seg, const L* lo, const L* hi, const L* f0, FirstSample<L>& first,
                          SegmentResult<L>& out) {
  using std::expm1;
  auto& ctx = seg.ctx();
  if (ctx.peakBound == nullptr) return false;
  const int M = ctx.tf.dims;
  double l[kMaxTfDims] = {}, h[kMaxTfDims] = {};
  for (int m = 0; m < M; ++m) {  // the margin covers the lanes' rounding of the curve's points
    l[m] = std::max(0.0, double(lo[m]) - kBoundBoxMargin);
    h[m] = std::min(1.0, double(hi[m]) + kBoundBoxMargin);
  }
  const double bound = ctx.peakBound->maxOpacity(l, h, ctx.peakFootprint);
  if (bound == 0.0) {
    ++ctx.monotonicSkips;
    out = SegmentResult<L>{};
    return true;
  }
  for (int m = 0; m < M; ++m) first.F[m] = f0[m];
  first.smp = ctx.classify(first.F);
  first.have = true;
  const L a = -expm1(-first.smp.kappa);
  if (!(double(a) >= bound)) return false;
  ++ctx.monotonicSkips;
  out = peakComposite(seg, a, first.smp.kappa, L(0), first.F, first.smp.color);
  return true;
}

/// peakSearch in the packet lane: the chord's points are classified kPacketWidth at a time,
/// then scanned in order as peakSearch does, a = 1 − e^{−κ} computed only where the sample's
/// monotone proxy v beats the best's (a never decreases in v). For a texture TF v is the stored
/// alpha x from lookupTexturePacket (bit-identical to evalTf<float>'s lookup, so the result is
/// the float lane's bit for bit, under either packet_math); for Gaussian lobes and sups of
/// Gaussians under packet_math `simd`, v = κ from lobesKappaPacket / supGaussianKappaPacket
/// (Highway's Exp: within a few ulps of the
/// float lane, so a near-tie may pick another sample; tests/render/packet_math_test.cpp holds
/// it to the float lane). The sample count is the float lane's.
template <class Tf, class Curve, class Classify, class KappaOf>
SegmentResult<float> peakSearchPacket(Segment<float, Tf>& seg, const PeakStepping& st, Curve& curve,
                                      const FirstSample<float>* first, Classify&& classify, KappaOf&& kappaOf) {
  using std::expm1;
  auto& ctx = seg.ctx();
  const int M = ctx.tf.dims;
  const std::int64_t jmax = seg.isLast ? st.n : st.n - 1;
  const float denom = float(st.denom);
  float F[kPacketWidth][kMaxTfDims], v[kPacketWidth], rgb[3 * kPacketWidth], s[kPacketWidth];
  float uBest[kMaxTfDims] = {}, best = -1.0f, sBest = 0.0f, kappaBest = 0.0f, vBest = 0.0f;
  Vec3<float> colorBest(0.0f);
  for (std::int64_t j0 = 0; j0 <= jmax; j0 += kPacketWidth) {
    const int count = int(std::min<std::int64_t>(kPacketWidth, jmax - j0 + 1));
    for (int k = 0; k < count; ++k) {
      const std::int64_t j = j0 + k;
      s[k] = j == st.n ? 1.0f : float(j) / denom;
      if (j == 0 && first != nullptr && first->have) {
        for (int m = 0; m < M; ++m) F[k][m] = first->F[m];
      } else {
        curve(s[k], j, F[k]);
        ++ctx.samples;  // as ctx.classify counts each sample it classifies
      }
    }
    classify(&F[0][0], count, v, rgb);
    for (int k = 0; k < count; ++k) {
      if (best >= 0.0f && !(v[k] > vBest)) continue;
      const float kappa = kappaOf(v[k]);
      const float a = -expm1(-kappa);
      if (a > best) {
        best = a;
        sBest = s[k];
        kappaBest = kappa;
        vBest = v[k];
        colorBest = Vec3<float>(rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]);
        for (int m = 0; m < M; ++m) uBest[m] = F[k][m];
      }
    }
  }
  return peakComposite(seg, best, kappaBest, sBest, uBest, colorBest);
}

/// The peak search shared by `peak-chord` and `peak-spline` (§8, §9): classify curve(s_j) for
/// j = 0..jmax (C5 half-open, the last segment of a ray also s = 1), ρ̄ = max a (strict '>':
/// the first maximum wins); zero ρ̄ → α = 0 (no shading). Otherwise one sample is composited:
/// t_ρ̄ = t0 + s_ρ̄·ℓ (S9), α = a(F(s_ρ̄)) (`constant`) or corr(a, ℓ) (`corrected`), colour
/// c(F(s_ρ̄)) shaded at R(t_ρ̄); tShade = t_ρ̄. `curve(s, j, F)` writes F(s) ∈ [0,1]^M; with
/// `first` set, j = 0 takes its F(0) and classification instead (they are the same values).
template <class L, class Tf, class Curve>
SegmentResult<L> peakSearch(Segment<L, Tf>& seg, const PeakStepping& st, Curve&& curve,
                            const FirstSample<L>* first = nullptr) {
  using std::expm1;
  auto& ctx = seg.ctx();
  const int M = ctx.tf.dims;
  const std::int64_t jmax = seg.isLast ? st.n : st.n - 1;
  const L denom = L(st.denom);
  L F[kMaxTfDims], uBest[kMaxTfDims];
  L best = L(-1), sBest = L(0), kappaBest = L(0);
  Vec3<L> colorBest(L(0));
  if constexpr (std::is_same_v<L, float> && std::is_same_v<Tf, TextureTf>) {
    if (ctx.packet && packetClassifiable(ctx.tf))  // the packet lane: chord lookups 8 at a time
      return peakSearchPacket(
          seg, st, curve, first, [&](const float* u, int n, float* x, float* rgb) { lookupTexturePacket(ctx.tf, u, n, x, rgb); },
          [&](float x) { return kappaFromAlpha(x, ctx.tf.alpha); });
  }
  if constexpr (std::is_same_v<L, float> && std::is_same_v<Tf, LobesTf>) {
    if (ctx.packet && ctx.options.packetMath == PacketMath::kSimd && ctx.tf.dims <= kMaxTfDims)
      return peakSearchPacket(
          seg, st, curve, first, [&](const float* u, int n, float* kappa, float* rgb) { lobesKappaPacket(ctx.tf, u, n, kappa, rgb); },
          [](float kappa) { return kappa; });
  }
  if constexpr (std::is_same_v<L, float> && std::is_same_v<Tf, SupGaussianTf>) {
    if (ctx.packet && ctx.options.packetMath == PacketMath::kSimd)
      return peakSearchPacket(
          seg, st, curve, first,
          [&](const float* u, int n, float* kappa, float* rgb) { supGaussianKappaPacket(ctx.tf, u, n, kappa, rgb); },
          [](float kappa) { return kappa; });
  }
  for (std::int64_t j = 0; j <= jmax; ++j) {
    const L s = j == st.n ? L(1) : L(j) / denom;
    TfSample<L> smp;
    if (j == 0 && first != nullptr && first->have) {
      for (int m = 0; m < M; ++m) F[m] = first->F[m];
      smp = first->smp;
    } else {
      curve(s, j, F);
      smp = ctx.classify(F);
    }
    // The float lanes skip expm1 where the sample cannot win: a = 1 − e^{−κ} is non-decreasing
    // in κ (float's expm1 checked at every κ ∈ [0, 120], tests/integrators/peak_chord_test.cpp),
    // so κ ≤ κ_best gives a ≤ ρ̄ and no replacement under the strict '>': bit-identical. The
    // double lane, whose libm is not checked so, computes every a.
    if constexpr (std::is_same_v<L, float>) {
      if (best >= L(0) && !(smp.kappa > kappaBest)) continue;
    }
    const L a = -expm1(-smp.kappa);  // reference opacity a = 1 − e^{−κ} (κ = ∞ → 1)
    if (a > best) {
      best = a;
      sBest = s;
      kappaBest = smp.kappa;
      colorBest = smp.color;
      for (int m = 0; m < M; ++m) uBest[m] = F[m];
    }
  }
  return peakComposite(seg, best, kappaBest, sBest, uBest, colorBest);
}

struct PeakChord : NoTables {  // classifies on the fly: no tables
  static constexpr std::string_view kName = "peak-chord";
  static constexpr std::string_view kGlsl = "peak_chord.glsl";
  static SkipPolicy skipPolicy(const Scene&) { return SkipPolicy::peakSearch(); }

  /// §8: sample the chord F(s) = f0 + s(f1 − f0) at s_j (S10, each F_j computed directly;
  /// s = 1 on the ray's last segment is f1 itself) and composite the one sample of largest
  /// reference opacity at t_ρ̄ = t0 + s_ρ̄·ℓ (S9). Classification uses the chord point, not
  /// f(R(t_ρ̄)) [P].
  template <class L, class Tf>
  static SegmentResult<L> integrate(Segment<L, Tf>& seg, const Tables&) {
    auto& ctx = seg.ctx();
    const L* f0 = seg.f0();
    const L* f1 = seg.f1();
    const int M = ctx.tf.dims;
    // F(0) = f0 + 0·(f1 − f0) = f0 exactly; the chord's hull is the box of f0 and f1.
    FirstSample<L> first;
    if (ctx.peakBound != nullptr) {
      L lo[kMaxTfDims], hi[kMaxTfDims];
      for (int m = 0; m < M; ++m) {
        lo[m] = std::min(f0[m], f1[m]);
        hi[m] = std::max(f0[m], f1[m]);
      }
      SegmentResult<L> r;
      if (monotonicFirstSample(seg, lo, hi, f0, first, r)) return r;
    }
    const PeakStepping st = peakStepping(ctx, f0, f1);
    return peakSearch(
        seg, st,
        [&](L s, std::int64_t j, L* F) {
          if (j == st.n) {
            for (int m = 0; m < M; ++m) F[m] = f1[m];
          } else {
            for (int m = 0; m < M; ++m) F[m] = f0[m] + s * (f1[m] - f0[m]);
          }
        },
        &first);
  }
};

}  // namespace peakcast
