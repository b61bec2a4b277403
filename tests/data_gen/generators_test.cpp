// data_gen generators: stable checksums at any thread count, seeds, analytic gradients against
// central differences, documented ranges, and the measured properties that make each scenario
// hard.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <tbb/global_control.h>

#include "data_gen/flow_terms.h"
#include "data_gen/ftle_pair.h"
#include "data_gen/generator.h"
#include "data_gen/rng.h"
#include "data_gen/vortex_jet.h"
#include "volume/analytic.h"

namespace peakcast::datagen {
namespace {

Volume generateSmall(const Generator& g, std::uint64_t seed = 1, Params params = {}) {
  Request r;
  r.dims = g.smallDims();
  r.seed = seed;
  r.params = std::move(params);
  Expected<Volume> v = generate(g, r, g.name());
  EXPECT_TRUE(v) << v.status().message();
  return v ? std::move(v.value()) : Volume();
}

const Generator& byName(const char* name) {
  const Generator* g = findGenerator(name);
  EXPECT_NE(g, nullptr) << name;
  return *g;
}

// FNV-1a 64 of each generator's small preset at seed 1 (volumeChecksum), recorded from this
// build (Debian 12, GCC, glibc libm). They change only when a generator's definition changes;
// update them together with data_gen/README.md.
struct Recorded {
  const char* name;
  const char* checksum;
};
constexpr Recorded kChecksums[] = {
    {"marschner-lobb", "78b6f5782508bd7c"}, {"vortex-jet", "9c34d49c5066e352"}, {"ftle-pair", "22b6d64fc710dd63"},
    {"cosmo-pair", "82cb6acca5352300"},  {"ct-phantom", "bfbf0e2fd8756e35"}, {"combustion4", "f4be6106ac33e822"},
};

TEST(DataGen, EveryGeneratorIsListedOnce) {
  ASSERT_EQ(generators().size(), std::size(kChecksums));
  for (const Recorded& r : kChecksums) EXPECT_NE(findGenerator(r.name), nullptr) << r.name;
  EXPECT_EQ(findGenerator("no-such"), nullptr);
}

TEST(DataGen, ChecksumsAreStableAndIndependentOfThreadCount) {
  for (const Recorded& r : kChecksums) {
    const Generator& g = byName(r.name);
    std::uint64_t one = 0, two = 0;
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
      one = volumeChecksum(generateSmall(g));
    }
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
      two = volumeChecksum(generateSmall(g));
    }
    EXPECT_EQ(one, two) << r.name << ": 1 and 2 threads differ";
    EXPECT_EQ(checksumHex(one), r.checksum) << r.name;
  }
}

TEST(DataGen, SameSeedSameDataOtherSeedOtherData) {
  for (const Generator* g : generators()) {
    if (g->name() == "marschner-lobb") continue;  // the test signal has no random part
    auto make = [&](std::uint64_t seed) {
      Request r;
      r.dims = {12, 10, 8};
      r.seed = seed;
      return *generate(*g, r, "test");
    };
    const Volume a = make(7), b = make(7), c = make(8);
    EXPECT_EQ(volumeChecksum(a), volumeChecksum(b)) << g->name();
    ASSERT_EQ(a.channels.size(), c.channels.size());
    for (std::size_t k = 0; k < a.channels.size(); ++k)
      EXPECT_NE(a.channels[k].data, c.channels[k].data) << g->name() << " " << a.channels[k].name;
  }
}

TEST(DataGen, ChannelsLieInTheirDocumentedRanges) {
  for (const Generator* g : generators()) {
    const Volume v = generateSmall(*g);
    const auto infos = g->channels();
    ASSERT_EQ(v.channels.size(), infos.size()) << g->name();
    for (std::size_t c = 0; c < infos.size(); ++c) {
      EXPECT_EQ(v.channels[c].name, infos[c].name);
      EXPECT_EQ(v.channels[c].sanitized.total(), 0u) << g->name();
      EXPECT_GE(v.channels[c].lo, infos[c].lo) << g->name() << " " << infos[c].name;
      EXPECT_LE(v.channels[c].hi, infos[c].hi) << g->name() << " " << infos[c].name;
      EXPECT_LT(v.channels[c].lo, v.channels[c].hi) << g->name() << " " << infos[c].name << " is constant";
    }
  }
  // ct-phantom: integers within its bit depth.
  for (int bits : {8, 16}) {
    const Volume v = generateSmall(byName("ct-phantom"), 1, {{"bits", bits}});
    const double full = std::ldexp(1.0, bits) - 1.0;
    for (float x : v.channels[0].data) {
      ASSERT_EQ(x, std::floor(x));
      ASSERT_LE(double(x), full);
      ASSERT_GE(x, 0.0f);
    }
  }
}

