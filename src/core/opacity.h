// peakcast — opacity correction (ALGORITHMS.md §1.5, S2) and its variants.
#pragma once

#include <cmath>
#include <limits>

#include "peakcast/render_options.h"

namespace peakcast {

/// corr(a, ℓ) = 1 − (1 − a)^{ℓ/dt_ref} (S2) with the numerics of §1.5 [S]: ℓ = 0 → 0,
/// a ≥ 1 → 1, else −expm1((ℓ/dt_ref)·log1p(−a)), accurate for tiny a and ℓ.
template <class L>
inline L corrOpacity(L a, L ell, L dtRef) {
  using std::expm1;
  using std::log1p;
  if (ell == L(0)) return L(0);
  if (a >= L(1)) return L(1);
  return -expm1((ell / dtRef) * log1p(-a));
}

/// Segment opacity from the optical depth per dt_ref κ = τ·dt_ref (so a = 1 − e^{−κ}):
/// α = 1 − e^{−κℓ/dt_ref}, which is (S2) with log1p(−a) = −κ, computed without forming a.
/// κ = +∞ (a = 1) gives α = 1 for ℓ > 0; ℓ = 0 gives 0 (never 0·∞).
template <class L>
inline L alphaFromKappa(L kappa, L ell, L dtRef, OpacityCorrection rule) {
  using std::expm1;
  using std::pow;
  if (ell == L(0) || kappa == L(0)) return L(0);
  if (kappa == std::numeric_limits<L>::infinity()) return L(1);
  switch (rule) {
    case OpacityCorrection::kExact:
      return -expm1(-(kappa * (ell / dtRef)));
    case OpacityCorrection::kPow: {
      const L a = -expm1(-kappa);
      return L(1) - pow(L(1) - a, ell / dtRef);
    }
    case OpacityCorrection::kNone:
      return -expm1(-kappa);
  }
  return L(0);
}

}  // namespace peakcast
