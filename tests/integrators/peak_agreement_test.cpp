// Agreement between peak modes, checked segment by segment through probe traces:
// I12 (M = 1, affine field, one TF peak: peak-chord with Δs → 0 and peak1d give the same
// t_ρ̄ within ℓ/(2n), C10's ℓ/n in the last half step of a segment that is not the ray's last).
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "io/scene_io.h"
#include "peakcast/probe.h"
#include "render/scene_builders.h"

namespace peakcast {
namespace {

using io::Json;

// An oblique affine ramp (gradient (1, 0.5, 0.25) on a 16³ box, normalised to [0, 1] by C6),
// seen in perspective; the 1-D sup-of-Gaussians TF (centre ½, exponent 2^14) has one peak.
Scene rampScene(const std::string& mode, double dt, double ds) {
  const std::string text = R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [1, 0.5, 0.25], "dims": [16, 16, 16]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "sup-gaussian"},
    "camera": {"eye": [40, -22, 30], "target": [7.5, 7.5, 7.5], "up": [0, 0, 1], "fov_deg": 16, "size": [7, 6]},
    "render": {"mode": "peak1d"}})";
  return test::sceneFromJson(text, Json{{"render", {{"mode", mode}, {"dt", dt}, {"ds", ds}}}});
}

TEST(PeakAgreement, I12PeakChordMatchesPeak1dPerSegment) {
  int checked = 0, lastHalf = 0;
  double worstRatio = 0.0;
  for (double dt : {0.7, 2.5, 6.0, 40.0}) {
    for (double ds : {0.02, 2.0, 40.0}) {
      const Scene p1 = rampScene("peak1d", dt, ds), pc = rampScene("peak-chord", dt, ds);
      for (int y = 0; y < p1.camera.height; ++y)
        for (int x = 0; x < p1.camera.width; ++x) {
          const Expected<ProbeResult> a = probePixel(p1, x, y), b = probePixel(pc, x, y);
          ASSERT_TRUE(a.hasValue() && b.hasValue());
          ASSERT_EQ(a->segments.size(), b->segments.size());  // the same lattice
          // peak1d's peak: the exact crossing of u = ½ (the reference secant, ~1e-9ℓ).
          const ProbeSegment* s1 = nullptr;
          for (const ProbeSegment& s : a->segments)
            if (!s.peaks.empty()) s1 = &s;
          if (s1 == nullptr) continue;  // the ray misses the u = ½ plane
          ASSERT_EQ(s1->peaks.size(), 1u);
          const double tStar = s1->peaks[0].t;
          const ProbeSegment& sc = b->segments[std::size_t(s1->index)];
          ASSERT_EQ(sc.t0, s1->t0);
          ASSERT_EQ(sc.peaks.size(), 1u);
          // n chord samples in [0, 1) (the last segment also samples s = 1, C5).
          const double n = double(sc.tfSamples) - (sc.last ? 1.0 : 0.0);
          const bool inLastHalf = !sc.last && (tStar - sc.t0) / sc.ell > 1.0 - 0.5 / n;
          const double bound = inLastHalf ? sc.ell / n : sc.ell / (2.0 * n);
          const double err = std::abs(sc.peaks[0].t - tStar);
          EXPECT_LE(err, bound + 1e-9 * sc.ell) << "dt " << dt << " ds " << ds << " pixel " << x << "," << y
                                                << " n " << n << " ell " << sc.ell;
          // Δs → 0 means many samples on the segment: the bound is a small fraction of ℓ.
          if (ds == 0.02) EXPECT_GE(n, 8.0) << "ell " << sc.ell;
          worstRatio = std::max(worstRatio, err / bound);
          lastHalf += inLastHalf ? 1 : 0;
          ++checked;
        }
    }
  }
  EXPECT_GE(checked, 150);
  EXPECT_GT(lastHalf, 0) << "no case exercised C10's last-half-step bound";
  std::printf("[I12] %d peaks checked (%d in a last half step), worst |t_chord − t_peak1d| = %.3f of the bound\n",
              checked, lastHalf, worstRatio);
}

}  // namespace
}  // namespace peakcast

namespace peakcast {
namespace {

// One peak opacity rule (render.peak_opacity) for every peak mode: recorded in the resolved
// scene, `corrected` differs from `constant` where segments are long (α = corr(a, ℓ) ≠ a), and
// the old per-mode key is refused with a message that says where it went.
TEST(PeakOpacityRule, SharedByEveryPeakMode) {
  for (const char* mode : {"peak1d", "peak-separable", "peak-chord", "peak-spline"}) {
    SCOPED_TRACE(mode);
    const std::string text = R"({"peakcast": 1,
      "volume": {"generator": "ramp", "gradient": [1, 0.5, 0.25], "dims": [16, 16, 16]},
      "tf_space": [{"channel": "value", "range": [0, 1]}],
      "transfer_function": {"type": "sup-gaussian", "height": 0.3},
      "camera": {"eye": [40, -22, 30], "target": [7.5, 7.5, 7.5], "up": [0, 0, 1], "fov_deg": 16, "size": [5, 4]},
      "render": {"dt": 5.0}})";
    double alpha[2] = {0.0, 0.0};
    int k = 0;
    for (const char* rule : {"constant", "corrected"}) {
      auto loaded = io::loadSceneText(text, "t", "", Json{{"render", {{"mode", mode}, {"peak_opacity", rule}}}});
      ASSERT_TRUE(loaded.hasValue()) << loaded.status().message();
      EXPECT_EQ(loaded->resolved["render"]["peak_opacity"], rule);
      const Film f = test::renderOrDie(loaded->scene);
      for (std::size_t i = 0; i < f.pixelCount(); ++i) alpha[k] += f.rgba[4 * i + 3];
      ++k;
    }
    // ℓ = 5 dt_ref: corr(a, 5) = 1 − (1 − a)^5 > a for 0 < a < 1.
    EXPECT_GT(alpha[1], alpha[0] * 1.5);
    auto old = io::loadSceneText(text, "t", "", Json{{"render", {{"mode", mode}, {"peak1d", {{"peak_opacity", "corrected"}}}}}});
    ASSERT_FALSE(old.hasValue());
    EXPECT_NE(old.status().message().find("render.peak_opacity"), std::string::npos) << old.status().message();
  }
  // The default is recorded for every peak mode, the rule the output used.
  auto loaded = io::loadSceneText(R"({"peakcast": 1, "volume": {"generator": "ramp", "dims": [4, 4, 4]},
      "tf_space": [{"channel": "value", "range": [0, 1]}], "transfer_function": {"type": "sup-gaussian"},
      "camera": {"eye": [10, 10, 10], "size": [2, 2]}, "render": {"mode": "peak1d"}})", "t", "");
  ASSERT_TRUE(loaded.hasValue()) << loaded.status().message();
  EXPECT_EQ(loaded->resolved["render"]["peak_opacity"], "constant");
}

}  // namespace
}  // namespace peakcast
