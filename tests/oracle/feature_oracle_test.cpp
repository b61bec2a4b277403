// The feature oracle and the feature metrics (src/oracle/feature_oracle.h, docs/algorithms.md
// §13.1) on cases with known answers: a ramp crossed by Diracs, nested sphere shells with
// grazing rays, a TF peak exactly on a sample breakpoint; the self-check; the metrics on
// constructed images (perfect, a feature missing, an extra one, depths shifted by a known
// amount); Z_hit of real renders; the cache file.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "oracle/feature_oracle.h"
#include "peakcast/probe.h"
#include "render/scene_builders.h"
#include "test_util.h"

namespace peakcast {
namespace {

using oracle::Feature;
using oracle::FeatureOracleOptions;
using test::num;
using test::renderOrDie;
using test::sceneFromJson;

constexpr double kInf = std::numeric_limits<double>::infinity();

// f = x / 32 on [0, 32] × [0, 8]², seen along +x by an orthographic camera from x = −10: every
// ray has t_in = 10 and f(t) = (t − 10)/32.
std::string rampScene(const std::string& tf, const std::string& render, bool sampled = false, int size = 8) {
  return R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [1, 0, 0], "dims": [33, 9, 9], "sampled": )" +
         std::string(sampled ? "true" : "false") + R"(},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": )" + tf + R"(,
    "camera": {"projection": "orthographic", "eye": [-10, 4, 4], "target": [16, 4, 4], "up": [0, 0, 1],
               "height": 3, "size": [)" + std::to_string(size) + ", " + std::to_string(size) + R"(]},
    "render": )" + render + "}";
}
const char* kZeroTf = R"({"type": "piecewise-linear", "resolution": 16, "points": [[0.0, 0.0, [1, 1, 1]]]})";

std::string lobes(const std::vector<double>& means, double sigma, double height) {
  std::string s = R"({"type": "gaussian", "alpha": "extinction", "combine": "max", "lobes": [)";
  for (std::size_t i = 0; i < means.size(); ++i)
    s += std::string(i ? ", " : "") + R"({"mean": [)" + num(means[i]) + R"(], "sigma": [)" + num(sigma) +
         R"(], "height": )" + num(height) + R"(, "color": [1, 0.5, 0.2]})";
  return s + "]}";
}

// The sphere field f = |x − c| / R_max (analytic, C6) on [0, 31]³, c the box centre; an
// orthographic camera along +z, eye z = −40, its 1×1 image's ray passing at (cx + b, cy).
const glm::dvec3 kCentre(15.5, 15.5, 15.5);
const double kRMax = std::sqrt(3.0) * 15.5;
std::string sphereScene(const std::string& tf, double b, int size = 1, double height = 0.5) {
  return R"({"peakcast": 1,
    "volume": {"generator": "sphere", "dims": [32, 32, 32]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": )" + tf + R"(,
    "camera": {"projection": "orthographic", "eye": [)" + num(15.5 + b) + R"(, 15.5, -40], "target": [)" + num(15.5 + b) +
         R"(, 15.5, 15.5], "up": [0, 1, 0], "height": )" + num(height) + R"(, "size": [)" + std::to_string(size) + ", " +
         std::to_string(size) + R"(]},
    "render": {"mode": "postclass", "dt": 1.0}})";
}

/// Where the ray o + t·d (d unit) meets the sphere of radius r about kCentre (NaN: no meeting).
std::array<double, 2> sphereHits(const glm::dvec3& o, const glm::dvec3& d, double r) {
  const glm::dvec3 oc = o - kCentre;
  const double b = glm::dot(oc, d), c = glm::dot(oc, oc) - r * r, disc = b * b - c;
  if (disc < 0.0) return {std::nan(""), std::nan("")};
  return {-b - std::sqrt(disc), -b + std::sqrt(disc)};
}

std::vector<Feature> featuresOrDie(const Scene& scene, int x, int y, double step = 0.0) {
  const double h = step > 0.0 ? step : oracle::featureStep(scene, {}).step;
  auto f = oracle::rayFeatures(scene, x, y, h);
  if (!f) ADD_FAILURE() << f.status().message();
  return f ? *f : std::vector<Feature>{};
}

