// `preclass` and `chord-integrate` (docs/algorithms.md §2, §4) and the peers' opacity laws.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "core/opacity.h"
#include "peakcast/metrics.h"
#include "render/scene_builders.h"

namespace peakcast {
namespace {

using io::Json;
using test::renderOrDie;
using test::sceneFromJson;

// Constant field seen along +z through 63 world units (as in the postclass I1 test).
std::string homogeneous(const std::string& mode, double opacity, double dt, const std::string& extra = "") {
  return R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [0, 0, 0], "dims": [64, 64, 64]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "piecewise-linear", "resolution": 8, "filter": "linear",
                          "points": [[0.0, )" + std::to_string(opacity) + R"(, [0.25, 0.5, 1.0]]]},
    "camera": {"projection": "orthographic", "eye": [31.5, 31.5, -10], "target": [31.5, 31.5, 0],
               "up": [0, 1, 0], "height": 20, "size": [3, 3]},
    "render": {"mode": ")" + mode + R"(", "dt": )" + std::to_string(dt) + extra + R"(}})";
}

// I1 for preclass and chord-integrate: T = (1 − a)^{L/dt_ref}, C = c(1 − T), 1e-12 relative.
TEST(PreclassChord, I1HomogeneousMedium) {
  const double a = 0.2, L = 63.0, T = std::pow(1.0 - a, L);
  for (const char* mode : {"preclass", "chord-integrate"}) {
    for (double dt : {0.37, 1.0, 2.5, 100.0}) {
      for (const char* rule : {"back", "mid"}) {
        const Film f = renderOrDie(sceneFromJson(homogeneous(mode, a, dt, std::string(R"(, "tag_rule": ")") + rule + "\"")));
        for (std::size_t i = 0; i < f.pixelCount(); ++i) {
          EXPECT_NEAR(f.rgba[4 * i + 3], 1.0 - T, 1e-12 * (1.0 - T)) << mode << " dt " << dt;
          EXPECT_NEAR(f.rgba[4 * i + 2], 1.0 * (1.0 - T), 1e-12) << mode << " dt " << dt;
          EXPECT_NEAR(f.rgba[4 * i + 0], 0.25 * (1.0 - T), 1e-12) << mode << " dt " << dt;
        }
      }
    }
  }
}

// I18: a affine in u and c constant → preclass = postclass; otherwise they differ.
TEST(PreclassChord, I18PreclassEqualsPostclassOnlyForAffineOpacity) {
  // A W = 2 linear texture is affine between its texel centres 0.25 and 0.75; the axis range
  // [-1, 3] maps the ramp's [0, 1] onto u ∈ [0.25, 0.5], inside that affine part.
  const std::string affine = R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [1, 2, 0.5], "dims": [24, 20, 16]},
    "tf_space": [{"channel": "value", "range": [-1, 3]}],
    "transfer_function": {"type": "texture", "resolution": [2], "filter": "linear",
                          "rgba": [0.3, 0.6, 0.9, 0.0, 0.3, 0.6, 0.9, 0.2]},
    "camera": {"eye": [70, 50, 40], "up": [0, 0, 1], "size": [16, 16]},
    "render": {"dt": 0.7, "tag_rule": "mid"}})";
  const Film post = renderOrDie(sceneFromJson(affine));
  const Film pre = renderOrDie(sceneFromJson(affine, Json{{"render", {{"mode", "preclass"}}}}));
  const ImageDiff d = compareRgba(post, pre);
  EXPECT_LE(d.maxAbs, 1e-12);
  double alpha = 0.0;
  for (std::size_t i = 0; i < post.pixelCount(); ++i) alpha += post.rgba[4 * i + 3];
  EXPECT_GT(alpha, 1.0);
  // A sharp TF on Marschner–Lobb: classification does not commute with interpolation.
  const Scene demo = test::smallDemo(24, 24, Json{{"render", {{"dt", 0.25}, {"shading", {{"model", "none"}}}}}});
  Scene demoPre = demo;
  demoPre.render.mode = Mode::kPreclass;
  EXPECT_GT(compareRgba(renderOrDie(demo), renderOrDie(demoPre)).maxAbs, 1e-2);
}

