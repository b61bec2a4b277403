// peakcast — transfer-function evaluation over any lane type (ALGORITHMS.md §1.3, C8).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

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

/// Texture lookup: nearest i = min(⌊uW⌋, W−1); multilinear on premultiplied texels with
/// g = uW − ½, corners clamped to [0, W−1] (§1.3).
template <class L>
TfSample<L> evalTf(const TextureTf& tf, const L* u) {
  using std::floor;
  L acc[4] = {L(0), L(0), L(0), L(0)};
  const int M = tf.dims;
  const float* t = tf.texels.data();
  const std::int64_t stride[3] = {1, tf.res[0], std::int64_t(tf.res[0]) * tf.res[1]};
  if (tf.filter == TfFilter::kNearest) {
    std::int64_t idx = 0;
    for (int m = 0; m < M; ++m) {
      const int W = tf.res[m];
      const std::int64_t i = std::min<std::int64_t>(std::int64_t(floor(u[m] * L(W))), W - 1);
      idx += std::max<std::int64_t>(i, 0) * stride[m];
    }
    for (int c = 0; c < 4; ++c) acc[c] = L(t[4 * idx + c]);
  } else {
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
      for (int c = 0; c < 4; ++c) acc[c] = acc[c] + weight * L(t[4 * idx + c]);
    }
  }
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

}  // namespace peakcast
