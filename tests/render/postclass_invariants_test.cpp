// Invariants of docs/algorithms.md §15 for `postclass` and the shared march loop.
#include <cmath>
#include <cstring>
#include <iomanip>
#include <vector>

#include <gtest/gtest.h>

#include "core/opacity.h"
#include "peakcast/metrics.h"
#include "render/render_helpers.h"
#include "render/scene_builders.h"

namespace peakcast {
namespace {

using io::Json;
using test::renderOrDie;
using test::sceneFromJson;

bool bitIdentical(const Film& a, const Film& b) {
  return a.rgba.size() == b.rgba.size() &&
         std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(double)) == 0 &&
         std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * sizeof(double)) == 0 &&
         a.samples == b.samples;
}

// A constant field (a ramp with zero gradient normalises to 0 everywhere, C6) seen by an
// orthographic camera along +z, so every ray crosses the whole box: path length = 63.
std::string homogeneousScene(double opacity, const std::string& rule, double dt) {
  return R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [0, 0, 0], "dims": [64, 64, 64]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "piecewise-linear", "resolution": 1, "filter": "nearest",
                          "points": [[0.0, )" + std::to_string(opacity) + R"(, [0.25, 0.5, 1.0]]]},
    "camera": {"projection": "orthographic", "eye": [31.5, 31.5, -10], "target": [31.5, 31.5, 0],
               "up": [0, 1, 0], "height": 20, "size": [4, 4]},
    "render": {"dt": )" + std::to_string(dt) + R"(, "tag_rule": ")" + rule + R"("}})";
}

// I1: T_final = (1 − a)^{L/dt_ref}, C = c(1 − T) for every Δt, both tag rules, 1e-12 relative.
TEST(PostclassInvariants, I1HomogeneousMediumIsExact) {
  const double a = 0.25;
  const double L = 63.0;  // box [0, 63] along z
  const double T = std::pow(1.0 - a, L / 1.0);
  for (const char* rule : {"back", "mid"}) {
    for (double dt : {0.3, 1.0, 1.7, 5.0, 100.0}) {
      const Scene s = sceneFromJson(homogeneousScene(a, rule, dt));
      const Film f = renderOrDie(s);
      for (std::size_t i = 0; i < f.pixelCount(); ++i) {
        EXPECT_NEAR(f.rgba[4 * i + 3], 1.0 - T, 1e-12 * (1.0 - T)) << rule << " dt=" << dt;
        const double c[3] = {0.25, 0.5, 1.0};
        for (int k = 0; k < 3; ++k)
          EXPECT_NEAR(f.rgba[4 * i + k], c[k] * (1.0 - T), 1e-12 * c[k] * (1.0 - T)) << rule << " dt=" << dt;
      }
    }
  }
}

