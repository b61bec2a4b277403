// `preint` (docs/algorithms.md §3): the table builders (I15), convergence to the exact segment
// integral (I14), I1, I3 (M = 1), the colour rules of (S7), opaque texels and bad input.
#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/interrupt.h"
#include "peakcast/transfer_function.h"
#include "render/scene_builders.h"
#include "tf/preint_table.h"
#include "tf/tf_eval.h"

namespace peakcast {
namespace {

using io::Json;
using test::renderOrDie;
using test::sceneFromJson;

TransferFunction pwl(const std::vector<ControlPoint>& pts, int W, TfFilter f, AlphaMeaning a = AlphaMeaning::kOpacity) {
  Expected<TextureTf> t = makePiecewiseLinearTexture(pts, W, f, a, "test");
  EXPECT_TRUE(t) << t.status().message();
  return TransferFunction(std::move(t.value()));
}

// Sharp features: steps, a narrow spike and a run of a = 1 (opacity) texels.
std::vector<ControlPoint> sharpPoints() {
  return {{0.0, 0.0, {0.1, 0.2, 0.3}},  {0.2, 0.05, {0.9, 0.1, 0.1}}, {0.2, 0.6, {0.1, 0.9, 0.2}},
          {0.31, 0.6, {0.2, 0.2, 0.9}}, {0.33, 1.0, {1.0, 1.0, 1.0}}, {0.41, 1.0, {1.0, 0.5, 0.0}},
          {0.41, 0.0, {0.0, 0.0, 0.0}}, {0.7, 0.0, {0.3, 0.3, 0.3}},  {0.71, 0.95, {0.8, 0.6, 0.1}},
          {0.72, 0.0, {0.3, 0.3, 0.3}}, {1.0, 0.3, {0.5, 0.5, 0.5}}};
}

PreintTableParams params(int W, int q, double dt, PreintColor c = PreintColor::kFull,
                         PreintBuilder b = PreintBuilder::kSliding) {
  PreintTableParams p;
  p.resolution = W;
  p.substeps = q;
  p.dt = dt;
  p.dtRef = 1.0;
  p.color = c;
  p.builder = b;
  return p;
}

PreintTable build(const TransferFunction& tf, const PreintTableParams& p) {
  Expected<PreintTable> t = buildPreintTable(tf, p, "test: render");
  EXPECT_TRUE(t) << t.status().message();
  return t ? std::move(t.value()) : PreintTable{};
}

double entryDiff(const PreintEntry& a, const PreintEntry& b) {
  double d = std::abs(a.alpha - b.alpha);
  for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a.color[c] - b.color[c]));
  return d;
}

// A table build polls the interrupt flag per diagonal: with SIGINT pending it stops and says
// so (exit 130 from the CLI) instead of finishing the table; cleared, the same build succeeds.
TEST(PreintTable, BuildStopsWhenInterrupted) {
  const TransferFunction tf = pwl(sharpPoints(), 64, TfFilter::kLinear);
  requestInterrupt(SIGINT);
  Expected<PreintTable> t = buildPreintTable(tf, params(256, 4, 1.0), "test: render");
  clearInterrupt();
  ASSERT_FALSE(t);
  EXPECT_EQ(t.status().code(), ErrorCode::kInterrupted);
  EXPECT_NE(t.status().message().find("interrupted by SIGINT"), std::string::npos) << t.status().message();
  EXPECT_TRUE(buildPreintTable(tf, params(256, 4, 1.0), "test: render"));
}

