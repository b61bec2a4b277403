// peakcast — the segment: the unit every mode integrates (docs/algorithms.md §1.4, DESIGN.md).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "core/opacity.h"
#include "core/vec.h"
#include "peakcast/probe.h"
#include "peakcast/render_options.h"
#include "peakcast/status.h"
#include "peakcast/transfer_function.h"
#include "integrators/shading.h"
#include "tf/classify_packet.h"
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
  /// Adaptive postclass (render.postclass): the ray's summed error estimate, and its pieces
  /// that stopped at min_piece; both stay 0 in every other mode.
  double errorEstimate = 0.0;
  std::uint64_t piecesAtMinimum = 0;
  /// The ray's transmittance before the current segment (set by marchRay): a segment's error
  /// reaches the pixel scaled by it, so adaptive postclass weighs tolerance and estimate by it.
  double transmittance = 1.0;
  /// Set only by probePixel: where the current segment's composited peaks are recorded.
  std::vector<ProbePeak>* probePeaks = nullptr;
  /// Monotonic-segment skipping (§14.4, render/skipping.h): the TF's bound and the mode's
  /// lookup rule, or nullptr when it is off; and the segments whose search it replaced.
  const TfBound* peakBound = nullptr;
  TfFootprint peakFootprint = TfFootprint::kFilter;
  std::uint64_t monotonicSkips = 0;
  /// The packet lane (precision `packet`, L = float only): breakpoints are reconstructed
  /// `packetWidth` at a time by TfSpaceSampler::evalPacket (BreakpointCache).
  bool packet = false;
  int packetWidth = kPacketWidth;
  /// A distributed rank's share (#22): marchRay integrates only the segments it owns.
  const SegmentOwner* owner = nullptr;
  /// packet_math `simd` (tf/classify_packet.h; postclass with tag rule `back` on a texture
  /// TF, in the packet lane): each packet of breakpoints is also classified in SIMD, and
  /// postclass reads BreakpointCache::classified() instead of classifying one by one.
  bool simdClassify = false;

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

/// Whether render.packet_math `simd` applies (RayContext::simdClassify): the packet lane runs,
/// the mode classifies exactly the breakpoints (postclass with tag rule back) and the TF is a
/// texture the kernel reads (tf/classify_packet.h).
template <class ModeT, class Tf>
bool simdClassifies(const RenderOptions& opt, bool packet, const Tf& tf) {
  if constexpr (std::is_same_v<Tf, TextureTf> && requires { ModeT::kClassifiesBreakpoints; })
    return packet && opt.packetMath == PacketMath::kSimd && opt.tagRule == TagRule::kBack && packetClassifiable(tf);
  return false;
}

/// For modes that precompute nothing: an empty Tables and a buildTables that cannot fail.
struct NoTables {
  struct Tables {};
  template <class Scene, class Tf>
  static Expected<Tables> buildTables(const Scene&, const Tf&) {
    return Tables{};
  }
};

/// The breakpoint values of one ray (§1.6: each breakpoint is reconstructed once, whichever
/// segments and stencils touch it). Breakpoint k lives in slot k mod kSlots while segments
/// k − 2 … k + 1 can ask for it. In the scalar lanes a value is computed when first asked
/// for; in the packet lane the first request for b_k reconstructs b_k … b_{k+w−1} (those not
/// yet held, up to b_n) in one SIMD call. A breakpoint's value depends on its t alone, so
/// when it is computed never changes it: packet and float renders are bit-identical.
/// Breakpoint b_i of a ray of n segments: t_in, (k_first + i − 1)·Δt (a product, §1.3), t_out;
/// rounded once to L.
template <class L>
inline L breakpointT(std::int64_t i, std::int64_t n, double tIn, double tOut, std::int64_t kFirst, double dt) {
  if (i == 0) return L(tIn);
  if (i == n) return L(tOut);
  return L(double(kFirst + i - 1) * dt);
}

