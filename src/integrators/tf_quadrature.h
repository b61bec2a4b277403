// peakcast — the TF-space chord quadrature shared by `preint` (variant `exact`, §3.2) and
// `chord-integrate` (§4, S8). Both modes call the same functions so that chord-integrate with
// M = 1 equals preint-exact bit for bit (I3).
#pragma once

#include <cstdint>

#include "core/opacity.h"
#include "integrators/segment.h"
#include "peakcast/transfer_function.h"

namespace peakcast {

/// W_m of axis m for a TF object (§1.3): texture resolution, or W_eff of an analytic TF.
/// Same values as tfAxisResolution() on the variant.
inline int tfObjectResolution(const TextureTf& tf, int m) { return tf.res[m]; }
inline int tfObjectResolution(const LobesTf& tf, int) { return tf.effectiveRes; }

/// (S8)'s sample count n = max(1, ⌈‖W ⊙ (f1 − f0)‖₂ / Δs⌉), capped at max_tf_samples through
/// RayContext::tfSampleCount (a cap hit is counted). For M = 1 this is §3.2's
/// K = max(1, ⌈|s_b − s_f|·W/Δs⌉) (sqrt(x·x) = |x| in IEEE arithmetic).
template <class L, class Tf>
std::int64_t chordSampleCount(RayContext<L, Tf>& ctx, const L* f0, const L* f1) {
  using std::sqrt;
  L sq = L(0);
  for (int m = 0; m < ctx.tf.dims; ++m) {
    const L d = L(tfObjectResolution(ctx.tf, m)) * (f1[m] - f0[m]);
    sq = sq + d * d;
  }
  return ctx.tfSampleCount(sqrt(sq) / L(ctx.options.ds));
}

/// (S8) / §3.2's composite midpoint rule along the TF-space chord f0 → f1 of a segment of
/// length ℓ with n ≥ 1 sub-intervals: s_j = (j + ½)/n, F_j = f0 + s_j (f1 − f0) per axis,
/// α_j = corr(a(F_j), ℓ/n) (RayContext::segmentAlpha: the scene's opacity law), composited
/// front to back. C4: carries (α_seg, T_seg) — α_seg ← α_seg + T_seg α_j, T_seg ← T_seg(1 − α_j)
/// — never 1 − ∏(1 − α_j); a single sample returns its α unchanged. Each F_j is classified
/// through ctx.classify (one TF sample each). Unshaded; tShade is left 0 for the caller.
template <class L, class Tf>
SegmentResult<L> chordQuadrature(RayContext<L, Tf>& ctx, const L* f0, const L* f1, L ell,
                                 std::int64_t n) {
  const int M = ctx.tf.dims;
  const L subEll = ell / L(n);
  const L invN = L(1) / L(n);
  SegmentResult<L> r;
  L T = L(1);
  L F[kMaxTfDims];
  for (std::int64_t j = 0; j < n; ++j) {
    const L s = (L(j) + L(0.5)) * invN;
    for (int m = 0; m < M; ++m) F[m] = f0[m] + s * (f1[m] - f0[m]);
    const TfSample<L> smp = ctx.classify(F);
    const L a = ctx.segmentAlpha(smp.kappa, subEll);
    if (a == L(0)) continue;  // adds exactly nothing
    const L w = T * a;
    r.alpha = r.alpha + w;
    r.color = r.color + smp.color * w;
    T = T * (L(1) - a);
    if (T == L(0)) {
      // Opaque (an a = 1 sample, or T underflowed): α_seg is 1 exactly, so the ray's T
      // becomes exactly 0 (§14.3); every later term would add exactly 0.
      r.alpha = L(1);
      break;
    }
  }
  return r;
}

/// Shading of a premultiplied segment colour (§4, §11.1): one lighting factor at ray parameter
/// tShade (the segment midpoint) for TF point u, applied to C_seg with the specular term
/// weighted by α_seg; sets r.tShade. A zero-opacity result is left untouched (no shading).
template <class L, class Tf>
void shadeSegment(RayContext<L, Tf>& ctx, SegmentResult<L>& r, L tShade, const L* u) {
  r.tShade = tShade;
  if (r.alpha == L(0) || !ctx.shader.enabled()) return;
  r.color = ctx.shader.template shadePremultiplied<L>(ctx.tf, ctx.position(tShade), ctx.dir, u,
                                                      r.color, r.alpha);
}

/// The whole per-segment computation of chord-integrate (§4) and preint-exact (§3.2), shared
/// so the two are bit-identical for M = 1: n by chordSampleCount, chordQuadrature over
/// [f0, f1] with length ℓ, then (if shading is on and α_seg > 0) one lighting factor at the
/// segment midpoint t = (t0 + t1)/2, chord midpoint u = (f0 + f1)/2; tShade = midpoint.
template <class L, class Tf>
SegmentResult<L> integrateChordSegment(Segment<L, Tf>& seg) {
  auto& ctx = seg.ctx();
  const L* f0 = seg.f0();
  const L* f1 = seg.f1();
  const std::int64_t n = chordSampleCount(ctx, f0, f1);
  SegmentResult<L> r = chordQuadrature(ctx, f0, f1, seg.ell, n);
  if (r.alpha == L(0)) return r;  // zero-opacity no-op (§1.5, C4): no shading
  L uMid[kMaxTfDims];
  for (int m = 0; m < ctx.tf.dims; ++m) uMid[m] = (f0[m] + f1[m]) * L(0.5);
  shadeSegment(ctx, r, (seg.t0 + seg.t1) * L(0.5), uMid);
  return r;
}

}  // namespace peakcast