// I2: 1 − (1 − corr(a, ℓ1))(1 − corr(a, ℓ2)) = corr(a, ℓ1 + ℓ2) within 1e-14.
TEST(PostclassInvariants, I2OpacityCorrectionComposes) {
  int checked = 0;
  for (double a : {1e-12, 1e-6, 0.01, 0.3, 0.5, 0.9, 0.999999}) {
    for (double l1 : {1e-9, 0.01, 0.5, 1.0, 2.5}) {
      for (double l2 : {1e-7, 0.25, 1.0, 3.0}) {
        const double lhs = 1.0 - (1.0 - corrOpacity(a, l1, 1.0)) * (1.0 - corrOpacity(a, l2, 1.0));
        EXPECT_NEAR(lhs, corrOpacity(a, l1 + l2, 1.0), 1e-14) << a << " " << l1 << " " << l2;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 7 * 5 * 4);
  // §1.5 numerics: ℓ = 0 → 0, a = 1 → 1, tiny a stays accurate (no cancellation to 0).
  EXPECT_EQ(corrOpacity(0.5, 0.0, 1.0), 0.0);
  EXPECT_EQ(corrOpacity(1.0, 1e-30, 1.0), 1.0);
  EXPECT_NEAR(corrOpacity(1e-20, 0.5, 1.0) / 0.5e-20, 1.0, 1e-15);
  EXPECT_EQ(alphaFromKappa(std::numeric_limits<double>::infinity(), 0.0, 1.0, OpacityCorrection::kExact), 0.0);
  EXPECT_EQ(alphaFromKappa(std::numeric_limits<double>::infinity(), 1e-9, 1.0, OpacityCorrection::kExact), 1.0);
}

// I8: bit-identical images for threads {1, 2} × tiles {1, 16, 64}, both lanes.
TEST(PostclassInvariants, I8DeterministicAcrossThreadsAndTiles) {
  for (const char* precision : {"double", "float"}) {
    Film reference;
    bool first = true;
    for (int threads : {1, 2}) {
      for (int tile : {1, 16, 64}) {
        const Scene s = test::smallDemo(48, 40, Json{{"render", {{"threads", threads}, {"tile", tile},
                                                                 {"precision", precision}}}});
        const Film f = renderOrDie(s);
        if (first) {
          reference = f;
          first = false;
          continue;
        }
        EXPECT_TRUE(bitIdentical(reference, f)) << precision << " threads=" << threads << " tile=" << tile;
      }
    }
    // The image is not trivially empty: the test could fail.
    double alphaSum = 0.0;
    for (std::size_t i = 0; i < reference.pixelCount(); ++i) alphaSum += reference.rgba[4 * i + 3];
    EXPECT_GT(alphaSum, 10.0) << precision;
  }
}

// I9: with ERT threshold ε, |I(ε) − I(0)| ≤ ε per channel.
TEST(PostclassInvariants, I9EarlyTerminationBound) {
  const std::string text = R"({"peakcast": 1,
    "volume": {"generator": "sphere", "dims": [48, 48, 48]},
    "tf_space": [{"channel": "value"}],
    "transfer_function": {"type": "piecewise-linear", "resolution": 256,
      "points": [[0.0, 0.6, [1, 0.5, 0.2]], [0.5, 0.1, [0.2, 0.6, 1.0]], [1.0, 0.0, [1, 1, 1]]]},
    "camera": {"eye": [120, 90, 70], "size": [24, 24]},
    "render": {"dt": 0.5, "background": [0.3, 0.6, 0.9]}})";
  RenderStats s0;
  const Film ref = renderOrDie(sceneFromJson(text), &s0);
  EXPECT_EQ(s0.terminatedEarly, 0u);
  for (double eps : {1e-4, 1e-3, 1e-2, 0.1}) {
    RenderStats st;
    const Film f = renderOrDie(sceneFromJson(text, Json{{"render", {{"ert", eps}}}}), &st);
    EXPECT_GT(st.terminatedEarly, 0u) << eps;  // ERT really cut rays short
    EXPECT_LT(st.samples, s0.samples) << eps;
    const ImageDiff d = compareRgba(ref, f);
    EXPECT_LE(d.maxAbs, eps) << eps;
    EXPECT_GT(d.maxAbs, 0.0) << eps;
  }
}

// I10: an empty TF gives the background bit for bit with alpha 0 and no contribution depth.
TEST(PostclassInvariants, I10EmptyTransferFunctionIsBackground) {
  const Json bg{0.2, 0.4, 0.6};
  for (const char* precision : {"double", "float"}) {
    for (const Json& tf : {Json::parse(R"({"type": "piecewise-linear", "points": [[0, 0, [1, 1, 1]], [1, 0, [1, 0, 0]]]})"),
                           Json::parse(R"({"type": "gaussian", "lobes": [{"mean": [0.5], "sigma": [0.1], "height": 0}]})")}) {
      Json patch{{"render", {{"background", bg}, {"precision", precision}}}, {"camera", {{"size", {20, 16}}}}};
      Json doc = Json::parse(io::demoSceneJson());
      doc["transfer_function"] = tf;
      const Scene s = sceneFromJson(doc.dump(), patch);
      RenderStats st;
      const Film f = renderOrDie(s, &st);
      EXPECT_GT(st.raysHit, 0u);
      const double expect[3] = {double(precision[0] == 'd' ? 0.2 : double(0.2f)),
                                double(precision[0] == 'd' ? 0.4 : double(0.4f)),
                                double(precision[0] == 'd' ? 0.6 : double(0.6f))};
      for (std::size_t i = 0; i < f.pixelCount(); ++i) {
        for (int c = 0; c < 3; ++c)
          ASSERT_EQ(f.rgba[4 * i + c], expect[c]) << std::setprecision(17) << precision << " pixel " << i << " channel " << c;
        ASSERT_EQ(f.rgba[4 * i + 3], 0.0);
        ASSERT_TRUE(std::isinf(f.depth[i]));
      }
    }
  }
}