template <class L, class Tf>
class BreakpointCache {
 public:
  /// Segment i reads b_{i−1} … b_{i+2}; a packet filled at k ≤ i + 2 writes up to b_{k+7}:
  /// 11 live slots, so 16 never evict a value still in use.
  static constexpr int kSlots = 16;

  /// Breakpoints b_0 = t_in, b_i = (k_first + i − 1)·Δt, b_n = t_out, rounded once to L.
  BreakpointCache(RayContext<L, Tf>& ctx, double tIn, double tOut, double dt, std::int64_t kFirst,
                  std::int64_t nSegments)
      : ctx_(ctx), tIn_(tIn), tOut_(tOut), dt_(dt), kFirst_(kFirst), n_(nSegments) {
    for (std::int64_t& k : key_) k = -1;
    for (std::int64_t& k : classKey_) k = -1;
  }

  L t(std::int64_t i) const { return breakpointT<L>(i, n_, tIn_, tOut_, kFirst_, dt_); }
  std::int64_t segments() const { return n_; }

  /// Installs a precomputed f(R(b_i)) (the segment benchmark, which times integrators on
  /// values computed outside its loop).
  void hold(std::int64_t i, const L* u) {
    for (int m = 0; m < ctx_.tf.dims; ++m) f_[slot(i)][m] = u[m];
    key_[slot(i)] = i;
  }

  /// f(R(b_i)), 0 ≤ i ≤ n.
  const L* f(std::int64_t i) {
    const int s = slot(i);
    if (key_[s] != i) fill(i);
    return f_[s];
  }

  /// packet_math `simd` (ctx.simdClassify): the opacity α of segment [b_{i−1}, b_i] (ℓ =
  /// t(i) − t(i−1), as Segment forms it) and the TF colour at b_i, computed with b_i's packet.
  struct Classified {
    L alpha = L(0);
    Vec3<L> color{L(0)};
  };
  const Classified& classified(std::int64_t i) {
    const int s = slot(i);
    if (key_[s] != i) fill(i);
    if (classKey_[s] != i) {  // a value installed by hold(): classified alone
      L u[1][kMaxTfDims];
      for (int m = 0; m < ctx_.tf.dims; ++m) u[0][m] = f_[s][m];
      classify(i, 1, u);
    }
    return class_[s];
  }

 private:
  static int slot(std::int64_t i) { return int(i & (kSlots - 1)); }

  void fill(std::int64_t i) {
    if constexpr (std::is_same_v<L, float>) {
      if (ctx_.packet) {
        fillPacket(i);
        return;
      }
    }
    ctx_.point(t(i), f_[slot(i)]);
    key_[slot(i)] = i;
  }

  /// b_i … b_{i+w−1} in one call, stopping at b_n or at a value already held.
  void fillPacket(std::int64_t i) {
    float ts[kPacketWidth] = {};
    float u[kPacketWidth][kMaxTfDims];
    int count = 0;
    const int width = std::clamp(ctx_.packetWidth, 1, kPacketWidth);
    for (std::int64_t k = i; k <= n_ && count < width && (k == i || key_[slot(k)] != k); ++k) ts[count++] = t(k);
    ctx_.sampler.evalPacket(ctx_.origin, ctx_.dir, ts, count, u);
    const int M = ctx_.tf.dims;
    for (int j = 0; j < count; ++j) {
      const int s = slot(i + j);
      for (int m = 0; m < M; ++m) f_[s][m] = u[j][m];
      key_[s] = i + j;
    }
    if (ctx_.simdClassify) classify(i, count, u);
  }

  /// Classifies b_i … b_{i+count−1} (their values in u) in one SIMD call: texture TFs in the
  /// float lane only (tf/classify_packet.h); RayContext sets simdClassify for no other.
  void classify(std::int64_t i, int count, const L (*u)[kMaxTfDims]) {
    if constexpr (std::is_same_v<L, float> && std::is_same_v<Tf, TextureTf>) {
      float ell[kPacketWidth], alpha[kPacketWidth], rgb[3 * kPacketWidth];
      for (int j = 0; j < count; ++j) ell[j] = i + j == 0 ? 0.0f : t(i + j) - t(i + j - 1);
      classifyTexturePacket(ctx_.tf, ctx_.law, ctx_.texScale, &u[0][0], ell, count, alpha, rgb);
      for (int j = 0; j < count; ++j) {
        const int s = slot(i + j);
        class_[s].alpha = alpha[j];
        class_[s].color = Vec3<L>(rgb[3 * j], rgb[3 * j + 1], rgb[3 * j + 2]);
        classKey_[s] = i + j;
      }
    } else {
      (void)i, (void)count, (void)u;
    }
  }

