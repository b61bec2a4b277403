// peakcast data_gen — `vortex-jet` (paper Fig. 1): a swirling jet built analytically from a
// Gaussian jet core, an axial swirl whose sense alternates downstream, vortex rings and
// vortex tubes of both helicity signs, and small-scale transverse Fourier modes. Channels
// "vorticity" = tanh(|ω|/ω_ref) ∈ [0, 1) and "helicity" = u·ω / √((|u|² + ε_u²)(|ω|² + ε_ω²))
// ∈ (−1, 1), both from the analytic velocity Jacobian (data_gen/README.md).
#pragma once

#include <vector>

#include "data_gen/flow_terms.h"
#include "data_gen/generator.h"

namespace peakcast::datagen {

/// The jet's velocity in physical coordinates p ∈ [−1.5, 1.5]² × [0, 4] (jet along +z).
struct VortexJetFlow {
  JetCore jet;
  AxialSwirl swirl;
  std::vector<VortexRing> rings;
  std::vector<VortexTube> tubes;
  std::vector<FourierMode> modes;
  double modeSigma = 0.6;   ///< radial envelope of the small-scale modes
  double omegaRef = 6.0;    ///< ω_ref of the vorticity channel
  static constexpr double kHalfWidth = 1.5, kLength = 4.0;
  static constexpr double kEpsU = 0.02, kEpsOmega = 0.05;

  /// Draws every random part from `seed`; `params` resolved.
  static VortexJetFlow make(std::uint64_t seed, const Params& params);

  /// Physical point of box coordinate q.
  template <class T>
  static Vec3<T> physical(const Vec3<T>& q) {
    return {(q.x - 0.5) * (2.0 * kHalfWidth), (q.y - 0.5) * (2.0 * kHalfWidth), q.z * kLength};
  }

  template <class T>
  FlowSample<T> sample(const Vec3<T>& p) const {
    using std::exp;
    FlowSample<T> s;
    jet.add(p, s);
    swirl.add(p, s);
    for (const VortexRing& r : rings) r.add(p, s);
    for (const VortexTube& t : tubes) t.add(p, s);
    // Small-scale modes under the envelope φ = exp(−r²/(2σ_e²)) (0.25 + 0.75 z/L).
    Vec3<T> v;
    Mat3T<T> Jv;
    modeSum(modes, p, v, Jv);
    const double is2 = 1.0 / (modeSigma * modeSigma);
    const T g = exp(-0.5 * (p.x * p.x + p.y * p.y) * is2);
    const T h = 0.25 + 0.75 * (p.z / kLength);
    const T phi = g * h;
    addTerm(s, phi, Vec3<T>(-phi * p.x * is2, -phi * p.y * is2, g * (0.75 / kLength)), v, Jv);
    return s;
  }

  /// out[0] = vorticity, out[1] = helicity at physical point p.
  template <class T>
  void channels(const Vec3<T>& p, T* out) const {
    using std::sqrt;
    using std::tanh;
    const FlowSample<T> s = sample(p);
    const Vec3<T> w = curl(s.J);
    const T w2 = w.x * w.x + w.y * w.y + w.z * w.z;
    const T u2 = s.u.x * s.u.x + s.u.y * s.u.y + s.u.z * s.u.z;
    out[0] = tanh(sqrt(w2) / omegaRef);
    out[1] = (s.u.x * w.x + s.u.y * w.y + s.u.z * w.z) / sqrt((u2 + kEpsU * kEpsU) * (w2 + kEpsOmega * kEpsOmega));
  }
};

const Generator& vortexJetGenerator();

}  // namespace peakcast::datagen