TEST(FeatureOracle, RampCrossedByDiracsHasOneFeaturePerCrossingAtTheAnalyticDepth) {
  const Scene scene = sceneFromJson(rampScene(kZeroTf, R"({"mode": "peak1d", "dt": 1.0, "peak1d": {"tf_peaks": false,
      "max_peaks": 2, "diracs": [[0.25, 0.5, [1, 0, 0]], [0.6, 0.4, [0, 1, 0]]]}})"));
  for (int y = 0; y < 8; y += 3)
    for (int x = 0; x < 8; x += 3) {
      const std::vector<Feature> f = featuresOrDie(scene, x, y);
      ASSERT_EQ(f.size(), 2u) << x << "," << y;
      EXPECT_NEAR(f[0].t, 10.0 + 0.25 * 32.0, 1e-8);
      EXPECT_NEAR(f[1].t, 10.0 + 0.6 * 32.0, 1e-8);
      EXPECT_TRUE(f[0].dirac && f[1].dirac);
      EXPECT_EQ(f[0].opacity, 0.5);
      EXPECT_EQ(f[1].opacity, 0.4);
      EXPECT_EQ(f[0].color, glm::dvec3(1, 0, 0));  // unshaded: the Dirac's colour
    }
  // The feature image composites them front to back: α = 1 − (1 − 0.5)(1 − 0.4), colour
  // 0.5·(1,0,0) + 0.5·0.4·(0,1,0); depth the first feature; Z_hit the first (0.5 ≥ a_hit).
  auto truth = oracle::featureTruth(scene);
  ASSERT_TRUE(truth) << truth.status().message();
  EXPECT_EQ(truth->featureRays, 64u);
  EXPECT_EQ(truth->features, 128u);
  const Film& img = truth->image;
  EXPECT_DOUBLE_EQ(img.rgba[3], 0.7);
  EXPECT_DOUBLE_EQ(img.rgba[0], 0.5);
  EXPECT_DOUBLE_EQ(img.rgba[1], 0.2);
  EXPECT_NEAR(img.depth[0], 18.0, 1e-8);
  EXPECT_NEAR(img.depthHit[0], 18.0, 1e-8);
}

TEST(FeatureOracle, DiracsBelowTheFloorAreNotFeatures) {
  const Scene scene = sceneFromJson(rampScene(kZeroTf, R"({"mode": "peak1d", "dt": 1.0, "peak1d": {"tf_peaks": false,
      "diracs": [[0.25, 0.005, [1, 0, 0]], [0.6, 0.4, [0, 1, 0]]]}})"));
  const std::vector<Feature> f = featuresOrDie(scene, 3, 3);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NEAR(f[0].t, 29.2, 1e-8);
}

TEST(FeatureOracle, NestedSphereShellsAtTheirRadiiAndAGrazingRayAtItsClosestApproach) {
  const double mu0 = 0.35, mu1 = 0.55, sigma = 0.01;
  const std::string tf = lobes({mu0, mu1}, sigma, 3.0);
  // A ray through the centre: four features at c_z ∓ r_k.
  {
    const Scene scene = sceneFromJson(sphereScene(tf, 0.0));
    glm::dvec3 o, d;
    scene.camera.ray(0, 0, o, d);
    const std::vector<Feature> f = featuresOrDie(scene, 0, 0);
    ASSERT_EQ(f.size(), 4u);
    const auto in = sphereHits(o, d, mu0 * kRMax), out = sphereHits(o, d, mu1 * kRMax);
    EXPECT_NEAR(f[0].t, out[0], 1e-6);
    EXPECT_NEAR(f[1].t, in[0], 1e-6);
    EXPECT_NEAR(f[2].t, in[1], 1e-6);
    EXPECT_NEAR(f[3].t, out[1], 1e-6);
    for (const Feature& x : f) EXPECT_NEAR(x.opacity, -std::expm1(-3.0), 1e-12);
  }
  // Off-centre rays: the features are the analytic crossings of every shell the ray meets.
  for (double b : {3.0, 6.5, 8.9}) {
    const Scene scene = sceneFromJson(sphereScene(tf, b));
    glm::dvec3 o, d;
    scene.camera.ray(0, 0, o, d);
    std::vector<double> expect;
    for (double mu : {mu0, mu1})
      for (double t : sphereHits(o, d, mu * kRMax))
        if (!std::isnan(t)) expect.push_back(t);
    std::sort(expect.begin(), expect.end());
    const std::vector<Feature> f = featuresOrDie(scene, 0, 0);
    ASSERT_EQ(f.size(), expect.size()) << "b = " << b;
    for (std::size_t k = 0; k < f.size(); ++k) EXPECT_NEAR(f[k].t, expect[k], 1e-6) << "b = " << b << " feature " << k;
  }
  // A grazing ray, just outside the inner shell (closest f = μ0 + σ): the inner shell shows as
  // one maximum at the closest approach t = c_z − o_z, with opacity 1 − e^{−3 e^{−1/2}}.
  {
    const double b = (mu0 + sigma) * kRMax;
    const Scene scene = sceneFromJson(sphereScene(tf, b));
    glm::dvec3 o, d;
    scene.camera.ray(0, 0, o, d);
    const std::vector<Feature> f = featuresOrDie(scene, 0, 0);
    ASSERT_EQ(f.size(), 3u);
    EXPECT_NEAR(f[1].t, kCentre.z - o.z, 1e-6);
    EXPECT_NEAR(f[1].opacity, -std::expm1(-3.0 * std::exp(-0.5)), 1e-9);
    const auto out = sphereHits(o, d, mu1 * kRMax);
    EXPECT_NEAR(f[0].t, out[0], 1e-6);
    EXPECT_NEAR(f[2].t, out[1], 1e-6);
  }
}