  RayContext<L, Tf>& ctx_;
  double tIn_, tOut_, dt_;
  std::int64_t kFirst_, n_;
  L f_[kSlots][kMaxTfDims];
  std::int64_t key_[kSlots];
  Classified class_[kSlots];
  std::int64_t classKey_[kSlots];
};

/// One segment [t0, t1] = [b_i, b_{i+1}] of a ray, with f(R(t0)) and f(R(t1)) read on demand
/// from the ray's BreakpointCache (so shared with the neighbouring segments, §1.6).
template <class L, class Tf>
class Segment {
 public:
  L t0, t1, ell;
  bool isLast;  ///< the ray's last segment (C5: it owns its back endpoint)

  Segment(BreakpointCache<L, Tf>& cache, RayContext<L, Tf>& ctx, std::int64_t i)
      : t0(cache.t(i)), t1(cache.t(i + 1)), ell(t1 - t0), isLast(i + 1 == cache.segments()), ctx_(ctx),
        cache_(cache), i_(i) {}

  const L* f0() { return cache_.f(i_); }
  const L* f1() { return cache_.f(i_ + 1); }
  /// packet_math `simd`: this segment's opacity and the colour at t1 (BreakpointCache::classified).
  const typename BreakpointCache<L, Tf>::Classified& classified1() { return cache_.classified(i_ + 1); }
  RayContext<L, Tf>& ctx() { return ctx_; }

  /// The spline stencil's outer breakpoints (§1.4, §9): b_{i−1} and b_{i+2}, or the linear
  /// ghosts at the ray's ends. Their values are read only when a mode asks (fm1()/f2()), so
  /// other modes pay nothing.
  bool hasPrev() const { return i_ > 0; }
  bool hasNext() const { return i_ + 2 <= cache_.segments(); }
  /// t_{−1} = b_{i−1}, or the linear ghost's t0 − ℓ at the ray's front (§9).
  L tm1() const { return hasPrev() ? cache_.t(i_ - 1) : t0 - ell; }
  /// t_2 = b_{i+2}, or the linear ghost's t1 + ℓ at the ray's back (§9).
  L t2() const { return hasNext() ? cache_.t(i_ + 2) : t1 + ell; }
  /// f_{−1} = f(R(b_{i−1})), or the linear ghost 2f0 − f1 (the field is never evaluated
  /// outside the box).
  const L* fm1() {
    if (hasPrev()) return cache_.f(i_ - 1);
    if (!haveGhostPrev_) {
      const L* a = f0();
      const L* b = f1();
      for (int m = 0; m < ctx_.tf.dims; ++m) ghostPrev_[m] = L(2) * a[m] - b[m];
      haveGhostPrev_ = true;
    }
    return ghostPrev_;
  }
  /// f_2 = f(R(b_{i+2})), or the linear ghost 2f1 − f0.
  const L* f2() {
    if (hasNext()) return cache_.f(i_ + 2);
    if (!haveGhostNext_) {
      const L* a = f0();
      const L* b = f1();
      for (int m = 0; m < ctx_.tf.dims; ++m) ghostNext_[m] = L(2) * b[m] - a[m];
      haveGhostNext_ = true;
    }
    return ghostNext_;
  }

 private:
  RayContext<L, Tf>& ctx_;
  BreakpointCache<L, Tf>& cache_;
  std::int64_t i_;
  L ghostPrev_[kMaxTfDims];
  L ghostNext_[kMaxTfDims];
  bool haveGhostPrev_ = false, haveGhostNext_ = false;
};

}  // namespace peakcast
