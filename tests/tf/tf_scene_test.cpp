// Transfer functions in scene files: bad TF input through the `peakcast` CLI (exit code 2, the
// file and the field named, nothing written) and the new TF types' scene keys.
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <OpenImageIO/imageio.h>

#include "io/scene_io.h"
#include "test_util.h"

namespace peakcast {
namespace {

using io::Json;
using test::CliResult;
using test::runCli;
using test::TempDir;
using test::writeText;

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

/// A small 1-D scene (16×16 pixels, a ramp volume) with a two-channel volume ("a", "b").
Json smallScene() {
  return Json::parse(R"({"peakcast": 1,
    "volume": {"dims": [8, 8, 8], "fields": [{"name": "a", "generator": "ramp"},
                                             {"name": "b", "generator": "sphere"},
                                             {"name": "c", "generator": "marschner-lobb"},
                                             {"name": "d", "generator": "ramp", "gradient": [0, 0, 1]}]},
    "tf_space": [{"channel": "a"}],
    "transfer_function": {"type": "piecewise-linear", "points": [[0, 0, [1, 1, 1]], [1, 0.5, [1, 0, 0]]]},
    "camera": {"eye": [20, 15, 12], "size": [16, 16]},
    "render": {"threads": 2}})");
}

/// Four TF axes a, b, c, d.
Json fourAxes() {
  return Json::array({Json{{"channel", "a"}}, Json{{"channel", "b"}}, Json{{"channel", "c"}}, Json{{"channel", "d"}}});
}

Json lobes2() {
  return Json::parse(R"({"type": "gaussian", "lobes": [{"mean": [0.5, 0.5], "sigma": [0.2, 0.2]}]})");
}

struct TfSceneCli : ::testing::Test {
  TempDir dir;
  std::string scenePath() const { return dir.file("scene.json"); }

  CliResult renderText(const std::string& text) {
    writeText(scenePath(), text);
    return runCli("render '" + scenePath() + "' -o '" + dir.file("out.exr") + "'");
  }
  /// Expects exit 2, the scene path and every needle in the output, and no output image.
  void expectRejectedText(const std::string& text, const std::vector<std::string>& needles) {
    const CliResult r = renderText(text);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_TRUE(contains(r.output, "peakcast: error: ")) << r.output;
    EXPECT_TRUE(contains(r.output, scenePath())) << r.output;
    for (const auto& n : needles) EXPECT_TRUE(contains(r.output, n)) << "no '" << n << "' in:\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir.file("out.exr")));
  }
  void expectRejected(const Json& scene, const std::vector<std::string>& needles) {
    expectRejectedText(scene.dump(2), needles);
  }
};

TEST_F(TfSceneCli, TheBaseSceneRenders) {
  // Guards the tests below: each fails for its own reason, not the base scene's.
  const CliResult r = renderText(smallScene().dump());
  EXPECT_EQ(r.exitCode, 0) << r.output;
}

TEST_F(TfSceneCli, ImageTfWithThreeChannels) {
  const std::string png = dir.file("rgb.png");
  {
    OIIO::ImageSpec spec(4, 1, 3, OIIO::TypeDesc::UINT8);
    auto out = OIIO::ImageOutput::create(png);
    ASSERT_TRUE(out && out->open(png, spec));
    const unsigned char px[12] = {0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110};
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px));
    out->close();
  }
  Json j = smallScene();
  j["transfer_function"] = {{"type", "image"}, {"file", "rgb.png"}};
  expectRejected(j, {"transfer_function.file", "4 channels (RGBA)", "it has 3"});
}

TEST_F(TfSceneCli, ResolutionZero) {
  Json j = smallScene();
  j["transfer_function"]["resolution"] = 0;
  expectRejected(j, {"transfer_function.resolution", "must lie in [1,"});
  j = smallScene();
  j["transfer_function"] = {{"type", "texture"}, {"resolution", {0}}, {"rgba", {1, 1, 1, 1}}};
  expectRejected(j, {"transfer_function.resolution", "integers ≥ 1"});
}

TEST_F(TfSceneCli, NonNumericControlPoint) {
  // JSON has no NaN literal; a string where a number belongs is the nearest thing.
  Json j = smallScene();
  j["transfer_function"]["points"][1][0] = "NaN";
  expectRejected(j, {"transfer_function.points[1]", "[u, x, [r, g, b]]"});
  j = smallScene();
  j["transfer_function"]["points"][0][2] = {1, "NaN", 1};
  expectRejected(j, {"transfer_function.points[0]", "colour"});
}