TEST(FeatureOracle, ATfPeakExactlyOnASampleBreakpoint) {
  // Sampled (trilinear, exact for the ramp) grid: node x = 16 has u = 0.5, and t = 26 is both a
  // grid plane the oracle cuts at and the lattice point 13·Δt of a Δt = 2 render.
  const Scene scene = sceneFromJson(rampScene(lobes({0.5}, 0.02, 2.0), R"({"mode": "peak-chord", "dt": 2.0})", true));
  const std::vector<Feature> f = featuresOrDie(scene, 2, 5);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NEAR(f[0].t, 26.0, 1e-7);
  EXPECT_FALSE(f[0].boundary);
  // peak-chord finds it: a hit, within ℓ/n (ℓ = 2, n = ⌈(2/32)·1024/2⌉ = 32). Not I4's
  // ℓ/(2n), which holds for interior peaks: this one is the back end of segment [24, 26], whose
  // samples s_j = j/n exclude it (C5), so that segment composites it one sample early.
  auto truth = oracle::featureTruth(scene);
  ASSERT_TRUE(truth) << truth.status().message();
  const Film img = renderOrDie(scene);
  auto sc = oracle::scoreFeatures(img, truth->rays, truth->width, truth->height, 2.0, 1.0);
  ASSERT_TRUE(sc) << sc.status().message();
  EXPECT_EQ(sc->hits, sc->pixels);
  EXPECT_EQ(sc->f1, 1.0);
  EXPECT_LE(sc->depthErrorMax, 2.0 / 32.0 + 1e-12);
  EXPECT_GT(sc->depthErrorMax, 2.0 / 64.0);  // and not better: the early sample is what shows
}

TEST(FeatureOracle, SelfCheckAtHalfTheStepChangesNoFeature) {
  Scene scene = sceneFromJson(sphereScene(lobes({0.35, 0.55}, 0.01, 3.0), 0.0, 24, 14.0));
  FeatureOracleOptions o;
  o.selfCheckRays = 12;
  auto truth = oracle::featureTruth(scene, o);
  ASSERT_TRUE(truth) << truth.status().message();
  EXPECT_EQ(truth->selfCheckRays, 144u);
  EXPECT_EQ(truth->selfCheckChanged, 0u);
  EXPECT_LE(truth->selfCheckMaxShift, truth->selfCheckTolerance);
  EXPECT_GT(truth->features, 24u * 24u);  // most rays cross both shells twice
  // Deterministic whatever the thread count.
  o.threads = 1;
  auto one = oracle::featureTruth(scene, o);
  ASSERT_TRUE(one);
  ASSERT_EQ(one->rays.size(), truth->rays.size());
  for (std::size_t i = 0; i < one->rays.size(); ++i) {
    ASSERT_EQ(one->rays[i].size(), truth->rays[i].size());
    for (std::size_t k = 0; k < one->rays[i].size(); ++k) EXPECT_EQ(one->rays[i][k].t, truth->rays[i][k].t);
  }
  EXPECT_EQ(one->image.rgba, truth->image.rgba);
}

