// peakcast data_gen — `cosmo-pair` (paper Fig. 7): gas density and dark-matter density as
// correlated lognormal fields with a cosmic web. Log-densities are sums of deterministic
// random Fourier modes (a common large-scale field and an independent small-scale scatter
// field) plus compactly supported blobs on halos and along the filaments that join them; gas
// is biased towards filaments and away from halo cores. Each channel is sigmoid(ln ρ / s) =
// ρ^{1/s}/(ρ^{1/s} + 1) ∈ (0, 1), s = 2.5; value and gradient are analytic.
#pragma once

#include <algorithm>
#include <vector>

#include "core/vec.h"
#include "data_gen/cosine_field.h"
#include "data_gen/dual.h"
#include "data_gen/generator.h"

namespace peakcast::datagen {

/// Blobs K(r) = A (1 − r²/R²)^4 for r < R (C³ at r = R), binned so a point visits only the
/// blobs whose support can contain it.
struct BlobSet {
  struct Blob {
    glm::dvec3 c;
    double R, A;
  };
  std::vector<Blob> blobs;
  int cells = 1;
  std::vector<std::vector<int>> bins;  ///< cells³ lists of blob indices, ascending
  void build();
  template <class T>
  T eval(const Vec3<T>& x) const {
    auto cell = [&](double v) { return std::clamp(int(v * cells), 0, cells - 1); };
    const std::vector<int>& list =
        bins[(std::size_t(cell(valueOf(x.z))) * cells + cell(valueOf(x.y))) * cells + cell(valueOf(x.x))];
    T s(0.0);
    for (int b : list) {
      const Blob& blob = blobs[std::size_t(b)];
      const T dx = x.x - blob.c.x, dy = x.y - blob.c.y, dz = x.z - blob.c.z;
      const T r2 = dx * dx + dy * dy + dz * dz;
      const double R2 = blob.R * blob.R;
      if (!(valueOf(r2) < R2)) continue;
      const T t = 1.0 - r2 / R2;
      const T t2 = t * t;
      s = s + blob.A * (t2 * t2);
    }
    return s;
  }
};

struct CosmoModel {
  static constexpr int kChannels = 2;
  CosineField common, scatter;
  BlobSet filaments, halos;
  double bias = 0.85, scatterAmp = 0.45;
  double logScale = 2.5;  ///< s of the channel map sigmoid(ln ρ / s) = ρ^{1/s} / (ρ^{1/s} + 1)
  /// Log-densities ln ρ_gas, ln ρ_dm at x ∈ [0,1]^3.
  template <class T>
  void logDensities(const Vec3<T>& x, T& gas, T& dm) const {
    const T g = common.eval(x), s = scatter.eval(x), f = filaments.eval(x), h = halos.eval(x);
    dm = 0.8 * g + 1.5 * f + 3.5 * h - 0.3;
    gas = (0.8 * bias) * g + scatterAmp * s + 3.5 * f + 1.0 * h - 0.3;
  }
  template <class T>
  void eval(const Vec3<T>& q, T* out) const {
    using std::exp;
    T gas, dm;
    logDensities(q, gas, dm);
    out[0] = 1.0 / (1.0 + exp(-gas * (1.0 / logScale)));
    out[1] = 1.0 / (1.0 + exp(-dm * (1.0 / logScale)));
  }
  static CosmoModel make(std::uint64_t seed, const Params& params);
};

const Generator& cosmoPairGenerator();

}  // namespace peakcast::datagen