// I15: the sliding-window (van Herk / Gil–Werman) table equals the brute-force table within
// 1e-12, over several W_pi and q, for TFs with steps, a spike and a = 1 texels.
TEST(PreintTable, I15SlidingEqualsBruteForce) {
  const TransferFunction tfs[] = {pwl(sharpPoints(), 64, TfFilter::kLinear),
                                  pwl(sharpPoints(), 37, TfFilter::kNearest)};
  double worst = 0.0;
  int opaque = 0, compared = 0;
  for (const TransferFunction& tf : tfs) {
    for (int W : {2, 3, 17, 64, 101}) {
      for (int q : {1, 3, 8}) {
        for (double dt : {0.5, 2.0}) {
          const PreintTable slide = build(tf, params(W, q, dt));
          const PreintTable brute = build(tf, params(W, q, dt, PreintColor::kFull, PreintBuilder::kBruteForce));
          ASSERT_EQ(slide.entries.size(), std::size_t(W) * W);
          ASSERT_EQ(brute.entries.size(), std::size_t(W) * W);
          for (std::size_t e = 0; e < slide.entries.size(); ++e) {
            const double d = entryDiff(slide.entries[e], brute.entries[e]);
            worst = std::max(worst, d);
            EXPECT_LE(d, 1e-12) << "W " << W << " q " << q << " dt " << dt << " entry " << e;
            if (brute.entries[e].alpha == 1.0) {
              ++opaque;
              EXPECT_EQ(slide.entries[e].alpha, 1.0) << "W " << W << " q " << q << " entry " << e;
            }
            ++compared;
          }
        }
      }
    }
  }
  EXPECT_GT(opaque, 1000);  // the a = 1 run is exercised
  std::printf("[I15] %d entries, %d opaque, max |sliding - brute| = %.3g\n", compared, opaque, worst);
  RecordProperty("max_diff", std::to_string(worst));
}

// A smooth TF: two overlapping Gaussian lobes of different colours, summed (C8 `sum`).
TransferFunction smoothLobes() {
  LobesTf l;
  l.dims = 1;
  l.combine = LobeCombine::kSum;
  l.alpha = AlphaMeaning::kExtinction;
  GaussianLobe a, b;
  a.mean = {0.35};
  a.sigma = {0.12};
  a.height = 1.2;
  a.color = {1.0, 0.6, 0.1};
  b.mean = {0.7};
  b.sigma = {0.1};
  b.height = 0.8;
  b.color = {0.1, 0.4, 1.0};
  l.lobes = {a, b};
  return l;
}

double fitSlope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += std::log(x[i]), my += std::log(y[i]);
  mx /= double(x.size());
  my /= double(y.size());
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dx = std::log(x[i]) - mx;
    sxy += dx * (std::log(y[i]) - my);
    sxx += dx * dx;
  }
  return sxy / sxx;
}

// I14: table → the exact segment integral (preint_quadrature with K → ∞) as W_pi → ∞, on the
// segment function itself: max error over seeded random (s_f, s_b) pairs falls like 1/W_pi
// (nearest) and 1/W_pi² (bilinear); fitted log-log slopes within ±0.3.
TEST(PreintTable, I14ConvergesToExactWithResolution) {
  const TransferFunction tf = smoothLobes();
  const double dt = 1.5;
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<std::pair<double, double>> pairs;
  for (int i = 0; i < 300; ++i) pairs.emplace_back(U(rng), U(rng));
  std::vector<PreintEntry> exact;
  for (const auto& [sf, sb] : pairs) exact.push_back(preintQuadrature(tf, sf, sb, dt, 20000, 1.0, OpacityCorrection::kExact));

  const std::vector<int> Ws = {16, 32, 64, 128, 256};
  std::vector<double> xs, errNearest, errBilinear;
  for (int W : Ws) {
    // q keeps the sub-sample lattice at ≈ 4096 points so the table's own quadrature error is
    // negligible next to the lookup error.
    const int q = int(std::ceil(4096.0 / (W - 1)));
    const PreintTable t = build(tf, params(W, q, dt));
    double en = 0.0, eb = 0.0;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      for (PreintLookup lk : {PreintLookup::kNearest, PreintLookup::kBilinear}) {
        double a;
        Vec3<double> C;
        lookupPreint(t, pairs[k].first, pairs[k].second, lk, a, C);
        double d = std::abs(a - exact[k].alpha);
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(C[c] - exact[k].color[c]));
        (lk == PreintLookup::kNearest ? en : eb) = std::max(lk == PreintLookup::kNearest ? en : eb, d);
      }
    }
    xs.push_back(W - 1);
    errNearest.push_back(en);
    errBilinear.push_back(eb);
    std::printf("[I14] W_pi %3d q %3d: max err nearest %.3e bilinear %.3e\n", W, q, en, eb);
  }
  const double sn = -fitSlope(xs, errNearest), sb = -fitSlope(xs, errBilinear);
  std::printf("[I14] slopes: nearest %.3f bilinear %.3f\n", sn, sb);
  RecordProperty("slope_nearest", std::to_string(sn));
  RecordProperty("slope_bilinear", std::to_string(sb));
  EXPECT_NEAR(sn, 1.0, 0.3);
  EXPECT_NEAR(sb, 2.0, 0.3);
}

