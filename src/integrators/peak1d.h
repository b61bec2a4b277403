// peakcast — `peak1d`: 1D peak finding (Knoll 2009), M = 1 (docs/algorithms.md §6). Per segment:
// the peaks whose value lies between the endpoint values (§6.2, half-open by C5), each solved
// for t by bracketed regula falsi (§6.3) and composited with constant opacity a(v) (§6.4), then
// the regular sample at t1 exactly as `postclass` rule `back` (I11).
#pragma once

#include <cmath>
#include <string>
#include <string_view>

#include "core/memory_budget.h"
#include "integrators/mode_facts.h"
#include "core/opacity.h"
#include "integrators/segment.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"
#include "tf/peak_table.h"

namespace peakcast {

/// §6.3's reference stopping rule: |c_new − c_old| ≤ kPeakSolveTolRel·ℓ, at most
/// kPeakSolveMaxIter iterations (64 halvings exhaust a double bracket).
inline constexpr double kPeakSolveTolRel = 1e-9;
inline constexpr int kPeakSolveMaxIter = 64;

struct Peak1d {
  static constexpr std::string_view kName = "peak1d";
  static constexpr std::string_view kGlsl = "peak1d.glsl";
  // Never skipped: Dirac peaks and root solves have no exactness proof here (§14.4).
  static std::optional<std::uint64_t> tableBytes(const Scene& scene) {
    const Peak1dOptions& o = scene.render.peak1d;
    if (o.detection != PeakDetection::kTable) return 0;
    return memory::checkedProduct({std::uint64_t(std::max(0, o.tableResolution)), std::uint64_t(std::max(0, o.tableResolution)),
                                   std::uint64_t(std::max(0, o.maxPeaks)), sizeof(std::int32_t)});
  }
  static std::string tableField(const Scene&) { return "the peak table (render.peak1d.table_resolution)"; }

  struct Tables {
    PeakTable peaks;
  };

  template <class Tf>
  static Expected<Tables> buildTables(const Scene& scene, const Tf&) {
    const std::string where = (scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath) + ": render";
    if (scene.tfSpace.dims() != 1 || tfDims(scene.tf) != 1)
      return Status::badInput(where + ".mode = peak1d: 1-D peak finding needs a 1-D TF space (M = 1), this scene has M = " +
                              std::to_string(scene.tfSpace.dims()) + " (use peak-chord for M-D TFs)");
    Expected<PeakTable> t = buildPeakTable(scene.tf, scene.render.peak1d, where);
    if (!t) return t.status();
    Tables tables;
    tables.peaks = std::move(*t);
    return tables;
  }

  /// §6.3: t ∈ [t0, t1] with f(R(t)) = v, from g0 = f(t0) − v and g1 = f(t1) − v of opposite
  /// signs (either may be 0, C5). `reference`: Illinois until |Δc| ≤ 10⁻⁹ℓ or 64 iterations;
  /// `gpu`: plain regula falsi, K iterations. Each iteration is one volume fetch.
  template <class L, class Tf>
  static L solve(RayContext<L, Tf>& ctx, L v, L t0, L g0, L t1, L g1, L ell) {
    using std::abs;
    if (g0 == L(0)) return t0;
    if (g1 == L(0)) return t1;
    const bool reference = ctx.options.peak1d.solver == PeakSolver::kReference;
    const int K = reference ? kPeakSolveMaxIter : ctx.options.peak1d.iterations;
    const L tol = L(kPeakSolveTolRel) * ell;
    L lo = t0, glo = g0, hi = t1, ghi = g1;
    L c = hi;
    int kept = 0;  // +1: lo was replaced last time, −1: hi was
    for (int it = 0; it < K; ++it) {
      ++ctx.solverIterations;
      const L cOld = c;
      c = hi - ghi * (hi - lo) / (ghi - glo);
      c = std::clamp(c, lo, hi);
      L u[kMaxTfDims];
      ctx.point(c, u);
      const L gc = u[0] - v;
      if (gc == L(0)) return c;
      if ((gc < L(0)) == (glo < L(0))) {
        lo = c;
        glo = gc;
        if (reference && kept == 1) ghi = ghi * L(0.5);  // hi retained twice: Illinois
        kept = 1;
      } else {
        hi = c;
        ghi = gc;
        if (reference && kept == -1) glo = glo * L(0.5);
        kept = -1;
      }
      if (reference && abs(c - cOld) <= tol) break;  // from the first iteration (c starts at t1)
    }
    return c;
  }