TEST(DataGen, ChannelSubsetsMatchTheFullVolume) {
  const Generator& g = byName("combustion4");
  const Volume all = generateSmall(g);
  Request r;
  r.dims = g.smallDims();
  r.channels = {"vorticity", "mixture_fraction"};
  Expected<Volume> some = generate(g, r, "test");
  ASSERT_TRUE(some) << some.status().message();
  ASSERT_EQ(some->channels.size(), 2u);
  EXPECT_EQ(some->channels[0].name, "vorticity");
  EXPECT_EQ(some->channels[0].data, all.channels[2].data);
  EXPECT_EQ(some->channels[1].data, all.channels[0].data);
}

// Central differences of the analytic value against its exact gradient. h = 1e-6 in box
// coordinates: the truncation error h²|f'''|/6 stays below 1e-6 relative for the highest
// wave numbers here (|k| ≤ 2π·50 per box), the rounding error ε|f|/h ≈ 1e-10.
constexpr double kFdStep = 1e-6;
constexpr double kFdTolerance = 2e-5;  // relative to 1 + |∇f|

TEST(DataGen, AnalyticGradientsMatchCentralDifferences) {
  for (const Generator* g : generators()) {
    const Params p = *resolveParams(*g, {}, "test");
    const std::unique_ptr<Field> f = g->field(3, p);
    if (!f) {
      EXPECT_EQ(g->name(), "ftle-pair");  // the only grid-only generator
      continue;
    }
    Draws d(99, 1);
    double worst = 0.0;
    int checked = 0;
    for (int n = 0; n < 200; ++n) {
      const glm::dvec3 q(d.uniform(0.02, 0.98), d.uniform(0.02, 0.98), d.uniform(0.02, 0.98));
      for (int c = 0; c < int(g->channels().size()); ++c) {
        // |ω| has no derivative where ω = 0: stay away from it.
        if (g->channels()[std::size_t(c)].name == "vorticity" && f->value(c, q) < 1e-3) continue;
        const glm::dvec3 grad = f->gradient(c, q);
        for (int a = 0; a < 3; ++a) {
          glm::dvec3 qp = q, qm = q;
          qp[a] += kFdStep;
          qm[a] -= kFdStep;
          const double fd = (f->value(c, qp) - f->value(c, qm)) / (2.0 * kFdStep);
          const double err = std::abs(fd - grad[a]) / (1.0 + glm::length(grad));
          worst = std::max(worst, err);
          EXPECT_LE(err, kFdTolerance) << g->name() << " channel " << c << " axis " << a << " at " << q.x << ","
                                       << q.y << "," << q.z << ": exact " << grad[a] << ", central " << fd;
        }
        ++checked;
      }
    }
    EXPECT_GT(checked, 150) << g->name();
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", worst);
    RecordProperty(g->name() + "_worst_fd_error", buf);
  }
}

TEST(DataGen, GridNodesAreTheFieldAtTheNodes) {
  for (const Generator* g : generators()) {
    const Params p = *resolveParams(*g, {}, "test");
    const std::unique_ptr<Field> f = g->field(1, p);
    if (!f || g->name() == "ct-phantom") continue;  // ct-phantom adds noise and quantises
    const Volume v = generateSmall(*g);
    const glm::ivec3 idx(v.dims.x / 3, v.dims.y / 2, v.dims.z - 2);
    const glm::dvec3 q = glm::dvec3(idx) / glm::dvec3(v.dims - 1);
    const std::size_t n = (std::size_t(idx.z) * v.dims.y + idx.y) * v.dims.x + idx.x;
    for (std::size_t c = 0; c < v.channels.size(); ++c)
      EXPECT_EQ(v.channels[c].data[n], float(f->value(int(c), q))) << g->name();
  }
}

TEST(DataGen, MarschnerLobbMatchesTheRenderersAnalyticField) {
  const Generator& g = byName("marschner-lobb");
  const Volume v = generateSmall(g);
  Volume box;
  box.dims = v.dims;
  const Channel ml = sampleToGrid(box, makeAnalyticChannel("value", FieldKind::kMarschnerLobb, AnalyticParams{}));
  AnalyticParams yzx;
  yzx.permuteYZX = true;
  const Channel ml2 = sampleToGrid(box, makeAnalyticChannel("value_yzx", FieldKind::kMarschnerLobb, yzx));
  double worst = 0.0;
  for (std::size_t n = 0; n < ml.data.size(); ++n) {
    worst = std::max(worst, double(std::abs(ml.data[n] - v.channels[0].data[n])));
    worst = std::max(worst, double(std::abs(ml2.data[n] - v.channels[1].data[n])));
  }
  EXPECT_LE(worst, 1e-6);  // same formula, float storage; evaluation order may differ
}