// Constant-colour scenes along +z through a ramp f = z/32 (box z ∈ [0, 32], path 32).
std::string rampScene(const std::string& tf, double dt, const std::string& preint, const std::string& extra = "") {
  return R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [0, 0, 1], "dims": [5, 5, 33]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": )" + tf + R"(,
    "camera": {"projection": "orthographic", "eye": [2, 2, -10], "target": [2, 2, 0],
               "up": [0, 1, 0], "height": 1, "size": [2, 2]},
    "render": {"mode": "preint", "dt": )" + std::to_string(dt) + R"(, "preint": )" + preint + extra + R"(}})";
}

// I1: homogeneous medium (TF constant over the whole table, field varying so the table's
// off-diagonal entries and multi-sample quadratures are used): T = (1 − a)^{L/dt_ref},
// C = c(1 − T) for every Δt; 1e-9 relative for the table (C10), 1e-12 for exact.
TEST(PreintRender, I1HomogeneousMedium) {
  // a = 1/16 and c are exact in the float texels, so the reference is exact.
  const double a = 0.0625, L = 32.0, T = std::pow(1.0 - a, L);
  const std::string tf = R"({"type": "piecewise-linear", "resolution": 256, "filter": "linear",
                             "points": [[0.5, 0.0625, [0.25, 0.5, 1.0]]]})";
  const double c[3] = {0.25, 0.5, 1.0};
  double worstTable = 0.0, worstExact = 0.0;
  for (const char* variant : {"table", "exact"}) {
    const double tol = std::string(variant) == "table" ? 1e-9 : 1e-12;
    for (const char* lookup : {"bilinear", "nearest"}) {
      for (double dt : {0.3, 1.0, 1.7, 7.0, 100.0}) {
        const std::string po = std::string(R"({"variant": ")") + variant + R"(", "lookup": ")" + lookup + "\"}";
        RenderStats st;
        const Film f = renderOrDie(sceneFromJson(rampScene(tf, dt, po, R"(, "ds": 0.5)")), &st);
        for (std::size_t i = 0; i < f.pixelCount(); ++i) {
          const double A = f.rgba[4 * i + 3];
          const double rel = std::abs(A - (1.0 - T)) / (1.0 - T);
          (std::string(variant) == "table" ? worstTable : worstExact) =
              std::max(std::string(variant) == "table" ? worstTable : worstExact, rel);
          EXPECT_NEAR(A, 1.0 - T, tol * (1.0 - T)) << variant << " " << lookup << " dt " << dt;
          EXPECT_NEAR(1.0 - A, T, tol * T) << variant << " " << lookup << " dt " << dt;
          for (int k = 0; k < 3; ++k)
            EXPECT_NEAR(f.rgba[4 * i + k], c[k] * (1.0 - T), tol * c[k] * (1.0 - T)) << variant << " dt " << dt;
        }
        if (std::string(variant) == "table") EXPECT_EQ(st.samples, st.segments);  // one lookup per segment
        else EXPECT_GT(st.samples, 3 * st.segments);                                  // K > 1 per segment
      }
    }
  }
  std::printf("[I1] max relative error: table %.3g, exact %.3g\n", worstTable, worstExact);
}

