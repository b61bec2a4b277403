// peakcast — the scanline peak modes (docs/algorithms.md §10, paper Sec. 4.5, Fig. 6),
// generalised to M-D: each scans the nearest texels of the TF texture between the texels of the
// segment's endpoints and composites the maximum with §8's peak rules (peakComposite). Each
// variant's file defines the texels a step visits and names the mode.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <type_traits>

#include "integrators/mode_facts.h"
#include "core/check.h"
#include "integrators/peak_chord.h"
#include "integrators/segment.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"
#include "tf/tf_eval.h"

namespace peakcast {

/// A scanline variant (each in its own mode file) is a struct with
///   static constexpr std::string_view kName, kGlsl;   // the mode's name and GLSL file
///   static constexpr TfFootprint kFootprint;          // the texels its steps may visit (§14.4)
///   static void offsets(std::int64_t j, std::int64_t a, std::int64_t N, std::int64_t& lo, std::int64_t& hi);
/// the offsets [lo, hi] along a minor axis with |Δ_m| = a at step j of N (N > 0).

/// The result of one scan (§10): ρ̄ = best (−1 if nothing was visited, which cannot happen),
/// its κ and colour, the step j̄ of its first occurrence, N, the texel, and how many texel
/// visits the scan made (each counts as one TF sample).
template <class L>
struct ScanPeak {
  L best = L(-1);
  L kappa = L(0);
  Vec3<L> color{L(0)};
  std::int64_t jBest = 0, n = 0;
  std::int64_t texel[3] = {0, 0, 0};
  std::uint64_t visited = 0;
};

namespace scan_detail {
inline std::int64_t floorDiv(std::int64_t a, std::int64_t b) {  // b > 0
  const std::int64_t q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}
inline std::int64_t ceilDiv(std::int64_t a, std::int64_t b) {  // b > 0
  const std::int64_t q = a / b;
  return (a % b != 0 && a > 0) ? q + 1 : q;
}
}  // namespace scan_detail

/// §10 for TF points f0, f1 ∈ [0,1]^M of a texture: p = texel(f) (nearest, min(⌊uW⌋, W − 1)),
/// Δ = p1 − p0, N = max|Δ_m|, steps j = 0..N−1 (C5 half-open) or 0..N (`closed`, the ray's
/// last segment); N = 0 visits p0 only. Per step and minor axis m the variant's offsets
/// r ∈ [r_lo, r_hi] (texel p0_m + sign(Δ_m)·r, V::offsets) — visited as a Cartesian product,
/// offsets ascending, lexicographic
/// with axis 0 most significant. a = 1 − e^{−κ} of the stored texel; strict '>' keeps the first
/// maximum in visit order.
template <class V, class L>
ScanPeak<L> scanTexels(const TextureTf& tf, const L* f0, const L* f1, bool closed) {
  using std::expm1;
  using std::floor;
  const int M = tf.dims;
  const std::int64_t stride[3] = {1, tf.res[0], std::int64_t(tf.res[0]) * tf.res[1]};
  std::int64_t p0[3] = {0, 0, 0}, ad[3] = {0, 0, 0}, sg[3] = {1, 1, 1};
  ScanPeak<L> r;
  for (int m = 0; m < M; ++m) {
    const int W = tf.res[m];
    auto texel = [&](L u) {
      const std::int64_t i = std::min<std::int64_t>(std::int64_t(floor(u * L(W))), W - 1);
      return std::max<std::int64_t>(i, 0);
    };
    p0[m] = texel(f0[m]);
    const std::int64_t d = texel(f1[m]) - p0[m];
    ad[m] = std::llabs(d);
    sg[m] = d < 0 ? -1 : 1;
    r.n = std::max(r.n, ad[m]);
  }
  const std::int64_t N = r.n;
  const std::int64_t jmax = closed ? N : std::max<std::int64_t>(N - 1, 0);
  L xBest = L(0);  // the stored alpha of the current best (float lanes' candidate test)
  auto t = [&tf](std::int64_t i) { return texelValue<L>(tf, std::size_t(i)); };  // double texels in the double lane
  for (std::int64_t j = 0; j <= jmax; ++j) {
    std::int64_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (int m = 0; m < M; ++m) {
      if (N == 0) continue;
      V::offsets(j, ad[m], N, lo[m], hi[m]);
    }
    std::int64_t off[3] = {lo[0], lo[1], lo[2]};
    for (;;) {
      std::int64_t idx = 0, q[3] = {0, 0, 0};
      for (int m = 0; m < M; ++m) {
        q[m] = p0[m] + sg[m] * off[m];
        idx += q[m] * stride[m];
      }
      ++r.visited;
      const L x = t(4 * idx + 3);
      // The float lanes classify only a texel that can win: a(κ(x)) never decreases in the
      // stored alpha x (float's log1p and expm1 checked at every float, peak_chord_test.cpp),
      // so x ≤ x_best cannot pass the strict '>': bit-identical, without log1p and expm1.
      bool candidate = true;
      if constexpr (std::is_same_v<L, float>) candidate = r.best < L(0) || x > xBest;
      if (candidate) {
        const L kappa = kappaFromAlpha(x, tf.alpha);
        const L a = -expm1(-kappa);  // as peakSearch: a = 1 − e^{−κ} (κ = ∞ → 1)
        if (a > r.best) {
          r.best = a;
          r.kappa = kappa;
          r.color = x > L(0) ? Vec3<L>(t(4 * idx) / x, t(4 * idx + 1) / x, t(4 * idx + 2) / x)
                             : Vec3<L>(L(0));
          r.jBest = j;
          for (int m = 0; m < 3; ++m) r.texel[m] = q[m];
          xBest = x;
        }
      }
      int m = M - 1;  // odometer: the last axis varies fastest
      while (m >= 0 && off[m] == hi[m]) {
        off[m] = lo[m];
        --m;
      }
      if (m < 0) break;
      ++off[m];
    }
  }
  return r;
}

/// A scanline mode (§10). DDA-family modes always use the texture (§12.3): any other TF is
/// rejected with kBadInput. The texture's filter setting is irrelevant: the scan reads nearest
/// texels. Depth t_ρ̄ = t0 + (j̄/N)·ℓ (S9, s = 0 for N = 0); the TF point handed to shading is
/// the centre of the winning texel.
template <class V>
struct PeakScanline {
  static constexpr std::string_view kName = V::kName;
  static constexpr std::string_view kGlsl = V::kGlsl;
  /// Empty space and monotonic segments over the variant's texels (§14.4).
  static SkipPolicy skipPolicy(const Scene&) { return SkipPolicy::peakSearch(V::kFootprint); }
  struct Tables {};

