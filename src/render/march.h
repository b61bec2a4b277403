// peakcast — the march loop, written once for every mode and lane (docs/algorithms.md §1.4–§1.6).
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/interrupt.h"
#include "glsl_shared/pc_shared.h"
#include "integrators/postclass.h"
#include "integrators/segment.h"
#include "tf/classify_packet.h"
#include "peakcast/image.h"
#include "peakcast/probe.h"
#include "peakcast/render_options.h"
#include "render/skipping.h"

namespace peakcast {

/// Slab test in double (§1.4): an axis with d_m = 0 is unconstrained if the origin lies within
/// [lo_m, hi_m] and a miss otherwise (no 0·∞). t_in = max(0, max near), t_out = min far.
/// Returns false for a miss (t_out ≤ t_in, including rays that only touch an edge) and for a
/// zero direction. The GLSL path runs the same function (src/glsl_shared/pc_shared.h).
inline bool clipRay(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo,
                    const glm::dvec3& hi, double& tIn, double& tOut) {
  return gpu::pcClipRay(o, d, lo, hi, tIn, tOut);
}

/// The lattice points strictly inside (t_in, t_out): k_first..k_last with t_k = k·Δt (64-bit
/// k, a product, never an accumulation). Adjusted both ways (C2) to absorb division rounding.
/// src/glsl_shared/pc_shared.h's pcLatticeRange is the same computation with k in a double (GLSL
/// has no portable 64-bit integer); equal below |t/Δt| = 2^52 (tested), this one stays exact
/// beyond.
/// k_last < k_first when there is none (one segment [t_in, t_out]).
inline void latticeRange(double tIn, double tOut, double dt, std::int64_t& kFirst,
                         std::int64_t& kLast) {
  kFirst = std::int64_t(std::floor(tIn / dt)) + 1;
  while (double(kFirst - 1) * dt > tIn) --kFirst;
  while (double(kFirst) * dt <= tIn) ++kFirst;
  kLast = std::int64_t(std::ceil(tOut / dt)) - 1;
  while (double(kLast + 1) * dt < tOut) ++kLast;
  while (double(kLast) * dt >= tOut) --kLast;
}

/// Fills a probe record from a segment just integrated: the values are the ones the mode
/// used (f0, f1 and the stencil re-read through the same sampler), widened to double.
template <class ModeT, class L, class Tf>
void recordProbeSegment(ProbeSegment& ps, RayContext<L, Tf>& ctx, Segment<L, Tf>& seg, const SegmentResult<L>& r,
                        std::int64_t index, const Vec3<L>& C, L T, std::uint64_t tfSamples, bool capped,
                        std::uint64_t iterations) {
  const int M = ctx.tf.dims;
  auto widen = [M](const L* u) {
    std::vector<double> v(static_cast<std::size_t>(M));
    for (int m = 0; m < M; ++m) v[std::size_t(m)] = double(u[m]);
    return v;
  };
  ps.index = index;
  ps.t0 = double(seg.t0);
  ps.t1 = double(seg.t1);
  ps.ell = double(seg.ell);
  ps.last = seg.isLast;
  ps.f0 = widen(seg.f0());
  ps.f1 = widen(seg.f1());
  if constexpr (requires { ModeT::kUsesStencil; }) {
    ps.hasStencil = true;
    ps.tm1 = double(seg.tm1());
    ps.t2 = double(seg.t2());
    ps.fm1 = widen(seg.fm1());
    ps.f2 = widen(seg.f2());
  }
  ps.tfSamples = tfSamples;
  ps.capped = capped;
  ps.solverIterations = iterations;
  ps.alpha = double(r.alpha);
  ps.color = {double(r.color.x), double(r.color.y), double(r.color.z)};
  ps.tShade = r.alpha != L(0) ? double(r.tShade) : 0.0;
  ps.accColor = {double(C.x), double(C.y), double(C.z)};
  ps.transmittance = double(T);
  ctx.probePeaks = nullptr;
}

template <class L>
struct PixelResult {
  Vec3<L> rgb{L(0)};
  L alpha = L(0);
  L depth = std::numeric_limits<L>::infinity();
  L depthHit = std::numeric_limits<L>::infinity();  ///< Z_hit (§13.1): 1 − T first ≥ kHitAlpha
  std::uint64_t segments = 0;
  std::uint64_t samples = 0;
  std::uint64_t capHits = 0;
  std::uint64_t solverIterations = 0;
  std::uint64_t skippedEmpty = 0;      ///< segments skipped as empty space (§14.4)
  std::uint64_t skippedMonotonic = 0;  ///< peak searches replaced by their first sample
  double errorEstimate = 0.0;          ///< adaptive postclass: Σ of its pieces' error estimates
  std::uint64_t piecesAtMinimum = 0;   ///< adaptive postclass: pieces stopped at min_piece
  L transmittance = L(1);              ///< T at the end (a distributed rank's partial, #22)
  bool hit = false;
  bool terminatedEarly = false;
};

/// Whether marchRay takes marchPostclassPackets where it applies (default on). A switch for
/// the test that holds it to the generic loop bit for bit, and for A/B timing; never a pixel.
inline std::atomic<bool>& fusedPostclass() {
  static std::atomic<bool> on{true};
  return on;
}

/// The packet lane's postclass under packet_math `simd` (#19): marchRay's loop fused for the
/// one mode and TF kind the SIMD classifier serves (Postclass, tag rule `back`, a texture TF,
/// not adaptive, no probe). Per packet of breakpoints b_i … b_{i+w−1} — the same packets
/// BreakpointCache::fillPacket forms — one evalPacket and one classifyTexturePacket, then the
/// segments composited in order, with the same float operations as Postclass::integrate's simd
/// branch and marchRay's compositing, so every pixel is the same bits as through the generic
/// loop (tests/render/packet_math_test.cpp checks it); only the cache and segment bookkeeping
/// per breakpoint is gone. Empty-space skipping and the interrupt poll per
/// kInterruptPollSegments segments as marchRay's.
template <class L, class Tf>
PixelResult<L> marchPostclassPackets(RayContext<L, Tf>& ctx, double tIn, double tOut, double dt, const Vec3<L>& background,
                                     RaySkip* skip) {
  static_assert(std::is_same_v<L, float> && std::is_same_v<Tf, TextureTf>);
  PixelResult<L> px;
  std::int64_t kFirst, kLast;
  latticeRange(tIn, tOut, dt, kFirst, kLast);
  const std::int64_t n = kLast >= kFirst ? kLast - kFirst + 2 : 1;  // segments; breakpoints 0 … n
  px.hit = true;
  const auto tAt = [&](std::int64_t i) { return breakpointT<L>(i, n, tIn, tOut, kFirst, dt); };
  const int width = std::clamp(ctx.packetWidth, 1, kPacketWidth);
  Vec3<L> C(L(0));
  L T = L(1);
  float ts[kPacketWidth], ell[kPacketWidth], alpha[kPacketWidth], rgb[3 * kPacketWidth];
  float u[kPacketWidth][kMaxTfDims];
  bool skipped[kPacketWidth];
  const L ert = L(ctx.options.ert);
  L tPrev = tAt(0);
  // The first breakpoint index k ≥ from with t_k > b (n + 1 when none): t_k never decreases
  // in k, so a guess from k·Δt ≈ b is walked to the exact place.
  const auto firstAbove = [&](double b, std::int64_t from) {
    double guess = std::floor(b / dt) - double(kFirst) + 2.0;
    std::int64_t k = guess < double(from) ? from : guess > double(n) ? n : std::int64_t(guess);
    while (k > from && double(tAt(k - 1)) > b) --k;
    while (k <= n && double(tAt(k)) <= b) ++k;
    return k;
  };
  std::int64_t i0 = 0;
  while (i0 < n) {
    // An empty run (render/skipping.h) is passed over in one step: the segments whose footprint
    // [b_i, b_{i+1}] it holds are exactly those up to the first b_{i+1} past its end (the
    // segment-by-segment test of marchRay, counted, not looped).
    if (skip != nullptr) {
      const L t1 = tAt(i0 + 1);
      if (skip->skips(double(tPrev), double(t1))) {
        // Segments i0 … end − 1; one that starts at the run's end (b_j = b_{j+1} = end, a
        // zero-length segment) is tested against the next run, as marchRay does.
        std::int64_t end = std::min(firstAbove(skip->runB, i0 + 2) - 1, n);
        while (end - 1 > i0 && double(tAt(end - 1)) >= skip->runB) --end;
        const std::int64_t count = end - i0;
        skip->skippedEmpty += std::uint64_t(count);
        px.segments += std::uint64_t(count);
        if ((i0 + count) / kInterruptPollSegments != i0 / kInterruptPollSegments && pollInterrupt()) [[unlikely]]
          break;
        i0 = end;
        tPrev = tAt(i0);
        continue;
      }
    }
    const int count = int(std::min<std::int64_t>(width, n - i0));
    // marchRay polls before each segment i with i ≡ K − 1 (mod K): here once per packet that
    // holds such an i (a packet is shorter than K), so the polls are as many.
    if ((i0 + count) / kInterruptPollSegments != i0 / kInterruptPollSegments && pollInterrupt()) [[unlikely]]
      break;
    // Segment i0 + j = [b_{i0+j}, b_{i0+j+1}], classified at its back breakpoint.
    int live = 0;
    for (int j = 0; j < count; ++j) {
      const L t1 = tAt(i0 + j + 1);
      ts[j] = t1;
      ell[j] = t1 - tPrev;
      skipped[j] = skip != nullptr && skip->skips(double(tPrev), double(t1));
      live += skipped[j] ? 0 : 1;
      tPrev = t1;
    }
    i0 += count;
    if (live == 0) {  // the whole packet in empty runs: nothing evaluated, as marchRay
      skip->skippedEmpty += std::uint64_t(count);
      px.segments += std::uint64_t(count);
      continue;
    }
    ctx.sampler.evalPacket(ctx.origin, ctx.dir, ts, count, u);
    classifyTexturePacket(ctx.tf, ctx.law, ctx.texScale, &u[0][0], ell, count, alpha, rgb);
    for (int j = 0; j < count; ++j) {
      ++px.segments;
      if (skipped[j]) {
        ++skip->skippedEmpty;
        continue;
      }
      ++ctx.samples;
      const L a = alpha[j];
      if (a == L(0)) continue;  // α_seg = 0 is an exact no-op (§1.5)
      const L t1 = ts[j];
      const Vec3<L> color = ctx.shade(t1, u[j], Vec3<L>(rgb[3 * j], rgb[3 * j + 1], rgb[3 * j + 2])) * a;
      if (px.depth == std::numeric_limits<L>::infinity()) px.depth = t1;
      C = C + color * T;
      T = T * (L(1) - a);
      if (px.depthHit == std::numeric_limits<L>::infinity() && L(1) - T >= L(kHitAlpha)) px.depthHit = t1;
      if (T <= ert) {
        px.terminatedEarly = i0 - count + j + 1 != n;
        px.rgb = C + background * T;
        px.alpha = L(1) - T;
        px.transmittance = T;
        px.samples = ctx.samples;
        if (skip != nullptr) px.skippedEmpty = skip->skippedEmpty;
        return px;
      }
    }
  }
  px.rgb = C + background * T;
  px.alpha = L(1) - T;
  px.transmittance = T;
  px.samples = ctx.samples;
  if (skip != nullptr) px.skippedEmpty = skip->skippedEmpty;
  return px;
}

/// The segments [begin, end) of a ray that `owner` owns (#22): those whose front breakpoint
/// t0 = b_i has zLo ≤ o_z + b_i·d_z < zHi, in double. b_i never decreases in i, so z(b_i) is
/// monotone and each bound is one binary search; d_z = 0 gives all or none.
template <class L, class Tf>
void ownedSegments(const RayContext<L, Tf>& ctx, double tIn, double tOut, double dt, std::int64_t kFirst,
                   std::int64_t n, std::int64_t& begin, std::int64_t& end) {
  const SegmentOwner& own = *ctx.owner;
  const double oz = double(ctx.origin.z), dz = double(ctx.dir.z);
  const auto z = [&](std::int64_t i) { return oz + double(breakpointT<L>(i, n, tIn, tOut, kFirst, dt)) * dz; };
  // The first i in [0, n) where pred turns true (pred monotone false → true), else n.
  const auto firstTrue = [&](auto&& pred) {
    std::int64_t lo = 0, hi = n;
    while (lo < hi) {
      const std::int64_t mid = lo + (hi - lo) / 2;
      if (pred(mid)) hi = mid;
      else lo = mid + 1;
    }
    return lo;
  };
  if (dz > 0.0) {
    begin = firstTrue([&](std::int64_t i) { return z(i) >= own.zLo; });
    end = firstTrue([&](std::int64_t i) { return z(i) >= own.zHi; });
  } else if (dz < 0.0) {
    begin = firstTrue([&](std::int64_t i) { return z(i) < own.zHi; });
    end = firstTrue([&](std::int64_t i) { return z(i) < own.zLo; });
  } else {
    const bool mine = oz >= own.zLo && oz < own.zHi;
    begin = 0;
    end = mine ? n : 0;
  }
  end = std::max(begin, end);
}

/// Marches one ray through [t_in, t_out] segment by segment and composites front to back
/// (S3): C ← C + T·C_seg, T ← T·(1 − α_seg); α_seg = 0 is an exact no-op; stops when T ≤ ε_ert
/// and still adds T·B. With `probe` set, every segment is also recorded there (probePixel);
/// recording reads values, it never changes one, so a probe's pixel is the rendered pixel.
/// With `skip` set, a segment whose footprint lies in an empty run (render/skipping.h) is
/// counted and passed over without evaluating anything: it would have been an α = 0 no-op. A
/// probe records it too, marked "empty", with f0 and f1 read for the trace.
template <class ModeT, class L, class Tf>
PixelResult<L> marchRay(RayContext<L, Tf>& ctx, const typename ModeT::Tables& tables, double tIn,
                        double tOut, double dt, const Vec3<L>& background, ProbeResult* probe = nullptr,
                        RaySkip* skip = nullptr) {
  if constexpr (std::is_same_v<ModeT, Postclass> && std::is_same_v<L, float> && std::is_same_v<Tf, TextureTf>) {
    if (ctx.simdClassify && probe == nullptr && ctx.owner == nullptr && !tables.adaptive &&
        fusedPostclass().load(std::memory_order_relaxed))
      return marchPostclassPackets(ctx, tIn, tOut, dt, background, skip);
  }
  PixelResult<L> px;
  std::int64_t kFirst, kLast;
  latticeRange(tIn, tOut, dt, kFirst, kLast);
  const std::int64_t nSegments = kLast >= kFirst ? kLast - kFirst + 2 : 1;
  px.hit = true;

  Vec3<L> C(L(0));
  L T = L(1);
  // Breakpoint values, shared by the segments (and spline stencils, §9) that touch each
  // breakpoint (§1.6); a value is computed only when a mode asks for it.
  BreakpointCache<L, Tf> cache(ctx, tIn, tOut, dt, kFirst, nSegments);
  // A distributed rank (#22) integrates its own run of segments, from T = 1.
  std::int64_t iBegin = 0, iEnd = nSegments;
  if (ctx.owner != nullptr) ownedSegments(ctx, tIn, tOut, dt, kFirst, nSegments, iBegin, iEnd);
  for (std::int64_t i = iBegin; i < iEnd; ++i) {
    // A long ray polls the interrupt flag (#24); once set the film is discarded, so leaving
    // the ray unfinished changes no pixel that is kept.
    if ((i & (kInterruptPollSegments - 1)) == kInterruptPollSegments - 1 && pollInterrupt()) [[unlikely]]
      break;
    Segment<L, Tf> seg(cache, ctx, i);
    const L t1 = seg.t1;
    const bool last = seg.isLast;
    if (skip != nullptr) {
      double lo = double(seg.t0), hi = double(t1);
      if constexpr (requires { ModeT::kUsesStencil; }) {  // the whole 4-point stencil (§14.4)
        if (seg.hasPrev()) lo = double(seg.tm1());
        if (seg.hasNext()) hi = double(seg.t2());
      }
      if (skip->skips(lo, hi)) {
        ++skip->skippedEmpty;
        ++px.segments;
        if (probe != nullptr) [[unlikely]] {  // recorded as skipped; reading f0, f1 changes nothing
          ProbeSegment& skipped = probe->segments.emplace_back();
          recordProbeSegment<ModeT>(skipped, ctx, seg, SegmentResult<L>{}, i, C, T, 0, false, 0);
          skipped.skipped = "empty";
        }
        continue;
      }
    }
    ProbeSegment* ps = nullptr;
    const std::uint64_t samples0 = ctx.samples, caps0 = ctx.capHits, iters0 = ctx.solverIterations,
                        mono0 = ctx.monotonicSkips;
    if (probe != nullptr) [[unlikely]] {
      ps = &probe->segments.emplace_back();
      ctx.probePeaks = &ps->peaks;
    }
    if constexpr (requires { ModeT::kReadsTransmittance; })
      ctx.transmittance = double(T);  // adaptive postclass weighs its tolerance and estimate by it
    const SegmentResult<L> r = ModeT::template integrate<L, Tf>(seg, tables);
    ++px.segments;
    if (r.alpha != L(0)) {  // α_seg = 0 is an exact no-op (§1.5)
      if (px.depth == std::numeric_limits<L>::infinity()) px.depth = r.tShade;
      C = C + r.color * T;
      T = T * (L(1) - r.alpha);
      // Z_hit reads T, it never changes it: the pixel is the same with or without it.
      if (px.depthHit == std::numeric_limits<L>::infinity() && L(1) - T >= L(kHitAlpha)) px.depthHit = r.tShade;
    }
    if (ps != nullptr) [[unlikely]] {
      recordProbeSegment<ModeT>(*ps, ctx, seg, r, i, C, T, ctx.samples - samples0, ctx.capHits != caps0,
                                ctx.solverIterations - iters0);
      if (ctx.monotonicSkips != mono0) ps->skipped = "monotonic";
    }
    if (r.alpha != L(0) && T <= L(ctx.options.ert)) {
      px.terminatedEarly = !last;
      break;
    }
  }
  px.rgb = C + background * T;
  px.alpha = L(1) - T;
  px.transmittance = T;
  px.samples = ctx.samples;
  px.capHits = ctx.capHits;
  px.solverIterations = ctx.solverIterations;
  px.skippedMonotonic = ctx.monotonicSkips;
  px.errorEstimate = ctx.errorEstimate;
  px.piecesAtMinimum = ctx.piecesAtMinimum;
  if (skip != nullptr) px.skippedEmpty = skip->skippedEmpty;
  return px;
}

}  // namespace peakcast