// I3 (M = 1): on an affine ramp, preint-exact has no Δt-dependent error. At Δt = 0.37 and at
// Δt = 50 (one segment) it matches a closed form (T) and a very fine independent quadrature
// (colour) within 1e-9 at Δs = 0.01 texels, and chord-integrate gives the same bits.
TEST(PreintRender, I3AffineFieldExactHasNoDtError) {
  const std::string tf = R"({"type": "gaussian", "combine": "sum", "effective_resolution": 1024, "lobes": [
      {"mean": [0.4], "sigma": [0.1], "height": 0.12, "color": [1.0, 0.5, 0.2]},
      {"mean": [0.65], "sigma": [0.08], "height": 0.1, "color": [0.1, 0.6, 1.0]}]})";
  // Closed form of the optical depth: ∫_0^32 κ(z/32) dz = 32 Σ h σ √(π/2) [erf((1−μ)/(σ√2)) + erf(μ/(σ√2))].
  auto lobeInt = [](double h, double mu, double s) {
    return h * s * std::sqrt(M_PI / 2.0) * (std::erf((1.0 - mu) / (s * std::sqrt(2.0))) + std::erf(mu / (s * std::sqrt(2.0))));
  };
  const double depth = 32.0 * (lobeInt(0.12, 0.4, 0.1) + lobeInt(0.1, 0.65, 0.08));
  const double Tref = std::exp(-depth);
  // Colour: ∫ c τ e^{−∫τ} dz by a fine midpoint rule in z, independent of the renderer.
  LobesTf lobes;
  {
    const Scene s = sceneFromJson(rampScene(tf, 1.0, "{}"));
    lobes = std::get<LobesTf>(s.tf);
  }
  double Cref[3] = {0, 0, 0}, Tq = 1.0;
  const int N = 4000000;
  for (int j = 0; j < N; ++j) {
    const double u = (j + 0.5) / N;
    const TfSample<double> smp = evalTf<double>(lobes, &u);
    const double a = -std::expm1(-smp.kappa * 32.0 / N);
    for (int k = 0; k < 3; ++k) Cref[k] += Tq * a * smp.color[k];
    Tq *= 1.0 - a;
  }
  EXPECT_NEAR(Tq, Tref, 1e-11);  // the reference quadrature itself
  double worst = 0.0;
  for (double dt : {0.37, 50.0}) {
    const std::string extra = R"(, "ds": 0.01, "max_tf_samples": 4194304)";
    RenderStats st;
    const Film f = renderOrDie(sceneFromJson(rampScene(tf, dt, R"({"variant": "exact"})", extra)), &st);
    EXPECT_EQ(st.tfSampleCapHits, 0u);
    for (std::size_t i = 0; i < f.pixelCount(); ++i) {
      worst = std::max(worst, std::abs(f.rgba[4 * i + 3] - (1.0 - Tref)));
      EXPECT_NEAR(f.rgba[4 * i + 3], 1.0 - Tref, 1e-9) << "dt " << dt;
      for (int k = 0; k < 3; ++k) {
        worst = std::max(worst, std::abs(f.rgba[4 * i + k] - Cref[k]));
        EXPECT_NEAR(f.rgba[4 * i + k], Cref[k], 1e-9) << "dt " << dt << " channel " << k;
      }
    }
    Json chord{{"render", {{"mode", "chord-integrate"}, {"preint", nullptr}}}};
    const Film g = renderOrDie(sceneFromJson(rampScene(tf, dt, R"({"variant": "exact"})", extra), chord));
    ASSERT_EQ(f.rgba.size(), g.rgba.size());
    EXPECT_EQ(std::memcmp(f.rgba.data(), g.rgba.data(), f.rgba.size() * sizeof(double)), 0)
        << "chord-integrate (M = 1) must equal preint-exact bit for bit, dt " << dt;
  }
  std::printf("[I3] T_ref %.6f, max |exact - reference| = %.3g\n", Tref, worst);
}