// I3 for chord-integrate: on an affine field it has no Δt-dependent error; with small Δs it
// matches the closed-form integral (a Gaussian extinction lobe over a ramp, as in I19).
TEST(PreclassChord, I3ChordIntegrateIsExactOnAffineFields) {
  const double mu = 0.35, sigma = 0.12, h = 0.08;
  auto text = [&](double dt) {
    return R"({"peakcast": 1,
      "volume": {"generator": "ramp", "gradient": [0, 0, 1], "dims": [8, 8, 64]},
      "tf_space": [{"channel": "value"}],
      "transfer_function": {"type": "gaussian", "lobes": [{"mean": [)" + std::to_string(mu) +
           R"(], "sigma": [)" + std::to_string(sigma) + R"(], "height": )" + std::to_string(h) + R"(}]},
      "camera": {"projection": "orthographic", "eye": [3.5, 3.5, -10], "target": [3.5, 3.5, 0], "up": [0, 1, 0],
                 "height": 1, "size": [1, 1]},
      "render": {"mode": "chord-integrate", "ds": 0.01, "dt": )" + std::to_string(dt) + R"(}})";
  };
  const double k = sigma * std::sqrt(2.0);
  const double depth = h * sigma * std::sqrt(M_PI / 2.0) * (std::erf((1.0 - mu) / k) - std::erf(-mu / k)) * 63.0;
  const double truth = -std::expm1(-depth);
  for (double dt : {0.5, 3.0, 8.0, 100.0}) {
    const Film f = renderOrDie(sceneFromJson(text(dt)));
    EXPECT_NEAR(f.rgba[3], truth, 1e-9) << "dt " << dt;
  }
  // Postclass at Δt = 8 is far off: the test distinguishes the modes.
  Scene post = sceneFromJson(text(8.0));
  post.render.mode = Mode::kPostclass;
  EXPECT_GT(std::abs(renderOrDie(post).rgba[3] - truth), 1e-4);
}

// As Δt → 0 chord-integrate converges to postclass (both to I_post).
TEST(PreclassChord, ChordIntegrateConvergesToPostclass) {
  const Json noShade{{"render", {{"shading", {{"model", "none"}}}, {"tag_rule", "mid"}}}};
  Scene ref = test::smallDemo(16, 16, noShade);
  ref.render.dt = 1.0 / 64;
  const Film truth = renderOrDie(ref);
  double previous = 1e9;
  for (double dt : {2.0, 1.0, 0.5}) {
    Scene s = test::smallDemo(16, 16, noShade);
    s.render.mode = Mode::kChordIntegrate;
    s.render.dt = dt;
    const double e = compareRgba(truth, renderOrDie(s)).rmse;
    EXPECT_LT(e, previous) << dt;
    previous = e;
  }
  EXPECT_LT(previous, 2e-2);
}

// §14.2: the TF-sample cap is applied, counted, and off by default on ordinary scenes.
TEST(PreclassChord, TfSampleCapIsCounted) {
  Scene s = test::smallDemo(16, 16, Json{{"render", {{"mode", "chord-integrate"}, {"ds", 0.01}}}});
  RenderStats st;
  renderOrDie(s, &st);
  EXPECT_EQ(st.tfSampleCapHits, 0u);
  s.render.maxTfSamples = 4;
  RenderStats capped;
  renderOrDie(s, &capped);
  EXPECT_GT(capped.tfSampleCapHits, 0u);
  EXPECT_GT(capped.raysCapped, 0u);
  EXPECT_LT(capped.samples, st.samples);
  EXPECT_LE(capped.samples, capped.segments * 4);
}

// Each peer opacity law at its reference step reproduces the TF's value.
TEST(OpacityLaws, ReferenceStepReproducesTheTfOpacity) {
  const double a = 0.3, kappa = -std::log1p(-a);
  OpacityLaw law;
  law.dtRef = 2.0;
  EXPECT_NEAR(law.alpha(kappa, 2.0, 1.0), a, 1e-15);  // native: at ℓ = dt_ref
  law.kind = OpacityLawKind::kVtk;
  law.unitDistance = 0.5;
  EXPECT_NEAR(law.alpha(kappa, 0.5, 1.0), a, 1e-15);  // at ℓ = unit distance
  EXPECT_NEAR(law.alpha(kappa, 1.0, 1.0), 1.0 - (1.0 - a) * (1.0 - a), 1e-15);
  EXPECT_EQ(law.alpha(-std::log1p(-5e-5), 3.0, 1.0), -std::expm1(std::log1p(-5e-5)));  // ≤ 1e-4: unchanged
  law.kind = OpacityLawKind::kOspray;
  law.densityScale = 4.0;  // T = exp(−a·ℓ·densityScale): the TF value is an extinction
  EXPECT_NEAR(law.alpha(kappa, 0.25, 1.0), 1.0 - std::exp(-a), 1e-15);
  law.kind = OpacityLawKind::kVoreen;  // reference step 1/200 in texture space
  EXPECT_NEAR(law.alpha(kappa, 1.0, 1.0 / 200.0), a, 1e-15);
  law.kind = OpacityLawKind::kInviwo;  // reference step 1/150 in texture space
  EXPECT_NEAR(law.alpha(kappa, 3.0, 1.0 / 450.0), a, 1e-15);
}

TEST(OpacityLaws, RenderUnderTheVtkLaw) {
  // Homogeneous slab, L = 63: under vtk with unit distance 2, T = (1 − a)^{63/2}, a the C7
  // value (exact in the double lane).
  const double a = 0.1;
  const Film f = renderOrDie(sceneFromJson(homogeneous("postclass", a, 0.9,
                                                       R"(, "opacity_law": "vtk", "vtk_unit_distance": 2.0)")));
  EXPECT_NEAR(f.rgba[3], 1.0 - std::pow(1.0 - a, 31.5), 1e-12);
  // Under inviwo the step is measured in texture space: ℓ_tex = 63/64 along z (N = 64 voxels).
  const Film g = renderOrDie(sceneFromJson(homogeneous("postclass", a, 0.9, R"(, "opacity_law": "inviwo")")));
  EXPECT_NEAR(g.rgba[3], 1.0 - std::pow(1.0 - a, 150.0 * 63.0 / 64.0), 1e-10);
}

}  // namespace
}  // namespace peakcast
