// peakcast data_gen — a Gaussian-like random field as a finite sum of deterministic random
// cosine modes: smooth, analytic, and band-limited by construction.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "core/vec.h"
#include "data_gen/flow_terms.h"
#include "data_gen/rng.h"

namespace peakcast::datagen {

/// Σ_m a_m cos(k_m·x + φ_m), normalised to unit variance (Σ a_m²/2 = 1).
struct CosineField {
  struct Mode {
    glm::dvec3 k;
    double a, phase;
  };
  std::vector<Mode> modes;
  template <class T>
  T eval(const Vec3<T>& x) const {
    using std::cos;
    T s(0.0);
    for (const Mode& m : modes) s = s + m.a * cos(m.k.x * x.x + m.k.y * x.y + m.k.z * x.z + m.phase);
    return s;
  }
};

/// `count` modes with wave numbers 2π n, n log-uniform in [n0, n1] (cycles per unit length),
/// isotropic directions, amplitude ∝ n^−β, from draws of (seed, stream).
inline CosineField makeCosineField(std::uint64_t seed, std::uint64_t stream, int count, double n0, double n1,
                                   double beta) {
  constexpr double kTwoPi = 6.28318530717958647692;
  Draws d(seed, stream);
  CosineField f;
  double var = 0.0;
  for (int m = 0; m < count; ++m) {
    const double n = n0 * std::pow(n1 / n0, d.uniform());
    const double u1 = d.uniform(), u2 = d.uniform();
    CosineField::Mode mode{kTwoPi * n * unitVector(u1, u2), std::pow(n, -beta), kTwoPi * d.uniform()};
    var += 0.5 * mode.a * mode.a;
    f.modes.push_back(mode);
  }
  const double s = var > 0.0 ? 1.0 / std::sqrt(var) : 0.0;
  for (auto& m : f.modes) m.a *= s;
  return f;
}

}  // namespace peakcast::datagen