// (S7): Engel's colour neglects self-attenuation and exceeds α (unclamped); engel-clamped
// clamps it to α; normalised and full stay ≤ α·max c per channel.
TEST(PreintTable, ColourRules) {
  const TransferFunction tf = pwl({{0.0, 0.9, {1.0, 0.3, 0.0}}, {0.5, 0.6, {0.2, 1.0, 0.4}}, {1.0, 0.95, {0.0, 0.5, 1.0}}},
                                  64, TfFilter::kLinear);
  const double maxc[3] = {1.0, 1.0, 1.0};
  const double dt = 2.0;
  const PreintTable engel = build(tf, params(33, 4, dt, PreintColor::kEngel));
  const PreintTable clamped = build(tf, params(33, 4, dt, PreintColor::kEngelClamped));
  const PreintTable norm = build(tf, params(33, 4, dt, PreintColor::kNormalised));
  const PreintTable full = build(tf, params(33, 4, dt, PreintColor::kFull));
  double maxRatio = 0.0;
  for (std::size_t e = 0; e < engel.entries.size(); ++e) {
    for (int c = 0; c < 3; ++c) {
      maxRatio = std::max(maxRatio, engel.entries[e].color[c] / engel.entries[e].alpha);
      EXPECT_LE(clamped.entries[e].color[c], clamped.entries[e].alpha);
      EXPECT_EQ(clamped.entries[e].color[c], std::min(engel.entries[e].color[c], engel.entries[e].alpha));
      EXPECT_LE(norm.entries[e].color[c], norm.entries[e].alpha * maxc[c] * (1 + 1e-12));
      EXPECT_LE(full.entries[e].color[c], full.entries[e].alpha * maxc[c] * (1 + 1e-12));
    }
    EXPECT_LT(engel.entries[e].alpha, 1.0);
  }
  EXPECT_GT(maxRatio, 2.0);  // ℓτc ≈ 4.6 vs α ≈ 0.99: Engel overshoots
  std::printf("[S7] max C_E/alpha = %.3f\n", maxRatio);
  // Diagonal limits: C_E = ℓτ(s)c(s), C_N = α c(s) at a node.
  const TfValue v = evalTf(tf, std::array<double, 1>{0.5}.data());
  const PreintEntry& d = engel.at(16, 16);
  EXPECT_NEAR(d.color[1], dt * v.kappa * v.color[1], 1e-12);
  EXPECT_NEAR(norm.at(16, 16).color[1], norm.at(16, 16).alpha * v.color[1], 1e-15);

  // Through the renderer: one segment (Δt > the box) with Engel colour exceeds its alpha.
  const std::string tfJson = R"({"type": "piecewise-linear", "resolution": 64, "filter": "linear",
                                 "points": [[0.0, 0.9, [1, 1, 1]]]})";
  const Film fe = renderOrDie(sceneFromJson(rampScene(tfJson, 100.0, R"({"color": "engel"})")));
  const Film fc = renderOrDie(sceneFromJson(rampScene(tfJson, 100.0, R"({"color": "engel-clamped"})")));
  const Film fn = renderOrDie(sceneFromJson(rampScene(tfJson, 100.0, R"({"color": "normalised"})")));
  EXPECT_GT(fe.rgba[0], 1.5 * fe.rgba[3]);
  EXPECT_LE(fc.rgba[0], fc.rgba[3]);
  EXPECT_NEAR(fn.rgba[0], fn.rgba[3], 1e-12);  // constant white: C_N = α
}

