// peakcast data_gen — `ct-phantom` (paper Fig. 8): a head-like CT phantom of nested ellipsoid
// materials (soft tissue, skull, brain, ventricles, a lesion, a dense implant) with
// erf-blurred boundaries, so value and gradient are analytic; the grid adds spatially
// correlated Gaussian noise from a counter-based RNG and is quantised to 8 or 16 bits.
#pragma once

#include <vector>

#include "core/vec.h"
#include "data_gen/dual.h"
#include "data_gen/generator.h"

namespace peakcast::datagen {

/// One ellipsoid: centre c, semi-axes a, rotated by θ about z; inside it the value rises by
/// `delta` (nested materials are differences of their parents' values).
struct PhantomEllipsoid {
  glm::dvec3 c{0.0}, a{1.0};
  double theta = 0.0, delta = 0.0;
};

struct PhantomModel {
  static constexpr int kChannels = 1;
  std::vector<PhantomEllipsoid> parts;
  double blur = 0.01;  ///< σ_b of the boundary blur, physical units (the box is [−1, 1]^3)
  double base = 0.0;   ///< the value outside every ellipsoid (air)

  /// Noise-free value in [0, 1] at box coordinate q:
  /// base + Σ δ_m · ½ erfc(d_m / (√2 σ_b)), d_m = (ρ_m² − 1)/√(|∇ρ_m²|² + 10⁻⁶) ≈ signed distance.
  template <class T>
  void eval(const Vec3<T>& q, T* out) const {
    using std::cos;
    using std::erf;
    using std::sin;
    using std::sqrt;
    const T x = 2.0 * q.x - 1.0, y = 2.0 * q.y - 1.0, z = 2.0 * q.z - 1.0;
    T v(base);
    for (const PhantomEllipsoid& e : parts) {
      const double c = std::cos(e.theta), s = std::sin(e.theta);
      const T dx = x - e.c.x, dy = y - e.c.y, dz = z - e.c.z;
      const T lx = (c * dx + s * dy) / e.a.x, ly = (-s * dx + c * dy) / e.a.y, lz = dz / e.a.z;
      const T f = lx * lx + ly * ly + lz * lz - 1.0;
      // ∇f in local (rotated) axes; rotation preserves its length.
      const T gx = 2.0 * lx / e.a.x, gy = 2.0 * ly / e.a.y, gz = 2.0 * lz / e.a.z;
      const T d = f / sqrt(gx * gx + gy * gy + gz * gz + 1e-6);
      v = v + e.delta * (0.5 - 0.5 * erf(d * (1.0 / (1.4142135623730951 * blur))));
    }
    // The physical box is 2 units wide: q-derivatives come from the chain rule through x = 2q − 1.
    out[0] = v;
  }
  static PhantomModel make(std::uint64_t seed, const Params& params);
};

/// Correlated noise at node (i, j, k): a normalised 3×3×3 binomial blur of per-node standard
/// normals hash3(seed, i, j, k), so it has unit variance and a correlation length of about one
/// voxel.
double phantomNoise(std::uint64_t seed, int i, int j, int k);

const Generator& ctPhantomGenerator();

}  // namespace peakcast::datagen
