// `peak-chord` (docs/algorithms.md §8): depth (I4), nested refinement (I5), half-open ownership
// (C5), peak opacity rules (I21), empty TF (I10), determinism (I8), the sample cap (§14.2).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "peakcast/metrics.h"
#include "render/scene_builders.h"
#include "test_util.h"
#include "tf/tf_eval.h"

namespace peakcast {
namespace {

using io::Json;
using test::renderOrDie;
using test::sceneFromJson;

using test::num;

// An affine ramp f = z/63 over a 8×8×64 box seen along +z from z = −10 (t = z + 10) by a
// 3×3 orthographic camera; tf_space maps u = (f − lo)/(hi − lo); `tf` is the TF object.
std::string rampScene(const std::string& tfSpace, const std::string& tf, double dt, const std::string& extra = "") {
  return R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [0, 0, 1], "dims": [8, 8, 64]},
    "tf_space": )" + tfSpace + R"(,
    "transfer_function": )" + tf + R"(,
    "camera": {"projection": "orthographic", "eye": [3.5, 3.5, -10], "target": [3.5, 3.5, 0],
               "up": [0, 1, 0], "height": 1, "size": [3, 3]},
    "render": {"mode": "peak-chord", "dt": )" + num(dt) + extra + R"(}})";
}
std::string axis(double lo, double hi) {
  return R"({"channel": "value", "range": [)" + num(lo) + ", " + num(hi) + "]}";
}

double rho1(double x, double k = 16384.0) { return std::exp(-k * (x - 0.5) * (x - 0.5)); }

