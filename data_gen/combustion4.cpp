#include "data_gen/combustion4.h"

#include <cmath>

#include "data_gen/rng.h"
#include "data_gen/templated_field.h"

namespace peakcast::datagen {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;
enum Stream : std::uint64_t { kWrinkles = 31, kWrinkles2 = 32, kExtinction = 33, kModes = 34 };

// Wavelengths λ log-uniform in [λ0, λ1], amplitude ∝ λ (equal slopes), isotropic directions.
std::vector<CombustionModel::Wrinkle> makeWrinkles(std::uint64_t seed, std::uint64_t stream, int count, double l0,
                                                double l1, double amp) {
  Draws d(seed, stream);
  std::vector<CombustionModel::Wrinkle> w;
  for (int m = 0; m < count; ++m) {
    const double l = l0 * std::pow(l1 / l0, d.uniform());
    const double u1 = d.uniform(), u2 = d.uniform();
    w.push_back({(kTwoPi / l) * unitVector(u1, u2), amp * l / std::sqrt(double(count)), kTwoPi * d.uniform()});
  }
  return w;
}

class Combustion4 final : public Generator {
 public:
  std::string name() const override { return "combustion4"; }
  std::string summary() const override {
    return "turbulent planar jet flame: mixture fraction, entropy-like, vorticity, second mixture fraction (paper Fig. 9)";
  }
  std::vector<ChannelInfo> channels() const override {
    return {{"mixture_fraction", 0.0, 1.0, "Z = (tanh((xi+h)/delta) - tanh((xi-h)/delta))/2"},
            {"entropy", 0.0, 1.0, "flamelet exp(-(Z-Z_st)^2/(2w^2)) times extinction factor in (0.1, 1)"},
            {"vorticity", 0.0, 1.0, "tanh(|curl u| / vorticity_scale)"},
            {"mixture_fraction_2", 0.0, 1.0, "co-flow fraction (1 - tanh((xi2+h2)/delta2))/2"}};
  }
  glm::ivec3 fullDims() const override { return {256, 192, 128}; }
  glm::ivec3 smallDims() const override { return {64, 48, 32}; }
  std::vector<ParamSpec> params() const override {
    return {{"wrinkles", 20, 0, 1024, true, "modes of the flame-sheet wrinkling"},
            {"modes", 24, 0, 1024, true, "small-scale velocity modes"},
            {"wrinkle_amplitude", 0.25, 0.0, 10.0, false, "wrinkle slope scale"},
            {"vorticity_scale", 10.0, 1e-6, 1e6, false, "omega_ref of the vorticity channel"}};
  }
  std::unique_ptr<Field> field(std::uint64_t seed, const Params& p) const override {
    return std::make_unique<TemplatedField<CombustionModel>>(CombustionModel::make(seed, p));
  }
};

}  // namespace

CombustionModel CombustionModel::make(std::uint64_t seed, const Params& p) {
  CombustionModel m;
  const int nw = int(p.at("wrinkles"));
  const double amp = p.at("wrinkle_amplitude");
  m.wrinkles = makeWrinkles(seed, kWrinkles, nw, 0.08, 0.5, amp);
  m.wrinkles2 = makeWrinkles(seed, kWrinkles2, nw, 0.06, 0.3, amp);
  m.extinction = makeCosineField(seed, kExtinction, 16, 1.0, 6.0, 0.5);
  m.omegaRef = p.at("vorticity_scale");
  Draws d(seed, kModes);
  m.modes = kolmogorovModes(d, int(p.at("modes")), kTwoPi / 0.4, kTwoPi / 0.05, 0.06);
  return m;
}

const Generator& combustion4Generator() {
  static const Combustion4 g;
  return g;
}

}  // namespace peakcast::datagen
