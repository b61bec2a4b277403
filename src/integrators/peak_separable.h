// peakcast — `peak-separable`: peak finding for separable M-D TFs with one shared bisection per
// segment over all channels (paper Sec. 4.1, docs/algorithms.md §7). Per segment: the first peak v_m
// of every channel m on [f0^m, f1^m) (§6.2 half-open, C5; the ray's last segment also accepts
// v_m = f1^m), one bisection over the candidate channels C, linear refinement in the root's
// channel m*, the snapped point classified with constant opacity and shaded with ∇f^{m*}
// (§11.2), then the regular sample at t1 exactly as `postclass` rule `back`.
//
// Separable TFs (a(u) = max_m a^m(u^m)): the sup-of-Gaussians TF (§12.1; channel m's only peak
// is its centre μ_m when μ_m ∈ [0, 1] and h > 0), and any 1-D TF whose peaks §6.1 defines
// (M = 1 is trivially separable). Everything else (M-D textures, Gaussian lobes, boxes,
// products) is rejected with kBadInput naming render.mode.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "integrators/mode_facts.h"
#include "core/check.h"
#include "integrators/segment.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"
#include "tf/peak_table.h"

namespace peakcast {

/// §7's reference bisection: until hi − lo ≤ 10⁻⁹ℓ, at most 60 halvings.
inline constexpr double kBisectionTolRel = 1e-9;
inline constexpr int kBisectionMaxIter = 60;

struct PeakSeparable {
  static constexpr std::string_view kName = "peak-separable";
  static constexpr std::string_view kGlsl = "peak_separable.glsl";
  // Never skipped: root solves have no exactness proof here (§14.4).

  struct Tables {
    std::vector<PeakTable> channels;  ///< per TF axis: its sorted peaks (exact detection, P_max = 1)
  };

