// peakcast — Blinn–Phong shading with central-difference gradients (docs/algorithms.md §11).
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/vec.h"
#include "peakcast/render_options.h"
#include "peakcast/scene.h"
#include "tf/tf_eval.h"
#include "volume/sampler.h"

namespace peakcast {

/// ε_g of §11.1: below this gradient norm (normalised value per world unit) a sample is left
/// unshaded, so a zero gradient never becomes a NaN normal.
inline constexpr double kMinGradientNorm = 1e-8;

/// Built once per render; only when shading is on does it hold samplers (a scene without
/// shading computes no gradient at all).
class Shader {
 public:
  Shader() = default;
  Shader(const Scene& scene) {
    const ShadingOptions& o = scene.render.shading;
    if (!o.enabled) return;
    enabled_ = true;
    ka_ = o.ka;
    kd_ = o.kd;
    ks_ = o.ks;
    shininess_ = o.shininess;
    normal_ = o.normal;
    const Volume& v = *scene.volume;
    const TfSpace& space = scene.tfSpace;
    const VolumeBox box = scene.render.volumeBox;  // §1.2: stencils clamp into this box
    // The packet lane gathers a channel gradient's six points in SIMD (ChannelSampler).
    const bool packet = scene.render.precision == Precision::kPacket;
    if (normal_ == ShadingNormal::kTfGradient) {
      tfSampler_ = std::make_shared<const TfSpaceSampler>(v, space, box);
      spacing_ = v.spacing;
      boxLo_ = v.boxLo(box);
      boxHi_ = v.boxHi(box);
      return;
    }
    if (normal_ == ShadingNormal::kAverage) {
      for (const TfAxis& a : space.axes) channels_.emplace_back(v, a.channelIndex, a.valueLo(), a.valueHi(), box, packet);
      return;
    }
    if (!o.gradientChannel.empty() || space.dims() == 1) {
      const int idx = o.gradientChannel.empty() ? space.axes[0].channelIndex
                                                : v.findChannel(o.gradientChannel);
      double lo = v.channels[idx].lo, hi = v.channels[idx].hi;
      for (const TfAxis& a : space.axes)  // a derived axis (§11.3) names its base channel
        if (a.channelIndex == idx) lo = a.valueLo(), hi = a.valueHi();
      channels_.emplace_back(v, idx, lo, hi, box, packet);
    } else {
      // §11.2 `channel` for general TFs: m* = argmax_m S_m‖∇f^m‖, S_m by one-sided TF
      // differences with δ_m = 1/W_m.
      for (int m = 0; m < space.dims(); ++m) {
        const TfAxis& a = space.axes[m];
        channels_.emplace_back(v, a.channelIndex, a.valueLo(), a.valueHi(), box, packet);
        delta_.push_back(1.0 / tfAxisResolution(scene.tf, m));
      }
    }
  }

  bool enabled() const { return enabled_; }

  /// Shaded colour (S12) of a sample with colour c at p for TF point u.
  template <class L, class Tf>
  Vec3<L> shade(const Tf& tf, const Vec3<L>& p, const Vec3<L>& dir, const L* u,
                const Vec3<L>& color) const {
    return shadeScaled(tf, p, dir, u, color, L(1));
  }

  /// §11.2 `channel` with the normal of TF axis m's channel (peak-separable: the root's
  /// channel m*), when the rule is `channel` with no gradient channel named and M > 1;
  /// otherwise exactly shade() (M = 1: the only channel; a named channel or another rule wins).
  template <class L, class Tf>
  Vec3<L> shadeAxis(const Tf& tf, const Vec3<L>& p, const Vec3<L>& dir, const L* u, const Vec3<L>& color,
                    int m) const {
    if (normal_ == ShadingNormal::kChannel && !delta_.empty() && m >= 0 && m < int(channels_.size()))
      return light(channels_[std::size_t(m)].gradient(p), dir, color, L(1));
    return shade(tf, p, dir, u, color);
  }

  /// §11.1 for a premultiplied segment colour C with opacity α (preintegration family, §4):
  /// the lighting factor of shade() multiplies C and the specular term is weighted by α,
  /// clamp_[0,α](k_a C + k_d C max(0, n·L) + k_s α max(0, n·H)^p), which equals α·shade(c)
  /// for C = α c. Unshaded (C returned) below the gradient threshold, as shade().
  template <class L, class Tf>
  Vec3<L> shadePremultiplied(const Tf& tf, const Vec3<L>& p, const Vec3<L>& dir, const L* u,
                             const Vec3<L>& C, L alpha) const {
    return shadeScaled(tf, p, dir, u, C, alpha);
  }

