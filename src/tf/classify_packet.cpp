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

void ClassifyTexturePacket(const TextureTf& tf, const OpacityLaw& law, float texScale, const float* HWY_RESTRICT u,
                           const float* HWY_RESTRICT ell, int n, float* HWY_RESTRICT alphaOut,
                           float* HWY_RESTRICT rgbOut) {
  const hn::CappedTag<float, kPacketWidth> df;
  const hn::RebindToSigned<decltype(df)> di;
  using VF = hn::Vec<decltype(df)>;
  using VI = hn::Vec<decltype(di)>;
  const int lanes = int(hn::Lanes(df));
  const int M = tf.dims;
  const float* texels = tf.texels.data();
  const std::int32_t stride[3] = {1, tf.res[0], tf.res[0] * tf.res[1]};
  HWY_ALIGN float buf[kPacketWidth];
  for (int j0 = 0; j0 < n; j0 += lanes) {
    const int active = std::min(lanes, n - j0);
    // Lanes past n repeat the last breakpoint: they read valid texels and are stored nowhere.
    auto load = [&](const float* src, int step) {
      for (int j = 0; j < lanes; ++j) buf[j] = src[std::size_t(j0 + std::min(j, active - 1)) * step];
      return hn::Load(df, buf);
    };
    VF acc[4] = {hn::Zero(df), hn::Zero(df), hn::Zero(df), hn::Zero(df)};
    auto addTexel = [&](VI idx, VF weight, bool weighted) {
      const VI at = hn::ShiftLeft<2>(idx);
      for (int c = 0; c < 4; ++c) {
        const VF t = hn::GatherIndex(df, texels + c, at);
        acc[c] = weighted ? hn::Add(acc[c], hn::Mul(weight, t)) : t;
      }
    };
    // evalTf<float>(TextureTf) (tf/tf_eval.h), in its order.
    if (tf.filter == TfFilter::kNearest) {
      VI idx = hn::Zero(di);
      for (int m = 0; m < M; ++m) {
        const VF um = load(u + m, kMaxTfDims);
        const VI i = hn::Min(hn::ConvertTo(di, hn::Floor(hn::Mul(um, hn::Set(df, float(tf.res[m]))))),
                             hn::Set(di, tf.res[m] - 1));
        idx = hn::Add(idx, hn::Mul(hn::Max(i, hn::Zero(di)), hn::Set(di, stride[m])));
      }
      addTexel(idx, hn::Zero(df), false);
    } else {
      VI i0[3], i1[3];
      VF w[3];
      for (int m = 0; m < M; ++m) {
        const int W = tf.res[m];
        const VF um = load(u + m, kMaxTfDims);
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
    const VF x = acc[3], zeroV = hn::Zero(df), one = hn::Set(df, 1.0f);
    // kappaFromAlpha: opacity → −log1p(−x) (x ≥ 1 → ∞), extinction → x.
    VF kappa = x;
    if (tf.alpha == AlphaMeaning::kOpacity) {
      const auto opaque = hn::Ge(x, one);
      kappa = hn::IfThenElse(opaque, hn::Set(df, std::numeric_limits<float>::infinity()),
                             hn::Neg(hn::Log1p(df, hn::Neg(hn::IfThenZeroElse(opaque, x)))));
    }
    const VF alpha = LawAlpha(df, law, kappa, load(ell, 1), texScale);
    hn::Store(alpha, df, buf);
    for (int j = 0; j < active; ++j) alphaOut[j0 + j] = buf[j];
    const auto lit = hn::Gt(x, zeroV);
    const VF xs = hn::IfThenElse(lit, x, one);
    for (int c = 0; c < 3; ++c) {
      hn::Store(hn::IfThenElseZero(lit, hn::Div(acc[c], xs)), df, buf);
      for (int j = 0; j < active; ++j) rgbOut[3 * (j0 + j) + c] = buf[j];
    }
  }
}

/// The lookup of ClassifyTexturePacket alone (evalTf<float>(TextureTf)'s, in its order, so
/// bit-identical to it): the stored alpha x and the non-premultiplied colour of each sample.
void LookupTexturePacket(const TextureTf& tf, const float* HWY_RESTRICT u, int n, float* HWY_RESTRICT xOut,
                         float* HWY_RESTRICT rgbOut) {
  const hn::CappedTag<float, kPacketWidth> df;
  const hn::RebindToSigned<decltype(df)> di;
  using VF = hn::Vec<decltype(df)>;
  using VI = hn::Vec<decltype(di)>;
  const int lanes = int(hn::Lanes(df));
  const int M = tf.dims;
  const float* texels = tf.texels.data();
  const std::int32_t stride[3] = {1, tf.res[0], tf.res[0] * tf.res[1]};
  HWY_ALIGN float buf[kPacketWidth];
  for (int j0 = 0; j0 < n; j0 += lanes) {
    const int active = std::min(lanes, n - j0);
    auto load = [&](const float* src, int step) {
      for (int j = 0; j < lanes; ++j) buf[j] = src[std::size_t(j0 + std::min(j, active - 1)) * step];
      return hn::Load(df, buf);
    };
    VF acc[4] = {hn::Zero(df), hn::Zero(df), hn::Zero(df), hn::Zero(df)};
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
        const VF um = load(u + m, kMaxTfDims);
        const VI i = hn::Min(hn::ConvertTo(di, hn::Floor(hn::Mul(um, hn::Set(df, float(tf.res[m]))))),
                             hn::Set(di, tf.res[m] - 1));
        idx = hn::Add(idx, hn::Mul(hn::Max(i, hn::Zero(di)), hn::Set(di, stride[m])));
      }
      addTexel(idx, hn::Zero(df), false);
    } else {
      VI i0[3], i1[3];
      VF w[3];
      for (int m = 0; m < M; ++m) {
        const int W = tf.res[m];
        const VF um = load(u + m, kMaxTfDims);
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
    const VF x = acc[3], zeroV = hn::Zero(df), one = hn::Set(df, 1.0f);
    hn::Store(x, df, buf);
    for (int j = 0; j < active; ++j) xOut[j0 + j] = buf[j];
    const auto lit = hn::Gt(x, zeroV);
    const VF xs = hn::IfThenElse(lit, x, one);
    for (int c = 0; c < 3; ++c) {
      hn::Store(hn::IfThenElseZero(lit, hn::Div(acc[c], xs)), df, buf);
      for (int j = 0; j < active; ++j) rgbOut[3 * (j0 + j) + c] = buf[j];
    }
  }
}

/// evalTf<float>(LobesTf) with Highway's Exp (≤ a few ulp from libm's): κ and the colour of
/// each sample, for the packet lane's peak search under packet_math `simd`. `max` keeps the
/// colour of the first lobe attaining the maximum (strict '>'), `sum` weights colours by x.
void LobesKappaPacket(const LobesTf& tf, const float* HWY_RESTRICT u, int n, float* HWY_RESTRICT kappaOut,
                      float* HWY_RESTRICT rgbOut) {
  const hn::CappedTag<float, kPacketWidth> df;
  using VF = hn::Vec<decltype(df)>;
  const int lanes = int(hn::Lanes(df));
  HWY_ALIGN float buf[kPacketWidth];
  for (int j0 = 0; j0 < n; j0 += lanes) {
    const int active = std::min(lanes, n - j0);
    VF um[kMaxTfDims];
    for (int m = 0; m < tf.dims; ++m) {
      for (int j = 0; j < lanes; ++j) buf[j] = u[std::size_t(j0 + std::min(j, active - 1)) * kMaxTfDims + m];
      um[m] = hn::Load(df, buf);
    }
    VF best = hn::Zero(df), color[3] = {hn::Zero(df), hn::Zero(df), hn::Zero(df)};
    for (const GaussianLobe& lobe : tf.lobes) {
      VF q = hn::Zero(df);
      for (int m = 0; m < tf.dims; ++m) {
        const VF z = hn::Div(hn::Sub(um[m], hn::Set(df, float(lobe.mean[m]))), hn::Set(df, float(lobe.sigma[m])));
        q = hn::Add(q, hn::Mul(z, z));
      }
      // exp of ≥ −104 (Highway's range; below it the lobe is 0 in float anyway)
      const VF e = hn::Exp(df, hn::Max(hn::Mul(hn::Set(df, -0.5f), q), hn::Set(df, -104.0f)));
      const VF x = hn::Mul(hn::Set(df, float(lobe.height)), e);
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
    VF kappa = best;  // kappaFromAlpha: extinction → x; opacity → −log1p(−x), x ≥ 1 → ∞
    if (tf.alpha == AlphaMeaning::kOpacity) {
      const VF one = hn::Set(df, 1.0f);
      const auto opaque = hn::Ge(best, one);
      kappa = hn::IfThenElse(opaque, hn::Set(df, std::numeric_limits<float>::infinity()),
                             hn::Neg(hn::Log1p(df, hn::Neg(hn::IfThenZeroElse(opaque, best)))));
    }
    hn::Store(kappa, df, buf);
    for (int j = 0; j < active; ++j) kappaOut[j0 + j] = buf[j];
    for (int k = 0; k < 3; ++k) {
      hn::Store(color[k], df, buf);
      for (int j = 0; j < active; ++j) rgbOut[3 * (j0 + j) + k] = buf[j];
    }
  }
}

/// evalTf<float>(SupGaussianTf) with Highway's Exp: ρ = max_m h·exp(−k (u_m − μ_m)²), the
/// colour of the first axis attaining it; κ by the alpha meaning, as LobesKappaPacket.
void SupGaussianKappaPacket(const SupGaussianTf& tf, const float* HWY_RESTRICT u, int n, float* HWY_RESTRICT kappaOut,
                            float* HWY_RESTRICT rgbOut) {
  const hn::CappedTag<float, kPacketWidth> df;
  using VF = hn::Vec<decltype(df)>;
  const int lanes = int(hn::Lanes(df));
  HWY_ALIGN float buf[kPacketWidth];
  for (int j0 = 0; j0 < n; j0 += lanes) {
    const int active = std::min(lanes, n - j0);
    VF best = hn::Zero(df), color[3] = {hn::Zero(df), hn::Zero(df), hn::Zero(df)};
    for (int m = 0; m < tf.dims; ++m) {
      for (int j = 0; j < lanes; ++j) buf[j] = u[std::size_t(j0 + std::min(j, active - 1)) * kMaxTfDims + m];
      const VF d = hn::Sub(hn::Load(df, buf), hn::Set(df, float(tf.centres[m])));
      const VF arg = hn::Mul(hn::Mul(hn::Set(df, float(-tf.k)), d), d);
      const VF x = hn::Mul(hn::Set(df, float(tf.height)), hn::Exp(df, hn::Max(arg, hn::Set(df, -104.0f))));
      const float c[3] = {float(tf.colors[m].x), float(tf.colors[m].y), float(tf.colors[m].z)};
      const auto wins = m == 0 ? hn::Eq(x, x) : hn::Gt(x, best);  // axis 0 always sets it
      best = hn::IfThenElse(wins, x, best);
      for (int k = 0; k < 3; ++k) color[k] = hn::IfThenElse(wins, hn::Set(df, c[k]), color[k]);
    }
    VF kappa = best;
    if (tf.alpha == AlphaMeaning::kOpacity) {
      const VF one = hn::Set(df, 1.0f);
      const auto opaque = hn::Ge(best, one);
      kappa = hn::IfThenElse(opaque, hn::Set(df, std::numeric_limits<float>::infinity()),
                             hn::Neg(hn::Log1p(df, hn::Neg(hn::IfThenZeroElse(opaque, best)))));
    }
    hn::Store(kappa, df, buf);
    for (int j = 0; j < active; ++j) kappaOut[j0 + j] = buf[j];
    for (int k = 0; k < 3; ++k) {
      hn::Store(color[k], df, buf);
      for (int j = 0; j < active; ++j) rgbOut[3 * (j0 + j) + k] = buf[j];
    }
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
