// Piecewise-linear TFs in the double lane (#20 item 1, docs/algorithms.md §1.3, C7): evaluated
// at the point, not through the W-texel raster the float lanes read; the raster's departure
// is stated (piecewiseLinearRasterError) and bounds the float lane's.
#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "peakcast/metrics.h"
#include "render/render_helpers.h"
#include "render/scene_builders.h"
#include "test_util.h"
#include "tf/tf_eval.h"
#include "tf/vtk_colormap.h"

namespace peakcast {
namespace {

using io::Json;
using test::renderOrDie;
using test::sceneFromJson;

// A constant field: a ramp with zero gradient is 0 everywhere (C6), and the axis range
// [−0.8, 1.2] maps it to u = 0.4. The TF's kink at u = 0.42 lies between the texel centres
// 0.3125 and 0.4375 of its W = 8 raster, so the raster and C7 differ at u = 0.4. An
// orthographic camera along +z: every ray crosses 63 world units (dt_ref = 1).
std::string constantScene(const std::string& evaluation, const std::string& precision) {
  return R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [0, 0, 0], "dims": [64, 64, 64]},
    "tf_space": [{"channel": "value", "range": [-0.8, 1.2]}],
    "transfer_function": {"type": "piecewise-linear", "resolution": 8, )" +
         (evaluation.empty() ? std::string() : "\"evaluation\": \"" + evaluation + "\", ") +
         R"("points": [[0.0, 0.0, [0, 0, 0]], [0.3, 0.01, [1, 0, 0]], [0.42, 0.06, [0, 0, 1]], [1.0, 0.0, [0, 0, 0]]]},
    "camera": {"projection": "orthographic", "eye": [31.5, 31.5, -10], "target": [31.5, 31.5, 0],
               "up": [0, 1, 0], "height": 20, "size": [3, 3]},
    "render": {"mode": "postclass", "dt": 0.7, "precision": ")" + precision + R"("}})";
}

// I1 with the TF value computed by hand: T = (1 − x)^63, C = c (1 − T).
void expectHomogeneousPixel(const Film& f, double x, const double c[3], double tol, const std::string& label) {
  const double T = std::pow(1.0 - x, 63.0);
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    EXPECT_NEAR(f.rgba[4 * i + 3], 1.0 - T, tol * (1.0 - T)) << label;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(f.rgba[4 * i + k], c[k] * (1.0 - T), tol) << label << " channel " << k;
  }
}

// The done-when test of #20: the double lane's pixel is C7's, to 1e-12. At u = 0.4,
// w = (0.4 − 0.3)/(0.42 − 0.3) = 5/6: x = 0.01 + 0.05·5/6 = 31/600, colour (1/6, 0, 5/6)
// interpolated non-premultiplied. `evaluation: texture` gives the raster's pixel instead:
// g = 0.4·8 − ½ = 2.7 between texels 2 and 3, x = 0.3·x(0.3125) + 0.7·x(0.4375) and the
// colour from the interpolated premultiplied texels.
TEST(PiecewiseLinearExact, DoubleLanePixelIsC7ByHand) {
  const double x = 31.0 / 600.0, c[3] = {1.0 / 6.0, 0.0, 5.0 / 6.0};
  const Scene exact = sceneFromJson(constantScene("", "double"));
  ASSERT_TRUE(std::get<TextureTf>(exact.tf).exactInDouble());  // the default
  expectHomogeneousPixel(renderOrDie(exact), x, c, 1e-12, "exact");

  // The raster by hand: x(0.3125) = 0.01 + 0.05·(0.0125/0.12) (red → blue at 0.0125/0.12),
  // x(0.4375) = 0.06·(1 − 0.0175/0.58) (blue, fading to black over [0.42, 1]).
  const double w2 = 0.0125 / 0.12, w3 = 0.0175 / 0.58;
  const double x2 = 0.01 + 0.05 * w2, x3 = 0.06 * (1.0 - w3);
  const double c2[3] = {1.0 - w2, 0.0, w2}, c3[3] = {0.0, 0.0, 1.0 - w3};
  const double xr = 0.3 * x2 + 0.7 * x3;
  double cr[3];
  for (int k = 0; k < 3; ++k) cr[k] = (0.3 * x2 * c2[k] + 0.7 * x3 * c3[k]) / xr;
  expectHomogeneousPixel(renderOrDie(sceneFromJson(constantScene("texture", "double"))), xr, cr, 1e-12, "texture");
  EXPECT_GT(std::abs(x - xr), 5e-3);  // the two evaluations really differ here
}

// The float lane reads the raster; it is held to the raster's pixel by float rounding, and to
// the exact pixel only within the stated raster error.
TEST(PiecewiseLinearExact, FloatLaneReadsTheRaster) {
  const Film d = renderOrDie(sceneFromJson(constantScene("texture", "double")));
  const Film f = renderOrDie(sceneFromJson(constantScene("", "float")));
  const Film e = renderOrDie(sceneFromJson(constantScene("", "double")));
  EXPECT_LE(compareRgba(d, f).maxAbs, 1e-5);
  EXPECT_GT(compareRgba(e, f).maxAbs, 1e-2);
}