// I4: on an affine field the sup-of-Gaussians peak's depth is within ℓ/(2n) of the analytic
// plane depth t* (u = 1/2). The camera is placed so that the peak lies in the ray's first
// segment, which is therefore the first contributing one (its t_ρ̄ is the depth AOV).
TEST(PeakChord, I4DepthOnAffineRamp) {
  const double lo = -0.9, hi = 1.1;  // u = 1/2 at f = 0.1, z* = 6.3, t* = 16.3
  const double zStar = 63.0 * (0.5 * (hi - lo) + lo), tStar = 10.0 + zStar;
  int checked = 0;
  for (double dt : {8.5, 9.0, 17.0, 30.0}) {
    for (double ds : {0.05, 0.5, 2.0, 8.0, 40.0}) {
      const double t1 = std::min((std::floor(10.0 / dt) + 1.0) * dt, 73.0);
      ASSERT_GT(t1, tStar) << dt;  // the peak lies in the first segment [10, t1]
      const double ell = t1 - 10.0;
      const double du = ell / 63.0 / (hi - lo);
      const double n = std::max(1.0, std::ceil(1024.0 * du / ds));
      const Film f = renderOrDie(sceneFromJson(rampScene("[" + axis(lo, hi) + "]", R"({"type": "sup-gaussian"})", dt,
                                                         R"(, "ds": )" + num(ds))));
      // C10: ℓ/n when t* lies in the last half step of a segment that is not the ray's last.
      const bool lastHalf = (tStar - 10.0) / ell > 1.0 - 0.5 / n;
      const double bound = lastHalf ? ell / n : ell / (2.0 * n);
      for (std::size_t i = 0; i < f.pixelCount(); ++i) {
        EXPECT_LE(std::abs(f.depth[i] - tStar), bound + 1e-9) << "dt " << dt << " ds " << ds << " n " << n;
        EXPECT_GT(f.rgba[4 * i + 3], 0.0);
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 20);
  // Δs → ∞: n = 1, the first segment's ρ̄ = a(f0) at t0 (C5).
  const Film f = renderOrDie(sceneFromJson(rampScene("[" + axis(lo, hi) + "]", R"({"type": "sup-gaussian"})", 9.0,
                                                     R"(, "ds": 1e9)")));
  EXPECT_EQ(f.depth[0], 10.0);
}

// I5: with one segment (Δt beyond the volume) and Δs chosen so that n = 2^k exactly, ρ̄ is
// non-decreasing in k (the samples are nested) and tends to §12.1's closed-form chord
// supremum max(ρ1(u*), ρ1(v*)), error ≤ max|a''|·h²/8 with h = 2^−k. With the `constant` rule
// and one segment the pixel's alpha is ρ̄ itself.
TEST(PeakChord, I5NestedRefinementTendsToChordSupremum) {
  // Two tf_space axes of the same ramp: u ∈ [0.2, 0.48] (its sup sits at the end u = 0.48)
  // and v = (f + 0.3)/1.3 ∈ [0.23, 1] (crosses ½ at s = 0.35).
  const double u0 = 0.2, u1 = 0.48, v0 = 0.3 / 1.3, v1 = 1.0;
  const std::string space = "[" + axis(-u0 / (u1 - u0), (1.0 - u0) / (u1 - u0)) + ", " + axis(-0.3, 1.0) + "]";
  const double texels = 1024.0 * std::hypot(u1 - u0, v1 - v0);
  const double uStar = std::clamp(0.5, u0, u1), vStar = std::clamp(0.5, v0, v1);
  const double supA = -std::expm1(-std::max(rho1(uStar), rho1(vStar)));
  const double a2 = 2.0 * 16384.0 * ((v1 - v0) * (v1 - v0));  // ≥ max|a''| in s along the chord
  double previous = -1.0;
  for (int k = 0; k <= 14; ++k) {
    const double n = std::ldexp(1.0, k);
    RenderStats st;
    const Film f = renderOrDie(sceneFromJson(rampScene(space, R"({"type": "sup-gaussian"})", 1000.0,
                                                       R"(, "ds": )" + num(texels / (n - 0.5)))),
                               &st);
    EXPECT_EQ(st.samples, st.raysHit * std::uint64_t(n + 1)) << k;  // j = 0..n on the last segment
    const double rho = f.rgba[3];
    EXPECT_GE(rho, previous) << "k " << k;
    EXPECT_LE(rho, supA + 1e-15) << "k " << k;
    if (k >= 6) {
      EXPECT_LE(supA - rho, a2 / (8.0 * n * n)) << "k " << k;
    }
    previous = rho;
  }
  EXPECT_NEAR(previous, supA, 1e-5);
}

// C5: a peak exactly on a breakpoint is composited once (not 1 − (1 − a)²), by the segment
// that starts there. A very narrow lobe (k = 10^10) makes that breakpoint the only sample with
// a > 0: t* = 41.5 is the lattice point 83·Δt.
TEST(PeakChord, C5PeakOnBreakpointCompositedOnce) {
  const double a = -std::expm1(-1.0);
  for (double dt : {0.5, 0.25}) {
    RenderStats st;
    const Film f = renderOrDie(
        sceneFromJson(rampScene("[" + axis(0.0, 1.0) + "]", R"({"type": "sup-gaussian", "k": 1e10})", dt)), &st);
    for (std::size_t i = 0; i < f.pixelCount(); ++i) {
      EXPECT_NEAR(f.rgba[4 * i + 3], a, 1e-12) << dt;
      EXPECT_EQ(f.depth[i], 41.5) << dt;
    }
  }
}

// Constant medium (a = 0.05 everywhere) through 63 world units.
std::string thick(double dt, const std::string& rule) {
  return R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [0, 0, 0], "dims": [8, 8, 64]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "piecewise-linear", "resolution": 8, "filter": "linear",
                          "points": [[0.0, 0.05, [0.25, 0.5, 1.0]]]},
    "camera": {"projection": "orthographic", "eye": [3.5, 3.5, -10], "target": [3.5, 3.5, 0],
               "up": [0, 1, 0], "height": 1, "size": [2, 2]},
    "render": {"mode": "peak-chord", "dt": )" + num(dt) + R"(, "peak_opacity": ")" + rule + R"("}})";
}

