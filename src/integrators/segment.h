// peakcast — the segment: the unit every mode integrates (ALGORITHMS.md §1.4, DESIGN.md).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/opacity.h"
#include "core/vec.h"
#include "peakcast/probe.h"
#include "peakcast/render_options.h"
#include "peakcast/status.h"
#include "peakcast/transfer_function.h"
#include "render/shading.h"
#include "tf/tf_bound.h"
#include "tf/tf_eval.h"
#include "volume/sampler.h"

namespace peakcast {

/// What a segment integrator returns: opacity α_seg, premultiplied colour C_seg, and the ray
/// parameter at which it classified / shaded (the depth AOV of the first contribution).
template <class L>
struct SegmentResult {
  L alpha = L(0);
  Vec3<L> color{L(0)};
  L tShade = L(0);
};

/// Per-ray state shared by all segments of one ray: the ray in lane precision, the sampler,
/// the TF, shading, and the per-ray counters. One per ray, never shared between threads.
template <class L, class Tf>
struct RayContext {
  const TfSpaceSampler& sampler;
  const Tf& tf;
  const Shader& shader;
  Vec3<L> origin, dir;
  L dtRef;
  const RenderOptions& options;
  const OpacityLaw& law;
  L texScale;                 ///< ℓ_tex/ℓ for this ray (peer laws that work in texture space)
  std::uint64_t samples = 0;  ///< TF classifications on this ray
  std::uint64_t capHits = 0;  ///< segments whose TF-space sample count hit max_tf_samples
  std::uint64_t solverIterations = 0;  ///< root-solver iterations (peak1d secant, bisection)
  /// Set only by probePixel: where the current segment's composited peaks are recorded.
  std::vector<ProbePeak>* probePeaks = nullptr;
  /// Monotonic-segment skipping (§14.4, render/skipping.h): the TF's bound and the mode's
  /// lookup rule, or nullptr when it is off; and the segments whose search it replaced.
  const TfBound* peakBound = nullptr;
  TfFootprint peakFootprint = TfFootprint::kFilter;
  std::uint64_t monotonicSkips = 0;

  /// Records a composited peak for a probe trace (s along the segment, ray parameter t,
  /// ρ, TF point u); a no-op when not probing. Never changes a computed value.
  void notePeak(L s, L t, L rho, const L* u, bool dirac = false) const {
    if (probePeaks == nullptr) [[likely]]
      return;
    ProbePeak p;
    p.s = double(s);
    p.t = double(t);
    p.rho = double(rho);
    p.dirac = dirac;
    for (int m = 0; m < tf.dims; ++m) p.u.push_back(double(u[m]));
    probePeaks->push_back(std::move(p));
  }

  /// n = max(1, ⌈x⌉) capped at max_tf_samples (§14.2); a cap hit is counted, never silent.
  std::int64_t tfSampleCount(L x) {
    using std::ceil;
    const double n = std::max(1.0, double(ceil(x)));
    if (!(n <= double(options.maxTfSamples))) {  // also catches NaN
      ++capHits;
      return options.maxTfSamples;
    }
    return std::int64_t(n);
  }

  Vec3<L> position(L t) const { return origin + dir * t; }

  /// Step opacity of optical depth per dt_ref κ over length ℓ under the scene's opacity law
  /// (native: S2 with the chosen correction; or a peer's rule, src/core/opacity.h).
  L segmentAlpha(L kappa, L ell) const { return law.alpha(kappa, ell, texScale); }

  /// u = f(R(t)) ∈ [0,1]^M.
  void point(L t, L* u) const { sampler.eval(position(t), u); }

  /// Classifies u (counts one TF sample).
  TfSample<L> classify(const L* u) {
    ++samples;
    return evalTf<L>(tf, u);
  }

  /// Shaded colour at ray parameter t for TF point u (§11); unchanged when shading is off.
  Vec3<L> shade(L t, const L* u, const Vec3<L>& color) const {
    if (!shader.enabled()) return color;
    return shader.shade<L>(tf, position(t), dir, u, color);
  }

