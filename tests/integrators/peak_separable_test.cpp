// `peak-separable` (docs/algorithms.md §7): depth agreement with peak-chord (I17), empty TF (I10),
// determinism (I8), rejection of non-separable TFs, recorded bisection options.
#include <cmath>
#include <cstdio>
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

using test::num;

// An affine ramp f = z/63 over an 8×8×64 box seen along +z from z = −10 (t = z + 10) by a
// 3×3 orthographic camera; two tf_space axes of the same channel with different ranges.
std::string rampScene(const std::string& mode, const std::string& tfSpace, const std::string& tf, double dt,
                      const std::string& extra = "", const std::string& camera = "") {
  const std::string cam = camera.empty() ? R"({"projection": "orthographic", "eye": [3.5, 3.5, -10], "target": [3.5, 3.5, 0],
               "up": [0, 1, 0], "height": 1, "size": [3, 3]})"
                                         : camera;
  return R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [0, 0, 1], "dims": [8, 8, 64]},
    "tf_space": )" + tfSpace + R"(,
    "transfer_function": )" + tf + R"(,
    "camera": )" + cam + R"(,
    "render": {"mode": ")" + mode + R"(", "dt": )" + num(dt) + extra + R"(}})";
}
std::string axis(double lo, double hi) {
  return R"({"channel": "value", "range": [)" + num(lo) + ", " + num(hi) + "]}";
}

// I17: sup-TF on an affine field; axis 0 u = (f + 0.9)/2 crosses ½ at z* = 6.3 (t* = 16.3),
// axis 1 v = (f + 3)/5 ∈ [0.6, 0.8] never does, so only one channel crosses ½ in the first
// contributing segment: the depth of peak-separable and of peak-chord (Δs = 0.05) agree
// within ℓ/(2n) + 1e-9 (C10: ℓ/n in the last half step of a non-last segment), and on an
// affine field the bisection's linear refinement is exact.
TEST(PeakSeparable, I17AgreesWithPeakChordOnOneCrossing) {
  const double lo = -0.9, hi = 1.1, tStar = 10.0 + 63.0 * (0.5 * (hi - lo) + lo);
  const std::string space = "[" + axis(lo, hi) + ", " + axis(-3.0, 2.0) + "]";
  const std::string tf = R"({"type": "sup-gaussian"})";
  int checked = 0;
  double worst = 0.0;
  for (double dt : {8.5, 9.0, 17.0, 30.0}) {
    for (const char* solver : {"gpu", "reference"}) {
      const double ds = 0.05;
      const double t1 = std::min((std::floor(10.0 / dt) + 1.0) * dt, 73.0);
      ASSERT_GT(t1, tStar);
      const double ell = t1 - 10.0;
      const double du = ell / 63.0 / (hi - lo), dv = ell / 63.0 / 5.0;
      const double n = std::max(1.0, std::ceil(1024.0 * std::sqrt(du * du + dv * dv) / ds));
      const Film sep = renderOrDie(sceneFromJson(rampScene("peak-separable", space, tf, dt,
                                                           std::string(R"(, "bisection_solver": ")") + solver + "\"")));
      const Film chord = renderOrDie(sceneFromJson(rampScene("peak-chord", space, tf, dt, R"(, "ds": )" + num(ds))));
      const bool lastHalf = (tStar - 10.0) / ell > 1.0 - 0.5 / n;
      const double bound = (lastHalf ? ell / n : ell / (2.0 * n)) + 1e-9;
      for (std::size_t i = 0; i < sep.pixelCount(); ++i) {
        const double d = std::abs(sep.depth[i] - chord.depth[i]);
        worst = std::max(worst, d);
        EXPECT_LE(d, bound) << "dt " << dt << " " << solver;
        EXPECT_NEAR(sep.depth[i], tStar, 1e-9) << "dt " << dt << " " << solver;  // affine: the refinement is exact
        EXPECT_GT(sep.rgba[4 * i + 3], 0.6);  // the snapped peak: a = 1 − e^{−1} at least
      }
      ++checked;
    }
  }
  RecordProperty("worst_depth_difference", std::to_string(worst));
  EXPECT_EQ(checked, 8);
}