// nlohmann 3.11 does not parse 1e999 as +inf: it throws json::out_of_range (406, "number
// overflow"), which parseJsonText maps to bad input (exit 2), naming the number.
TEST_F(TfSceneCli, OverflowingNumberIsBadInput) {
  std::string text = smallScene().dump();
  const std::string from = "[[0,0,[1,1,1]]";
  ASSERT_TRUE(contains(text, from)) << text;
  text.replace(text.find(from), from.size(), "[[0,1e999,[1,1,1]]");
  expectRejectedText(text, {"1e999"});
}

TEST_F(TfSceneCli, LobeWithNegativeSigma) {
  Json j = smallScene();
  j["transfer_function"] = Json::parse(R"({"type": "gaussian", "lobes": [
      {"mean": [0.5], "sigma": [0.1]}, {"mean": [0.5], "sigma": [-0.1]}]})");
  expectRejected(j, {"transfer_function.lobes[1].sigma", "> 0"});
}

TEST_F(TfSceneCli, TfSpaceAxisNamesAMissingChannel) {
  Json j = smallScene();
  j["tf_space"][0]["channel"] = "nope";
  expectRejected(j, {"volume", "'nope'"});
}

TEST_F(TfSceneCli, ProductFactorsOverlapOrMissAnAxis) {
  Json j = smallScene();
  j["tf_space"] = fourAxes();
  Json f0 = lobes2(), f1 = lobes2();
  f0["axes"] = {0, 1};
  f1["axes"] = {1, 2};
  j["transfer_function"] = {{"type", "product"}, {"factors", {f0, f1}}};
  expectRejected(j, {"transfer_function.factors[1].axes", "axis 1 already belongs to factors[0]"});
  f1["axes"] = {2};
  f1["lobes"][0] = {{"mean", {0.5}}, {"sigma", {0.2}}};
  j["transfer_function"]["factors"] = {f0, f1};
  expectRejected(j, {"transfer_function.factors", "axis 3 belongs to no factor"});
  f1["axes"] = {2, 7};
  j["transfer_function"]["factors"] = {f0, f1};
  expectRejected(j, {"transfer_function.factors[1].axes", "not a tf_space axis index"});
  // A factor's own errors are named under its path.
  f1 = lobes2();
  f1["axes"] = {2, 3};
  f1["lobes"][0]["sigma"] = {0.2, 0.0};
  j["transfer_function"]["factors"] = {f0, f1};
  expectRejected(j, {"transfer_function.factors[1].lobes[0].sigma"});
  f1 = lobes2();
  f1["axes"] = {2, 3};
  f1["colour"] = 1;
  j["transfer_function"]["factors"] = {f0, f1};
  expectRejected(j, {"transfer_function.factors[1].colour", "unknown key"});
  // A factor cannot be a product.
  Json nested = {{"type", "product"}, {"axes", {2, 3}}, {"factors", Json::array()}};
  j["transfer_function"]["factors"] = {f0, nested};
  expectRejected(j, {"transfer_function.factors[1].type", "cannot itself be a product"});
}

TEST_F(TfSceneCli, ParaViewPresetWithoutPoints) {
  writeText(dir.file("preset.json"), R"([{"Name": "NoOpacity", "ColorSpace": "RGB",
      "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}])");
  Json j = smallScene();
  j["transfer_function"] = {{"type", "paraview"}, {"file", "preset.json"}};
  expectRejected(j, {"transfer_function.file", "preset.json", "'NoOpacity'.Points", "transfer_function.opacity"});
  // With the scene's opacity points instead it renders.
  j["transfer_function"]["opacity"] = {{0.0, 0.0}, {1.0, 0.4}};
  const CliResult r = renderText(j.dump());
  EXPECT_EQ(r.exitCode, 0) << r.output;
}