  /// As shade(), with the normal from TF axis m's channel (§11.2, peak-separable's root channel).
  Vec3<L> shadeAxis(L t, const L* u, const Vec3<L>& color, int m) const {
    if (!shader.enabled()) return color;
    return shader.shadeAxis<L>(tf, position(t), dir, u, color, m);
  }
};

/// For modes that precompute nothing: an empty Tables and a buildTables that cannot fail.
struct NoTables {
  struct Tables {};
  template <class Scene, class Tf>
  static Expected<Tables> buildTables(const Scene&, const Tf&) {
    return Tables{};
  }
};

/// One segment [t0, t1] of a ray, with f(R(t0)) and f(R(t1)) evaluated on demand and shared
/// with the neighbouring segments by the march loop (§1.6: each breakpoint once).
template <class L, class Tf>
class Segment {
 public:
  L t0, t1, ell;
  bool isLast;  ///< the ray's last segment (C5: it owns its back endpoint)

  Segment(RayContext<L, Tf>& ctx, L a, L b, bool last, L* f0, bool* have0, L* f1, bool* have1)
      : t0(a), t1(b), ell(b - a), isLast(last), ctx_(ctx), f0_(f0), f1_(f1), have0_(have0), have1_(have1) {}

  const L* f0() {
    if (!*have0_) {
      ctx_.point(t0, f0_);
      *have0_ = true;
    }
    return f0_;
  }
  const L* f1() {
    if (!*have1_) {
      ctx_.point(t1, f1_);
      *have1_ = true;
    }
    return f1_;
  }
  RayContext<L, Tf>& ctx() { return ctx_; }

  /// The spline stencil's outer breakpoints (§1.4, §9), set by the march loop: b_{i−1} and
  /// b_{i+2} with their shared value caches, or `has… = false` at the ray's ends. Their values
  /// are evaluated only when a mode asks (fm1()/f2()), so other modes pay nothing.
  void setStencil(bool hasPrev, L tPrev, L* fPrev, bool* havePrev, bool hasNext, L tNext, L* fNext,
                  bool* haveNext) {
    hasPrev_ = hasPrev;
    hasNext_ = hasNext;
    tPrev_ = tPrev;
    tNext_ = tNext;
    fm1_ = fPrev;
    f2_ = fNext;
    havem1_ = havePrev;
    have2_ = haveNext;
  }
  /// t_{−1} = b_{i−1}, or the linear ghost's t0 − ℓ at the ray's front (§9).
  L tm1() const { return hasPrev_ ? tPrev_ : t0 - ell; }
  /// t_2 = b_{i+2}, or the linear ghost's t1 + ℓ at the ray's back (§9).
  L t2() const { return hasNext_ ? tNext_ : t1 + ell; }
  /// f_{−1} = f(R(b_{i−1})), or the linear ghost 2f0 − f1 (the field is never evaluated
  /// outside the box).
  const L* fm1() {
    if (!*havem1_) {
      if (hasPrev_) {
        ctx_.point(tPrev_, fm1_);
      } else {
        const L* a = f0();
        const L* b = f1();
        for (int m = 0; m < ctx_.tf.dims; ++m) fm1_[m] = L(2) * a[m] - b[m];
      }
      *havem1_ = true;
    }
    return fm1_;
  }
  /// f_2 = f(R(b_{i+2})), or the linear ghost 2f1 − f0.
  const L* f2() {
    if (!*have2_) {
      if (hasNext_) {
        ctx_.point(tNext_, f2_);
      } else {
        const L* a = f0();
        const L* b = f1();
        for (int m = 0; m < ctx_.tf.dims; ++m) f2_[m] = L(2) * b[m] - a[m];
      }
      *have2_ = true;
    }
    return f2_;
  }

 private:
  RayContext<L, Tf>& ctx_;
  L* f0_;
  L* f1_;
  bool* have0_;
  bool* have1_;
  bool hasPrev_ = false, hasNext_ = false;
  L tPrev_ = L(0), tNext_ = L(0);
  L* fm1_ = nullptr;
  L* f2_ = nullptr;
  bool* havem1_ = nullptr;
  bool* have2_ = nullptr;
};

}  // namespace peakcast