// I10: the empty TF gives the background bit-exactly, alpha 0.
TEST(PeakSeparable, I10EmptyTfGivesBackground) {
  const Film f = renderOrDie(sceneFromJson(rampScene("peak-separable", "[" + axis(0.0, 1.0) + ", " + axis(-1.0, 1.0) + "]",
                                                     R"({"type": "sup-gaussian", "height": 0})", 0.7,
                                                     R"(, "background": [0.2, 0.3, 0.4], "shading": {"model": "blinn-phong"})")));
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    EXPECT_EQ(f.rgba[4 * i + 0], 0.2);
    EXPECT_EQ(f.rgba[4 * i + 1], 0.3);
    EXPECT_EQ(f.rgba[4 * i + 2], 0.4);
    EXPECT_EQ(f.rgba[4 * i + 3], 0.0);
  }
}

// I8: threads and tiles do not change a bit (shaded two-channel sup-TF scene, perspective).
TEST(PeakSeparable, I8ThreadsAndTilesBitIdentical) {
  const std::string cam = R"({"projection": "perspective", "eye": [20, 14, -30], "target": [3.5, 3.5, 32],
               "up": [0, 1, 0], "fov_deg": 40, "size": [37, 29]})";
  for (const char* solver : {"gpu", "reference"}) {
    Scene base = sceneFromJson(rampScene("peak-separable", "[" + axis(-0.9, 1.1) + ", " + axis(-0.2, 1.0) + "]",
                                         R"({"type": "sup-gaussian"})", 0.9,
                                         std::string(R"(, "shading": {"model": "blinn-phong"}, "bisection_solver": ")") + solver + "\"",
                                         cam));
    base.render.threads = 1;
    base.render.tileSize = 1;
    const Film ref = renderOrDie(base);
    double alphaSum = 0.0;
    for (std::size_t i = 0; i < ref.pixelCount(); ++i) alphaSum += ref.rgba[4 * i + 3];
    EXPECT_GT(alphaSum, 1.0);  // the scene shows something
    test::expectSameAcrossThreadsAndTiles(base, ref);
  }
}

// Non-separable TFs (an M-D Gaussian lobe) are rejected with kBadInput naming render.mode.
TEST(PeakSeparable, RejectsNonSeparableTf) {
  const Scene s = sceneFromJson(rampScene("peak-separable", "[" + axis(0.0, 1.0) + ", " + axis(-1.0, 1.0) + "]",
                                          R"({"type": "gaussian", "lobes": [{"mean": [0.5, 0.5], "sigma": [0.1, 0.1]}]})",
                                          0.7));
  const auto f = render(s);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(f.status().message().find("render.mode = peak-separable"), std::string::npos) << f.status().message();
}

// The bisection options are recorded in the resolved scene for this mode only.
TEST(PeakSeparable, BisectionOptionsRecorded) {
  const std::string space = "[" + axis(0.0, 1.0) + ", " + axis(-1.0, 1.0) + "]";
  auto loaded = io::loadSceneText(rampScene("peak-separable", space, R"({"type": "sup-gaussian"})", 0.7), "t", "");
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded.value().resolved["render"]["bisection_solver"], "gpu");
  EXPECT_EQ(loaded.value().resolved["render"]["bisection_steps"], 8);
  auto other = io::loadSceneText(rampScene("peak-chord", space, R"({"type": "sup-gaussian"})", 0.7), "t", "");
  ASSERT_TRUE(other);
  EXPECT_FALSE(other.value().resolved["render"].contains("bisection_steps"));
}

}  // namespace
}  // namespace peakcast