// #20 item 2: a texture TF given in double keeps double texels, premultiplied in double, in
// the double lane. One texel of a = 0.1 (not a float) on the constant field: I1 with a = 0.1
// itself to 1e-12, where float32 texels would be off by 1.5e-9 relative in a per sample.
TEST(PiecewiseLinearExact, TextureTexelsStayDoubleInTheDoubleLane) {
  std::string text = constantScene("", "double");
  const std::string pwl = text.substr(text.find("{\"type\": \"piecewise-linear\""));
  text.replace(text.find("{\"type\": \"piecewise-linear\""), pwl.find("]]]}") + 4,
               R"({"type": "texture", "resolution": [1], "filter": "nearest", "rgba": [0.3, 0.6, 0.9, 0.1]})");
  const Scene s = sceneFromJson(text);
  const auto& tf = std::get<TextureTf>(s.tf);
  ASSERT_EQ(tf.texelsD.size(), 4u);
  EXPECT_EQ(tf.texelsD[3], 0.1);
  EXPECT_EQ(tf.texelsD[0], 0.3 * 0.1);
  EXPECT_EQ(tf.texels[0], 0.3f * 0.1f);  // the float lane's texel as float arithmetic gives it
  const double c[3] = {0.3, 0.6, 0.9};
  const Film f = renderOrDie(s);
  expectHomogeneousPixel(f, 0.1, c, 1e-12, "double texels");
  const double T = std::pow(1.0 - double(0.1f), 63.0);  // what a float texel would give
  EXPECT_GT(std::abs(f.rgba[3] - (1.0 - T)), 1e-10);  // 1.4e-10 here, far above the 1e-12 tolerance
}

// C7 itself, against hand values: interpolation, constant ends, a step where the later point
// wins, and the colour interpolated without premultiplication.
TEST(PiecewiseLinearExact, EvaluatesC7AtThePoint) {
  auto t = makePiecewiseLinearTexture({{0.2, 0.1, {1, 0, 0}}, {0.6, 0.5, {0, 1, 0}}, {0.6, 0.2, {0, 0, 1}},
                                       {0.9, 0.8, {1, 1, 1}}},
                                      16, TfFilter::kLinear, AlphaMeaning::kOpacity, "tf");
  ASSERT_TRUE(t);
  auto at = [&](double u) { return evalTf<double>(*t, &u); };
  EXPECT_EQ(at(0.0).kappa, -std::log1p(-0.1));  // before the first point: constant
  EXPECT_EQ(at(0.95).kappa, -std::log1p(-0.8));  // beyond the last
  const TfSample<double> mid = at(0.5);         // w = 3/4 of [0.2, 0.6]
  EXPECT_NEAR(mid.kappa, -std::log1p(-0.4), 1e-15);
  EXPECT_NEAR(mid.color.x, 0.25, 1e-15);
  EXPECT_NEAR(mid.color.y, 0.75, 1e-15);
  EXPECT_EQ(mid.color.z, 0.0);
  EXPECT_NEAR(at(0.6).kappa, -std::log1p(-0.2), 1e-15);  // the step: the later point wins
  EXPECT_EQ(at(0.6).color.z, 1.0);
  const TfSample<double> hi = at(0.75);  // w = ½ of [0.6, 0.9] from the later point
  EXPECT_NEAR(hi.kappa, -std::log1p(-0.5), 1e-15);
  EXPECT_NEAR(hi.color.x, 0.5, 1e-15);
  EXPECT_NEAR(hi.color.z, 1.0, 1e-15);
}

// The stated raster error is the exact supremum: never below a dense sample of
// |x_raster − x_C7|, attained by one of them to 1e-9, and it bounds the float lane's lookup
// (float lookups add a few ulps of u times the slope).
TEST(PiecewiseLinearExact, RasterErrorIsTheSupremum) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (TfFilter filter : {TfFilter::kLinear, TfFilter::kNearest}) {
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<ControlPoint> pts;
      const int K = 2 + trial % 5;
      for (int k = 0; k < K; ++k) pts.push_back({U(rng), U(rng), {U(rng), U(rng), U(rng)}});
      const int W = 4 + 7 * trial;
      auto t = makePiecewiseLinearTexture(pts, W, filter, AlphaMeaning::kExtinction, "tf");
      ASSERT_TRUE(t);
      TextureTf raster = *t;
      raster.evaluation = PwlEvaluation::kTexture;
      double maxSlope = 0.0;
      for (std::size_t k = 1; k < t->controlPoints.size(); ++k) {
        const ControlPoint &a = t->controlPoints[k - 1], &b = t->controlPoints[k];
        if (b.u > a.u) maxSlope = std::max(maxSlope, std::abs(b.x - a.x) / (b.u - a.u));
      }
      const double E = piecewiseLinearRasterError(*t);
      double dense = 0.0, floatWorst = 0.0;
      for (int i = 0; i <= 20000; ++i) {
        const double u = i / 20000.0;
        const float uf = float(u);
        const double xe = evalTf<double>(*t, &u).kappa;  // extinction: κ = x
        dense = std::max(dense, std::abs(evalTf<double>(raster, &u).kappa - xe));
        // Near a step the float u may fall on the other side: compare where C7 is continuous.
        const double uu = double(uf);
        if (std::abs(evalTf<double>(*t, &uu).kappa - xe) < 1e-5 + maxSlope * 1e-7)
          floatWorst = std::max(floatWorst, std::abs(double(evalTf<float>(*t, &uf).kappa) - xe));
      }
      EXPECT_GE(E, dense - 1e-12) << tfFilterName(filter) << " trial " << trial;
      if (filter == TfFilter::kLinear) {  // the linear error peaks at a control point, which the grid nearly hits
        EXPECT_LE(E, dense + maxSlope * 2.0 / 20000.0 + 1e-9) << "trial " << trial;
      }
      EXPECT_LE(floatWorst, E + maxSlope * 4e-7 + 1e-6) << tfFilterName(filter) << " trial " << trial;
    }
  }
}