  template <class Tf>
  static Expected<Tables> buildTables(const Scene& scene, const Tf& tf) {
    const std::string where =
        (scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath) + ": render.mode = peak-separable";
    const int M = scene.tfSpace.dims();
    Tables t;
    t.channels.resize(std::size_t(M));
    if constexpr (std::is_same_v<Tf, SupGaussianTf>) {
      for (int m = 0; m < M; ++m) {
        const double mu = tf.centres[std::size_t(m)];
        if (!(tf.height > 0.0 && mu >= 0.0 && mu <= 1.0)) continue;
        Peak p;
        p.value = mu;
        t.channels[std::size_t(m)].peaks.push_back(p);
      }
    } else {
      if (M != 1 || tfDims(scene.tf) != 1)
        return Status::badInput(where + ": needs a separable TF a(u) = max_m a^m(u^m) — a sup-gaussian TF (any M) or "
                                        "a 1-D TF with peaks (docs/algorithms.md §7); this " + std::to_string(M) +
                                "-D TF is not separable (use peak-chord)");
      Expected<std::vector<Peak>> p = findTfPeaks(scene.tf, where);
      if (!p) return p.status();
      std::vector<Peak> peaks = std::move(*p);
      std::stable_sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.value < b.value; });
      t.channels[0].peaks = std::move(peaks);
    }
    for (PeakTable& c : t.channels) c.maxPeaks = 1;
    return t;
  }

  /// g0, g1 bracket a root (a zero or a sign change), without forming a product that may underflow.
  template <class L>
  static bool straddles(L g0, L g1) {
    return g0 == L(0) || g1 == L(0) || ((g0 < L(0)) != (g1 < L(0)));
  }

  template <class L, class Tf>
  static SegmentResult<L> integrate(Segment<L, Tf>& seg, const Tables& tables) {
    using std::expm1;
    auto& ctx = seg.ctx();
    const int M = int(tables.channels.size());
    const L* f0 = seg.f0();
    const L* f1 = seg.f1();
    // The candidate channels C with their first peak v_m on the segment (§6.2, C5).
    int cand[kMaxTfDims];
    L v[kMaxTfDims];
    int nC = 0;
    for (int m = 0; m < M; ++m) {
      const PeakTable& pt = tables.channels[std::size_t(m)];
      if (pt.peaks.empty()) continue;
      int idx[kMaxPeaksPerSegment];
      if (detectPeaksExact(pt, f0[m], f1[m], seg.isLast, idx) > 0) {
        cand[nC] = m;
        v[m] = L(pt.peaks[std::size_t(idx[0])].value);
        ++nC;
      }
    }
    SegmentResult<L> r;
    L T = L(1);
    bool any = false;
    if (nC > 0) {
      // Closed front (C5): a channel with f0^m = v_m has its root at t0 without bisecting.
      int mStar = -1;
      L tPeak = seg.t0;
      for (int k = 0; k < nC && mStar < 0; ++k)
        if (f0[cand[k]] == v[cand[k]]) mStar = cand[k];
      L up[kMaxTfDims];
      if (mStar >= 0) {
        for (int m = 0; m < M; ++m) up[m] = f0[m];
      } else {
        L lo = seg.t0, hi = seg.t1;
        L flo[kMaxTfDims], fhi[kMaxTfDims], fc[kMaxTfDims];
        for (int m = 0; m < M; ++m) flo[m] = f0[m], fhi[m] = f1[m];
        const bool reference = ctx.options.bisectionSolver == PeakSolver::kReference;
        const int K = reference ? kBisectionMaxIter : std::clamp(ctx.options.bisectionSteps, 1, kBisectionMaxIter);
        const L tol = L(kBisectionTolRel) * seg.ell;
        for (int it = 0; it < K; ++it) {
          if (reference && hi - lo <= tol) break;
          ++ctx.solverIterations;
          const L c = (lo + hi) * L(0.5);
          ctx.point(c, fc);  // one M-channel fetch
          bool left = false;
          for (int k = 0; k < nC && !left; ++k) left = straddles(flo[cand[k]] - v[cand[k]], fc[cand[k]] - v[cand[k]]);
          if (left) {
            hi = c;
            for (int m = 0; m < M; ++m) fhi[m] = fc[m];
          } else {
            lo = c;
            for (int m = 0; m < M; ++m) flo[m] = fc[m];
          }
        }
        for (int k = 0; k < nC && mStar < 0; ++k)
          if (straddles(flo[cand[k]] - v[cand[k]], fhi[cand[k]] - v[cand[k]])) mStar = cand[k];
        // The bisection keeps a half in which some candidate channel changes sign.
        PEAKCAST_CHECK(mStar >= 0, "peak-separable: no candidate channel straddles its peak value in the final "
                                   "bracket [" << double(lo) << ", " << double(hi) << "] of " << nC << " candidates");
        const L den = fhi[mStar] - flo[mStar];
        tPeak = den == L(0) ? (lo + hi) * L(0.5) : lo + (v[mStar] - flo[mStar]) / den * (hi - lo);
        tPeak = std::clamp(tPeak, lo, hi);
        ctx.point(tPeak, up);
      }
      up[mStar] = v[mStar];  // snapped (§7): the peak height is not lost to solver tolerance
      const TfSample<L> s = ctx.classify(up);
      const L rho = -expm1(-s.kappa);  // the reference opacity a(u_p)
      ctx.notePeak(seg.ell > L(0) ? (tPeak - seg.t0) / seg.ell : L(0), tPeak, rho, up);
      // render.peak_opacity: `constant` a(u_p) (default), or `corrected` corr(a(u_p), ℓ).
      const L a = ctx.options.peakOpacity == PeakOpacity::kConstant ? rho : ctx.segmentAlpha(s.kappa, seg.ell);
      if (a > L(0)) {
        r.color = ctx.shadeAxis(tPeak, up, s.color, mStar) * a;
        r.alpha = a;
        r.tShade = tPeak;
        T = L(1) - a;
        any = true;
      }
    }
    // The regular sample: postclass rule `back` (S4).
    const TfSample<L> s = ctx.classify(f1);
    const L ar = ctx.segmentAlpha(s.kappa, seg.ell);
    if (ar == L(0)) return r;
    if (!any) {  // a single sample: returned unchanged (C4)
      r.alpha = ar;
      r.color = ctx.shade(seg.t1, f1, s.color) * ar;
      r.tShade = seg.t1;
      return r;
    }
    r.color = r.color + (ctx.shade(seg.t1, f1, s.color) * ar) * T;
    r.alpha = r.alpha + T * ar;
    T = T * (L(1) - ar);
    if (T == L(0)) r.alpha = L(1);
    return r;
  }
};

}  // namespace peakcast