TEST(DataGen, VortexJetJacobianMatchesCentralDifferencesOfTheVelocity) {
  const Generator& g = byName("vortex-jet");
  const VortexJetFlow flow = VortexJetFlow::make(5, *resolveParams(g, {}, "test"));
  Draws d(5, 2);
  constexpr double h = 1e-6;
  for (int n = 0; n < 300; ++n) {
    const Vec3<double> p(d.uniform(-1.0, 1.0), d.uniform(-1.0, 1.0), d.uniform(0.2, 3.8));
    const FlowSample<double> s = flow.sample(p);
    double norm = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) norm = std::max(norm, std::abs(s.J.m[i][j]));
    for (int j = 0; j < 3; ++j) {
      Vec3<double> pp = p, pm = p;
      pp[j] += h;
      pm[j] -= h;
      const FlowSample<double> a = flow.sample(pp), b = flow.sample(pm);
      for (int i = 0; i < 3; ++i)
        ASSERT_NEAR((a.u[i] - b.u[i]) / (2.0 * h), s.J.m[i][j], 1e-6 * (1.0 + norm)) << "J" << i << j;
    }
  }
}

// What makes each scenario hard, measured on the small presets.

TEST(DataGenProperties, VortexJetHelicityTakesBothSignsInStrongVortices) {
  const Volume v = generateSmall(byName("vortex-jet"));
  std::size_t pos = 0, neg = 0, strong = 0;
  for (std::size_t n = 0; n < v.nodeCount(); ++n) {
    if (v.channels[0].data[n] < 0.6f) continue;  // high vorticity
    ++strong;
    pos += v.channels[1].data[n] > 0.5f;
    neg += v.channels[1].data[n] < -0.5f;
  }
  EXPECT_GT(strong, v.nodeCount() / 100);
  EXPECT_GT(pos, strong / 20) << "positive-helicity vortices";
  EXPECT_GT(neg, strong / 20) << "negative-helicity vortices";
}

double correlation(const std::vector<float>& a, const std::vector<float>& b) {
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= double(a.size());
  mb /= double(b.size());
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

TEST(DataGenProperties, CosmoFieldsAreCorrelatedButScattered) {
  const Volume v = generateSmall(byName("cosmo-pair"));
  const double r = correlation(v.channels[0].data, v.channels[1].data);
  RecordProperty("correlation", std::to_string(r));
  EXPECT_GT(r, 0.6);
  EXPECT_LT(r, 0.95);
  // "One quantity high relative to the other" happens both ways.
  std::size_t gasRich = 0, dmRich = 0;
  for (std::size_t n = 0; n < v.nodeCount(); ++n) {
    const float d = v.channels[0].data[n] - v.channels[1].data[n];
    gasRich += d > 0.1f;
    dmRich += d < -0.1f;
  }
  EXPECT_GT(gasRich, v.nodeCount() / 200);
  EXPECT_GT(dmRich, v.nodeCount() / 200);
}

TEST(DataGenProperties, FtleForwardAndBackwardDifferAndHaveRidges) {
  const Generator& g = byName("ftle-pair");
  const Volume v = generateSmall(g);
  double diff = 0.0;
  for (std::size_t n = 0; n < v.nodeCount(); ++n) diff += std::abs(v.channels[0].data[n] - v.channels[1].data[n]);
  EXPECT_GT(diff / double(v.nodeCount()), 0.1);
  // Raw FTLE: ridges stand well above the typical value.
  DoubleGyre3d flow;
  for (double T : {6.0, -6.0}) {
    std::vector<double> f = ftleField(flow, g.smallDims(), 0.0, T, 24);
    std::vector<double> sorted = f;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2], max = sorted.back();
    RecordProperty(T > 0 ? "forward_max_over_median" : "backward_max_over_median", std::to_string(max / median));
    EXPECT_GT(max, 2.0 * median) << "T = " << T;  // 2.5 measured on the small preset
  }
}

TEST(DataGenProperties, FtleOfAnAffineMapIsItsStretchRate) {
  // C = diag(e^{2a}, 1, e^{−2a}) has λ_max = e^{2a}; FTLE = a/T.
  const double m[9] = {std::exp(2.0), 0, 0, 0, 1, 0, 0, 0, std::exp(-2.0)};
  EXPECT_NEAR(largestSymmetricEigenvalue(m), std::exp(2.0), 1e-12 * std::exp(2.0));
  const double s[9] = {2, 1, 0, 1, 2, 0, 0, 0, 1};  // eigenvalues 3, 1, 1
  EXPECT_NEAR(largestSymmetricEigenvalue(s), 3.0, 1e-12);
  // The double gyre's walls are invariant: a particle on y = 0 stays there.
  DoubleGyre3d flow;
  const glm::dvec3 p = flow.flowMap({0.7, 0.0, 0.4}, 0.0, 6.0, 24);
  EXPECT_NEAR(p.y, 0.0, 1e-12);
}