TEST(FeatureOracle, StepFromTheCompositeBandwidth) {
  // Gaussian lobe σ = 0.01 on the analytic ramp (|∇u| = 1/32 per unit, estimated ×1.5):
  // ν = 0.59163/0.01 · 1.5/32, h0 = min(1/8, 1/(8ν)).
  const Scene scene = sceneFromJson(rampScene(lobes({0.5}, 0.01, 1.0), R"({"mode": "postclass"})"));
  const oracle::FeatureStep s = oracle::featureStep(scene, {});
  EXPECT_NEAR(s.tfBandwidth, 59.163, 1e-9);
  EXPECT_NEAR(s.maxSlope, 1.5 / 32.0, 1e-12);
  EXPECT_NEAR(s.step, std::min(0.125, 1.0 / (8.0 * 59.163 * 1.5 / 32.0)), 1e-12);
  EXPECT_FALSE(s.clamped);
}

// ---------------------------------------------------------------------------------------
// Metrics on constructed images: a 4×1 truth whose rays have features at t = 10 (and t = 30 on
// ray 1), ray 3 none.

std::vector<std::vector<Feature>> constructedTruth() {
  std::vector<std::vector<Feature>> t(4);
  auto feat = [](double at) {
    Feature f;
    f.t = at;
    f.opacity = 0.5;
    return f;
  };
  t[0] = {feat(10.0)};
  t[1] = {feat(10.0), feat(30.0)};
  t[2] = {feat(10.0)};
  return t;
}
Film withHits(const std::vector<double>& z) {
  Film f;
  f.resize(int(z.size()), 1);
  f.depthHit = z;
  return f;
}

TEST(FeatureMetrics, PerfectMissingExtraAndShifted) {
  const auto truth = constructedTruth();
  auto score = [&](const std::vector<double>& z, double tau = 1.0, double voxel = 0.5) {
    auto s = oracle::scoreFeatures(withHits(z), truth, 4, 1, tau, voxel);
    EXPECT_TRUE(s) << s.status().message();
    return *s;
  };
  const auto perfect = score({10.0, 10.0, 10.0, kInf});
  EXPECT_EQ(perfect.hits, 3u);
  EXPECT_EQ(perfect.recall, 1.0);
  EXPECT_EQ(perfect.precision, 1.0);
  EXPECT_EQ(perfect.f1, 1.0);
  EXPECT_EQ(perfect.depthErrorMax, 0.0);

  const auto missing = score({10.0, 10.0, kInf, kInf});  // ray 2's feature not shown
  EXPECT_EQ(missing.holes, 1u);
  EXPECT_DOUBLE_EQ(missing.recall, 2.0 / 3.0);
  EXPECT_EQ(missing.precision, 1.0);
  EXPECT_DOUBLE_EQ(missing.f1, 0.8);
  EXPECT_DOUBLE_EQ(missing.holeRate, 1.0 / 3.0);

  const auto extra = score({10.0, 10.0, 10.0, 20.0});  // ray 3 shows something where nothing is
  EXPECT_EQ(extra.falseHits, 1u);
  EXPECT_EQ(extra.recall, 1.0);
  EXPECT_DOUBLE_EQ(extra.precision, 0.75);
  EXPECT_DOUBLE_EQ(extra.falseRate, 0.25);

  const auto late = score({10.0, 30.2, 10.0, kInf});  // ray 1 skipped its first feature
  EXPECT_EQ(late.late, 1u);
  EXPECT_EQ(late.falseHits, 0u);
  EXPECT_DOUBLE_EQ(late.recall, 2.0 / 3.0);
  EXPECT_EQ(late.precision, 1.0);

  // Shifted by 0.75 (within τ = 1): still hits, depth error 0.75 / 0.5 = 1.5 voxels; by 1.25: false.
  const auto shifted = score({10.75, 9.25, 10.75, kInf});
  EXPECT_EQ(shifted.hits, 3u);
  EXPECT_DOUBLE_EQ(shifted.depthErrorMean, 1.5);
  EXPECT_DOUBLE_EQ(shifted.depthErrorMax, 1.5);
  const auto far = score({11.25, 10.0, 10.0, kInf});
  EXPECT_EQ(far.falseHits, 1u);
  EXPECT_EQ(far.hits, 2u);

  // Bad input: no Z_hit, or another size.
  Film noHit;
  noHit.resize(4, 1);
  EXPECT_FALSE(oracle::scoreFeatures(noHit, truth, 4, 1, 1.0, 1.0));
  EXPECT_FALSE(oracle::scoreFeatures(withHits({1, 2}), truth, 4, 1, 1.0, 1.0));
}

