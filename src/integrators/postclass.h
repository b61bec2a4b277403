// peakcast — `postclass`: postclassified Riemann sum with opacity correction
// (docs/algorithms.md §2, S4).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>
#include <vector>

#include <glm/geometric.hpp>
#include <type_traits>

#include "integrators/mode_facts.h"
#include "core/opacity.h"
#include "integrators/segment.h"
#include "peakcast/scene.h"
#include "peakcast/volume.h"
#include "peakcast/status.h"

namespace peakcast {

struct Postclass {
  /// Classifies on the fly; the tables hold only what adaptive postclass (render.postclass,
  /// §13 `gt`) needs: its tolerance per unit length and the grid planes it splits at.
  struct Tables {
    bool adaptive = false;
    double tolPerLength = 0.0;  ///< ε / D, D the box diagonal plus one voxel (≥ any ray's length)
    double minPiece = 0.0;
    bool grid = false;          ///< a grid channel: split at the planes of its nodes
    glm::dvec3 origin{0.0}, spacing{1.0};
  };
  template <class Scene, class Tf>
  static Expected<Tables> buildTables(const Scene& scene, const Tf&) {
    Tables t;
    const PostclassOptions& o = scene.render.postclass;
    if (!o.adaptive()) return t;
    const Volume& v = *scene.volume;
    t.adaptive = true;
    const glm::dvec3 lo = v.boxLo(scene.render.volumeBox), hi = v.boxHi(scene.render.volumeBox);
    t.tolPerLength = o.adaptiveTolerance / (glm::length(hi - lo) + glm::length(v.spacing));
    t.minPiece = o.minPiece ? *o.minPiece : scene.dtRef() * 0x1p-30;
    for (const Channel& c : v.channels) t.grid = t.grid || c.kind == FieldKind::kGrid;
    t.origin = v.origin;
    t.spacing = v.spacing;
    return t;
  }
  static constexpr std::string_view kName = "postclass";
  static constexpr std::string_view kGlsl = "postclass.glsl";
  /// a at points of the segment: empty space only (§14.4).
  static SkipPolicy skipPolicy(const Scene&) { return SkipPolicy::emptyOnly(); }
  /// With tag rule `back` it classifies exactly the breakpoints, so the packet lane can
  /// classify them a packet at a time (packet_math `simd`, tf/classify_packet.h).
  static constexpr bool kClassifiesBreakpoints = true;
  /// Adaptive postclass reads the ray's transmittance before each segment (RayContext).
  static constexpr bool kReadsTransmittance = true;