TEST_F(TfSceneCli, ParaViewBadPresetFiles) {
  Json j = smallScene();
  j["transfer_function"] = {{"type", "paraview"}, {"file", "preset.json"}};
  writeText(dir.file("preset.json"), R"([{"Name": "A", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1],
      "Points": [0, 0, 0.5, 0, 1, 1, 0.5]}])");
  expectRejected(j, {"'A'.Points", "multiple of 4"});
  writeText(dir.file("preset.json"), R"([{"Name": "A", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1],
      "Points": [0, 0, 0.5, 0, 1, 1, 0.5, 2]}])");
  expectRejected(j, {"'A'.Points[1]", "sharpness"});
  writeText(dir.file("preset.json"), R"([{"Name": "A", "IndexedColors": [1, 0, 0]}, {"Name": "B"}])");
  expectRejected(j, {"2 presets", "'A', 'B'", "transfer_function.name"});
  j["transfer_function"]["name"] = "B";
  expectRejected(j, {"'B'.RGBPoints", "missing"});
  j["transfer_function"]["name"] = "C";
  expectRejected(j, {"no preset is named 'C'"});
  j["transfer_function"].erase("name");
  j["transfer_function"]["file"] = "missing.json";
  expectRejected(j, {"transfer_function.file", "missing.json", "cannot open"});
}

// ---------------------------------------------------------------------------------------
// Scene keys of the new types (through the library loader).

Expected<io::LoadedScene> loadTf(const Json& tf, const Json& axes) {
  Json j = smallScene();
  j["tf_space"] = axes;
  j["transfer_function"] = tf;
  return io::loadSceneText(j.dump(), "s.json", "");
}

Json twoAxes() { return Json::array({Json{{"channel", "a"}}, Json{{"channel", "b"}}}); }

TEST(TfSceneKeys, SupGaussianKeysAndDefaultsAreRecorded) {
  auto s = loadTf({{"type", "sup-gaussian"}}, twoAxes());
  ASSERT_TRUE(s) << s.status().message();
  const Json& r = s->resolved["transfer_function"];
  EXPECT_EQ(r["k"], 16384.0);
  EXPECT_EQ(r["centres"], Json({0.5, 0.5}));
  EXPECT_EQ(r["height"], 1.0);
  EXPECT_EQ(r["colors"], Json::parse("[[1.0, 0.6, 0.1], [0.1, 0.5, 1.0]]"));
  EXPECT_EQ(r["alpha"], "extinction");
  EXPECT_EQ(r["effective_resolution"], 1024);
  auto t = loadTf(Json::parse(R"({"type": "sup-gaussian", "k": 100, "centres": [0.3, 0.6], "height": 0.5,
      "colors": [[0, 0, 1], [0, 1, 0]], "alpha": "opacity", "effective_resolution": 64})"),
                  twoAxes());
  ASSERT_TRUE(t) << t.status().message();
  const SupGaussianTf& g = std::get<SupGaussianTf>(t->scene.tf);
  EXPECT_EQ(g.k, 100.0);
  EXPECT_EQ(g.centres[1], 0.6);
  EXPECT_EQ(g.alpha, AlphaMeaning::kOpacity);
  EXPECT_EQ(g.effectiveRes, 64);
  EXPECT_EQ(g.colors[1], glm::dvec3(0, 1, 0));
  // Errors name the field.
  auto bad = loadTf(Json::parse(R"({"type": "sup-gaussian", "colors": [[0, 0, 1]]})"), twoAxes());
  ASSERT_FALSE(bad);
  EXPECT_TRUE(contains(bad.status().message(), "s.json: transfer_function.colors")) << bad.status().message();
  bad = loadTf(Json::parse(R"({"type": "sup-gaussian", "height": 2, "alpha": "opacity"})"), twoAxes());
  ASSERT_FALSE(bad);
  EXPECT_TRUE(contains(bad.status().message(), "transfer_function.height")) << bad.status().message();
  bad = loadTf(Json::parse(R"({"type": "sup-gaussian", "centre": [0.5, 0.5]})"), twoAxes());
  ASSERT_FALSE(bad);
  EXPECT_TRUE(contains(bad.status().message(), "transfer_function.centre: unknown key")) << bad.status().message();
}

