#include "data_gen/ftle_pair.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "data_gen/grid_sampling.h"
#include "data_gen/rng.h"

namespace peakcast::datagen {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;

}  // namespace

glm::dvec3 DoubleGyre3d::velocity(const glm::dvec3& p, double t) const {
  constexpr double kPi = 3.14159265358979323846;
  const double a = epsilon * std::sin(omega * t + kappa * p.z), b = 1.0 - 2.0 * a;
  const double f = (a * p.x + b) * p.x, dfdx = 2.0 * a * p.x + b;
  const double spf = std::sin(kPi * f), cpf = std::cos(kPi * f);
  const double spy = std::sin(kPi * p.y), cpy = std::cos(kPi * p.y);
  return {-kPi * A * spf * cpy, kPi * A * cpf * spy * dfdx, W * std::sin(kPi * p.z) * std::cos(kPi * p.x)};
}

glm::dvec3 DoubleGyre3d::flowMap(const glm::dvec3& p0, double t0, double duration, int steps) const {
  const double h = duration / double(steps);
  glm::dvec3 p = p0;
  for (int s = 0; s < steps; ++s) {
    const double t = t0 + h * double(s);
    const glm::dvec3 k1 = velocity(p, t);
    const glm::dvec3 k2 = velocity(p + (0.5 * h) * k1, t + 0.5 * h);
    const glm::dvec3 k3 = velocity(p + (0.5 * h) * k2, t + 0.5 * h);
    const glm::dvec3 k4 = velocity(p + h * k3, t + h);
    p += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return p;
}

double largestSymmetricEigenvalue(const double m[9]) {
  // Smith (1961): eigenvalues of a symmetric 3×3 matrix from the trace, the deviator's norm
  // and its determinant.
  const double a00 = m[0], a11 = m[4], a22 = m[8], a01 = m[1], a02 = m[2], a12 = m[5];
  const double p1 = a01 * a01 + a02 * a02 + a12 * a12;
  const double q = (a00 + a11 + a22) / 3.0;
  if (p1 <= 1e-300 * (q * q + 1e-300)) return std::max({a00, a11, a22});
  const double b00 = a00 - q, b11 = a11 - q, b22 = a22 - q;
  const double p2 = b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * p1;
  const double p = std::sqrt(p2 / 6.0);
  const double det = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02);
  const double r = std::clamp(det / (2.0 * p * p * p), -1.0, 1.0);
  const double phi = std::acos(r) / 3.0;
  return q + 2.0 * p * std::cos(phi);
}

std::vector<double> ftleField(const DoubleGyre3d& flow, const glm::ivec3& dims, double t0, double duration,
                              int steps) {
  // Flow map on the grid plus one ghost layer, so every node has central differences.
  const glm::ivec3 pd = dims + 2;
  const glm::dvec3 lo(DoubleGyre3d::kLo[0], DoubleGyre3d::kLo[1], DoubleGyre3d::kLo[2]);
  const glm::dvec3 hi(DoubleGyre3d::kHi[0], DoubleGyre3d::kHi[1], DoubleGyre3d::kHi[2]);
  const glm::dvec3 h = (hi - lo) / glm::dvec3(dims - 1);
  std::vector<glm::dvec3> phi(std::size_t(pd.x) * pd.y * pd.z);
  forEachSlice(pd.z, [&](int k) {
    for (int j = 0; j < pd.y; ++j)
      for (int i = 0; i < pd.x; ++i) {
        const glm::dvec3 p0 = lo + glm::dvec3(double(i - 1), double(j - 1), double(k - 1)) * h;
        phi[(std::size_t(k) * pd.y + j) * pd.x + i] = flow.flowMap(p0, t0, duration, steps);
      }
  });
  std::vector<double> out(std::size_t(dims.x) * dims.y * dims.z);
  const double invT = 1.0 / std::abs(duration);
  forEachSlice(dims.z, [&](int k) {
    auto at = [&](int i, int j, int kk) { return phi[(std::size_t(kk + 1) * pd.y + (j + 1)) * pd.x + (i + 1)]; };
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        // F = ∂Φ/∂x0, column c from the central difference along axis c.
        const glm::dvec3 cols[3] = {(at(i + 1, j, k) - at(i - 1, j, k)) / (2.0 * h.x),
                                    (at(i, j + 1, k) - at(i, j - 1, k)) / (2.0 * h.y),
                                    (at(i, j, k + 1) - at(i, j, k - 1)) / (2.0 * h.z)};
        double c[9];
        for (int r = 0; r < 3; ++r)
          for (int s = 0; s < 3; ++s)
            c[3 * r + s] = cols[r].x * cols[s].x + cols[r].y * cols[s].y + cols[r].z * cols[s].z;
        const double lmax = std::max(largestSymmetricEigenvalue(c), std::numeric_limits<double>::min());
        out[(std::size_t(k) * dims.y + j) * dims.x + i] = 0.5 * std::log(lmax) * invT;
      }
  });
  return out;
}