// I21 sign: with `constant` every segment adds a fixed opacity, so alpha grows as Δt shrinks
// in a thick region; with `corrected` the homogeneous medium is exact (I1) at every Δt.
TEST(PeakChord, I21ConstantRuleAlphaGrowsAsDtShrinks) {
  const double a = 0.05, T = std::pow(1.0 - a, 63.0);  // C7 at the point, exact in the double lane
  double previous = 0.0;
  for (double dt : {16.0, 8.0, 4.0, 2.0, 1.0, 0.5, 0.25}) {
    const Film c = renderOrDie(sceneFromJson(thick(dt, "constant")));
    EXPECT_GT(c.rgba[3], previous) << dt;
    previous = c.rgba[3];
    const Film k = renderOrDie(sceneFromJson(thick(dt, "corrected")));
    EXPECT_NEAR(k.rgba[3], 1.0 - T, 1e-12 * (1.0 - T)) << dt;
    EXPECT_NEAR(k.rgba[2], 1.0 * (1.0 - T), 1e-12) << dt;
  }
  // At Δt = dt_ref the two rules coincide.
  EXPECT_NEAR(renderOrDie(sceneFromJson(thick(1.0, "constant"))).rgba[3], 1.0 - T, 1e-12);
}

// I21 convergence: rule `corrected` → postclass (I_post) as Δt → 0 (measured rmse 0.075, 0.062,
// 0.045, 0.028, 0.015 at Δt = 2 … 1/8); `constant` moves away (0.10 at Δt = 1/8).
TEST(PeakChord, I21CorrectedConvergesToPostclass) {
  const Json noShade{{"render", {{"shading", {{"model", "none"}}}, {"tag_rule", "mid"}}}};
  Scene ref = test::smallDemo(16, 16, noShade);
  ref.render.dt = 1.0 / 64;
  const Film truth = renderOrDie(ref);
  double previous = 1e9, constantErr = 0.0;
  for (double dt : {2.0, 1.0, 0.5, 0.25, 0.125}) {
    Scene s = test::smallDemo(16, 16, Json{{"render", {{"shading", {{"model", "none"}}},
                                                       {"mode", "peak-chord"}, {"peak_opacity", "corrected"}}}});
    s.render.dt = dt;
    const double e = compareRgba(truth, renderOrDie(s)).rmse;
    EXPECT_LT(e, previous) << dt;
    previous = e;
    s.render.peakOpacity = PeakOpacity::kConstant;
    constantErr = compareRgba(truth, renderOrDie(s)).rmse;
  }
  RecordProperty("corrected_rmse_dt_0.125", std::to_string(previous));
  RecordProperty("constant_rmse_dt_0.125", std::to_string(constantErr));
  EXPECT_LT(previous, 2e-2);
  EXPECT_GT(constantErr, previous);  // `constant` does not converge (§8)
}

// I10: the empty TF gives the background bit-exactly, alpha 0.
TEST(PeakChord, I10EmptyTfGivesBackground) {
  const Film f = renderOrDie(sceneFromJson(rampScene("[" + axis(0.0, 1.0) + "]", R"({"type": "sup-gaussian", "height": 0})",
                                                     0.7, R"(, "background": [0.2, 0.3, 0.4], "shading": {"model": "blinn-phong"})")));
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    EXPECT_EQ(f.rgba[4 * i + 0], 0.2);
    EXPECT_EQ(f.rgba[4 * i + 1], 0.3);
    EXPECT_EQ(f.rgba[4 * i + 2], 0.4);
    EXPECT_EQ(f.rgba[4 * i + 3], 0.0);
  }
}

// I8: threads and tiles do not change a bit (shaded demo scene, both opacity rules).
TEST(PeakChord, I8ThreadsAndTilesBitIdentical) {
  for (const char* rule : {"constant", "corrected"}) {
    Scene base = test::smallDemo(40, 33, Json{{"render", {{"mode", "peak-chord"}, {"peak_opacity", rule}, {"dt", 0.8}}}});
    base.render.threads = 1;
    base.render.tileSize = 1;
    const Film ref = renderOrDie(base);
    test::expectSameAcrossThreadsAndTiles(base, ref);
  }
}