 private:
  // shade() with the colour scaled by α (α = 1 for a plain colour): the normal rule of
  // §11.2 (`channel`, `tf-gradient`, or `average` of the per-channel shaded colours).
  template <class L, class Tf>
  Vec3<L> shadeScaled(const Tf& tf, const Vec3<L>& p, const Vec3<L>& dir, const L* u,
                      const Vec3<L>& color, L alpha) const {
    if (normal_ == ShadingNormal::kAverage) {
      Vec3<L> sum(L(0));
      for (const ChannelSampler& c : channels_) sum = sum + light(c.gradient(p), dir, color, alpha);
      return sum * (L(1) / L(channels_.size()));
    }
    Vec3<L> g;
    if (normal_ == ShadingNormal::kTfGradient) g = tfGradient(tf, p);
    else g = delta_.empty() ? channels_[0].gradient(p) : selectGradient(tf, p, u);
    return light(g, dir, color, alpha);
  }

  // (S12) with headlight L = V, two-sided; the specular term weighted by α, clamped to [0, α].
  template <class L>
  Vec3<L> light(const Vec3<L>& g, const Vec3<L>& dir, const Vec3<L>& color, L alpha) const {
    using std::max;
    using std::pow;
    const L norm = length(g);
    if (!(norm > L(kMinGradientNorm))) return color;
    Vec3<L> n = g * (L(1) / norm);
    const Vec3<L> V = -dir;
    if (dot(n, V) < L(0)) n = -n;  // two-sided
    const Vec3<L> Ldir = V;         // headlight
    Vec3<L> H = Ldir + V;
    H = H * (L(1) / length(H));
    const L ndl = max(L(0), dot(n, Ldir));
    const L spec = pow(max(L(0), dot(n, H)), L(shininess_));
    Vec3<L> c;
    for (int i = 0; i < 3; ++i)
      c[i] = std::clamp(L(ka_) * color[i] + L(kd_) * color[i] * ndl + L(ks_) * spec * alpha, L(0), alpha);
    return c;
  }

  // §11.2 `tf-gradient`: ∇(a∘f) by central differences of the reference opacity a(f(p ± h_m e_m)),
  // each stencil point classified, clamped into the box and divided by the span covered.
  template <class L, class Tf>
  Vec3<L> tfGradient(const Tf& tf, const Vec3<L>& p) const {
    using std::expm1;
    Vec3<L> g(L(0));
    L u[kMaxTfDims];
    for (int m = 0; m < 3; ++m) {
      const L h = L(spacing_[m]);
      Vec3<L> a = p, b = p;
      a[m] = std::min(p[m] + h, L(boxHi_[m]));
      b[m] = std::max(p[m] - h, L(boxLo_[m]));
      const L span = a[m] - b[m];
      if (!(span > L(0))) continue;
      tfSampler_->eval(a, u);
      const L fa = -expm1(-evalTf<L>(tf, u).kappa);
      tfSampler_->eval(b, u);
      const L fb = -expm1(-evalTf<L>(tf, u).kappa);
      g[m] = (fa - fb) / span;
    }
    return g;
  }

  template <class L, class Tf>
  Vec3<L> selectGradient(const Tf& tf, const Vec3<L>& p, const L* u) const {
    using std::abs;
    using std::expm1;
    const int M = int(channels_.size());
    const L a0 = -expm1(-evalTf<L>(tf, u).kappa);
    Vec3<L> best(L(0));
    L bestScore = L(-1);
    for (int m = 0; m < M; ++m) {
      L v[kMaxTfDims];
      for (int k = 0; k < M; ++k) v[k] = u[k];
      v[m] = std::min(L(1), u[m] + L(delta_[m]));
      const L ap = -expm1(-evalTf<L>(tf, v).kappa);
      v[m] = std::max(L(0), u[m] - L(delta_[m]));
      const L am = -expm1(-evalTf<L>(tf, v).kappa);
      const L S = std::max(abs(ap - a0), abs(am - a0));
      const Vec3<L> g = channels_[m].gradient(p);
      const L score = S * length(g);
      if (score > bestScore) {  // ties go to the lowest m
        bestScore = score;
        best = g;
      }
    }
    return best;
  }

  bool enabled_ = false;
  ShadingNormal normal_ = ShadingNormal::kChannel;
  double ka_ = 0.2, kd_ = 0.8, ks_ = 0.2, shininess_ = 32.0;
  std::shared_ptr<const TfSpaceSampler> tfSampler_;  // tf-gradient only
  glm::dvec3 spacing_{1.0}, boxLo_{0.0}, boxHi_{0.0};
  std::vector<ChannelSampler> channels_;
  std::vector<double> delta_;
};

}  // namespace peakcast