// α = 1 texels (opacity 1) make T exactly 0 in `full`: table entries whose samples include
// them are exactly 1, and a ray crossing the run has alpha exactly 1 (table and exact).
TEST(PreintRender, OpaqueTexelsGiveZeroTransmittance) {
  const std::string tf = R"({"type": "piecewise-linear", "resolution": 64, "filter": "nearest",
      "points": [[0.0, 0.1, [0.2, 0.4, 0.6]], [0.4, 0.1, [0.2, 0.4, 0.6]], [0.4, 1.0, [1, 1, 1]],
                 [0.6, 1.0, [1, 1, 1]], [0.6, 0.1, [0.2, 0.4, 0.6]]]})";
  for (const char* variant : {"table", "exact"}) {
    for (const char* lookup : {"bilinear", "nearest"}) {
      for (double dt : {0.5, 1.0, 3.0, 100.0}) {
        const std::string po = std::string(R"({"variant": ")") + variant + R"(", "lookup": ")" + lookup + "\"}";
        const Film f = renderOrDie(sceneFromJson(rampScene(tf, dt, po)));
        for (std::size_t i = 0; i < f.pixelCount(); ++i)
          EXPECT_EQ(f.rgba[4 * i + 3], 1.0) << variant << " " << lookup << " dt " << dt;
      }
    }
  }
  // The entry spanning everything, and one inside the run, are exactly opaque.
  const Scene s = sceneFromJson(rampScene(tf, 1.0, "{}"));
  const PreintTable t = build(s.tf, params(64, 4, 1.0));
  EXPECT_EQ(t.at(0, 63).alpha, 1.0);
  EXPECT_EQ(t.at(63, 0).alpha, 1.0);
  EXPECT_EQ(t.at(30, 33).alpha, 1.0);
  EXPECT_LT(t.at(5, 10).alpha, 1.0);
}

// Empty TF: background bit-exactly, alpha 0 (I10) — zero-opacity segments are no-ops.
TEST(PreintRender, EmptyTfIsBackground) {
  const std::string tf = R"({"type": "piecewise-linear", "resolution": 16, "points": [[0.0, 0.0, [1, 1, 1]]]})";
  for (const char* variant : {"table", "exact"}) {
    const Film f = renderOrDie(sceneFromJson(rampScene(tf, 0.7, std::string(R"({"variant": ")") + variant + "\"}",
                                                       R"(, "background": [0.25, 0.5, 0.75])")));
    for (std::size_t i = 0; i < f.pixelCount(); ++i) {
      EXPECT_EQ(f.rgba[4 * i + 0], 0.25);
      EXPECT_EQ(f.rgba[4 * i + 1], 0.5);
      EXPECT_EQ(f.rgba[4 * i + 2], 0.75);
      EXPECT_EQ(f.rgba[4 * i + 3], 0.0);
    }
  }
}

bool sameBits(const Film& a, const Film& b) {
  return a.rgba.size() == b.rgba.size() &&
         std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(double)) == 0 &&
         std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * sizeof(double)) == 0;
}

// The shaded demo (Marschner–Lobb, sharp TF): preint-exact equals chord-integrate bit for bit
// with shading on; the table is deterministic across threads/tiles (I8), stays in [0, 1],
// and the float lane follows the double reference.
TEST(PreintRender, ShadedDemoDeterministicAndExactMatchesChord) {
  const Json exact{{"render", {{"mode", "preint"}, {"preint", {{"variant", "exact"}}}}}};
  const Film pe = renderOrDie(test::smallDemo(24, 24, exact));
  const Film ch = renderOrDie(test::smallDemo(24, 24, Json{{"render", {{"mode", "chord-integrate"}}}}));
  EXPECT_TRUE(sameBits(pe, ch));
  const Json table{{"render", {{"mode", "preint"}, {"threads", 1}, {"tile", 1}}}};
  const Film t1 = renderOrDie(test::smallDemo(24, 24, table));
  const Film t4 = renderOrDie(test::smallDemo(24, 24, Json{{"render", {{"mode", "preint"}, {"threads", 4}, {"tile", 7}}}}));
  EXPECT_TRUE(sameBits(t1, t4));
  double lit = 0.0;
  for (double v : t1.rgba) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
    lit += v;
  }
  EXPECT_GT(lit, 1.0);  // something was hit
  const Film tf = renderOrDie(test::smallDemo(24, 24, Json{{"render", {{"mode", "preint"}, {"precision", "float"}}}}));
  double worst = 0.0;
  for (std::size_t i = 0; i < tf.rgba.size(); ++i) worst = std::max(worst, std::abs(tf.rgba[i] - t1.rgba[i]));
  EXPECT_LT(worst, 1e-3);
}