TEST(DataGenProperties, CtPhantomHasItsMaterialsAndNoise) {
  const Generator& g = byName("ct-phantom");
  const Volume v = generateSmall(g, 1, {{"bits", 8}});
  // Air in the corner: mean about 0.04·255, standard deviation about noise·255.
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i) {
        const double x = v.channels[0].data[(std::size_t(k) * v.dims.y + j) * v.dims.x + i];
        sum += x;
        sum2 += x * x;
        ++n;
      }
  const double mean = sum / n, sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
  EXPECT_NEAR(mean, 0.04 * 255, 1.5);
  EXPECT_NEAR(sd, 0.015 * 255, 1.5);
  // The centre is brain (0.42) and the skull (0.85) lies between it and the skin.
  const std::unique_ptr<Field> f = g.field(1, *resolveParams(g, {{"bits", 8}}, "test"));
  EXPECT_NEAR(f->value(0, {0.5, 0.5, 0.45}), 0.42, 0.01);
  double maxAlongRay = 0.0;
  for (int s = 0; s <= 100; ++s) maxAlongRay = std::max(maxAlongRay, f->value(0, {0.5 + 0.5 * s / 100.0, 0.5, 0.5}));
  EXPECT_NEAR(maxAlongRay, 0.85, 0.02);
}

TEST(DataGenProperties, Combustion4ChannelsAreDistinctAndTheFlameSheetIsWrinkled) {
  const Volume v = generateSmall(byName("combustion4"));
  for (std::size_t a = 0; a < 4; ++a)
    for (std::size_t b = a + 1; b < 4; ++b)
      EXPECT_LT(std::abs(correlation(v.channels[a].data, v.channels[b].data)), 0.9) << a << " vs " << b;
  // The stoichiometric surface Z = 0.42 is crossed along many grid lines in y, at several y per
  // column where the sheet folds.
  int folded = 0;
  for (int k = 0; k < v.dims.z; ++k)
    for (int i = 0; i < v.dims.x; ++i) {
      int crossings = 0;
      for (int j = 1; j < v.dims.y; ++j) {
        const float z0 = v.channels[0].data[(std::size_t(k) * v.dims.y + j - 1) * v.dims.x + i];
        const float z1 = v.channels[0].data[(std::size_t(k) * v.dims.y + j) * v.dims.x + i];
        crossings += (z0 < 0.42f) != (z1 < 0.42f);
      }
      EXPECT_GE(crossings, 2);  // both shear layers
      folded += crossings > 2;
    }
  EXPECT_GT(folded, 0);
}

TEST(DataGenParams, ResolveRejectsUnknownOutOfRangeAndNonInteger) {
  const Generator& g = byName("ct-phantom");
  EXPECT_FALSE(resolveParams(g, {{"nope", 1}}, "p"));
  EXPECT_FALSE(resolveParams(g, {{"noise", -1}}, "p"));
  EXPECT_FALSE(resolveParams(g, {{"bits", 8.5}}, "p"));
  Request r;
  r.dims = {4, 4, 4};
  r.params = {{"bits", 12}};
  Expected<Volume> v = generate(g, r, "p");
  ASSERT_FALSE(v);
  EXPECT_NE(v.status().message().find("bits must be 8 or 16"), std::string::npos);
  r.params = {};
  r.dims = {1, 4, 4};
  EXPECT_FALSE(generate(g, r, "p"));
  r.dims = {4, 4, 4};
  r.channels = {"nope"};
  Expected<Volume> w = generate(g, r, "p");
  ASSERT_FALSE(w);
  EXPECT_NE(w.status().message().find("has no channel 'nope'"), std::string::npos);
  EXPECT_FALSE(parseParamAssignments({"bits"}, "--param"));
  EXPECT_FALSE(parseParamAssignments({"bits=x"}, "--param"));
  EXPECT_FALSE(parseParamAssignments({"bits=8", "bits=16"}, "--param"));
  EXPECT_TRUE(parseParamAssignments({"bits=8", "noise=0.01"}, "--param"));
}

TEST(DataGenRng, CounterBasedDrawsArePureFunctions) {
  EXPECT_EQ(hash3(1, 2, 3), hash3(1, 2, 3));
  EXPECT_NE(hash3(1, 2, 3), hash3(1, 2, 4));
  EXPECT_NE(hash3(1, 2, 3), hash3(2, 2, 3));
  double mean = 0.0, var = 0.0;
  constexpr int kN = 20000;
  for (int i = 0; i < kN; ++i) {
    const double z = normalFrom(hash3(5, 0, 2 * i), hash3(5, 0, 2 * i + 1));
    mean += z;
    var += z * z;
  }
  EXPECT_NEAR(mean / kN, 0.0, 0.03);
  EXPECT_NEAR(var / kN, 1.0, 0.04);
}

}  // namespace
}  // namespace peakcast::datagen