TEST(FeatureMetrics, ZHitIsWhereTheAccumulatedAlphaFirstReachesAHit) {
  // Two Diracs of opacity 0.03 and 0.5: the first is faint (1 − T = 0.03 < a_hit), so Z marks
  // it but Z_hit marks the second.
  const Scene scene = sceneFromJson(rampScene(kZeroTf, R"({"mode": "peak1d", "dt": 1.0, "peak1d": {"tf_peaks": false,
      "max_peaks": 2, "diracs": [[0.25, 0.03, [1, 0, 0]], [0.6, 0.5, [0, 1, 0]]]}})"));
  const Film img = renderOrDie(scene);
  ASSERT_EQ(img.depthHit.size(), img.pixelCount());
  EXPECT_NEAR(img.depth[0], 18.0, 1e-6);
  EXPECT_NEAR(img.depthHit[0], 29.2, 1e-6);
  auto probe = probePixel(scene, 0, 0);
  ASSERT_TRUE(probe);
  EXPECT_EQ(probe->depthHit, img.depthHit[0]);  // the probe is the pixel
}

TEST(FeatureMetrics, PostclassAtCoarseStepsMissesThinFeaturesThatPeakModesKeep) {
  // A thin lobe (σ = 0.002 in u: 0.064 voxel along the ramp) at Δt 4: postclass samples miss
  // it on most rays; peak-chord keeps every one (the paper's claim, scored by features).
  const std::string tf = lobes({0.37}, 0.002, 4.0);
  Scene post = sceneFromJson(rampScene(tf, R"({"mode": "postclass", "dt": 4.0})", false, 16));
  Scene chord = sceneFromJson(rampScene(tf, R"({"mode": "peak-chord", "dt": 4.0, "ds": 0.5})", false, 16));
  auto truth = oracle::featureTruth(post);
  ASSERT_TRUE(truth) << truth.status().message();
  EXPECT_EQ(truth->featureRays, 256u);
  auto sp = oracle::scoreFeatures(renderOrDie(post), truth->rays, 16, 16, 4.0, 1.0);
  auto sc = oracle::scoreFeatures(renderOrDie(chord), truth->rays, 16, 16, 4.0, 1.0);
  ASSERT_TRUE(sp && sc);
  EXPECT_EQ(sc->recall, 1.0);
  EXPECT_LT(sp->recall, 0.5);
  EXPECT_GT(sc->f1, sp->f1);
}

TEST(FeatureOracle, FeatureFileRoundTripsAndRefusesTruncation) {
  const Scene scene = sceneFromJson(sphereScene(lobes({0.35, 0.55}, 0.01, 3.0), 0.0, 6, 12.0));
  auto truth = oracle::featureTruth(scene);
  ASSERT_TRUE(truth);
  test::TempDir dir;
  const std::string path = dir.file("t.features");
  ASSERT_TRUE(oracle::writeFeatureFile(path, *truth));
  int w = 0, h = 0;
  auto back = oracle::readFeatureFile(path, w, h);
  ASSERT_TRUE(back) << back.status().message();
  EXPECT_EQ(w, 6);
  EXPECT_EQ(h, 6);
  ASSERT_EQ(back->size(), truth->rays.size());
  for (std::size_t i = 0; i < back->size(); ++i) {
    ASSERT_EQ((*back)[i].size(), truth->rays[i].size());
    for (std::size_t k = 0; k < (*back)[i].size(); ++k) {
      EXPECT_EQ((*back)[i][k].t, truth->rays[i][k].t);
      EXPECT_EQ((*back)[i][k].opacity, truth->rays[i][k].opacity);
    }
  }
  std::string text = test::readText(path);
  test::writeText(path, text.substr(0, text.size() - 5));
  auto cut = oracle::readFeatureFile(path, w, h);
  ASSERT_FALSE(cut);
  EXPECT_NE(cut.status().message().find("truncated"), std::string::npos) << cut.status().message();
}

}  // namespace
}  // namespace peakcast