  /// §6.4 with C4's (α, T) pair: peak samples in ray order (constant opacity a(v), or
  /// corr(a(v), ℓ) with peak_opacity `corrected`; colour shaded at R(t_ρ̄)), then the regular
  /// `back` sample (dropped in peak segments with peak_replaces_regular). tShade is the first
  /// contributing sample's t. Without peaks the result is the postclass `back` result exactly.
  template <class L, class Tf>
  static SegmentResult<L> integrate(Segment<L, Tf>& seg, const Tables& tables) {
    auto& ctx = seg.ctx();
    const Peak1dOptions& o = ctx.options.peak1d;
    const PeakTable& pt = tables.peaks;
    const L sf = seg.f0()[0];
    const L* f1 = seg.f1();
    const L sb = f1[0];
    int idx[kMaxPeaksPerSegment];
    int n = 0;
    if (!pt.peaks.empty())
      n = o.detection == PeakDetection::kTable ? detectPeaksTable(pt, sf, sb, seg.isLast, idx)
                                               : detectPeaksExact(pt, sf, sb, seg.isLast, idx);
    SegmentResult<L> r;
    L T = L(1);
    bool any = false;
    auto add = [&](L a, const Vec3<L>& premul, L t) {
      r.color = r.color + premul * T;
      r.alpha = r.alpha + T * a;
      T = T * (L(1) - a);
      if (!any) r.tShade = t;
      any = true;
    };
    L tPrev = seg.t0, fPrev = sf;
    for (int k = 0; k < n; ++k) {
      const Peak& p = pt.peaks[idx[k]];
      const L v = L(p.value);
      const L t = solve(ctx, v, tPrev, fPrev - v, seg.t1, sb - v, seg.ell);
      tPrev = t;
      fPrev = v;
      L a, rho;
      Vec3<L> c;
      const L u[1] = {v};
      if (p.dirac) {
        a = rho = L(p.alpha);
        if (ctx.options.peakOpacity == PeakOpacity::kCorrected) a = ctx.segmentAlpha(-std::log1p(-a), seg.ell);
        c = Vec3<L>::from(p.color);
      } else {
        const TfSample<L> s = ctx.classify(u);
        using std::expm1;
        rho = -expm1(-s.kappa);
        a = ctx.options.peakOpacity == PeakOpacity::kCorrected ? ctx.segmentAlpha(s.kappa, seg.ell) : rho;
        c = s.color;
      }
      ctx.notePeak(seg.ell > L(0) ? (t - seg.t0) / seg.ell : L(0), t, rho, u, p.dirac);
      if (a == L(0)) continue;  // zero-opacity no-op: no shading
      add(a, ctx.shade(t, u, c) * a, t);
    }
    if (n > 0 && o.peakReplacesRegular) {
      if (T == L(0)) r.alpha = L(1);
      return r;
    }
    // The regular sample: postclass rule `back` (S4).
    const TfSample<L> s = ctx.classify(f1);
    const L ar = ctx.segmentAlpha(s.kappa, seg.ell);
    if (ar == L(0)) return r;
    if (!any) {  // a single sample: returned unchanged (C4, I11)
      r.alpha = ar;
      r.color = ctx.shade(seg.t1, f1, s.color) * ar;
      r.tShade = seg.t1;
      return r;
    }
    add(ar, ctx.shade(seg.t1, f1, s.color) * ar, seg.t1);
    if (T == L(0)) r.alpha = L(1);
    return r;
  }
};

}  // namespace peakcast
