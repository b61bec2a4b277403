// peakcast data_gen — analytic velocity building blocks with hand-written Jacobians
// J_ij = ∂u_i/∂x_j, templated over the scalar so that T = Dual3 also differentiates the
// Jacobian itself (the gradient of vorticity and helicity). Every term is an envelope φ times
// a simple vector field v, accumulated as u += φ v, J += v ⊗ ∇φ + φ ∂v/∂x.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/vec.h"
#include "data_gen/dual.h"
#include "data_gen/rng.h"

namespace peakcast::datagen {

template <class T>
struct Mat3T {
  T m[3][3];
  Mat3T() {
    for (auto& row : m)
      for (T& e : row) e = T(0.0);
  }
};

/// Velocity and its Jacobian at one point.
template <class T>
struct FlowSample {
  Vec3<T> u{T(0.0), T(0.0), T(0.0)};
  Mat3T<T> J;
};

/// u += φ v; J += v ⊗ ∇φ + φ Jv.
template <class T>
inline void addTerm(FlowSample<T>& s, const T& phi, const Vec3<T>& gradPhi, const Vec3<T>& v, const Mat3T<T>& Jv) {
  for (int i = 0; i < 3; ++i) {
    s.u[i] = s.u[i] + phi * v[i];
    for (int j = 0; j < 3; ++j) s.J.m[i][j] = s.J.m[i][j] + v[i] * gradPhi[j] + phi * Jv.m[i][j];
  }
}

/// Envelopes whose exponent exceeds this are skipped: e^{−40} ≈ 4·10⁻¹⁸, invisible in double
/// next to the O(1) velocity.
inline constexpr double kNegligibleExponent = 40.0;

/// Axial jet u = U exp(−r²/(2σ²)) e_z, r² = x² + y².
struct JetCore {
  double U = 1.0, sigma = 0.35;
  template <class T>
  void add(const Vec3<T>& p, FlowSample<T>& s) const {
    using std::exp;
    const double is2 = 1.0 / (sigma * sigma);
    const T phi = U * exp(-0.5 * (p.x * p.x + p.y * p.y) * is2);
    addTerm(s, phi, Vec3<T>(-phi * p.x * is2, -phi * p.y * is2, T(0.0)), Vec3<T>(T(0.0), T(0.0), T(1.0)),
            Mat3T<T>());
  }
};

/// Swirl about the jet axis whose sense alternates downstream:
/// u = S sin(k_z z + ψ) exp(−r²/(2σ²)) (−y, x, 0).
struct AxialSwirl {
  double S = 1.0, sigma = 0.35, kz = 4.0, psi = 0.0;
  template <class T>
  void add(const Vec3<T>& p, FlowSample<T>& s) const {
    using std::cos;
    using std::exp;
    using std::sin;
    const double is2 = 1.0 / (sigma * sigma);
    const T g = exp(-0.5 * (p.x * p.x + p.y * p.y) * is2);
    const T a = S * sin(kz * p.z + psi);
    const T phi = a * g;
    Mat3T<T> Jv;
    Jv.m[0][1] = T(-1.0);
    Jv.m[1][0] = T(1.0);
    addTerm(s, phi, Vec3<T>(-phi * p.x * is2, -phi * p.y * is2, S * kz * cos(kz * p.z + psi) * g),
            Vec3<T>(-p.y, p.x, T(0.0)), Jv);
  }
};

/// A vortex ring about the jet axis at height z0, radius R, Gaussian core c: rotation Ω in the
/// meridional plane, u = φ [Ω(−d_z x/r_s, −d_z y/r_s, d_r) + (W/R)(−y, x, 0)], with
/// r_s = √(x² + y² + ε²) (smooth on the axis), d_r = r_s − R, d_z = z − z0,
/// φ = exp(−(d_r² + d_z²)/(2c²)). W adds swirl along the core, so sign(ΩW) is the sign of
/// the ring's helicity.
struct VortexRing {
  double z0 = 1.0, R = 0.4, c = 0.08, omega = 3.0, W = 1.0;
  static constexpr double kEps2 = 1e-4;
  template <class T>
  void add(const Vec3<T>& p, FlowSample<T>& s) const {
    using std::exp;
    using std::sqrt;
    const T rs = sqrt(p.x * p.x + p.y * p.y + kEps2);
    const T dr = rs - R, dz = p.z - z0;
    const T e = (dr * dr + dz * dz) * (0.5 / (c * c));
    if (valueOf(e) > kNegligibleExponent) return;
    const T phi = exp(-e);
    const T irs = 1.0 / rs;
    const T xr = p.x * irs, yr = p.y * irs;
    const double ic2 = 1.0 / (c * c);
    const Vec3<T> gradPhi(-phi * ic2 * dr * xr, -phi * ic2 * dr * yr, -phi * ic2 * dz);
    const double w = W / R;
    const Vec3<T> v(-omega * dz * xr - w * p.y, -omega * dz * yr + w * p.x, omega * dr);
    Mat3T<T> Jv;
    const T irs3 = irs * irs * irs;
    Jv.m[0][0] = -omega * dz * (irs - p.x * p.x * irs3);
    Jv.m[0][1] = omega * dz * p.x * p.y * irs3 - w;
    Jv.m[0][2] = -omega * xr;
    Jv.m[1][0] = omega * dz * p.x * p.y * irs3 + w;
    Jv.m[1][1] = -omega * dz * (irs - p.y * p.y * irs3);
    Jv.m[1][2] = -omega * yr;
    Jv.m[2][0] = omega * xr;
    Jv.m[2][1] = omega * yr;
    addTerm(s, phi, gradPhi, v, Jv);
  }
};

/// A straight vortex tube through c along the unit axis a, Gaussian core r_c, tapered along
/// the axis over L: u = φ [Ω a × (x − c) + W a], φ = exp(−ρ²/(2r_c²) − s²/(2L²)),
/// s = a·(x − c), ρ² = |x − c|² − s². sign(ΩW) is the sign of its helicity.
struct VortexTube {
  glm::dvec3 c{0.0}, a{0.0, 0.0, 1.0};
  double rc = 0.08, L = 0.4, omega = 4.0, W = 1.0;
  template <class T>
  void add(const Vec3<T>& p, FlowSample<T>& s) const {
    using std::exp;
    const Vec3<T> d(p.x - c.x, p.y - c.y, p.z - c.z);
    const T sa = a.x * d.x + a.y * d.y + a.z * d.z;
    const Vec3<T> perp(d.x - sa * a.x, d.y - sa * a.y, d.z - sa * a.z);
    const T rho2 = perp.x * perp.x + perp.y * perp.y + perp.z * perp.z;
    const double irc2 = 1.0 / (rc * rc), iL2 = 1.0 / (L * L);
    const T e = 0.5 * (rho2 * irc2 + sa * sa * iL2);
    if (valueOf(e) > kNegligibleExponent) return;
    const T phi = exp(-e);
    Vec3<T> gradPhi;
    for (int j = 0; j < 3; ++j) gradPhi[j] = -phi * (perp[j] * irc2 + sa * (a[j] * iL2));
    const Vec3<T> v(omega * (a.y * d.z - a.z * d.y) + W * a.x, omega * (a.z * d.x - a.x * d.z) + W * a.y,
                    omega * (a.x * d.y - a.y * d.x) + W * a.z);
    Mat3T<T> Jv;  // Ω [a]×
    Jv.m[0][1] = T(-omega * a.z);
    Jv.m[0][2] = T(omega * a.y);
    Jv.m[1][0] = T(omega * a.z);
    Jv.m[1][2] = T(-omega * a.x);
    Jv.m[2][0] = T(-omega * a.y);
    Jv.m[2][1] = T(omega * a.x);
    addTerm(s, phi, gradPhi, v, Jv);
  }
};

/// One transverse Fourier mode A b sin(k·x + ψ), b ⊥ k a unit vector (divergence-free).
struct FourierMode {
  glm::dvec3 k{1.0, 0.0, 0.0}, b{0.0, 1.0, 0.0};
  double A = 0.0, psi = 0.0;
};

/// Σ_modes A b sin(k·x + ψ), without an envelope: value and Jacobian.
template <class T>
inline void modeSum(const std::vector<FourierMode>& modes, const Vec3<T>& p, Vec3<T>& v, Mat3T<T>& Jv) {
  using std::cos;
  using std::sin;
  v = Vec3<T>(T(0.0), T(0.0), T(0.0));
  Jv = Mat3T<T>();
  for (const FourierMode& m : modes) {
    const T arg = m.k.x * p.x + m.k.y * p.y + m.k.z * p.z + m.psi;
    const T sn = m.A * sin(arg), cs = m.A * cos(arg);
    for (int i = 0; i < 3; ++i) {
      v[i] = v[i] + sn * m.b[i];
      for (int j = 0; j < 3; ++j) Jv.m[i][j] = Jv.m[i][j] + cs * (m.b[i] * m.k[j]);
    }
  }
}

/// A random unit vector orthogonal to the unit vector n, from two uniforms in [0,1).
inline glm::dvec3 orthogonalUnit(const glm::dvec3& n, double u) {
  constexpr double kTwoPi = 6.28318530717958647692;
  const glm::dvec3 helper = std::abs(n.x) < 0.9 ? glm::dvec3(1.0, 0.0, 0.0) : glm::dvec3(0.0, 1.0, 0.0);
  glm::dvec3 e1(n.y * helper.z - n.z * helper.y, n.z * helper.x - n.x * helper.z, n.x * helper.y - n.y * helper.x);
  const double l1 = std::sqrt(e1.x * e1.x + e1.y * e1.y + e1.z * e1.z);
  e1 /= l1;
  const glm::dvec3 e2(n.y * e1.z - n.z * e1.y, n.z * e1.x - n.x * e1.z, n.x * e1.y - n.y * e1.x);
  const double t = kTwoPi * u;
  return std::cos(t) * e1 + std::sin(t) * e2;
}

/// A uniformly distributed unit vector from two uniforms in [0,1).
inline glm::dvec3 unitVector(double u1, double u2) {
  constexpr double kTwoPi = 6.28318530717958647692;
  const double z = 2.0 * u1 - 1.0, r = std::sqrt(std::max(0.0, 1.0 - z * z)), t = kTwoPi * u2;
  return {r * std::cos(t), r * std::sin(t), z};
}

/// `count` divergence-free small-scale modes A b sin(k·x + ψ) (b ⊥ k): |k| log-uniform in
/// [k0, k1], direction uniform, A = a0 (|k|/k0)^(−5/6) (a Kolmogorov-like spectrum), ψ uniform;
/// drawn from `d` in this order (the generators' checksums depend on it).
inline std::vector<FourierMode> kolmogorovModes(Draws& d, int count, double k0, double k1, double a0) {
  constexpr double kTwoPi = 6.28318530717958647692;
  std::vector<FourierMode> modes;
  for (int n = 0; n < count; ++n) {
    FourierMode mode;
    const double kk = k0 * std::pow(k1 / k0, d.uniform());
    const double u1 = d.uniform(), u2 = d.uniform();
    const glm::dvec3 dir = unitVector(u1, u2);
    mode.k = kk * dir;
    mode.b = orthogonalUnit(dir, d.uniform());
    mode.A = a0 * std::pow(kk / k0, -5.0 / 6.0);
    mode.psi = kTwoPi * d.uniform();
    modes.push_back(mode);
  }
  return modes;
}

/// Vorticity ω = ∇ × u from the Jacobian.
template <class T>
inline Vec3<T> curl(const Mat3T<T>& J) {
  return {J.m[2][1] - J.m[1][2], J.m[0][2] - J.m[2][0], J.m[1][0] - J.m[0][1]};
}

}  // namespace peakcast::datagen