namespace {

class FtlePair final : public Generator {
 public:
  std::string name() const override { return "ftle-pair"; }
  std::string summary() const override {
    return "forward/backward FTLE of a 3D time-periodic double gyre, RK4 flow maps on the grid (paper Fig. 5)";
  }
  std::vector<ChannelInfo> channels() const override {
    return {{"ftle_forward", 0.0, 1.0, "forward FTLE over [t0, t0+T], min-max normalised over the grid"},
            {"ftle_backward", 0.0, 1.0, "backward FTLE over [t0, t0-T], min-max normalised over the grid"}};
  }
  glm::ivec3 fullDims() const override { return {160, 80, 80}; }
  glm::ivec3 smallDims() const override { return {32, 16, 16}; }
  std::vector<ParamSpec> params() const override {
    return {{"time", 6.0, 1e-3, 1000.0, false, "integration time T (both directions)"},
            {"steps", 24, 1, 100000, true, "RK4 steps over T"},
            {"t0", 0.0, -1e6, 1e6, false, "start time (the seed adds a fraction of the forcing period)"},
            {"amplitude", 0.1, 0.0, 10.0, false, "A"},
            {"epsilon", 0.25, 0.0, 10.0, false, "forcing amplitude"},
            {"omega", 0.6283185307179586, 0.0, 100.0, false, "forcing angular frequency"},
            {"kappa", 3.14159265358979323846, 0.0, 100.0, false, "forcing phase per unit z"},
            {"w", 0.05, 0.0, 10.0, false, "W of the cross-layer stirring"}};
  }
  Volume sample(const Request& r) const override {
    DoubleGyre3d flow;
    flow.A = r.params.at("amplitude");
    flow.epsilon = r.params.at("epsilon");
    flow.omega = r.params.at("omega");
    flow.kappa = r.params.at("kappa");
    flow.W = r.params.at("w");
    // The seed shifts the time window by a seeded fraction of the forcing period, so seeds give
    // different (equally valid) snapshots of one flow.
    const double period = flow.omega > 0.0 ? kTwoPi / flow.omega : 1.0;
    const double t0 = r.params.at("t0") + period * uniform01(hash3(r.seed, 0x46544c45ull, 0));
    const double T = r.params.at("time");
    const int steps = int(r.params.at("steps"));
    Volume v;
    v.dims = r.dims;
    for (const std::string& name : r.channels) {
      const bool forward = name == "ftle_forward";
      const std::vector<double> f = ftleField(flow, r.dims, t0, forward ? T : -T, steps);
      double lo = f[0], hi = f[0];
      for (double x : f) lo = std::min(lo, x), hi = std::max(hi, x);
      const double scale = hi > lo ? 1.0 / (hi - lo) : 0.0;
      Channel ch;
      ch.name = name;
      ch.data.resize(f.size());
      for (std::size_t n = 0; n < f.size(); ++n) ch.data[n] = float((f[n] - lo) * scale);
      sanitizeChannel(ch);
      v.channels.push_back(std::move(ch));
    }
    return v;
  }
};

}  // namespace

const Generator& ftlePairGenerator() {
  static const FtlePair g;
  return g;
}

}  // namespace peakcast::datagen
