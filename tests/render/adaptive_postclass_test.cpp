// Adaptive postclass (render.postclass, docs/algorithms.md §13 `gt`): the converged truth's
// integrator. Its per-pixel error estimate is checked against a far tighter run of itself, it
// is exact on a homogeneous medium, and it refuses what it does not integrate.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "peakcast/metrics.h"
#include "render/scene_builders.h"
#include "test_util.h"

namespace peakcast {
namespace {

using io::Json;
using test::renderOrDie;
using test::sceneFromJson;

// A sampled Marschner–Lobb grid (so the rays cross grid planes) under a smooth-shouldered
// TF with kinks, seen obliquely; shading on.
std::string mlScene(double tolerance) {
  return R"({"peakcast": 1,
    "volume": {"generator": "marschner-lobb", "dims": [17, 17, 17], "sampled": true},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "piecewise-linear", "resolution": 256,
      "points": [[0.0, 0.0, [0, 0, 0]], [0.4, 0.0, [0.2, 0.3, 0.9]], [0.5, 0.6, [1, 0.8, 0.3]], [0.6, 0.0, [0.9, 0.2, 0.1]]]},
    "camera": {"eye": [40, 30, 35], "target": [8, 8, 8], "up": [0, 0, 1], "fov_deg": 30, "size": [12, 12]},
    "render": {"mode": "postclass", "dt": 0.5, "shading": {"model": "blinn-phong", "gradient": "value"},
               "postclass": {"adaptive_tolerance": )" + test::num(tolerance) + "}}}";
}

// The estimate bounds the error: against a run at 1e-10 (whose own estimate is far below),
// every pixel of the 1e-5 run is within its reported maximum estimate, which is itself ≤ 1e-5.
TEST(AdaptivePostclass, ErrorEstimateBoundsTheError) {
  RenderStats coarseStats, fineStats;
  const Film coarse = renderOrDie(sceneFromJson(mlScene(1e-5)), &coarseStats);
  const Film fine = renderOrDie(sceneFromJson(mlScene(1e-10)), &fineStats);
  EXPECT_LE(coarseStats.maxErrorEstimate, 1e-5);
  EXPECT_LE(fineStats.maxErrorEstimate, 1e-10);
  EXPECT_GT(coarseStats.maxErrorEstimate, 0.0);
  const ImageDiff d = compareRgba(coarse, fine);
  EXPECT_LE(d.maxAbs, coarseStats.maxErrorEstimate + fineStats.maxErrorEstimate) << "worst pixel " << d.worstPixel;
  EXPECT_GT(fineStats.samples, coarseStats.samples);  // refinement really happened
  // Plain postclass at the same lattice is far from converged on this TF.
  Scene plain = sceneFromJson(mlScene(1e-5));
  plain.render.postclass = PostclassOptions{};
  plain.render.tagRule = TagRule::kMid;
  EXPECT_GT(compareRgba(renderOrDie(plain), fine).maxAbs, 1e-3);
}

// I1: a homogeneous medium: the optical depth is exact (Simpson on a constant κ), so alpha
// is 1 − T to 1e-12; the emission ∫κc e^{−κt} is not a polynomial, and its colour is within
// the reported estimate, itself within the bound.
TEST(AdaptivePostclass, HomogeneousMediumIsExact) {
  const Scene s = sceneFromJson(R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [0, 0, 0], "dims": [16, 16, 64], "sampled": true},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "piecewise-linear", "resolution": 4, "points": [[0.0, 0.05, [0.25, 0.5, 1.0]]]},
    "camera": {"projection": "orthographic", "eye": [7.5, 7.5, -10], "target": [7.5, 7.5, 0], "up": [0, 1, 0],
               "height": 4, "size": [3, 3]},
    "render": {"mode": "postclass", "dt": 0.7, "postclass": {"adaptive_tolerance": 1e-6}}})");
  RenderStats st;
  const Film f = renderOrDie(s, &st);
  const double T = std::pow(0.95, 63.0);
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    EXPECT_NEAR(f.rgba[4 * i + 3], 1.0 - T, 1e-12);
    EXPECT_NEAR(f.rgba[4 * i + 2], 1.0 - T, st.maxErrorEstimate + 1e-12);
  }
  EXPECT_LE(st.maxErrorEstimate, 1e-6);
}

// What it does not integrate is refused, naming the field.
TEST(AdaptivePostclass, RefusesOtherModesLanesAndLaws) {
  const std::string base = mlScene(1e-6);
  for (const auto& [patch, want] :
       {std::pair{Json{{"render", {{"precision", "float"}}}}, "double lane"},
        std::pair{Json{{"render", {{"mode", "peak-chord"}}}}, "adapts postclass only"},
        std::pair{Json{{"render", {{"opacity_law", "vtk"}}}}, "native emission"},
        std::pair{Json{{"render", {{"postclass", {{"adaptive_tolerance", -1.0}}}}}}, "adaptive_tolerance"}}) {
    auto l = io::loadSceneText(base, "s.json", "", patch);
    ASSERT_FALSE(l) << patch.dump();
    EXPECT_NE(l.status().message().find(want), std::string::npos) << l.status().message();
    EXPECT_NE(l.status().message().find("render.postclass"), std::string::npos) << l.status().message();
  }
}

}  // namespace
}  // namespace peakcast
