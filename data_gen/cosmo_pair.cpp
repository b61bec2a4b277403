#include "data_gen/cosmo_pair.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "data_gen/dual.h"
#include "data_gen/flow_terms.h"
#include "data_gen/rng.h"
#include "data_gen/templated_field.h"

namespace peakcast::datagen {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;
enum Stream : std::uint64_t { kCommon = 11, kScatter = 12, kHalos = 13 };

// ∫_{-1}^{1} (1 − t²)^4 dt: a line of blobs of radius R spaced s sums to ≈ R·this/s on its axis.
constexpr double kKernelLineIntegral = 256.0 / 315.0;

}  // namespace

void BlobSet::build() {
  double rmax = 0.0;
  for (const Blob& b : blobs) rmax = std::max(rmax, b.R);
  cells = rmax > 0.0 ? std::clamp(int(1.0 / rmax), 1, 64) : 1;
  bins.assign(std::size_t(cells) * cells * cells, {});
  for (std::size_t n = 0; n < blobs.size(); ++n) {
    const Blob& b = blobs[n];
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::clamp(int(std::floor((b.c[a] - b.R) * cells)), 0, cells - 1);
      hi[a] = std::clamp(int(std::floor((b.c[a] + b.R) * cells)), 0, cells - 1);
    }
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) bins[(std::size_t(z) * cells + y) * cells + x].push_back(int(n));
  }
}

CosmoModel CosmoModel::make(std::uint64_t seed, const Params& p) {
  CosmoModel m;
  const int modes = int(p.at("modes"));
  m.common = makeCosineField(seed, kCommon, modes, 1.5, 40.0, 0.6);
  m.scatter = makeCosineField(seed, kScatter, std::max(1, (3 * modes) / 4), 4.0, 48.0, 0.3);
  m.bias = p.at("bias");
  m.scatterAmp = p.at("scatter");
  m.logScale = p.at("log_scale");
  // Halos: random points; filaments join each halo to its two nearest neighbours (shorter than
  // 0.45), as a line of overlapping blobs.
  Draws d(seed, kHalos);
  const int nh = int(p.at("halos"));
  std::vector<glm::dvec3> centres;
  for (int h = 0; h < nh; ++h) {
    const double x = d.uniform(), y = d.uniform(), z = d.uniform();
    centres.emplace_back(x, y, z);
    m.halos.blobs.push_back({centres.back(), d.uniform(0.03, 0.07), 1.0});
  }
  std::set<std::pair<int, int>> edges;
  for (int a = 0; a < nh; ++a) {
    std::vector<std::pair<double, int>> byDistance;
    for (int b = 0; b < nh; ++b)
      if (b != a) {
        const glm::dvec3 e = centres[b] - centres[a];
        byDistance.emplace_back(std::sqrt(e.x * e.x + e.y * e.y + e.z * e.z), b);
      }
    std::sort(byDistance.begin(), byDistance.end());
    for (std::size_t n = 0; n < byDistance.size() && n < 2; ++n)
      if (byDistance[n].first < 0.45) edges.emplace(std::min(a, byDistance[n].second), std::max(a, byDistance[n].second));
  }
  constexpr double kFilamentRadius = 0.035, kSpacing = 0.6 * kFilamentRadius;
  const double blobA = kSpacing / (kFilamentRadius * kKernelLineIntegral);
  for (const auto& [a, b] : edges) {
    const glm::dvec3 e = centres[b] - centres[a];
    const double len = std::sqrt(e.x * e.x + e.y * e.y + e.z * e.z);
    const int n = std::max(1, int(std::ceil(len / kSpacing)));
    for (int s = 0; s <= n; ++s) m.filaments.blobs.push_back({centres[a] + (double(s) / n) * e, kFilamentRadius, blobA});
  }
  m.halos.build();
  m.filaments.build();
  return m;
}

namespace {

class CosmoPair final : public Generator {
 public:
  std::string name() const override { return "cosmo-pair"; }
  std::string summary() const override {
    return "correlated lognormal gas and dark-matter densities with halos and filaments (paper Fig. 7)";
  }
  std::vector<ChannelInfo> channels() const override {
    return {{"density", 0.0, 1.0, "gas density sigmoid(ln rho / log_scale), rho lognormal"},
            {"dark_matter", 0.0, 1.0, "dark-matter density sigmoid(ln rho / log_scale), rho lognormal"}};
  }
  glm::ivec3 fullDims() const override { return {160, 160, 160}; }
  glm::ivec3 smallDims() const override { return {40, 40, 40}; }
  std::vector<ParamSpec> params() const override {
    return {{"halos", 40, 0, 2000, true, "halo count (filaments join nearest neighbours)"},
            {"modes", 64, 1, 4096, true, "Fourier modes of the common field (3/4 as many for the scatter)"},
            {"bias", 0.85, 0.0, 10.0, false, "gas response to the common field relative to dark matter"},
            {"scatter", 0.45, 0.0, 10.0, false, "amplitude of the independent small-scale gas field"},
            {"log_scale", 2.5, 1e-3, 100.0, false, "s of the channel map sigmoid(ln rho / s)"}};
  }
  std::unique_ptr<Field> field(std::uint64_t seed, const Params& p) const override {
    return std::make_unique<TemplatedField<CosmoModel>>(CosmoModel::make(seed, p));
  }
};

}  // namespace

const Generator& cosmoPairGenerator() {
  static const CosmoPair g;
  return g;
}

}  // namespace peakcast::datagen
