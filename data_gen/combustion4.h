// peakcast data_gen — `combustion4` (paper Fig. 9): four channels of a turbulent planar jet
// flame, all analytic. A wrinkling displacement ξ(x) = y + e(x)·Σ b_k sin(k·x + φ_k) bends the
// jet's two shear layers; mixture fraction Z = ½[tanh((ξ + h)/δ) − tanh((ξ − h)/δ)]; an
// entropy-like flamelet variable peaks on the stoichiometric surface Z = Z_st and is modulated
// by a random extinction field; vorticity is tanh(|∇×u|/ω_ref) of the jet's velocity (shear
// profile in ξ plus small-scale modes, analytic Jacobian); a second mixture fraction marks a
// lower co-flow stream with its own wrinkling.
#pragma once

#include <vector>

#include "data_gen/cosine_field.h"
#include "data_gen/flow_terms.h"
#include "data_gen/generator.h"

namespace peakcast::datagen {

struct CombustionModel {
  static constexpr int kChannels = 4;
  static constexpr double kLx = 2.0, kLy = 1.5, kLz = 1.0;  ///< physical box [0,2]×[−.75,.75]×[0,1]
  static constexpr double kH = 0.2, kDelta = 0.025;          ///< jet half-width, scalar layer thickness
  static constexpr double kDeltaU = 0.05;                   ///< velocity layer thickness
  static constexpr double kZst = 0.42, kFlameWidth = 0.12;  ///< flamelet: exp(−(Z − Z_st)²/(2w²))
  static constexpr double kH2 = 0.32, kDelta2 = 0.06;        ///< co-flow interface of Z2

  struct Wrinkle {
    glm::dvec3 k;
    double b, phase;
  };
  std::vector<Wrinkle> wrinkles, wrinkles2;
  CosineField extinction;
  std::vector<FourierMode> modes;
  double omegaRef = 10.0;

  /// Growth of the wrinkling downstream, e(X) = 0.3 + 0.35 X.
  template <class T>
  static T growth(const T& X) { return 0.3 + 0.35 * X; }

  /// Σ b sin(k·x + φ) and its gradient.
  template <class T>
  static void wrinkleSum(const std::vector<Wrinkle>& w, const Vec3<T>& p, T& s, Vec3<T>& g) {
    using std::cos;
    using std::sin;
    s = T(0.0);
    g = Vec3<T>(T(0.0), T(0.0), T(0.0));
    for (const Wrinkle& k : w) {
      const T arg = k.k.x * p.x + k.k.y * p.y + k.k.z * p.z + k.phase;
      s = s + k.b * sin(arg);
      const T c = k.b * cos(arg);
      g = Vec3<T>(g.x + c * k.k.x, g.y + c * k.k.y, g.z + c * k.k.z);
    }
  }

  template <class T>
  void eval(const Vec3<T>& q, T* out) const {
    using std::exp;
    using std::sqrt;
    using std::tanh;
    const Vec3<T> p(q.x * kLx, (q.y - 0.5) * kLy, q.z * kLz);
    T S;
    Vec3<T> gS;
    wrinkleSum(wrinkles, p, S, gS);
    const T e = growth(p.x);
    const T xi = p.y + e * S;
    // Mixture fraction and the flamelet entropy-like variable.
    const T Z = 0.5 * (tanh((xi + kH) / kDelta) - tanh((xi - kH) / kDelta));
    const T dZ = Z - kZst;
    const T flame = exp(-(dZ * dZ) * (0.5 / (kFlameWidth * kFlameWidth)));
    out[0] = Z;
    out[1] = flame * (0.55 + 0.45 * tanh(1.5 * extinction.eval(p)));
    // Velocity: u_x = P(ξ) with thicker layers, plus modes under exp(−y²/(2·0.3²)) e(X).
    FlowSample<T> s;
    {
      const T ta = tanh((xi + kH) / kDeltaU), tb = tanh((xi - kH) / kDeltaU);
      const T P = 0.5 * (ta - tb);
      const T dP = (0.5 / kDeltaU) * ((1.0 - ta * ta) - (1.0 - tb * tb));
      const Vec3<T> gradXi(S * 0.35 + e * gS.x, 1.0 + e * gS.y, e * gS.z);
      Mat3T<T> Jv;
      addTerm(s, P, Vec3<T>(dP * gradXi.x, dP * gradXi.y, dP * gradXi.z), Vec3<T>(T(1.0), T(0.0), T(0.0)), Jv);
    }
    {
      Vec3<T> v;
      Mat3T<T> Jv;
      modeSum(modes, p, v, Jv);
      constexpr double is2 = 1.0 / (0.3 * 0.3);
      const T g = exp(-0.5 * (p.y * p.y) * is2);
      const T phi = g * e;
      addTerm(s, phi, Vec3<T>(g * 0.35, -phi * p.y * is2, T(0.0)), v, Jv);
    }
    const Vec3<T> w = curl(s.J);
    out[2] = tanh(sqrt(w.x * w.x + w.y * w.y + w.z * w.z) / omegaRef);
    // Second mixture fraction: the lower co-flow, 1 below its own wrinkled interface.
    T S2;
    Vec3<T> gS2;
    wrinkleSum(wrinkles2, p, S2, gS2);
    const T xi2 = xi + 0.6 * e * S2;
    out[3] = 0.5 - 0.5 * tanh((xi2 + kH2) / kDelta2);
  }
  static CombustionModel make(std::uint64_t seed, const Params& params);
};

const Generator& combustion4Generator();

}  // namespace peakcast::datagen
