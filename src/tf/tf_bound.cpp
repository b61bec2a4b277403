#include "tf/tf_bound.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace peakcast {

namespace {

/// Relative margin for the lanes' rounding of a classified opacity (filter weights that sum to
/// 1 + a few ulps, log1p/expm1 round trips): far above float's 6e-8, so never undercut.
constexpr double kRelMargin = 1e-5;
/// Absolute widening of the box before a closed-form bound (covers the float rounding of
/// u − μ and of the box's own margins).
constexpr double kBoxWiden = 1e-6;

/// Stored alpha x → reference opacity a = 1 − e^{−κ} (§1.3), monotone in x.
double opacityOf(double x, AlphaMeaning meaning) {
  if (!(x > 0.0)) return 0.0;
  if (meaning == AlphaMeaning::kOpacity) return std::min(x, 1.0);
  return -std::expm1(-x);
}

/// Distance from μ to [lo, hi], less kBoxWiden, never negative.
double gap(double mu, double lo, double hi) {
  const double d = mu < lo ? lo - mu : (mu > hi ? mu - hi : 0.0);
  return std::max(0.0, d - kBoxWiden);
}

/// exp(−q') with q' = q·(1 − kRelMargin): a bound of e^{−q} as the lanes compute it.
double gaussBound(double h, double q) { return h * std::exp(-q * (1.0 - kRelMargin)); }

}  // namespace

TfBound::Mip::Mip(const TextureTf& tf) : dims(tf.dims) {
  std::array<int, 3> r = tf.res;
  for (int m = tf.dims; m < 3; ++m) r[m] = 1;
  std::vector<float> base(std::size_t(r[0]) * r[1] * r[2]);
  // Both lanes' alpha: the float texel, and the double texel rounded up to float (a double
  // alpha of 1e-50 is a float 0, but the double lane must not skip it).
  for (std::size_t i = 0; i < base.size(); ++i) {
    const double d = tf.texelDouble(4 * i + 3);
    float up = float(d);
    if (double(up) < d) up = std::nextafter(up, std::numeric_limits<float>::infinity());
    base[i] = std::max(tf.texels[4 * i + 3], up);
  }
  if (tf.dims == 1) {  // sparse table: sparse[k][i] = max over [i, i + 2^k)
    sparse.push_back(base);
    for (int k = 1; (1 << k) <= r[0]; ++k) {
      const std::vector<float>& prev = sparse.back();
      std::vector<float> next(std::size_t(r[0] - (1 << k) + 1));
      for (std::size_t i = 0; i < next.size(); ++i) next[i] = std::max(prev[i], prev[i + (std::size_t(1) << (k - 1))]);
      sparse.push_back(std::move(next));
    }
  }
  res.push_back(r);
  levels.push_back(std::move(base));
  while (res.back()[0] > 1 || res.back()[1] > 1 || res.back()[2] > 1) {
    const std::array<int, 3> p = res.back();
    const std::array<int, 3> q = {(p[0] + 1) / 2, (p[1] + 1) / 2, (p[2] + 1) / 2};
    const std::vector<float>& src = levels.back();
    std::vector<float> dst(std::size_t(q[0]) * q[1] * q[2], 0.0f);
    for (int z = 0; z < p[2]; ++z)
      for (int y = 0; y < p[1]; ++y)
        for (int x = 0; x < p[0]; ++x) {
          float& d = dst[(std::size_t(z / 2) * q[1] + y / 2) * q[0] + x / 2];
          d = std::max(d, src[(std::size_t(z) * p[1] + y) * p[0] + x]);
        }
    res.push_back(q);
    levels.push_back(std::move(dst));
  }
}

float TfBound::Mip::maxOver(const int* a, const int* b) const {
  int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (int m = 0; m < dims; ++m) {
    lo[m] = std::clamp(std::min(a[m], b[m]), 0, res[0][m] - 1);
    hi[m] = std::clamp(std::max(a[m], b[m]), 0, res[0][m] - 1);
  }
  if (dims == 1) {  // exact: two overlapping power-of-two windows of the sparse table
    const int span = hi[0] - lo[0] + 1;
    int k = 0;
    while ((2 << k) <= span) ++k;
    const std::vector<float>& row = sparse[std::size_t(k)];
    return std::max(row[std::size_t(lo[0])], row[std::size_t(hi[0] - (1 << k) + 1)]);
  }
  // The finest level where the box spans at most 4 entries per axis (≤ 4^M reads).
  std::size_t level = 0;
  for (; level + 1 < levels.size(); ++level) {
    bool narrow = true;
    for (int m = 0; m < dims; ++m) narrow = narrow && (hi[m] >> level) - (lo[m] >> level) <= 3;
    if (narrow) break;
  }
  const std::array<int, 3>& r = res[level];
  const std::vector<float>& v = levels[level];
  float best = 0.0f;
  for (int z = lo[2] >> level; z <= (hi[2] >> level); ++z)
    for (int y = lo[1] >> level; y <= (hi[1] >> level); ++y)
      for (int x = lo[0] >> level; x <= (hi[0] >> level); ++x)
        best = std::max(best, v[(std::size_t(z) * r[1] + y) * r[0] + x]);
  return best;
}

