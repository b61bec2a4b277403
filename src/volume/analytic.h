// peakcast — analytic fields evaluated exactly, over any lane type (docs/algorithms.md §12.4, C6).
#pragma once

#include <cmath>

#include "core/vec.h"
#include "peakcast/volume.h"

namespace peakcast {

inline constexpr double kPi = 3.14159265358979323846;

/// Precomputed constants of one analytic channel over a box.
struct AnalyticField {
  FieldKind kind = FieldKind::kMarschnerLobb;
  // C6 as written: each field divides by its extent (no reciprocal is formed, so r/R_max
  // rounds once: a ray tangent to an isosurface on a breakpoint sees the value the spec says).
  glm::dvec3 lo{0.0}, extent{1.0};  // box → [0,1]^3 (hi − lo)
  glm::dvec3 rampGradient{1.0, 0.0, 0.0};
  double rampMin = 0.0, rampRange = 0.0;  // normalised over the box corners (0: a constant ramp, value 0)
  glm::dvec3 centre{0.0};
  double rmax = 1.0;  // the largest centre-to-corner distance (0: value 0)
  bool permute = false;
  double fM = 6.0, alpha = 0.25;

  AnalyticField() = default;
  AnalyticField(const Volume& volume, const Channel& channel);

  /// Value at a world point; the result lies in [0, 1] for points in the box.
  template <class L>
  L eval(const Vec3<L>& p) const {
    using std::cos;
    using std::sin;
    using std::sqrt;
    switch (kind) {
      case FieldKind::kMarschnerLobb: {
        // Box mapped linearly onto [-1,1]^3 (C6), optionally permuted to (y, z, x).
        L x = L(2) * (p.x - L(lo.x)) / L(extent.x) - L(1);
        L y = L(2) * (p.y - L(lo.y)) / L(extent.y) - L(1);
        L z = L(2) * (p.z - L(lo.z)) / L(extent.z) - L(1);
        if (permute) {
          const L t = x;
          x = y;
          y = z;
          z = t;
        }
        const L r = sqrt(x * x + y * y);
        const L rhoR = cos(L(2 * kPi * fM) * cos(L(kPi / 2) * r));
        return (L(1) - sin(L(kPi / 2) * z) + L(alpha) * (L(1) + rhoR)) / L(2 * (1 + alpha));
      }
      case FieldKind::kRamp: {
        const L v = L(rampGradient.x) * p.x + L(rampGradient.y) * p.y + L(rampGradient.z) * p.z;
        return rampRange > 0.0 ? (v - L(rampMin)) / L(rampRange) : L(0);
      }
      case FieldKind::kSphere: {
        const Vec3<L> d = p - Vec3<L>::from(centre);
        return rmax > 0.0 ? length(d) / L(rmax) : L(0);
      }
      case FieldKind::kGrid:
        break;
    }
    return L(0);
  }
};

}  // namespace peakcast