// I16: reversing a ray (rule `mid`, the same sample positions) leaves alpha unchanged.
TEST(PostclassInvariants, I16RayReversalKeepsAlpha) {
  // Box [0,63]^3; eyes 10 units outside on either side along z, orthographic, Δt = 1: both
  // lattices put breakpoints on the same integer z planes.
  auto scene = [](double eyeZ, double targetZ) {
    return R"({"peakcast": 1,
      "volume": {"generator": "marschner-lobb", "dims": [64, 64, 64]},
      "tf_space": [{"channel": "value"}],
      "transfer_function": {"type": "piecewise-linear", "resolution": 1024,
        "points": [[0.0, 0.0, [0, 0, 0]], [0.4, 0.02, [0.2, 0.3, 0.9]], [0.5, 0.3, [1.0, 0.8, 0.3]], [0.6, 0.0, [0.9, 0.2, 0.1]]]},
      "camera": {"projection": "orthographic", "eye": [31.5, 31.5, )" + std::to_string(eyeZ) +
           R"(], "target": [31.5, 31.5, )" + std::to_string(targetZ) + R"(], "up": [0, 1, 0], "height": 30, "size": [24, 24]},
      "render": {"dt": 1.0, "tag_rule": "mid"}})";
  };
  const Film a = renderOrDie(sceneFromJson(scene(-10.0, 0.0)));
  const Film b = renderOrDie(sceneFromJson(scene(73.0, 63.0)));
  // e_r flips with e_f (C1), so pixel p of one image is pixel W−1−p of the other.
  double maxDiff = 0.0, alphaSum = 0.0, colourDiff = 0.0;
  for (int q = 0; q < a.height; ++q)
    for (int p = 0; p < a.width; ++p) {
      const std::size_t ia = std::size_t(q) * a.width + p, ib = std::size_t(q) * b.width + (b.width - 1 - p);
      maxDiff = std::max(maxDiff, std::abs(a.rgba[4 * ia + 3] - b.rgba[4 * ib + 3]));
      colourDiff = std::max(colourDiff, std::abs(a.rgba[4 * ia] - b.rgba[4 * ib]));
      alphaSum += a.rgba[4 * ia + 3];
    }
  EXPECT_LE(maxDiff, 1e-12);
  EXPECT_GT(alphaSum, 1.0);
  EXPECT_GT(colourDiff, 1e-6);  // colour does depend on the direction: the test is not symmetric by accident
}