TfBound::TfBound(const TransferFunction& tf, bool doubleLane) : dims_(tfDims(tf)), doubleLane_(doubleLane) {
  auto add = [this](std::vector<int> axes, const auto& t) {
    Part p;
    p.axes = std::move(axes);
    using T = std::decay_t<decltype(t)>;
    if constexpr (std::is_same_v<T, TextureTf>)
      p.factor = std::make_unique<Factor>(TextureFactor{&t, Mip(t)});
    else
      p.factor = std::make_unique<Factor>(&t);
    parts_.push_back(std::move(p));
  };
  std::visit(
      [&](const auto& t) {
        using T = std::decay_t<decltype(t)>;
        if constexpr (std::is_same_v<T, ProductTf>) {
          product_ = true;
          for (const ProductFactor& f : t.factors) std::visit([&](const auto& ft) { add(f.axes, ft); }, f.tf);
        } else {
          std::vector<int> axes(static_cast<std::size_t>(dims_));
          for (int m = 0; m < dims_; ++m) axes[std::size_t(m)] = m;
          add(std::move(axes), t);
        }
      },
      tf);
}

TfBound::~TfBound() = default;

double TfBound::factorBound(const Part& p, const double* lo, const double* hi, TfFootprint footprint) const {
  const int M = int(p.axes.size());
  double l[kMaxTfDims], h[kMaxTfDims];
  for (int k = 0; k < M; ++k) {
    l[k] = lo[p.axes[std::size_t(k)]];
    h[k] = hi[p.axes[std::size_t(k)]];
  }
  return std::visit(
      [&](const auto& f) -> double {
        using T = std::decay_t<decltype(f)>;
        if constexpr (std::is_same_v<T, TextureFactor>) {
          const TextureTf& tf = *f.tf;
          int a[3] = {0, 0, 0}, b[3] = {0, 0, 0};
          for (int k = 0; k < M; ++k) {
            const double W = tf.res[std::size_t(k)];
            if (footprint == TfFootprint::kFilter && tf.filter == TfFilter::kLinear) {
              // corners ⌊uW − ½⌋ and ⌊uW − ½⌋ + 1 (§1.3)
              a[k] = int(std::floor(l[k] * W - 0.5));
              b[k] = int(std::floor(h[k] * W - 0.5)) + 1;
            } else {
              a[k] = int(std::floor(l[k] * W));  // min(⌊uW⌋, W − 1), clamped by maxOver
              b[k] = int(std::floor(h[k] * W));
              if (footprint == TfFootprint::kNearestWidened) {
                --a[k];
                ++b[k];
              }
            }
          }
          double x = double(f.mip.maxOver(a, b));
          // The double lane evaluates an exact piecewise-linear TF at the point (C7): its
          // maximum over the box is at an end or a control point inside, which may lie between
          // texel centres above both neighbouring texels.
          if (doubleLane_ && footprint == TfFootprint::kFilter && tf.exactInDouble())
            x = std::max(x, piecewiseLinearMax(tf.controlPoints, l[0] - kBoxWiden, h[0] + kBoxWiden));
          return opacityOf(x, tf.alpha);
        } else if constexpr (std::is_same_v<T, const LobesTf*>) {
          double x = 0.0;
          for (const GaussianLobe& lobe : f->lobes) {
            double q = 0.0;
            for (int k = 0; k < M; ++k) {
              const double z = gap(lobe.mean[std::size_t(k)], l[k], h[k]) / lobe.sigma[std::size_t(k)];
              q += z * z;
            }
            const double v = gaussBound(lobe.height, 0.5 * q);
            x = f->combine == LobeCombine::kMax ? std::max(x, v) : x + v;
          }
          return opacityOf(x, f->alpha);
        } else if constexpr (std::is_same_v<T, const SupGaussianTf*>) {
          double x = 0.0;
          for (int k = 0; k < M; ++k) {
            const double d = gap(f->centres[std::size_t(k)], l[k], h[k]);
            x = std::max(x, gaussBound(f->height, f->k * d * d));
          }
          return opacityOf(x, f->alpha);
        } else {
          double x = 0.0;
          for (const TfBox& box : f->boxes) {
            bool meets = true;
            for (int k = 0; k < M && meets; ++k)
              meets = h[k] + kBoxWiden >= box.lo[std::size_t(k)] && l[k] - kBoxWiden <= box.hi[std::size_t(k)];
            if (meets) x = std::max(x, box.height);
          }
          return opacityOf(x, f->alpha);
        }
      },
      *p.factor);
}

double TfBound::maxOpacity(const double* lo, const double* hi, TfFootprint footprint) const {
  double a = 1.0;
  for (const Part& p : parts_) {
    a *= factorBound(p, lo, hi, footprint);
    if (a == 0.0) return 0.0;
  }
  // Relative margin, plus float's smallest subnormal: an exp() that underflows into the
  // subnormals rounds with a large relative error.
  return std::min(1.0, a * (1.0 + kRelMargin) + 1.5e-45);
}

}  // namespace peakcast
