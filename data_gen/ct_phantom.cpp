#include "data_gen/ct_phantom.h"

#include <algorithm>
#include <cmath>

#include "data_gen/grid_sampling.h"
#include "data_gen/rng.h"
#include "data_gen/templated_field.h"

namespace peakcast::datagen {

namespace {

constexpr double kPi = 3.14159265358979323846;
enum Stream : std::uint64_t { kShapes = 21, kNoise = 22 };

// Material values (fraction of full scale): air 0.04 (above 0, so the noise is not clipped),
// soft tissue 0.30, bone 0.85, brain 0.42, CSF 0.33, lesion 0.60, implant 0.97.
constexpr double kAir = 0.04, kSoft = 0.30, kBone = 0.85, kBrain = 0.42, kCsf = 0.33, kLesion = 0.60, kImplant = 0.97;

}  // namespace

PhantomModel PhantomModel::make(std::uint64_t seed, const Params& p) {
  PhantomModel m;
  m.blur = p.at("blur");
  m.base = kAir;
  // Small seeded jitter of the anatomy: every seed is a different "patient".
  Draws d(seed, kShapes);
  auto j = [&](double scale) { return 1.0 + scale * d.uniform(-1.0, 1.0); };
  const double tilt = 0.08 * d.uniform(-1.0, 1.0);
  m.parts.push_back({{0.0, 0.0, 0.0}, {0.72 * j(0.03), 0.86 * j(0.03), 0.90 * j(0.02)}, tilt, kSoft - kAir});
  m.parts.push_back({{0.0, 0.02, 0.05}, {0.64 * j(0.02), 0.78 * j(0.02), 0.82 * j(0.02)}, tilt, kBone - kSoft});
  m.parts.push_back({{0.0, 0.02, 0.06}, {0.58 * j(0.02), 0.72 * j(0.02), 0.75 * j(0.02)}, tilt, kBrain - kBone});
  const double vt = (15.0 + 5.0 * d.uniform(-1.0, 1.0)) * kPi / 180.0;
  m.parts.push_back({{-0.11, 0.05, 0.12}, {0.07 * j(0.1), 0.24 * j(0.1), 0.11 * j(0.1)}, tilt + vt, kCsf - kBrain});
  m.parts.push_back({{0.11, 0.05, 0.12}, {0.07 * j(0.1), 0.24 * j(0.1), 0.11 * j(0.1)}, tilt - vt, kCsf - kBrain});
  const double lx = d.uniform(0.2, 0.35), ly = d.uniform(-0.45, -0.25), lz = d.uniform(0.1, 0.3);
  m.parts.push_back({{lx, ly, lz}, {0.09 * j(0.2), 0.09 * j(0.2), 0.09 * j(0.2)}, 0.0, kLesion - kBrain});
  const double ix = d.uniform(-0.4, -0.25), iy = d.uniform(0.2, 0.4), iz = d.uniform(-0.45, -0.3);
  m.parts.push_back({{ix, iy, iz}, {0.05, 0.05, 0.05}, 0.0, kImplant - kBrain});
  return m;
}

double phantomNoise(std::uint64_t seed, int i, int j, int k) {
  // 3×3×3 binomial weights (1 2 1)^⊗3 / 64; Σw² = (6/16)^3, so dividing by √ of it gives
  // unit variance.
  constexpr double kW[3] = {0.25, 0.5, 0.25};
  constexpr double kNorm = 4.3546484636842;  // 1/√((3/8)^3)
  double s = 0.0;
  for (int c = -1; c <= 1; ++c)
    for (int b = -1; b <= 1; ++b)
      for (int a = -1; a <= 1; ++a) {
        const std::uint64_t node = (std::uint64_t(std::uint32_t(k + c)) << 42) ^
                                   (std::uint64_t(std::uint32_t(j + b)) << 21) ^ std::uint64_t(std::uint32_t(i + a));
        const std::uint64_t h1 = hash3(seed, kNoise, 2 * node), h2 = hash3(seed, kNoise, 2 * node + 1);
        s += kW[a + 1] * kW[b + 1] * kW[c + 1] * normalFrom(h1, h2);
      }
  return s * kNorm;
}

namespace {

class CtPhantom final : public Generator {
 public:
  std::string name() const override { return "ct-phantom"; }
  std::string summary() const override {
    return "noisy CT head phantom of nested blurred ellipsoids, quantised to 8 or 16 bits (paper Fig. 8)";
  }
  std::vector<ChannelInfo> channels() const override {
    return {{"value", 0.0, 65535.0,
             "round((2^bits - 1) clamp(v + noise sigma n, 0, 1)), v the blurred phantom in [0, 1]"}};
  }
  glm::ivec3 fullDims() const override { return {256, 256, 256}; }
  glm::ivec3 smallDims() const override { return {48, 48, 48}; }
  std::vector<ParamSpec> params() const override {
    return {{"bits", 16, 8, 16, true, "quantisation: 8 (uint8) or 16 (uint16)"},
            {"noise", 0.015, 0.0, 1.0, false, "noise standard deviation, fraction of full scale"},
            {"blur", 0.01, 1e-4, 1.0, false, "boundary blur sigma_b (box = [-1,1]^3)"}};
  }
  Status check(const Params& p, const std::string& where) const override {
    const double b = p.at("bits");
    if (b != 8.0 && b != 16.0) return Status::badInput(where + ": bits must be 8 or 16");
    return Status::ok();
  }
  std::string storedType(const Params& p) const override { return p.at("bits") == 8.0 ? "uint8" : "uint16"; }
  std::unique_ptr<Field> field(std::uint64_t seed, const Params& p) const override {
    return std::make_unique<TemplatedField<PhantomModel>>(PhantomModel::make(seed, p));
  }
  Volume sample(const Request& r) const override {
    const PhantomModel m = PhantomModel::make(r.seed, r.params);
    const double full = std::ldexp(1.0, int(r.params.at("bits"))) - 1.0;
    const double sigma = r.params.at("noise");
    Volume v;
    v.dims = r.dims;
    Channel ch;
    ch.name = "value";
    ch.data.resize(v.nodeCount());
    forEachSlice(r.dims.z, [&](int k) {
      double out = 0.0;
      for (int j = 0; j < r.dims.y; ++j)
        for (int i = 0; i < r.dims.x; ++i) {
          const Vec3<double> q(nodeCoord(i, r.dims.x), nodeCoord(j, r.dims.y), nodeCoord(k, r.dims.z));
          m.eval(q, &out);
          const double noisy = out + (sigma > 0.0 ? sigma * phantomNoise(r.seed, i, j, k) : 0.0);
          ch.data[(std::size_t(k) * r.dims.y + j) * r.dims.x + i] = float(std::nearbyint(std::clamp(noisy, 0.0, 1.0) * full));
        }
    });
    sanitizeChannel(ch);
    v.channels.push_back(std::move(ch));
    return v;
  }
};

}  // namespace

const Generator& ctPhantomGenerator() {
  static const CtPhantom g;
  return g;
}

}  // namespace peakcast::datagen