  template <class Tf>
  static Expected<Tables> buildTables(const Scene& scene, const Tf&) {
    if constexpr (!std::is_same_v<Tf, TextureTf>) {
      return Status::badInput(scene.sourcePath + ": render.mode = " + std::string(kName) +
                              ": scans the texels of a texture transfer function (§12.3); this "
                              "transfer function is analytic: rasterise it (\"rasterize\": W for Gaussian lobes), "
                              "give an image or texture TF, or use peak-chord, which samples it directly");
    } else {
      return Tables{};
    }
  }

  /// The segment-level scan (exposed for tests): see scanTexels.
  template <class L>
  static ScanPeak<L> scan(const TextureTf& tf, const L* f0, const L* f1, bool closed) {
    return scanTexels<V, L>(tf, f0, f1, closed);
  }

  /// Monotonic-segment skipping (§14.4, render/skipping.h): every variant visits texel p0
  /// first (all offsets are 0 at j = 0), and every texel it visits lies in the nearest-texel
  /// box of f0 and f1 (widened by one where V::kFootprint says so). When the bound over that box is no larger
  /// than a(p0), the scan's first maximum is p0 at j = 0: that is its result, exactly.
  template <class L, class Tf>
  static bool monotonicFirstTexel(RayContext<L, Tf>& ctx, const L* f0, const L* f1, ScanPeak<L>& out) {
    using std::expm1;
    using std::floor;
    if (ctx.peakBound == nullptr) return false;
    const TextureTf& tf = ctx.tf;
    const int M = tf.dims;
    double lo[kMaxTfDims] = {}, hi[kMaxTfDims] = {};
    std::int64_t idx = 0, q[3] = {0, 0, 0};
    const std::int64_t stride[3] = {1, tf.res[0], std::int64_t(tf.res[0]) * tf.res[1]};
    for (int m = 0; m < M; ++m) {
      lo[m] = std::max(0.0, double(std::min(f0[m], f1[m])) - kBoundBoxMargin);
      hi[m] = std::min(1.0, double(std::max(f0[m], f1[m])) + kBoundBoxMargin);
      const int W = tf.res[m];
      q[m] = std::max<std::int64_t>(std::min<std::int64_t>(std::int64_t(floor(f0[m] * L(W))), W - 1), 0);
      idx += q[m] * stride[m];
    }
    const double bound = ctx.peakBound->maxOpacity(lo, hi, ctx.peakFootprint);
    auto t = [&tf](std::int64_t i) { return texelValue<L>(tf, std::size_t(i)); };  // double texels in the double lane
    const L x = t(4 * idx + 3);
    const L kappa = kappaFromAlpha(x, tf.alpha);
    const L a = -expm1(-kappa);
    if (bound != 0.0 && !(double(a) >= bound)) return false;
    ++ctx.monotonicSkips;
    out = ScanPeak<L>{};
    out.best = a;
    out.kappa = kappa;
    out.color = x > L(0) ? Vec3<L>(t(4 * idx) / x, t(4 * idx + 1) / x, t(4 * idx + 2) / x) : Vec3<L>(L(0));
    out.jBest = 0;
    out.n = 1;  // s = j̄/N = 0 for any N
    for (int m = 0; m < 3; ++m) out.texel[m] = q[m];
    out.visited = 1;
    return true;
  }

  template <class L, class Tf>
  static SegmentResult<L> integrate(Segment<L, Tf>& seg, const Tables&) {
    if constexpr (!std::is_same_v<Tf, TextureTf>) {
      PEAKCAST_UNREACHABLE("scanline peak finding on a non-texture TF: buildTables refuses it");
      return SegmentResult<L>{};
    } else {
      auto& ctx = seg.ctx();
      const L* f0 = seg.f0();
      const L* f1 = seg.f1();
      ScanPeak<L> p;
      if (!monotonicFirstTexel(ctx, f0, f1, p)) p = scan<L>(ctx.tf, f0, f1, seg.isLast);
      ctx.samples += p.visited;
      L u[kMaxTfDims] = {};
      for (int m = 0; m < ctx.tf.dims; ++m) u[m] = (L(p.texel[m]) + L(0.5)) / L(ctx.tf.res[m]);
      const L s = p.n == 0 ? L(0) : L(p.jBest) / L(p.n);
      return peakComposite(seg, p.best, p.kappa, s, u, p.color);
    }
  }
};

}  // namespace peakcast