  /// (S4): tag point t* = t1 (`back`, first order) or (t0 + t1)/2 (`mid`, second order);
  /// α_seg = corr(a(f(R(t*))), ℓ), C_seg = α_seg·c, shaded at R(t*). With `back` the sample is
  /// the segment's back breakpoint, shared with the next segment's front.
  template <class L, class Tf>
  static SegmentResult<L> integrate(Segment<L, Tf>& seg, const Tables& tables) {
    if constexpr (std::is_same_v<L, double>) {
      if (tables.adaptive) return integrateAdaptive(seg, tables);
    }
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

 private:
  /// A composited piece of a segment and its error estimate: colour and opacity separately,
  /// so that composition can carry them (|δ(C_P + (1 − α_P)C_Q)| ≤ δC_P + δα_P·max C_Q + δC_Q).
  struct Piece {
    double alpha = 0.0;
    Vec3<double> color{0.0};
    double tShade = std::numeric_limits<double>::infinity();
    double errColor = 0.0, errAlpha = 0.0;
  };
  /// One point of the integrand: κ (optical depth per dt_ref) and the shaded colour.
  struct Point {
    double t = 0.0, kappa = 0.0;
    Vec3<double> color{0.0};
  };
  static Piece over(const Piece& p, const Piece& q) {
    Piece r;
    r.alpha = p.alpha + (1.0 - p.alpha) * q.alpha;  // C4: no 1 − Π(1 − α)
    r.color = p.color + q.color * (1.0 - p.alpha);
    r.tShade = p.alpha != 0.0 ? p.tShade : q.tShade;
    r.errColor = p.errColor + p.errAlpha * std::max({q.color.x, q.color.y, q.color.z}) + q.errColor;
    r.errAlpha = p.errAlpha + q.errAlpha;
    return r;
  }
  template <class Tf>
  static Point at(RayContext<double, Tf>& ctx, double t) {
    double u[kMaxTfDims];
    ctx.point(t, u);
    const TfSample<double> s = ctx.classify(u);
    Point p;
    p.t = t;
    p.kappa = s.kappa;
    if (s.kappa > 0.0) p.color = ctx.shade(t, u, s.color);
    return p;
  }
  /// Simpson's rule for the emission–absorption integral on [a, b] from its ends and midpoint
  /// (4th order where the integrand is smooth): optical depth ∫κ/dt_ref by Simpson,
  /// T(a, m) from the quadratic through the three κ, C = ∫ κ c T(a, t) dt / dt_ref by Simpson.
  /// An infinite κ makes the piece opaque at once (α = 1, colour of the first opaque point).
  static Piece simpson(const Point& a, const Point& m, const Point& b, double dtRef) {
    Piece p;
    const double h = b.t - a.t;
    if (!(std::isfinite(a.kappa) && std::isfinite(m.kappa) && std::isfinite(b.kappa))) {
      const Point& o = std::isinf(a.kappa) ? a : (std::isinf(m.kappa) ? m : b);
      p.alpha = 1.0;
      p.color = o.color;
      p.tShade = o.t;
      return p;
    }
    if (a.kappa == 0.0 && m.kappa == 0.0 && b.kappa == 0.0) return p;  // an exact no-op
    const double depthAm = h / 24.0 * (5.0 * a.kappa + 8.0 * m.kappa - b.kappa) / dtRef;
    const double depthAb = h / 6.0 * (a.kappa + 4.0 * m.kappa + b.kappa) / dtRef;
    const double Tm = std::exp(-std::max(0.0, depthAm)), Tb = std::exp(-depthAb);
    p.alpha = -std::expm1(-depthAb);
    p.color = (a.color * a.kappa + m.color * (4.0 * m.kappa * Tm) + b.color * (b.kappa * Tb)) * (h / 6.0 / dtRef);
    p.tShade = a.kappa > 0.0 ? a.t : (m.kappa > 0.0 ? m.t : b.t);
    return p;
  }
  /// Halves [a, b] until its halves agree with `whole` to ε·ℓ/(D T) (max over RGBA, counted for
  /// colour and opacity both) or a half would be shorter than min_piece. Each level adds the
  /// two quarter points; the ends and midpoint are shared with the level above.
  template <class Tf>
  static Piece refine(RayContext<double, Tf>& ctx, const Tables& tb, double tolPerLength, const Point& a,
                      const Point& m, const Point& b, const Piece& whole) {
    const double dtRef = double(ctx.dtRef);
    const Point q1 = at(ctx, 0.5 * (a.t + m.t)), q3 = at(ctx, 0.5 * (m.t + b.t));
    const Piece left = simpson(a, q1, m, dtRef), right = simpson(m, q3, b, dtRef);
    Piece halves = over(left, right);
    double d = std::abs(halves.alpha - whole.alpha);
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(halves.color[c] - whole.color[c]));
    const double ell = b.t - a.t;
    const bool atMinimum = 0.5 * ell < tb.minPiece;
    if (2.0 * d <= tolPerLength * ell || atMinimum) {
      if (atMinimum && 2.0 * d > tolPerLength * ell) ++ctx.piecesAtMinimum;
      halves.errColor = d;  // the halves' error, for convergence of order ≥ 1
      halves.errAlpha = d;
      return halves;
    }
    return over(refine(ctx, tb, tolPerLength, a, q1, m, left), refine(ctx, tb, tolPerLength, m, q3, b, right));
  }
  /// Adaptive postclass on one lattice segment: split at the grid planes inside (t0, t1),
  /// each piece refined by refine(); the segment's estimate goes to the ray's sum.
  template <class Tf>
  static SegmentResult<double> integrateAdaptive(Segment<double, Tf>& seg, const Tables& tb) {
    auto& ctx = seg.ctx();
    thread_local std::vector<double> cuts;  // the piece ends: t0, the planes crossed, t1
    cuts.assign(1, seg.t0);
    if (tb.grid) {
      for (int a = 0; a < 3; ++a) {
        const double d = ctx.dir[a];
        if (d == 0.0) continue;
        const double x0 = ctx.origin[a] + d * seg.t0, x1 = ctx.origin[a] + d * seg.t1;
        const double k0 = std::ceil((std::min(x0, x1) - tb.origin[a]) / tb.spacing[a]);
        const double k1 = std::floor((std::max(x0, x1) - tb.origin[a]) / tb.spacing[a]);
        for (double k = k0; k <= k1; ++k) {
          const double t = (tb.origin[a] + k * tb.spacing[a] - ctx.origin[a]) / d;
          if (t > seg.t0 && t < seg.t1) cuts.push_back(t);
        }
      }
      std::sort(cuts.begin() + 1, cuts.end());
    }
    cuts.push_back(seg.t1);
    // The pixel sees this segment's error times T before it (Σ T_i·ε ℓ_i/(D T_i) ≤ ε): the
    // tolerance widens by 1/T, and an opaque ray (T = 0) takes the unrefined rule.
    const double T = ctx.transmittance;
    const double tolPerLength = T > 0.0 ? tb.tolPerLength / T : std::numeric_limits<double>::infinity();
    Piece acc;
    bool first = true;
    Point a = at(ctx, cuts[0]);
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      if (!(cuts[i + 1] > cuts[i])) continue;
      const Point m = at(ctx, 0.5 * (cuts[i] + cuts[i + 1])), b = at(ctx, cuts[i + 1]);
      const Piece p = refine(ctx, tb, tolPerLength, a, m, b, simpson(a, m, b, double(ctx.dtRef)));
      acc = first ? p : over(acc, p);
      first = false;
      a = b;
    }
    ctx.errorEstimate += T * (acc.errColor + acc.errAlpha);
    SegmentResult<double> r;
    r.alpha = acc.alpha;
    r.color = acc.color;
    r.tShade = acc.alpha != 0.0 ? acc.tShade : 0.0;
    return r;
  }
};

}  // namespace peakcast