// Every render.preint key is recorded, with W_pi and q resolved from the TF (§3.3 defaults).
TEST(PreintOptions, DefaultsAreRecorded) {
  const std::string tf = R"({"type": "piecewise-linear", "resolution": 100, "points": [[0.0, 0.2, [1, 1, 1]]]})";
  auto r = io::loadSceneText(rampScene(tf, 1.0, "{}"), "t.json", "", Json());
  ASSERT_TRUE(r) << r.status().message();
  const Json& p = r->resolved["render"]["preint"];
  EXPECT_EQ(p["variant"], "table");
  EXPECT_EQ(p["color"], "full");
  EXPECT_EQ(p["lookup"], "bilinear");
  EXPECT_EQ(p["builder"], "sliding");
  EXPECT_EQ(p["resolution"], 100);
  EXPECT_EQ(p["substeps"], 5);  // ⌈4·100/99⌉
  // Without a "preint" object, mode preint still records it.
  Json patch{{"render", {{"preint", nullptr}}}};
  auto r2 = io::loadSceneText(rampScene(tf, 1.0, "{}"), "t.json", "", patch);
  ASSERT_TRUE(r2) << r2.status().message();
  EXPECT_EQ(r2->resolved["render"]["preint"]["variant"], "table");
  EXPECT_EQ(r2->resolved["render"]["preint"]["resolution"], 100);
}

// Bad input: W_pi = 1 (parser and API), an oversized table, and preint on an M = 2 scene.
TEST(PreintOptions, BadInputNamesTheField) {
  const std::string tf = R"({"type": "piecewise-linear", "resolution": 16, "points": [[0.0, 0.2, [1, 1, 1]]]})";
  auto r = io::loadSceneText(rampScene(tf, 1.0, R"({"resolution": 1})"), "t.json", "", Json());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(r.status().message().find("render.preint.resolution"), std::string::npos) << r.status().message();

  Scene s = sceneFromJson(rampScene(tf, 1.0, "{}"));
  s.render.preint.resolution = 1;
  auto f = render(s);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(f.status().message().find("render.preint.resolution"), std::string::npos) << f.status().message();

  s.render.preint.resolution = 8000;  // 8000² × 32 bytes ≈ 1.9 GiB > 1 GiB
  f = render(s);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(f.status().message().find("MiB"), std::string::npos) << f.status().message();

  const std::string twoD = R"({"peakcast": 1,
    "volume": {"dims": [8, 8, 8], "fields": [{"name": "a", "generator": "ramp", "gradient": [1, 0, 0]},
                                             {"name": "b", "generator": "sphere"}]},
    "tf_space": [{"channel": "a"}, {"channel": "b"}],
    "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.5, 0.5], "sigma": [0.1, 0.1]}]},
    "camera": {"eye": [20, 20, 20], "size": [2, 2]},
    "render": {"mode": "preint"}})";
  for (const char* variant : {"table", "exact"}) {
    const Scene s2 = sceneFromJson(twoD, Json{{"render", {{"preint", {{"variant", variant}}}}}});
    auto g = render(s2);
    ASSERT_FALSE(g);
    EXPECT_EQ(g.status().code(), ErrorCode::kBadInput);
    EXPECT_NE(g.status().message().find("render.mode"), std::string::npos) << g.status().message();
  }
}

}  // namespace
}  // namespace peakcast
