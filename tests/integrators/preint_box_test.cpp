// `preint-box` (docs/algorithms.md §5) and invariant I22.
#include <cmath>

#include <gtest/gtest.h>

#include "integrators/preint_box.h"
#include "peakcast/metrics.h"
#include "render/scene_builders.h"

namespace peakcast {
namespace {

using io::Json;
using test::renderOrDie;
using test::sceneFromJson;

// 4×4 nearest texture, opacity a_ij = 0.05 + 0.01·(i + 4j), colour varying with i and j.
Json texture4x4(const char* filter = "nearest") {
  Json rgba = Json::array();
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      rgba.push_back(0.2 + 0.2 * i);
      rgba.push_back(0.9 - 0.2 * j);
      rgba.push_back(0.5);
      rgba.push_back(0.05 + 0.01 * (i + 4 * j));
    }
  return Json{{"type", "texture"}, {"resolution", {4, 4}}, {"filter", filter}, {"rgba", rgba}};
}

std::string twoChannelScene(double lo, double hi) {
  Json doc = Json::parse(R"({"peakcast": 1,
    "volume": {"dims": [32, 32, 32], "fields": [
        {"name": "a", "generator": "ramp", "gradient": [1, 0.3, 0]},
        {"name": "b", "generator": "marschner-lobb"}]},
    "camera": {"eye": [90, 70, 60], "up": [0, 0, 1], "size": [20, 20]},
    "render": {"mode": "preint-box", "dt": 1.5}})");
  doc["tf_space"] = Json::array({Json{{"channel", "a"}, {"range", {lo, hi}}}, Json{{"channel", "b"}, {"range", {lo, hi}}}});
  doc["transfer_function"] = texture4x4();
  return doc.dump();
}

// I22: with both endpoints of every segment in one texel, preint-box = chord-integrate on the
// nearest texture. The axis range [−10, 10] squeezes both [0, 1] fields into u ∈ [0.5, 0.55],
// inside texel 2 of 4 on both axes.
TEST(PreintBox, I22OneTexelEqualsChordIntegrate) {
  const Scene box = sceneFromJson(twoChannelScene(-10.0, 10.0));
  Scene chord = box;
  chord.render.mode = Mode::kChordIntegrate;
  const Film a = renderOrDie(box), b = renderOrDie(chord);
  EXPECT_LE(compareRgba(a, b).maxAbs, 1e-12);
  double alpha = 0.0;
  for (std::size_t i = 0; i < a.pixelCount(); ++i) alpha += a.rgba[4 * i + 3];
  EXPECT_GT(alpha, 1.0);
  // Over the full range the endpoints span several texels and the two modes differ.
  const Scene wide = sceneFromJson(twoChannelScene(0.0, 1.0));
  Scene wideChord = wide;
  wideChord.render.mode = Mode::kChordIntegrate;
  EXPECT_GT(compareRgba(renderOrDie(wide), renderOrDie(wideChord)).maxAbs, 1e-3);
}

// I1 for preint-box: a constant 2-D field through 63 world units, T = (1 − a)^{63}.
TEST(PreintBox, I1HomogeneousMedium) {
  Json doc = Json::parse(R"({"peakcast": 1,
    "volume": {"dims": [64, 64, 64], "fields": [
        {"name": "a", "generator": "ramp", "gradient": [0, 0, 0]},
        {"name": "b", "generator": "ramp", "gradient": [0, 0, 0]}]},
    "tf_space": [{"channel": "a", "range": [0, 1]}, {"channel": "b", "range": [0, 1]}],
    "camera": {"projection": "orthographic", "eye": [31.5, 31.5, -10], "target": [31.5, 31.5, 0],
               "up": [0, 1, 0], "height": 20, "size": [3, 3]},
    "render": {"mode": "preint-box"}})");
  doc["transfer_function"] = texture4x4();
  const double a = 0.05, T = std::pow(1.0 - a, 63.0);  // texel (0, 0), a double texel
  for (double dt : {0.3, 1.0, 7.0, 100.0}) {
    doc["render"]["dt"] = dt;
    const Film f = renderOrDie(sceneFromJson(doc.dump()));
    for (std::size_t i = 0; i < f.pixelCount(); ++i)
      EXPECT_NEAR(f.rgba[4 * i + 3], 1.0 - T, 1e-12 * (1.0 - T)) << dt;
  }
}

TEST(PreintBox, BoxMeansAreExactForPiecewiseConstantTextures) {
  const Scene s = sceneFromJson(twoChannelScene(0.0, 1.0));
  const auto& tf = std::get<TextureTf>(s.tf);
  auto tables = PreintBox::buildTables(s, tf);
  ASSERT_TRUE(tables) << tables.status().message();
  // The tables integrate the double texels: the given opacities, not their float32 rounding.
  auto kappa = [&](int i, int j) { return -std::log1p(-(0.05 + 0.01 * (i + 4 * j))); };
  double m[4];
  // Texel-aligned box [0.25, 0.75] × [0, 0.5]: the mean of texels i ∈ {1, 2}, j ∈ {0, 1}.
  PreintBox::boxMean(*tables, 0.25, 0.75, 0.0, 0.5, m);
  EXPECT_NEAR(m[0], (kappa(1, 0) + kappa(2, 0) + kappa(1, 1) + kappa(2, 1)) / 4.0, 1e-14);
  // A box inside one texel returns that texel; half-texel overlaps weigh by area.
  PreintBox::boxMean(*tables, 0.3, 0.4, 0.8, 0.9, m);
  EXPECT_NEAR(m[0], kappa(1, 3), 1e-14);
  PreintBox::boxMean(*tables, 0.125, 0.375, 0.1, 0.2, m);  // half in texel 0, half in texel 1
  EXPECT_NEAR(m[0], 0.5 * (kappa(0, 0) + kappa(1, 0)), 1e-13);
  // Degenerate boxes: a horizontal line and a point.
  PreintBox::boxMean(*tables, 0.0, 1.0, 0.6, 0.6, m);
  EXPECT_NEAR(m[0], (kappa(0, 2) + kappa(1, 2) + kappa(2, 2) + kappa(3, 2)) / 4.0, 1e-14);
  PreintBox::boxMean(*tables, 0.9, 0.9, 0.1, 0.1, m);
  EXPECT_EQ(m[0], kappa(3, 0));
  // Emission means give back the colour where the texel is uniform: ē/τ̄ = c.
  PreintBox::boxMean(*tables, 0.3, 0.4, 0.8, 0.9, m);
  EXPECT_NEAR(m[1] / m[0], 0.4, 1e-6);  // float premultiplied texels
  EXPECT_NEAR(m[2] / m[0], 0.3, 1e-6);
}

TEST(PreintBox, RejectsWhatItCannotIntegrate) {
  Json doc = Json::parse(twoChannelScene(0.0, 1.0));
  doc["transfer_function"] = texture4x4("linear");
  auto r = render(sceneFromJson(doc.dump()));
  EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(r.status().message().find("nearest"), std::string::npos);
  Scene demo = test::smallDemo(8, 8);
  demo.render.mode = Mode::kPreintBox;
  EXPECT_EQ(render(demo).status().code(), ErrorCode::kBadInput);  // a 1-D TF
}

}  // namespace
}  // namespace peakcast
