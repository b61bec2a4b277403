#include "data_gen/marschner_lobb.h"

#include <cmath>

#include "data_gen/templated_field.h"

namespace peakcast::datagen {

namespace {

constexpr double kPi = 3.14159265358979323846;

// ρ_ML of §12.4: (1 − sin(πz/2) + α(1 + cos(2π f_M cos(πr/2)))) / (2(1 + α)), r = √(x² + y²).
struct MarschnerLobbModel {
  static constexpr int kChannels = 2;
  double fM = 6.0, alpha = 0.25;

  template <class T>
  T rho(const T& x, const T& y, const T& z) const {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const T r = sqrt(x * x + y * y);
    const T rhoR = cos(2.0 * kPi * fM * cos(0.5 * kPi * r));
    return (1.0 - sin(0.5 * kPi * z) + alpha * (1.0 + rhoR)) / (2.0 * (1.0 + alpha));
  }
  template <class T>
  void eval(const Vec3<T>& q, T* out) const {
    const T x = 2.0 * q.x - 1.0, y = 2.0 * q.y - 1.0, z = 2.0 * q.z - 1.0;
    out[0] = rho(x, y, z);
    out[1] = rho(y, z, x);
  }
};

class MarschnerLobb final : public Generator {
 public:
  std::string name() const override { return "marschner-lobb"; }
  std::string summary() const override {
    return "Marschner-Lobb test signal (docs/algorithms.md §12.4), plus its (y,z,x) permutation";
  }
  std::vector<ChannelInfo> channels() const override {
    return {{"value", 0.0, 1.0, "rho_ML(x, y, z), box mapped onto [-1,1]^3"},
            {"value_yzx", 0.0, 1.0, "rho_ML(y, z, x) (C6)"}};
  }
  glm::ivec3 fullDims() const override { return {128, 128, 128}; }
  glm::ivec3 smallDims() const override { return {41, 41, 41}; }
  std::vector<ParamSpec> params() const override {
    return {{"frequency", 6.0, 0.0, 1000.0, false, "f_M"}, {"alpha", 0.25, 0.0, 1000.0, false, "alpha"}};
  }
  std::unique_ptr<Field> field(std::uint64_t, const Params& p) const override {
    MarschnerLobbModel m;
    m.fM = p.at("frequency");
    m.alpha = p.at("alpha");
    return std::make_unique<TemplatedField<MarschnerLobbModel>>(m);
  }
};

}  // namespace

const Generator& marschnerLobbGenerator() {
  static const MarschnerLobb g;
  return g;
}

}  // namespace peakcast::datagen
