#include "data_gen/vortex_jet.h"

#include <cmath>

#include "data_gen/rng.h"
#include "data_gen/templated_field.h"

namespace peakcast::datagen {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;

// Draw streams, one per kind of random part (rng.h).
enum Stream : std::uint64_t { kSwirl = 1, kRings = 2, kTubes = 3, kModes = 4 };

struct VortexJetModel {
  static constexpr int kChannels = 2;
  VortexJetFlow flow;
  template <class T>
  void eval(const Vec3<T>& q, T* out) const {
    flow.channels(VortexJetFlow::physical(q), out);
  }
};

class VortexJet final : public Generator {
 public:
  std::string name() const override { return "vortex-jet"; }
  std::string summary() const override {
    return "swirling jet of vortex rings/tubes of both helicity signs plus small-scale modes (paper Fig. 1)";
  }
  std::vector<ChannelInfo> channels() const override {
    return {{"vorticity", 0.0, 1.0, "tanh(|curl u| / vorticity_scale)"},
            {"helicity", -1.0, 1.0, "normalised helicity u.w / sqrt((|u|^2 + 0.02^2)(|w|^2 + 0.05^2))"}};
  }
  glm::ivec3 fullDims() const override { return {192, 192, 256}; }
  glm::ivec3 smallDims() const override { return {48, 48, 64}; }
  std::vector<ParamSpec> params() const override {
    return {{"rings", 6, 0, 64, true, "vortex rings along the jet"},
            {"tubes", 18, 0, 256, true, "vortex tubes of random orientation and sign"},
            {"modes", 32, 0, 1024, true, "small-scale Fourier modes"},
            {"swirl", 1.2, 0.0, 100.0, false, "amplitude S of the alternating axial swirl"},
            {"vorticity_scale", 6.0, 1e-6, 1e6, false, "omega_ref of the vorticity channel"}};
  }
  std::unique_ptr<Field> field(std::uint64_t seed, const Params& p) const override {
    return std::make_unique<TemplatedField<VortexJetModel>>(VortexJetModel{VortexJetFlow::make(seed, p)});
  }
};

}  // namespace

VortexJetFlow VortexJetFlow::make(std::uint64_t seed, const Params& p) {
  VortexJetFlow f;
  f.omegaRef = p.at("vorticity_scale");
  f.jet = JetCore{1.0, 0.35};
  {
    Draws d(seed, kSwirl);
    f.swirl = AxialSwirl{p.at("swirl"), 0.35, kTwoPi / 1.6, kTwoPi * d.uniform()};
  }
  {
    Draws d(seed, kRings);
    const int n = int(p.at("rings"));
    for (int k = 0; k < n; ++k) {
      VortexRing r;
      const double t = n > 1 ? double(k) / double(n - 1) : 0.5;
      r.z0 = 0.5 + 3.0 * t + d.uniform(-0.1, 0.1);
      r.R = 0.38 * (1.0 + 0.5 * t) * d.uniform(0.9, 1.1);
      r.c = 0.07 + 0.03 * t;
      r.omega = d.uniform(2.5, 3.5);  // the shear layer rolls up one way...
      r.W = d.sign() * d.uniform(0.8, 1.6);  // ...with swirl of either sense
      f.rings.push_back(r);
    }
  }
  {
    Draws d(seed, kTubes);
    const int n = int(p.at("tubes"));
    for (int k = 0; k < n; ++k) {
      VortexTube t;
      const double r = d.uniform(0.1, 0.7), th = kTwoPi * d.uniform();
      t.c = glm::dvec3(r * std::cos(th), r * std::sin(th), d.uniform(0.6, 3.7));
      const double u1 = d.uniform(), u2 = d.uniform();
      t.a = unitVector(u1, u2);
      t.rc = d.uniform(0.05, 0.1);
      t.L = d.uniform(0.25, 0.6);
      t.omega = d.sign() * d.uniform(3.0, 6.0);
      t.W = d.sign() * d.uniform(0.5, 1.5);
      f.tubes.push_back(t);
    }
  }
  {
    Draws d(seed, kModes);
    f.modes = kolmogorovModes(d, int(p.at("modes")), kTwoPi / 0.6, kTwoPi / 0.12, 0.08);
  }
  return f;
}

const Generator& vortexJetGenerator() {
  static const VortexJet g;
  return g;
}

}  // namespace peakcast::datagen