// Skipping bounds the exact TF, not only its raster: a spike between texel centres rasterises
// to zeros, yet the double lane sees it; images are bit-identical with skipping on and off
// (I7), the spike is visible in the double lane and absent from the float lane's raster.
TEST(PiecewiseLinearExact, SkippingBoundsTheExactTf) {
  test::TempDir dir;
  const std::string file = dir.file("spike.json");
  std::ofstream(file) << R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [0, 0, 1], "dims": [16, 16, 64], "sampled": true},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "piecewise-linear", "resolution": 8,
      "points": [[0.0, 0.0, [0, 0, 0]], [0.50, 0.0, [1, 1, 1]], [0.505, 0.8, [1, 1, 1]], [0.51, 0.0, [1, 1, 1]]]},
    "camera": {"projection": "orthographic", "eye": [7.5, 7.5, -10], "target": [7.5, 7.5, 0],
               "up": [0, 1, 0], "height": 6, "size": [4, 4]},
    "render": {"mode": "postclass", "dt": 0.25}})";
  auto skip = [](bool on, const char* precision) {
    return Json{{"render", {{"precision", precision}, {"skipping", {{"empty", on}, {"monotonic", on}, {"macrocell", 4}}}}}};
  };
  const test::Rendered off = test::renderWith(file, skip(false, "double"));
  const test::Rendered on = test::renderWith(file, skip(true, "double"));
  EXPECT_EQ(test::filmBitDifferences(off.film, on.film), 0);
  EXPECT_GT(on.stats.segmentsSkippedEmpty, 0u);  // the rest of the ramp is still skipped
  EXPECT_GT(on.film.rgba[3], 0.1);               // the spike, seen at the point
  EXPECT_EQ(test::renderWith(file, skip(true, "float")).film.rgba[3], 0.0);  // the raster is zero
}

// A ParaView colour map with linear nodes is a C7 TF: its control points are the union of
// the colour and opacity nodes (two at a step), and the double lane's value equals VTK's
// interpolation at every point off the steps; shaped nodes keep the raster, and asking for
// `exact` on them is refused.
TEST(PiecewiseLinearExact, LinearParaViewColorMapsAreExact) {
  const std::vector<ColorNode> color{{0.0, {0, 0, 1}}, {0.3, {0, 1, 0}}, {1.0, {1, 0, 0}}};
  const std::vector<PiecewiseNode> opacity{{0.0, 0.0}, {0.5, 0.2}, {0.5, 0.7}, {0.8, 0.1}};
  auto t = makeVtkColormapTexture(color, opacity, 64, TfFilter::kLinear, "c", "o", "tf");
  ASSERT_TRUE(t) << t.status().message();
  ASSERT_EQ(t->controlPoints.size(), 6u);  // 0, 0.3, 0.5 (twice), 0.8, 1
  EXPECT_TRUE(t->exactInDouble());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const double u = U(rng);
    const TfSample<double> s = evalTf<double>(*t, &u);
    const double x = vtkPiecewiseValue(opacity, u);
    EXPECT_NEAR(s.kappa, -std::log1p(-x), 1e-14) << u;
    if (x > 0.0) {
      const glm::dvec3 c = vtkColorValue(color, u);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.color[k], c[k], 1e-15) << u;
    }
  }
  std::vector<PiecewiseNode> shaped = opacity;
  shaped[1].sharpness = 0.5;
  auto raster = makeVtkColormapTexture(color, shaped, 64, TfFilter::kLinear, "c", "o", "tf");
  ASSERT_TRUE(raster);
  EXPECT_TRUE(raster->controlPoints.empty());
  auto refused = makeVtkColormapTexture(color, shaped, 64, TfFilter::kLinear, "c", "o", "tf", PwlEvaluation::kExact);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.status().message().find("tf.evaluation"), std::string::npos) << refused.status().message();
}

}  // namespace
}  // namespace peakcast