TEST(TfSceneKeys, BoxKeysAndValidation) {
  auto s = loadTf(Json::parse(R"({"type": "box", "boxes": [{"lo": [0.1, 0.2], "hi": [0.3, 0.4]},
      {"lo": [0, 0], "hi": [1, 1], "height": 0.25, "color": [1, 0, 0]}]})"),
                  twoAxes());
  ASSERT_TRUE(s) << s.status().message();
  const BoxTf& b = std::get<BoxTf>(s->scene.tf);
  ASSERT_EQ(b.boxes.size(), 2u);
  EXPECT_EQ(b.alpha, AlphaMeaning::kExtinction);
  EXPECT_EQ(b.boxes[1].height, 0.25);
  EXPECT_EQ(s->resolved["transfer_function"]["boxes"][0]["height"], 1.0);
  EXPECT_EQ(s->resolved["transfer_function"]["boxes"][0]["color"], Json({1.0, 1.0, 1.0}));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"type": "box", "boxes": [{"lo": [0.5, 0.2], "hi": [0.3, 0.4]}]})", "transfer_function.boxes[0].hi"},
      {R"({"type": "box", "boxes": [{"lo": [0.1, -0.2], "hi": [0.3, 0.4]}]})", "transfer_function.boxes[0].lo"},
      {R"({"type": "box", "boxes": [{"lo": [0.1, 0.2], "hi": [0.3, 1.5]}]})", "transfer_function.boxes[0].hi"},
      {R"({"type": "box", "boxes": [{"lo": [0.1], "hi": [0.3, 0.4]}]})", "transfer_function.boxes[0].lo"},
      {R"({"type": "box", "boxes": [{"lo": [0, 0], "hi": [1, 1], "height": -1}]})", "transfer_function.boxes[0].height"},
      {R"({"type": "box", "alpha": "opacity", "boxes": [{"lo": [0, 0], "hi": [1, 1], "height": 1.5}]})",
       "transfer_function.boxes[0].height"},
      {R"({"type": "box", "boxes": []})", "transfer_function.boxes"},
      {R"({"type": "box", "boxes": [{"lo": [0, 0], "hi": [1, 1], "size": 1}]})", "transfer_function.boxes[0].size"},
  };
  for (const auto& [text, field] : cases) {
    auto r = loadTf(Json::parse(text), twoAxes());
    ASSERT_FALSE(r) << text;
    EXPECT_TRUE(contains(r.status().message(), "s.json: " + field)) << r.status().message();
  }
}

TEST(TfSceneKeys, ProductOfMixedFactorsIn3D) {
  Json f0 = Json::parse(R"({"type": "piecewise-linear", "axes": [2], "resolution": 16,
      "points": [[0, 0, [1, 1, 1]], [1, 1, [1, 0, 0]]]})");
  Json f1 = Json::parse(R"({"type": "sup-gaussian", "axes": [1, 0], "k": 50})");
  Json axes = Json::array({Json{{"channel", "a"}}, Json{{"channel", "b"}}, Json{{"channel", "c"}}});
  auto s = loadTf({{"type", "product"}, {"factors", {f0, f1}}}, axes);
  ASSERT_TRUE(s) << s.status().message();
  const ProductTf& p = std::get<ProductTf>(s->scene.tf);
  EXPECT_EQ(p.dims, 3);
  EXPECT_EQ(tfAxisResolution(s->scene.tf, 2), 16);
  EXPECT_EQ(tfAxisResolution(s->scene.tf, 0), 1024);
  EXPECT_EQ(s->resolved["transfer_function"]["factors"][1]["k"], 50.0);
  EXPECT_EQ(s->resolved["transfer_function"]["factors"][0]["alpha"], "opacity");
  // tf_res overrides every factor's W.
  Json j = smallScene();
  j["tf_space"] = axes;
  j["transfer_function"] = {{"type", "product"}, {"factors", {f0, f1}}};
  j["render"]["tf_res"] = 32;
  auto r = io::loadSceneText(j.dump(), "s.json", "");
  ASSERT_TRUE(r) << r.status().message();
  for (int m = 0; m < 3; ++m) EXPECT_EQ(tfAxisResolution(r->scene.tf, m), 32);
  // A factor of the wrong dimension for its axes is refused, naming it.
  f0["axes"] = {2, 0};
  f1["axes"] = {1};
  auto bad = loadTf({{"type", "product"}, {"factors", {f0, f1}}}, axes);
  ASSERT_FALSE(bad);
  EXPECT_TRUE(contains(bad.status().message(), "transfer_function.factors[0].type")) << bad.status().message();
}

}  // namespace
}  // namespace peakcast