// §14.2: the cap n ≤ max_tf_samples applies and is counted; Δs → ∞ gives n = 1 (one sample
// per segment plus the back endpoint of the ray's last segment).
TEST(PeakChord, TfSampleCapIsCounted) {
  Scene s = test::smallDemo(16, 16, Json{{"render", {{"mode", "peak-chord"}, {"ds", 0.01}}}});
  s.render.skipping.empty = s.render.skipping.monotonic = false;  // counts every segment's samples
  RenderStats st;
  renderOrDie(s, &st);
  EXPECT_EQ(st.tfSampleCapHits, 0u);
  s.render.maxTfSamples = 4;
  RenderStats capped;
  renderOrDie(s, &capped);
  EXPECT_GT(capped.tfSampleCapHits, 0u);
  EXPECT_GT(capped.raysCapped, 0u);
  EXPECT_LT(capped.samples, st.samples);
  EXPECT_LE(capped.samples, capped.segments * 4 + capped.raysHit);
  s.render.ds = 1e12;
  RenderStats one;
  renderOrDie(s, &one);
  EXPECT_EQ(one.samples, one.segments + one.raysHit);
}

// `chord_stepping` `literal` (§17 item 6): the same sample count as `corrected`, recorded in
// the resolved scene, and the same I4 depth bound with the literal step d_s.
TEST(PeakChord, LiteralSteppingIsRecordedAndBounded) {
  const std::string text = rampScene("[" + axis(-0.9, 1.1) + "]", R"({"type": "sup-gaussian"})", 9.0,
                                     R"(, "ds": 3.0, "chord_stepping": "literal")");
  auto loaded = io::loadSceneText(text, "t", "");
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded.value().resolved["render"]["chord_stepping"], "literal");
  EXPECT_EQ(loaded.value().resolved["render"]["peak_opacity"], "constant");
  RenderStats lit, cor;
  const Film f = renderOrDie(loaded.value().scene, &lit);
  Scene c = loaded.value().scene;
  c.render.chordStepping = ChordStepping::kCorrected;
  renderOrDie(c, &cor);
  EXPECT_EQ(lit.samples, cor.samples);
  const double x = 1024.0 * (8.0 / 63.0 / 2.0) / 3.0;  // 1/d_s on the first segment
  EXPECT_LE(std::abs(f.depth[0] - 16.3), 8.0 / x);
}

// The float lanes' peak search skips expm1 where κ ≤ κ_best (integrators/peak_chord.h), which
// is bit-identical only if a(κ) = −expm1f(−κ) never decreases: checked at every float κ in
// [0, 120] (beyond, a is 1). Under ASan the check samples every 64th float.
TEST(PeakChord, FloatOpacityIsMonotoneInKappa) {
  const std::uint32_t stride = test::kUnderAsan ? 64 : 1;
  float previous = -1.0f;
  std::uint64_t decreases = 0, checked = 0;
  for (std::uint32_t bits = 0;; bits += stride) {
    float kappa;
    std::memcpy(&kappa, &bits, sizeof kappa);
    if (!(kappa <= 120.0f)) break;
    const float a = -std::expm1(-kappa);
    decreases += a < previous;
    previous = a;
    ++checked;
  }
  EXPECT_EQ(decreases, 0u);
  EXPECT_GT(checked, 1000000u);
  // The scanline modes skip on the stored alpha x (integrators/peak_scanline.h): κ(x) =
  // −log1p(−x) never decreases over x ∈ [0, 1) either (x ≥ 1 is κ = ∞).
  float previousKappa = -1.0f;
  std::uint64_t kappaDecreases = 0;
  for (std::uint32_t bits = 0;; bits += stride) {
    float x;
    std::memcpy(&x, &bits, sizeof x);
    if (!(x < 1.0f)) break;
    const float kappa = kappaFromAlpha(x, AlphaMeaning::kOpacity);
    kappaDecreases += kappa < previousKappa;
    previousKappa = kappa;
  }
  EXPECT_EQ(kappaDecreases, 0u);
  EXPECT_EQ(-std::expm1(-120.0f), 1.0f);
  EXPECT_EQ(-std::expm1(-std::numeric_limits<float>::infinity()), 1.0f);
}

}  // namespace
}  // namespace peakcast