// I19: on a smooth field and TF the error slope in Δt is 1 (rule back) and 2 (rule mid).
// Truth: a Gaussian extinction lobe over an affine ramp has a closed-form optical depth
// ∫ h·exp(−½((u − μ)/σ)²) dt = h σ √(π/2) [erf((u1 − μ)/(σ√2)) − erf((u0 − μ)/(σ√2))] / (du/dt),
// and postclass with exact correction gives α = 1 − exp(−Σ κ_i ℓ_i), so the alpha error is the
// Riemann-sum error of the optical depth alone.
TEST(PostclassInvariants, I19ConvergenceSlopes) {
  const double mu = 0.35, sigma = 0.12, h = 0.08;
  auto text = [&](const std::string& rule, double dt) {
    return R"({"peakcast": 1,
      "volume": {"generator": "ramp", "gradient": [0, 0, 1], "dims": [8, 8, 64]},
      "tf_space": [{"channel": "value"}],
      "transfer_function": {"type": "gaussian", "lobes": [{"mean": [)" + std::to_string(mu) +
           R"(], "sigma": [)" + std::to_string(sigma) + R"(], "height": )" + std::to_string(h) + R"(}]},
      "camera": {"projection": "orthographic", "eye": [3.5, 3.5, -10], "target": [3.5, 3.5, 0], "up": [0, 1, 0],
                 "height": 1, "size": [1, 1]},
      "render": {"dt": )" + std::to_string(dt) + R"(, "tag_rule": ")" + rule + R"("}})";
  };
  // u runs from 0 to 1 over z ∈ [0, 63]: du/dt = 1/63; dt_ref = 1 (analytic field, C9).
  const double k = sigma * std::sqrt(2.0);
  const double depth = h * sigma * std::sqrt(M_PI / 2.0) * (std::erf((1.0 - mu) / k) - std::erf((0.0 - mu) / k)) * 63.0;
  const double truth = -std::expm1(-depth);
  for (const char* rule : {"back", "mid"}) {
    std::vector<double> x, y;
    for (double dt : {2.0, 1.0, 0.5, 0.25, 0.125}) {
      const Film f = renderOrDie(sceneFromJson(text(rule, dt)));
      const double err = std::abs(f.rgba[3] - truth);
      ASSERT_GT(err, 0.0);
      x.push_back(std::log(dt));
      y.push_back(std::log(err));
    }
    const double n = double(x.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < x.size(); ++i) sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
    const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    const double expected = std::string(rule) == "back" ? 1.0 : 2.0;
    EXPECT_NEAR(slope, expected, 0.3) << rule;
  }
}

// The float lane is held to the double reference. Bound: float carries ~1e-7 relative error
// into positions and field values; the demo TF's slope is at most 0.9/0.02 = 45 opacity per
// unit of u, so a 1e-6 shift in u moves one sample's opacity by ≤ 5e-5; over a few hundred
// composited samples (and float compositing's own rounding) 2e-3 max and 1e-4 RMSE hold with
// margin. Shading adds float gradients of the same order. The double lane here evaluates the
// same raster (`evaluation: texture`), so only rounding separates the lanes.
TEST(PostclassInvariants, FloatLaneMatchesDoubleReference) {
  const Json raster{{"transfer_function", {{"evaluation", "texture"}}}};
  const Film d = renderOrDie(test::smallDemo(64, 64, test::merged(raster, Json{{"render", {{"precision", "double"}}}})));
  const Film f = renderOrDie(test::smallDemo(64, 64, Json{{"render", {{"precision", "float"}}}}));
  const ImageDiff diff = compareRgba(d, f);
  EXPECT_LE(diff.maxAbs, 2e-3) << "worst pixel " << diff.worstPixel;
  EXPECT_LE(diff.rmse, 1e-4);
  EXPECT_GT(diff.differingValues, 0u);  // the lanes really differ: the float path ran in float
}

// Against the exact double lane (C7 at the point, the default) the float lane also carries the
// raster's error E = piecewiseLinearRasterError (0.022 for the demo TF: its peak at u = 0.5
// sits on a texel boundary, where the raster reads 0.878 for 0.9). Stated bound: a pixel
// differs by at most E plus the rounding bound above, and the RMSE stays below 2e-3. The
// difference is real: the double lane does not read the raster.
TEST(PostclassInvariants, FloatLaneRasterAgainstExactDoubleLane) {
  const Scene ds = test::smallDemo(64, 64, Json{{"render", {{"precision", "double"}}}});
  const Film d = renderOrDie(ds);
  const Film f = renderOrDie(test::smallDemo(64, 64, Json{{"render", {{"precision", "float"}}}}));
  const double E = piecewiseLinearRasterError(std::get<TextureTf>(ds.tf));
  EXPECT_NEAR(E, 0.9 * 0.5 / 1024 / 0.02, 1e-9);  // half a texel down the peak's slope of 45
  const ImageDiff diff = compareRgba(d, f);
  EXPECT_LE(diff.maxAbs, E + 2e-3) << "worst pixel " << diff.worstPixel;
  EXPECT_LE(diff.rmse, 2e-3);
  EXPECT_GT(diff.maxAbs, 1e-3);
}

// §14.3: a TF with a = 1e-39 (subnormal in float) gives a tiny non-zero result in the double
// reference, identical across thread counts.
TEST(PostclassInvariants, DenormalOpacityStaysNonZero) {
  Json doc = Json::parse(io::demoSceneJson());
  doc["transfer_function"] = Json::parse(R"({"type": "piecewise-linear", "resolution": 4, "points": [[0.0, 1e-39, [1, 1, 1]]]})");
  doc["render"]["shading"] = {{"model", "none"}};
  Film ref;
  for (int threads : {1, 2}) {
    const Film f = renderOrDie(sceneFromJson(doc.dump(), Json{{"camera", {{"size", {8, 8}}}}, {"render", {{"threads", threads}}}}));
    // The colour C = Σ T·α·c holds the tiny contribution; alpha = 1 − T rounds to 0 because
    // 1 − 1e-39 = 1 in double.
    const double c = f.rgba[4 * (4 * 8 + 4) + 0];  // a pixel near the centre hits the box
    EXPECT_GT(c, 0.0);
    EXPECT_LT(c, 1e-35);
    if (threads == 1) ref = f;
    else EXPECT_TRUE(bitIdentical(ref, f));
  }
}

}  // namespace
}  // namespace peakcast
