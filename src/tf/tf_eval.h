// peakcast — transfer-function evaluation over any lane type (docs/algorithms.md §1.3, C8).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <variant>

#include "core/vec.h"
#include "peakcast/transfer_function.h"

namespace peakcast {

/// What classification returns: the optical depth per dt_ref κ = τ·dt_ref (a = 1 − e^{−κ})
/// and the non-premultiplied emitted colour.
template <class L>
struct TfSample {
  L kappa;
  Vec3<L> color;
};

/// Converts a stored alpha x to κ by its meaning (§1.3): opacity → −ln(1 − x) (x ≥ 1 → ∞),
/// extinction → x.
template <class L>
inline L kappaFromAlpha(L x, AlphaMeaning meaning) {
  using std::log1p;
  if (meaning == AlphaMeaning::kExtinction) return x;
  if (x >= L(1)) return std::numeric_limits<L>::infinity();
  return -log1p(-x);
}

/// Component i of a texture's texel store as lane L reads it: the double lane reads the
/// double texels (TextureTf::texelDouble), the float lanes the float32 ones.
template <class L>
inline L texelValue(const TextureTf& tf, std::size_t i) {
  if constexpr (std::is_same_v<L, double>) return tf.texelDouble(i);
  else return L(tf.texels[i]);
}

/// The texture's raster at u: nearest i = min(⌊uW⌋, W−1); multilinear on premultiplied
/// texels with g = uW − ½, corners clamped to [0, W−1] (§1.3). acc = (x·r, x·g, x·b, x).
template <class L>
void textureLookup(const TextureTf& tf, const L* u, L* acc) {
  using std::floor;
  for (int c = 0; c < 4; ++c) acc[c] = L(0);
  const int M = tf.dims;
  const std::int64_t stride[3] = {1, tf.res[0], std::int64_t(tf.res[0]) * tf.res[1]};
  if (tf.filter == TfFilter::kNearest) {
    std::int64_t idx = 0;
    for (int m = 0; m < M; ++m) {
      const int W = tf.res[m];
      const std::int64_t i = std::min<std::int64_t>(std::int64_t(floor(u[m] * L(W))), W - 1);
      idx += std::max<std::int64_t>(i, 0) * stride[m];
    }
    for (int c = 0; c < 4; ++c) acc[c] = texelValue<L>(tf, std::size_t(4 * idx + c));
    return;
  }
  std::int64_t i0[3] = {0, 0, 0}, i1[3] = {0, 0, 0};
  L w[3] = {L(0), L(0), L(0)};
  for (int m = 0; m < M; ++m) {
    const int W = tf.res[m];
    const L g = u[m] * L(W) - L(0.5);
    const L gf = floor(g);
    const std::int64_t i = std::int64_t(gf);
    w[m] = g - gf;
    i0[m] = std::clamp<std::int64_t>(i, 0, W - 1);
    i1[m] = std::clamp<std::int64_t>(i + 1, 0, W - 1);
  }
  const int corners = 1 << M;
  for (int k = 0; k < corners; ++k) {
    L weight = L(1);
    std::int64_t idx = 0;
    for (int m = 0; m < M; ++m) {
      const bool hi = (k >> m) & 1;
      weight = weight * (hi ? w[m] : L(1) - w[m]);
      idx += (hi ? i1[m] : i0[m]) * stride[m];
    }
    for (int c = 0; c < 4; ++c) acc[c] = acc[c] + weight * texelValue<L>(tf, std::size_t(4 * idx + c));
  }
}

/// Texture TF: the raster's lookup (textureLookup), κ by the alpha meaning and the colour
/// un-premultiplied. In the double lane a piecewise-linear TF whose evaluation is `exact` is
/// C7 at u itself (no raster), its colour not premultiplied.
template <class L>
TfSample<L> evalTf(const TextureTf& tf, const L* u) {
  if constexpr (std::is_same_v<L, double>) {
    if (tf.exactInDouble()) {
      double x;
      glm::dvec3 c;
      evalPiecewiseLinear(tf.controlPoints, u[0], x, c);
      TfSample<L> s;
      s.kappa = kappaFromAlpha(x, tf.alpha);
      s.color = x > 0.0 ? Vec3<L>(c.x, c.y, c.z) : Vec3<L>(L(0));
      return s;
    }
  }
  L acc[4];
  textureLookup(tf, u, acc);
  TfSample<L> s;
  const L x = acc[3];
  s.kappa = kappaFromAlpha(x, tf.alpha);
  s.color = x > L(0) ? Vec3<L>(acc[0] / x, acc[1] / x, acc[2] / x) : Vec3<L>(L(0));
  return s;
}

/// Gaussian lobes, exact (C8): x = h·exp(−½ Σ((u_m − μ_m)/σ_m)²); `max` takes the colour of the
/// first lobe attaining the maximum, `sum` weights colours by x.
template <class L>
TfSample<L> evalTf(const LobesTf& tf, const L* u) {
  using std::exp;
  L best = L(0);
  Vec3<L> color(L(0));
  for (const GaussianLobe& lobe : tf.lobes) {
    L q = L(0);
    for (int m = 0; m < tf.dims; ++m) {
      const L z = (u[m] - L(lobe.mean[m])) / L(lobe.sigma[m]);
      q = q + z * z;
    }
    const L x = L(lobe.height) * exp(L(-0.5) * q);
    const Vec3<L> c = Vec3<L>::from(lobe.color);
    if (tf.combine == LobeCombine::kMax) {
      if (x > best) {
        best = x;
        color = c;
      }
    } else {
      best = best + x;
      color = color + c * x;
    }
  }
  if (tf.combine == LobeCombine::kSum && best > L(0)) color = color * (L(1) / best);
  TfSample<L> s;
  s.kappa = kappaFromAlpha(best, tf.alpha);
  s.color = color;
  return s;
}

/// §12.1 (S13): ρ = max_m h·exp(−k (u_m − μ_m)²), colour of the first axis attaining the max
/// (ties to the lowest index, so c_u when ρ1(u) ≥ ρ1(v)).
template <class L>
TfSample<L> evalTf(const SupGaussianTf& tf, const L* u) {
  using std::exp;
  L best = L(0);
  Vec3<L> color(L(0));
  for (int m = 0; m < tf.dims; ++m) {
    const L d = u[m] - L(tf.centres[m]);
    const L x = L(tf.height) * exp(L(-tf.k) * d * d);
    if (m == 0 || x > best) {
      best = x;
      color = Vec3<L>::from(tf.colors[m]);
    }
  }
  TfSample<L> s;
  s.kappa = kappaFromAlpha(best, tf.alpha);
  s.color = color;
  return s;
}

/// Boxes: x = max over the closed boxes containing u, colour of the first box attaining it;
/// x = 0 (colour 0) outside every box.
template <class L>
TfSample<L> evalTf(const BoxTf& tf, const L* u) {
  L best = L(0);
  Vec3<L> color(L(0));
  bool found = false;
  for (const TfBox& b : tf.boxes) {
    bool inside = true;
    for (int m = 0; m < tf.dims && inside; ++m) inside = u[m] >= L(b.lo[m]) && u[m] <= L(b.hi[m]);
    if (!inside) continue;
    if (!found || L(b.height) > best) {
      best = L(b.height);
      color = Vec3<L>::from(b.color);
      found = true;
    }
  }
  TfSample<L> s;
  s.kappa = kappaFromAlpha(best, tf.alpha);
  s.color = color;
  return s;
}

/// §12.2 product: a = Π_f a_f with a_f = 1 − e^{−κ_f} of each factor at its own axes,
/// c = Σ a_f c_f / Σ a_f (0 if every a_f is 0), κ = −ln(1 − a) (∞ at a = 1). The factor's
/// type is a per-sample switch (std::visit); its kernel is still statically typed.
template <class L>
TfSample<L> evalTf(const ProductTf& tf, const L* u) {
  using std::expm1;
  L a = L(1), wsum = L(0);
  Vec3<L> csum(L(0));
  for (const ProductFactor& f : tf.factors) {
    L sub[kMaxTfDims];
    for (std::size_t k = 0; k < f.axes.size(); ++k) sub[k] = u[f.axes[k]];
    const TfSample<L> s = std::visit([&](const auto& t) { return evalTf<L>(t, sub); }, f.tf);
    const L af = -expm1(-s.kappa);
    a = a * af;
    wsum = wsum + af;
    csum = csum + s.color * af;
  }
  TfSample<L> s;
  s.kappa = kappaFromAlpha(a, AlphaMeaning::kOpacity);
  s.color = wsum > L(0) ? csum * (L(1) / wsum) : Vec3<L>(L(0));
  return s;
}

/// W_m of axis m for the analytic and product TF objects (§1.3); the texture and lobe
/// overloads live beside their first user (integrators/tf_quadrature.h). Same values as
/// tfAxisResolution() on the variant.
inline int tfObjectResolution(const SupGaussianTf& tf, int) { return tf.effectiveRes; }
inline int tfObjectResolution(const BoxTf& tf, int) { return tf.effectiveRes; }
inline int tfObjectResolution(const ProductTf& tf, int m) { return productAxisResolution(tf, m); }

}  // namespace peakcast
