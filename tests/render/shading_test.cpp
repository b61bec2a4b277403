// Blinn–Phong (S12) and the normal rules of §11.2.
#include <cmath>

#include <gtest/gtest.h>

#include "peakcast/metrics.h"
#include "render/scene_builders.h"
#include "test_util.h"

namespace peakcast {
namespace {

using io::Json;
using test::renderOrDie;
using test::sceneFromJson;

// A ramp along z seen head-on along +z: the normal is ±z, so with the headlight n·L = n·H = 1
// and every sample's shaded colour is clamp(k_a c + k_d c + k_s) = min(1, c + 0.2).
std::string rampScene(const std::string& shading, const std::string& gradient = "[0, 0, 1]") {
  return R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": )" + gradient + R"(, "dims": [16, 16, 32]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "piecewise-linear", "resolution": 64,
                          "points": [[0.0, 0.02, [0.3, 0.5, 0.9]], [1.0, 0.06, [0.3, 0.5, 0.9]]]},
    "camera": {"projection": "orthographic", "eye": [7.5, 7.5, -5], "target": [7.5, 7.5, 0],
               "up": [0, 1, 0], "height": 3, "size": [4, 4]},
    "render": {"dt": 0.5, "shading": )" + shading + R"(}})";
}

TEST(Shading, HeadOnPlaneHasTheAnalyticBlinnPhongColour) {
  const Film lit = renderOrDie(sceneFromJson(rampScene(R"({"model": "blinn-phong", "gradient": "value"})")));
  for (std::size_t i = 0; i < lit.pixelCount(); ++i) {
    const double A = lit.rgba[4 * i + 3];
    ASSERT_GT(A, 0.1);
    // Every sample has the same shaded colour, so C = c_sh·A; 1e-7: the texels (and so the
    // classified colour) are float.
    EXPECT_NEAR(lit.rgba[4 * i + 0], 0.5 * A, 1e-7);
    EXPECT_NEAR(lit.rgba[4 * i + 1], 0.7 * A, 1e-7);
    EXPECT_NEAR(lit.rgba[4 * i + 2], 1.0 * A, 1e-12);  // clamped to 1: exact
  }
}

TEST(Shading, ZeroGradientLeavesSamplesUnshaded) {
  const Film f = renderOrDie(sceneFromJson(rampScene(R"({"model": "blinn-phong"})", "[0, 0, 0]")));
  const double A = f.rgba[3];
  ASSERT_GT(A, 0.1);
  EXPECT_NEAR(f.rgba[0], 0.3 * A, 1e-7);  // ε_g: no NaN normal, the colour as classified
  EXPECT_NEAR(f.rgba[2], 0.9 * A, 1e-7);
}

// On a ramp with a TF whose opacity rises with u, ∇(a∘f) ∥ ∇f: tf-gradient gives the same
// normals as the channel rule; `average` over one channel is the channel rule.
TEST(Shading, NormalRulesAgreeWhereTheyMust) {
  const std::string g = "[1, 0.5, 2]";  // an oblique plane, so lighting is not trivial
  const Film channel = renderOrDie(sceneFromJson(rampScene(R"({"model": "blinn-phong", "normal": "channel"})", g)));
  const Film tfgrad = renderOrDie(sceneFromJson(rampScene(R"({"model": "blinn-phong", "normal": "tf-gradient"})", g)));
  const Film average = renderOrDie(sceneFromJson(rampScene(R"({"model": "blinn-phong", "normal": "average"})", g)));
  const Film unlit = renderOrDie(sceneFromJson(rampScene(R"({"model": "none"})", g)));
  // 1e-6: the TF texture is affine in u except in its outer half texels, where a stencil
  // straddling the clamp tilts ∇(a∘f) slightly away from ∇f.
  EXPECT_LE(compareRgba(channel, tfgrad).maxAbs, 1e-6);
  EXPECT_EQ(compareRgba(channel, average).maxAbs, 0.0);
  EXPECT_GT(compareRgba(channel, unlit).maxAbs, 1e-3);  // shading really changed the image
}

TEST(Shading, TfGradientDiffersOnAMultiChannelTf) {
  // Two ML channels and a lobe TF: ∇(a∘f) mixes both channels, the channel rule picks one.
  Json doc = Json::parse(test::readText(std::string(PEAKCAST_SOURCE_DIR) + "/eval/scenes/ml_two_channel.json"));
  doc["camera"]["size"] = {24, 24};
  const Film channel = renderOrDie(sceneFromJson(doc.dump()));
  doc["render"]["shading"]["normal"] = "tf-gradient";
  const Film tfgrad = renderOrDie(sceneFromJson(doc.dump()));
  EXPECT_GT(compareRgba(channel, tfgrad).maxAbs, 1e-3);
}

}  // namespace
}  // namespace peakcast
