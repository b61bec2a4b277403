// peakcast — the packet lane's SIMD classification (tf/classify_packet.h). Compiled once per
// ISA by Highway's foreach_target, dispatched like volume/sampler_packet.cpp (so --simd and
// setSimdTarget() pin both).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "tf/classify_packet.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

#include <algorithm>
#include <limits>

#include "tf/classify_packet.h"
#include "volume/sampler_packet.h"

HWY_BEFORE_NAMESPACE();
namespace peakcast {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Every transcendental call below gets a benign argument in the lanes whose result a select
// replaces (x ≥ 1, b = 0, …), so no lane ever evaluates outside Highway's documented range.

/// −expm1(−y) for y ≥ 0 (y = +∞ allowed): 1 − e^{−y}. Below −88, expm1 is −1 in float, so the
/// argument is held there (Highway's range starts at −104).
template <class DF, class VF>
HWY_INLINE VF OneMinusExpNeg(DF df, VF y) {
  return hn::Neg(hn::Expm1(df, hn::Max(hn::Neg(y), hn::Set(df, -88.0f))));
}

/// pow(b, e) for b ∈ [0, 1], e > 0 finite: e^{e·ln b}; 0 at b = 0 and 1 at b = 1, as powf.
template <class DF, class VF>
HWY_INLINE VF PowUnit(DF df, VF b, VF e) {
  const VF one = hn::Set(df, 1.0f);
  const auto zero = hn::Eq(b, hn::Zero(df));
  const VF safe = hn::IfThenElse(zero, one, b);
  const VF r = hn::Exp(df, hn::Max(hn::Mul(e, hn::Log(df, safe)), hn::Set(df, -104.0f)));
  return hn::IfThenZeroElse(zero, hn::IfThenElse(hn::Eq(b, one), one, r));
}

/// OpacityLaw::alpha<float>(κ, ℓ, texScale), operation for operation, with the vector
/// transcendentals: the early-outs (ℓ = 0 or κ = 0 → 0; native κ = ∞ → 1) are selects.
template <class DF, class VF>
HWY_INLINE VF LawAlpha(DF df, const OpacityLaw& law, VF kappa, VF ell, float texScale) {
  const VF zeroV = hn::Zero(df), one = hn::Set(df, 1.0f);
  const auto none = hn::Or(hn::Eq(ell, zeroV), hn::Eq(kappa, zeroV));
  const auto inf = hn::Eq(kappa, hn::Set(df, std::numeric_limits<float>::infinity()));
  VF v;
  if (law.kind == OpacityLawKind::kNative) {
    const VF ratio = hn::Div(ell, hn::Set(df, float(law.dtRef)));
    switch (law.correction) {
      case OpacityCorrection::kExact:
        v = OneMinusExpNeg(df, hn::IfThenZeroElse(inf, hn::Mul(kappa, ratio)));
        break;
      case OpacityCorrection::kPow:
        v = hn::Sub(one, PowUnit(df, hn::Sub(one, OneMinusExpNeg(df, hn::IfThenZeroElse(inf, kappa))), ratio));
        break;
      case OpacityCorrection::kNone:
      default:
        v = OneMinusExpNeg(df, hn::IfThenZeroElse(inf, kappa));
        break;
    }
    return hn::IfThenZeroElse(none, hn::IfThenElse(inf, one, v));
  }
  const VF a = hn::IfThenElse(inf, one, OneMinusExpNeg(df, hn::IfThenZeroElse(inf, kappa)));
  const VF ellPos = hn::IfThenElse(none, one, ell);  // e > 0 for PowUnit in the lanes kept
  switch (law.kind) {
    case OpacityLawKind::kVtk: {
      const VF p = hn::Sub(one, PowUnit(df, hn::Sub(one, a), hn::Div(ellPos, hn::Set(df, float(law.unitDistance)))));
      v = hn::IfThenElse(hn::Gt(a, hn::Set(df, 1e-4f)), p, a);
      break;
    }
    case OpacityLawKind::kOspray:
      v = OneMinusExpNeg(df, hn::Mul(hn::Mul(a, ell), hn::Set(df, float(law.densityScale))));
      break;
    case OpacityLawKind::kVoreen:
    case OpacityLawKind::kInviwo: {
      const float base = law.kind == OpacityLawKind::kVoreen ? 200.0f : 150.0f;
      const VF e = hn::Mul(hn::Mul(hn::Set(df, base), ellPos), hn::Set(df, texScale));
      v = hn::Sub(one, PowUnit(df, hn::Sub(one, a), e));
      break;
    }
    default:
      v = zeroV;
      break;
  }
  return hn::IfThenZeroElse(none, v);
}

using DF = hn::CappedTag<float, kPacketWidth>;
using VF = hn::Vec<DF>;

/// Lane j of src[(j0 + j)·step], lanes past `active` repeating the last one (they compute on
/// valid inputs and are stored nowhere).
HWY_INLINE VF LoadRepeat(DF df, const float* HWY_RESTRICT src, std::size_t step, int j0, int active, float* buf) {
  const int lanes = int(hn::Lanes(df));
  for (int j = 0; j < lanes; ++j) buf[j] = src[std::size_t(j0 + std::min(j, active - 1)) * step];
  return hn::Load(df, buf);
}

/// The first `active` lanes of v into out[(j0 + j)·step].
HWY_INLINE void StoreActive(DF df, VF v, float* HWY_RESTRICT out, std::size_t step, int j0, int active, float* buf) {
  hn::Store(v, df, buf);
  for (int j = 0; j < active; ++j) out[std::size_t(j0 + j) * step] = buf[j];
}

/// kappaFromAlpha: opacity → −log1p(−x) (x ≥ 1 → ∞), extinction → x.
HWY_INLINE VF KappaFromStored(DF df, VF x, AlphaMeaning meaning) {
  if (meaning != AlphaMeaning::kOpacity) return x;
  const auto opaque = hn::Ge(x, hn::Set(df, 1.0f));
  return hn::IfThenElse(opaque, hn::Set(df, std::numeric_limits<float>::infinity()),
                        hn::Neg(hn::Log1p(df, hn::Neg(hn::IfThenZeroElse(opaque, x)))));
}

/// The colour a classification returns: c = acc_c / x where x > 0, else 0, into rgbOut.
HWY_INLINE void StoreColor(DF df, const VF* acc, VF x, float* HWY_RESTRICT rgbOut, int j0, int active, float* buf) {
  const auto lit = hn::Gt(x, hn::Zero(df));
  const VF xs = hn::IfThenElse(lit, x, hn::Set(df, 1.0f));
  for (int c = 0; c < 3; ++c) StoreActive(df, hn::IfThenElseZero(lit, hn::Div(acc[c], xs)), rgbOut + c, 3, j0, active, buf);
}

/// evalTf<float>(TextureTf)'s lookup (tf/tf_eval.h), in its order, for the samples j0 … j0 +
/// lanes − 1: the premultiplied RGBA sums acc[0..3] (acc[3] is the stored alpha x).
HWY_INLINE void TextureLookup(DF df, const TextureTf& tf, const float* HWY_RESTRICT u, int j0, int active, float* buf,
                              VF* acc) {
  const hn::RebindToSigned<DF> di;
  using VI = hn::Vec<decltype(di)>;
  const int M = tf.dims;
  const float* texels = tf.texels.data();
  const std::int32_t stride[3] = {1, tf.res[0], tf.res[0] * tf.res[1]};
  for (int c = 0; c < 4; ++c) acc[c] = hn::Zero(df);
  auto addTexel = [&](VI idx, VF weight, bool weighted) {
    const VI at = hn::ShiftLeft<2>(idx);
    for (int c = 0; c < 4; ++c) {
      const VF t = hn::GatherIndex(df, texels + c, at);
      acc[c] = weighted ? hn::Add(acc[c], hn::Mul(weight, t)) : t;
    }
  };
  if (tf.filter == TfFilter::kNearest) {
    VI idx = hn::Zero(di);
    for (int m = 0; m < M; ++m) {
      const VF um = LoadRepeat(df, u + m, kMaxTfDims, j0, active, buf);
      const VI i = hn::Min(hn::ConvertTo(di, hn::Floor(hn::Mul(um, hn::Set(df, float(tf.res[m]))))),
                           hn::Set(di, tf.res[m] - 1));
      idx = hn::Add(idx, hn::Mul(hn::Max(i, hn::Zero(di)), hn::Set(di, stride[m])));
    }
    addTexel(idx, hn::Zero(df), false);
    return;
  }
  VI i0[3], i1[3];
  VF w[3];
  for (int m = 0; m < M; ++m) {
    const int W = tf.res[m];
    const VF um = LoadRepeat(df, u + m, kMaxTfDims, j0, active, buf);
    const VF g = hn::Sub(hn::Mul(um, hn::Set(df, float(W))), hn::Set(df, 0.5f));
    const VF gf = hn::Floor(g);
    const VI i = hn::ConvertTo(di, gf);
    w[m] = hn::Sub(g, gf);
    const VI lo = hn::Zero(di), hi = hn::Set(di, W - 1);
    i0[m] = hn::Min(hn::Max(i, lo), hi);
    i1[m] = hn::Min(hn::Max(hn::Add(i, hn::Set(di, 1)), lo), hi);
  }
  const int corners = 1 << M;
  for (int k = 0; k < corners; ++k) {
    VF weight = hn::Set(df, 1.0f);
    VI idx = hn::Zero(di);
    for (int m = 0; m < M; ++m) {
      const bool hiCorner = (k >> m) & 1;
      weight = hn::Mul(weight, hiCorner ? w[m] : hn::Sub(hn::Set(df, 1.0f), w[m]));
      idx = hn::Add(idx, hn::Mul(hiCorner ? i1[m] : i0[m], hn::Set(di, stride[m])));
    }
    addTexel(idx, weight, true);
  }
}

/// The segment length at which a law's correction is the identity on a stored opacity x
/// (α = x in exact arithmetic): native exact/pow at ℓ = dt_ref (α = 1 − (1 − x)^{ℓ/dt_ref}),
/// native `none` at any ℓ > 0, VTK at ℓ = unit distance (α = 1 − (1 − x)^{ℓ/d} for x > 10⁻⁴,
/// else x). 0 when there is none (OSPRay, Voreen, Inviwo scale by texScale or density), −1
/// for any ℓ > 0.
float identityLength(const OpacityLaw& law) {
  if (law.kind == OpacityLawKind::kNative)
    return law.correction == OpacityCorrection::kNone ? -1.0f : float(law.dtRef);
  if (law.kind == OpacityLawKind::kVtk) return float(law.unitDistance);
  return 0.0f;
}

void ClassifyTexturePacket(const TextureTf& tf, const OpacityLaw& law, float texScale, const float* HWY_RESTRICT u,
                           const float* HWY_RESTRICT ell, int n, float* HWY_RESTRICT alphaOut,
                           float* HWY_RESTRICT rgbOut) {
  const DF df;
  const int lanes = int(hn::Lanes(df));
  HWY_ALIGN float buf[kPacketWidth];
  // packet_math simd (#19): where the correction is the identity (every interior segment when
  // Δt = dt_ref, the common case), α = x without the log1p/expm1 round trip — within a few
  // float ulps of it, inside the lane's stated tolerance (tests/render/packet_math_test.cpp).
  const float unitEll = tf.alpha == AlphaMeaning::kOpacity ? identityLength(law) : 0.0f;
  for (int j0 = 0; j0 < n; j0 += lanes) {
    const int active = std::min(lanes, n - j0);
    VF acc[4];
    TextureLookup(df, tf, u, j0, active, buf, acc);
    const VF ellV = LoadRepeat(df, ell, 1, j0, active, buf);
    // Per lane, so a breakpoint's α never depends on which packet it was classified in (the
    // packets shift with skipping, I7): identity lanes take x (ℓ = 0, no segment, 0; x ≥ 1
    // opaque, 1), the others the law; the law is evaluated only when some lane needs it.
    const auto zeroEll = hn::Eq(ellV, hn::Zero(df));
    const auto identity = unitEll == 0.0f ? hn::FirstN(df, 0)
                          : unitEll < 0.0f ? hn::Not(zeroEll)
                                           : hn::Eq(ellV, hn::Set(df, unitEll));
    const VF x = hn::IfThenZeroElse(zeroEll, hn::Min(acc[3], hn::Set(df, 1.0f)));
    if (hn::AllTrue(df, hn::Or(identity, zeroEll))) {
      StoreActive(df, x, alphaOut, 1, j0, active, buf);
    } else if (unitEll > 0.0f && law.correction != OpacityCorrection::kNone) {
      // Off the unit length the same algebra: a = 1 − e^{−κ} = x with κ = −log1p(−x), so
      // native exact and pow and vtk all are α = 1 − (1 − x)^r = −expm1(r·log1p(−x)), r = ℓ/dt_ref
      // (native) or ℓ/d (vtk; x ≤ 10⁻⁴ keeps α = x): two transcendentals instead of up to four.
      const VF one = hn::Set(df, 1.0f);
      const auto opaque = hn::Ge(acc[3], one);
      const VF r = hn::Div(ellV, hn::Set(df, unitEll));
      const VF logT = hn::Log1p(df, hn::Neg(hn::IfThenZeroElse(opaque, acc[3])));  // ln(1 − x) ≤ 0
      VF a = hn::Neg(hn::Expm1(df, hn::Max(hn::Mul(r, logT), hn::Set(df, -88.0f))));
      a = hn::IfThenElse(opaque, one, a);
      if (law.kind == OpacityLawKind::kVtk) a = hn::IfThenElse(hn::Gt(acc[3], hn::Set(df, 1e-4f)), a, x);
      StoreActive(df, hn::IfThenElse(identity, x, hn::IfThenZeroElse(hn::Or(zeroEll, hn::Eq(acc[3], hn::Zero(df))), a)),
                  alphaOut, 1, j0, active, buf);
    } else {
      const VF kappa = KappaFromStored(df, acc[3], tf.alpha);
      StoreActive(df, hn::IfThenElse(identity, x, LawAlpha(df, law, kappa, ellV, texScale)), alphaOut, 1, j0, active,
                  buf);
    }
    StoreColor(df, acc, acc[3], rgbOut, j0, active, buf);
  }
}

/// The lookup of ClassifyTexturePacket alone (evalTf<float>(TextureTf)'s, in its order, so
/// bit-identical to it): the stored alpha x and the non-premultiplied colour of each sample.
void LookupTexturePacket(const TextureTf& tf, const float* HWY_RESTRICT u, int n, float* HWY_RESTRICT xOut,
                         float* HWY_RESTRICT rgbOut) {
  const DF df;
  const int lanes = int(hn::Lanes(df));
  HWY_ALIGN float buf[kPacketWidth];
  for (int j0 = 0; j0 < n; j0 += lanes) {
    const int active = std::min(lanes, n - j0);
    VF acc[4];
    TextureLookup(df, tf, u, j0, active, buf, acc);
    StoreActive(df, acc[3], xOut, 1, j0, active, buf);
    StoreColor(df, acc, acc[3], rgbOut, j0, active, buf);
  }
}

/// h·exp(−q) with Highway's Exp, the argument held at ≥ −104 (Highway's range; below it the
/// value is 0 in float anyway).
HWY_INLINE VF Gauss(DF df, double height, VF minusQ) {
  return hn::Mul(hn::Set(df, float(height)), hn::Exp(df, hn::Max(minusQ, hn::Set(df, -104.0f))));
}

/// evalTf<float>(LobesTf) with Highway's Exp (≤ a few ulp from libm's): κ and the colour of
/// each sample, for the packet lane's peak search under packet_math `simd`. `max` keeps the
/// colour of the first lobe attaining the maximum (strict '>'), `sum` weights colours by x.
void LobesKappaPacket(const LobesTf& tf, const float* HWY_RESTRICT u, int n, float* HWY_RESTRICT kappaOut,
                      float* HWY_RESTRICT rgbOut) {
  const DF df;
  const int lanes = int(hn::Lanes(df));
  HWY_ALIGN float buf[kPacketWidth];
  for (int j0 = 0; j0 < n; j0 += lanes) {
    const int active = std::min(lanes, n - j0);
    VF um[kMaxTfDims];
    for (int m = 0; m < tf.dims; ++m) um[m] = LoadRepeat(df, u + m, kMaxTfDims, j0, active, buf);
    VF best = hn::Zero(df), color[3] = {hn::Zero(df), hn::Zero(df), hn::Zero(df)};
    for (const GaussianLobe& lobe : tf.lobes) {
      VF q = hn::Zero(df);
      for (int m = 0; m < tf.dims; ++m) {
        const VF z = hn::Div(hn::Sub(um[m], hn::Set(df, float(lobe.mean[m]))), hn::Set(df, float(lobe.sigma[m])));
        q = hn::Add(q, hn::Mul(z, z));
      }
      const VF x = Gauss(df, lobe.height, hn::Mul(hn::Set(df, -0.5f), q));
      const float c[3] = {float(lobe.color.x), float(lobe.color.y), float(lobe.color.z)};
      if (tf.combine == LobeCombine::kMax) {
        const auto wins = hn::Gt(x, best);
        best = hn::IfThenElse(wins, x, best);
        for (int k = 0; k < 3; ++k) color[k] = hn::IfThenElse(wins, hn::Set(df, c[k]), color[k]);
      } else {
        best = hn::Add(best, x);
        for (int k = 0; k < 3; ++k) color[k] = hn::Add(color[k], hn::Mul(hn::Set(df, c[k]), x));
      }
    }
    if (tf.combine == LobeCombine::kSum) {
      const auto lit = hn::Gt(best, hn::Zero(df));
      const VF inv = hn::Div(hn::Set(df, 1.0f), hn::IfThenElse(lit, best, hn::Set(df, 1.0f)));
      for (int k = 0; k < 3; ++k) color[k] = hn::IfThenElseZero(lit, hn::Mul(color[k], inv));
    }
    StoreActive(df, KappaFromStored(df, best, tf.alpha), kappaOut, 1, j0, active, buf);
    for (int k = 0; k < 3; ++k) StoreActive(df, color[k], rgbOut + k, 3, j0, active, buf);
  }
}

/// evalTf<float>(SupGaussianTf) with Highway's Exp: ρ = max_m h·exp(−k (u_m − μ_m)²), the
/// colour of the first axis attaining it; κ by the alpha meaning, as LobesKappaPacket.
void SupGaussianKappaPacket(const SupGaussianTf& tf, const float* HWY_RESTRICT u, int n, float* HWY_RESTRICT kappaOut,
                            float* HWY_RESTRICT rgbOut) {
  const DF df;
  const int lanes = int(hn::Lanes(df));
  HWY_ALIGN float buf[kPacketWidth];
  for (int j0 = 0; j0 < n; j0 += lanes) {
    const int active = std::min(lanes, n - j0);
    VF best = hn::Zero(df), color[3] = {hn::Zero(df), hn::Zero(df), hn::Zero(df)};
    for (int m = 0; m < tf.dims; ++m) {
      const VF d = hn::Sub(LoadRepeat(df, u + m, kMaxTfDims, j0, active, buf), hn::Set(df, float(tf.centres[m])));
      const VF x = Gauss(df, tf.height, hn::Mul(hn::Mul(hn::Set(df, float(-tf.k)), d), d));
      const float c[3] = {float(tf.colors[m].x), float(tf.colors[m].y), float(tf.colors[m].z)};
      const auto wins = m == 0 ? hn::Eq(x, x) : hn::Gt(x, best);  // axis 0 always sets it
      best = hn::IfThenElse(wins, x, best);
      for (int k = 0; k < 3; ++k) color[k] = hn::IfThenElse(wins, hn::Set(df, c[k]), color[k]);
    }
    StoreActive(df, KappaFromStored(df, best, tf.alpha), kappaOut, 1, j0, active, buf);
    for (int k = 0; k < 3; ++k) StoreActive(df, color[k], rgbOut + k, 3, j0, active, buf);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace peakcast
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace peakcast {

HWY_EXPORT(ClassifyTexturePacket);
HWY_EXPORT(LookupTexturePacket);
HWY_EXPORT(LobesKappaPacket);
HWY_EXPORT(SupGaussianKappaPacket);

bool packetClassifiable(const TextureTf& tf) {
  return tf.dims >= 1 && tf.dims <= 3 && !tf.texels.empty() &&
         tf.texels.size() <= std::size_t(std::numeric_limits<std::int32_t>::max()) - 4;
}

void classifyTexturePacket(const TextureTf& tf, const OpacityLaw& law, float texScale, const float* u,
                           const float* ell, int n, float* alpha, float* rgb) {
  HWY_DYNAMIC_DISPATCH(ClassifyTexturePacket)(tf, law, texScale, u, ell, n, alpha, rgb);
}

void lookupTexturePacket(const TextureTf& tf, const float* u, int n, float* x, float* rgb) {
  HWY_DYNAMIC_DISPATCH(LookupTexturePacket)(tf, u, n, x, rgb);
}

void lobesKappaPacket(const LobesTf& tf, const float* u, int n, float* kappa, float* rgb) {
  HWY_DYNAMIC_DISPATCH(LobesKappaPacket)(tf, u, n, kappa, rgb);
}

void supGaussianKappaPacket(const SupGaussianTf& tf, const float* u, int n, float* kappa, float* rgb) {
  HWY_DYNAMIC_DISPATCH(SupGaussianKappaPacket)(tf, u, n, kappa, rgb);
}

}  // namespace peakcast
#endif  // HWY_ONCE
