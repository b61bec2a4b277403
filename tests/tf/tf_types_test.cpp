// The analytic and composite TF types (docs/algorithms.md §12.1, §12.2, C8) and ParaView colour-map
// presets (vtkPiecewiseFunction / vtkColorTransferFunction interpolation).
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <vtkNew.h>
#include <vtkPiecewiseFunction.h>

#include "io/scene_io.h"
#include "peakcast/renderer.h"
#include "peakcast/transfer_function.h"
#include "render/scene_builders.h"
#include "test_util.h"
#include "tf/tf_eval.h"
#include "tf/vtk_colormap.h"

namespace peakcast {
namespace {

using io::Json;

double opacityOf(double kappa) { return -std::expm1(-kappa); }

SupGaussianTf defaultSupGaussian(int M) {
  SupGaussianTf g;
  g.dims = M;
  g.centres.assign(std::size_t(M), 0.5);
  for (int m = 0; m < M; ++m) g.colors.push_back(supGaussianDefaultColor(m));
  return g;
}

void expectColor(const Vec3<double>& c, glm::dvec3 want, double tol = 0.0) {
  EXPECT_NEAR(c.x, want.x, tol);
  EXPECT_NEAR(c.y, want.y, tol);
  EXPECT_NEAR(c.z, want.z, tol);
}

// ---------------------------------------------------------------------------------------
// Sup of Gaussians (S13).

TEST(TfTypesSupGaussian, PeakIsExactlyOneInExtinction) {
  const SupGaussianTf g = defaultSupGaussian(2);
  const double u[2] = {0.5, 0.2};
  const TfSample<double> s = evalTf<double>(g, u);
  EXPECT_EQ(s.kappa, 1.0);  // ρ1(0.5) = e^0, `extinction`: κ = x
  EXPECT_NEAR(opacityOf(s.kappa), 1.0 - std::exp(-1.0), 1e-15);  // a ≈ 0.632 (§12.1)
  expectColor(s.color, {1.0, 0.6, 0.1});
  // The scene default is the same TF.
  const Scene sc = test::sceneFromJson(R"({"peakcast": 1,
    "volume": {"fields": [{"name": "a", "generator": "ramp"}, {"name": "b", "generator": "sphere"}], "dims": [4, 4, 4]},
    "tf_space": [{"channel": "a"}, {"channel": "b"}],
    "transfer_function": {"type": "sup-gaussian"},
    "camera": {"eye": [10, 10, 10], "size": [2, 2]}})");
  ASSERT_TRUE(std::holds_alternative<SupGaussianTf>(sc.tf));
  EXPECT_EQ(evalTf(sc.tf, u).kappa, 1.0);
  EXPECT_EQ(tfAxisResolution(sc.tf, 1), 1024);
}

TEST(TfTypesSupGaussian, HalfMaximumAtTheFwhmOfSection12_1) {
  const SupGaussianTf g = defaultSupGaussian(1);
  const double half = std::sqrt(std::log(2.0) / 16384.0);
  EXPECT_NEAR(2.0 * half, 0.01301, 1e-5);  // FWHM = 2√(ln2/2^14) ≈ 0.01301
  for (double u : {0.5 - half, 0.5 + half}) EXPECT_NEAR(evalTf<double>(g, &u).kappa, 0.5, 1e-12);
  // σ = 2^{−7.5}: one σ from the centre, ρ1 = e^{−½}.
  const double u = 0.5 + std::pow(2.0, -7.5);
  EXPECT_NEAR(evalTf<double>(g, &u).kappa, std::exp(-0.5), 1e-12);
  // The largest texel-centre value at W = 1024 is e^{−4096/W²} = 0.99610.
  const double c = 0.5 + 0.5 / 1024;
  EXPECT_NEAR(evalTf<double>(g, &c).kappa, 0.99610, 5e-6);
}

TEST(TfTypesSupGaussian, ColourOfTheAxisAttainingTheMaxTiesToAxisZero) {
  const SupGaussianTf g = defaultSupGaussian(2);
  const glm::dvec3 cu{1.0, 0.6, 0.1}, cv{0.1, 0.5, 1.0};
  const double uWins[2] = {0.501, 0.49};
  const double vWins[2] = {0.49, 0.501};
  expectColor(evalTf<double>(g, uWins).color, cu);
  expectColor(evalTf<double>(g, vWins).color, cv);
  EXPECT_NEAR(evalTf<double>(g, vWins).kappa, std::exp(-16384.0 * 0.001 * 0.001), 1e-12);
  // An exact tie (ρ1(u) = ρ1(v) = e^{−1/4}, distances ±2^{−8}): c_u, as ρ1(u) ≥ ρ1(v).
  const double tie[2] = {0.5 + 1.0 / 256, 0.5 - 1.0 / 256};
  expectColor(evalTf<double>(g, tie).color, cu);
  EXPECT_NEAR(evalTf<double>(g, tie).kappa, std::exp(-0.25), 1e-15);
  // Per-axis colours and centres are honoured.
  SupGaussianTf h = g;
  h.centres = {0.2, 0.8};
  h.colors = {glm::dvec3(0, 1, 0), glm::dvec3(1, 0, 1)};
  const double atV[2] = {0.5, 0.8};
  expectColor(evalTf<double>(h, atV).color, {1, 0, 1});
  EXPECT_EQ(evalTf<double>(h, atV).kappa, 1.0);
}

// ---------------------------------------------------------------------------------------
// Boxes.

BoxTf threeBoxes() {
  BoxTf b;
  b.dims = 2;
  b.boxes = {{{0.2, 0.2}, {0.6, 0.6}, 0.5, {1, 0, 0}},
             {{0.4, 0.4}, {0.8, 0.8}, 0.5, {0, 1, 0}},
             {{0.5, 0.5}, {0.55, 0.55}, 0.7, {0, 0, 1}}};
  return b;
}

TEST(TfTypesBox, InsideOutsideAndClosedBoundaries) {
  const BoxTf b = threeBoxes();
  auto at = [&](double x, double y) {
    const double u[2] = {x, y};
    return evalTf<double>(b, u);
  };
  EXPECT_EQ(at(0.1, 0.1).kappa, 0.0);  // outside every box
  expectColor(at(0.1, 0.1).color, {0, 0, 0});
  EXPECT_EQ(at(0.3, 0.3).kappa, 0.5);  // inside the first only
  EXPECT_EQ(at(0.2, 0.6).kappa, 0.5);  // on the first box's corner: closed
  EXPECT_EQ(at(0.8, 0.8).kappa, 0.5);  // on the second's far corner
  EXPECT_EQ(at(std::nextafter(0.8, 1.0), 0.5).kappa, 0.0);  // just beyond
  EXPECT_EQ(at(0.6, std::nextafter(0.2, 0.0)).kappa, 0.0);
  EXPECT_EQ(at(0.52, 0.55).kappa, 0.7);  // the highest box containing u wins
  expectColor(at(0.52, 0.55).color, {0, 0, 1});
  // Opacity meaning converts x.
  BoxTf o = b;
  o.alpha = AlphaMeaning::kOpacity;
  const double u[2] = {0.3, 0.3};
  EXPECT_NEAR(opacityOf(evalTf<double>(o, u).kappa), 0.5, 1e-15);
}

TEST(TfTypesBox, FirstBoxAttainingTheMaxGivesTheColour) {
  const BoxTf b = threeBoxes();
  const double both[2] = {0.45, 0.45};  // boxes 0 and 1, equal heights
  expectColor(evalTf<double>(b, both).color, {1, 0, 0});
  BoxTf swapped = b;
  std::swap(swapped.boxes[0], swapped.boxes[1]);
  expectColor(evalTf<double>(swapped, both).color, {0, 1, 0});
  const double only1[2] = {0.7, 0.7};
  expectColor(evalTf<double>(b, only1).color, {0, 1, 0});
}

// ---------------------------------------------------------------------------------------
// Products (§12.2).

TextureTf randomTexture(int dims, std::array<int, 3> res, std::mt19937& rng, TfFilter f = TfFilter::kLinear) {
  std::uniform_real_distribution<float> d(0.0f, 1.0f);
  std::size_t n = 1;
  for (int m = 0; m < dims; ++m) n *= std::size_t(res[m]);
  std::vector<float> rgba(4 * n);
  for (float& v : rgba) v = d(rng);
  auto t = makeTextureFromRgba(dims, res, rgba, f, AlphaMeaning::kOpacity, kDefaultTfMemoryBudget, "tf");
  EXPECT_TRUE(t) << t.status().message();
  return t.value();
}

ProductTf product(int M, std::vector<ProductFactor> factors) {
  auto p = makeProductTf(M, std::move(factors), "tf");
  EXPECT_TRUE(p) << p.status().message();
  return p.value();
}

/// Checks a = Π a_f and c = Σ a_f c_f / Σ a_f at random points, evaluating each factor alone.
void expectProductRule(const ProductTf& p, int M, std::mt19937& rng) {
  std::uniform_real_distribution<double> d(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    double u[kMaxTfDims];
    for (int m = 0; m < M; ++m) u[m] = trial == 0 ? 0.5 : d(rng);
    double a = 1.0, w = 0.0;
    glm::dvec3 c(0.0);
    for (const ProductFactor& f : p.factors) {
      double sub[kMaxTfDims];
      for (std::size_t k = 0; k < f.axes.size(); ++k) sub[k] = u[f.axes[k]];
      const TfSample<double> s = std::visit([&](const auto& t) { return evalTf<double>(t, sub); }, f.tf);
      const double af = opacityOf(s.kappa);
      a *= af;
      w += af;
      c += af * glm::dvec3(s.color.x, s.color.y, s.color.z);
    }
    const TfSample<double> s = evalTf<double>(p, u);
    ASSERT_NEAR(opacityOf(s.kappa), a, 1e-12) << "trial " << trial;
    if (w > 0.0) expectColor(s.color, c / w, 1e-12);
  }
}

TEST(TfTypesProduct, FourDProductOfTwoTexturesIsThePointwiseProductOfOpacities) {
  std::mt19937 rng(7);
  // ν over axes (0, 1), μ over (3, 2): an axis list in any order.
  const ProductTf p = product(4, {{{0, 1}, randomTexture(2, {8, 5, 1}, rng)},
                                  {{3, 2}, randomTexture(2, {6, 7, 1}, rng)}});
  expectProductRule(p, 4, rng);
  EXPECT_EQ(tfAxisResolution(TransferFunction(p), 0), 8);
  EXPECT_EQ(tfAxisResolution(TransferFunction(p), 1), 5);
  EXPECT_EQ(tfAxisResolution(TransferFunction(p), 2), 7);  // axis 2 is μ's second axis
  EXPECT_EQ(tfAxisResolution(TransferFunction(p), 3), 6);
  EXPECT_EQ(tfDims(TransferFunction(p)), 4);
}

TEST(TfTypesProduct, MixedFactorsInThreeAndFourDimensions) {
  std::mt19937 rng(11);
  LobesTf lobes;
  lobes.dims = 1;
  lobes.lobes = {{{0.4}, {0.2}, 1.5, {0.2, 0.9, 0.4}}};
  lobes.effectiveRes = 300;
  BoxTf box;
  box.dims = 1;
  box.boxes = {{{0.1}, {0.9}, 0.8, {0.9, 0.1, 0.3}}};
  SupGaussianTf sg = defaultSupGaussian(1);
  sg.k = 20.0;  // wide, so random points see non-trivial values
  sg.effectiveRes = 77;
  const ProductTf p3 = product(3, {{{2}, lobes}, {{0, 1}, randomTexture(2, {4, 9, 1}, rng, TfFilter::kNearest)}});
  expectProductRule(p3, 3, rng);
  EXPECT_EQ(tfAxisResolution(TransferFunction(p3), 2), 300);
  const ProductTf p4 = product(4, {{{1}, sg}, {{3}, box}, {{0, 2}, randomTexture(2, {3, 3, 1}, rng)}});
  expectProductRule(p4, 4, rng);
  EXPECT_EQ(tfAxisResolution(TransferFunction(p4), 1), 77);
  EXPECT_EQ(tfAxisResolution(TransferFunction(p4), 3), 1024);
  // The float lane computes the same thing.
  const float uf[4] = {0.3f, 0.45f, 0.6f, 0.5f};
  const double ud[4] = {0.3f, 0.45f, 0.6f, 0.5f};
  EXPECT_NEAR(double(evalTf<float>(p4, uf).kappa), evalTf<double>(p4, ud).kappa, 1e-5);
}

TEST(TfTypesProduct, ColourFormulaAndVanishingFactors) {
  // Two constant factors: a_ν = 0.5 red, a_μ = 0.25 blue → a = 0.125,
  // c = (0.5 red + 0.25 blue)/0.75 = (2/3, 0, 1/3).
  auto constant = [](float a, glm::vec3 c) {
    auto t = makeTextureFromRgba(1, {1, 1, 1}, std::vector<float>{c.x, c.y, c.z, a}, TfFilter::kNearest, AlphaMeaning::kOpacity,
                                 1 << 20, "tf");
    return t.value();
  };
  const ProductTf p = product(2, {{{0}, constant(0.5f, {1, 0, 0})}, {{1}, constant(0.25f, {0, 0, 1})}});
  const double u[2] = {0.3, 0.7};
  const TfSample<double> s = evalTf<double>(p, u);
  EXPECT_NEAR(opacityOf(s.kappa), 0.125, 1e-15);
  expectColor(s.color, {2.0 / 3.0, 0.0, 1.0 / 3.0}, 1e-15);
  // Both vanish: a = 0 and c = 0; one vanishes: a = 0, colour of the other.
  const ProductTf zero = product(2, {{{0}, constant(0.0f, {1, 0, 0})}, {{1}, constant(0.0f, {0, 0, 1})}});
  EXPECT_EQ(evalTf<double>(zero, u).kappa, 0.0);
  expectColor(evalTf<double>(zero, u).color, {0, 0, 0});
  EXPECT_TRUE(tfIsEmpty(TransferFunction(zero)));
  const ProductTf half = product(2, {{{0}, constant(0.0f, {1, 0, 0})}, {{1}, constant(0.5f, {0, 0, 1})}});
  EXPECT_EQ(evalTf<double>(half, u).kappa, 0.0);
  EXPECT_TRUE(tfIsEmpty(TransferFunction(half)));
  EXPECT_FALSE(tfIsEmpty(TransferFunction(p)));
  // a = 1 in every factor → κ = ∞.
  const ProductTf full = product(2, {{{0}, constant(1.0f, {1, 1, 1})}, {{1}, constant(1.0f, {1, 1, 1})}});
  EXPECT_TRUE(std::isinf(evalTf<double>(full, u).kappa));
}

TEST(TfTypesProduct, MakeProductRejectsBadPartitions) {
  auto tex = [] {
    return makeTextureFromRgba(1, {2, 1, 1}, std::vector<float>{1, 1, 1, 0.5f, 1, 1, 1, 0.5f}, TfFilter::kLinear,
                               AlphaMeaning::kOpacity, 1 << 20, "tf")
        .value();
  };
  auto msg = [](const Expected<ProductTf>& p) { return p ? std::string() : p.status().message(); };
  const auto overlap = makeProductTf(2, {{{0}, tex()}, {{0}, tex()}}, "s: transfer_function");
  EXPECT_NE(msg(overlap).find("transfer_function.factors[1].axes"), std::string::npos) << msg(overlap);
  const auto missing = makeProductTf(3, {{{0}, tex()}, {{2}, tex()}}, "s: transfer_function");
  EXPECT_NE(msg(missing).find("axis 1 belongs to no factor"), std::string::npos) << msg(missing);
  const auto dims = makeProductTf(2, {{{0, 1}, tex()}}, "s: transfer_function");
  EXPECT_NE(msg(dims).find("factors[0].axes"), std::string::npos) << msg(dims);
}

/// A 4-channel analytic volume for 4-D TFs.
const char* kFourChannelVolume = R"("volume": {"dims": [6, 6, 6], "fields": [
      {"name": "a", "generator": "ramp", "gradient": [1, 0, 0]},
      {"name": "b", "generator": "ramp", "gradient": [0, 1, 0]},
      {"name": "c", "generator": "sphere"},
      {"name": "d", "generator": "marschner-lobb"}]},
    "tf_space": [{"channel": "a"}, {"channel": "b"}, {"channel": "c"}, {"channel": "d"}])";

// render.tf_res (--tf-res, a sweep's W) sets the resolution lobes are rasterised at: the
// texture then has W texels per axis and the resolved scene records rasterize = W.
TEST(TfTypesLobes, TfResOverridesTheRasterisation) {
  const std::string text = std::string(R"({"peakcast": 1, )") + R"(
    "volume": {"dims": [6, 6, 6], "fields": [{"name": "a", "generator": "ramp", "gradient": [1, 0, 0]},
                                             {"name": "b", "generator": "ramp", "gradient": [0, 1, 0]}]},
    "tf_space": [{"channel": "a"}, {"channel": "b"}],
    "transfer_function": {"type": "gaussian", "rasterize": 64,
                          "lobes": [{"mean": [0.5, 0.5], "sigma": [0.1, 0.2]}]},
    "camera": {"eye": [20, 14, 12], "size": [4, 4]}})";
  for (const auto& [patch, want] : std::vector<std::pair<Json, int>>{{Json::object(), 64},
                                                                      {Json{{"render", {{"tf_res", 16}}}}, 16}}) {
    auto loaded = io::loadSceneText(text, "l.json", "", patch);
    ASSERT_TRUE(loaded) << loaded.status().message();
    ASSERT_TRUE(std::holds_alternative<TextureTf>(loaded->scene.tf));
    const TextureTf& t = std::get<TextureTf>(loaded->scene.tf);
    EXPECT_EQ(t.res[0], want);
    EXPECT_EQ(t.res[1], want);
    EXPECT_EQ(t.texels.size(), std::size_t(want) * want * 4);
    EXPECT_EQ(loaded->resolved["transfer_function"]["rasterize"], want);
  }
}

TEST(TfTypesProduct, FourDSceneAt1024AllocatesOnlyTheTwoFactorTextures) {
  const std::string lobe2 = R"({"type": "gaussian", "rasterize": 1024,
      "lobes": [{"mean": [0.5, 0.5], "sigma": [0.1, 0.2], "color": [1, 0.5, 0]}]})";
  const std::string text = std::string(R"({"peakcast": 1, )") + kFourChannelVolume + R"(,
    "transfer_function": {"type": "product", "factors": [
      )" + lobe2.substr(0, lobe2.size() - 1) + R"(, "axes": [0, 1]},
      )" + lobe2.substr(0, lobe2.size() - 1) + R"(, "axes": [2, 3]}]},
    "camera": {"eye": [20, 14, 12], "size": [8, 8]},
    "render": {"threads": 2}})";
  auto loaded = io::loadSceneText(text, "p.json", "");
  ASSERT_TRUE(loaded) << loaded.status().message();
  const Scene& s = loaded->scene;
  ASSERT_TRUE(std::holds_alternative<ProductTf>(s.tf));
  const ProductTf& p = std::get<ProductTf>(s.tf);
  ASSERT_EQ(p.factors.size(), 2u);
  std::size_t texels = 0;
  for (const ProductFactor& f : p.factors) {
    ASSERT_TRUE(std::holds_alternative<TextureTf>(f.tf));
    const TextureTf& t = std::get<TextureTf>(f.tf);
    EXPECT_EQ(t.dims, 2);
    EXPECT_EQ(t.res[0], 1024);
    EXPECT_EQ(t.res[1], 1024);
    EXPECT_EQ(t.texels.size(), std::size_t(1024) * 1024 * 4);
    texels += t.texels.size();
  }
  EXPECT_EQ(texels, 2 * std::size_t(1024) * 1024 * 4);  // 32 MiB in all, not a 1024^4 texture
  for (int m = 0; m < 4; ++m) EXPECT_EQ(tfAxisResolution(s.tf, m), 1024);
  // The resolved scene records each factor with its axes.
  const Json& rf = loaded->resolved["transfer_function"]["factors"];
  ASSERT_EQ(rf.size(), 2u);
  EXPECT_EQ(rf[1]["axes"], Json({2, 3}));
  EXPECT_EQ(rf[1]["rasterize"], 1024);
  // And it renders.
  const Film f = test::renderOrDie(s);
  double sum = 0.0;
  for (std::size_t i = 3; i < f.rgba.size(); i += 4) sum += f.rgba[i];
  EXPECT_GT(sum, 0.0);
}

// ---------------------------------------------------------------------------------------
// A 2-D texture that is constant along axis 1 renders as the 1-D TF it extends.

TEST(TfTypesTexture, TwoDConstantAlongOneAxisRendersAsTheOneDTf) {
  const int W = 64, H = 5;
  std::vector<double> row;
  for (int i = 0; i < W; ++i) {
    const double u = (i + 0.5) / W;
    const double a = 0.6 * std::exp(-40.0 * (u - 0.45) * (u - 0.45));
    for (double v : {u, 1.0 - u, 0.5 + 0.5 * std::sin(9 * u), a}) row.push_back(v);
  }
  Json rgba1 = row, rgba2 = Json::array();
  for (int j = 0; j < H; ++j)
    for (double v : row) rgba2.push_back(v);
  const std::string base = R"({"peakcast": 1,
    "volume": {"dims": [12, 10, 9], "sampled": true, "fields": [
      {"name": "a", "generator": "marschner-lobb"}, {"name": "b", "generator": "sphere"}]},
    "camera": {"eye": [30, 20, 16], "size": [12, 12]},
    "render": {"mode": "postclass", "dt": 0.5, "threads": 2}})";
  Json one = Json::parse(base), two = Json::parse(base);
  one["tf_space"] = Json::array({Json{{"channel", "a"}}});
  one["transfer_function"] = {{"type", "texture"}, {"resolution", {W}}, {"rgba", rgba1}};
  two["tf_space"] = Json::array({Json{{"channel", "a"}}, Json{{"channel", "b"}}});
  two["transfer_function"] = {{"type", "texture"}, {"resolution", {W, H}}, {"rgba", rgba2}};
  for (const char* filter : {"linear", "nearest"}) {
    one["transfer_function"]["filter"] = filter;
    two["transfer_function"]["filter"] = filter;
    const Film f1 = test::renderOrDie(test::sceneFromJson(one.dump()));
    const Film f2 = test::renderOrDie(test::sceneFromJson(two.dump()));
    ASSERT_EQ(f1.rgba.size(), f2.rgba.size());
    double maxDiff = 0.0, alphaSum = 0.0;
    for (std::size_t i = 0; i < f1.rgba.size(); ++i) maxDiff = std::max(maxDiff, std::abs(f1.rgba[i] - f2.rgba[i]));
    for (std::size_t i = 3; i < f1.rgba.size(); i += 4) alphaSum += f1.rgba[i];
    EXPECT_LE(maxDiff, 1e-12) << filter;
    EXPECT_GT(alphaSum, 1.0) << filter << ": the image should not be empty";
  }
}

// ---------------------------------------------------------------------------------------
// ParaView presets.

struct TfTypesParaView : ::testing::Test {
  test::TempDir dir;

  /// Writes the preset file and loads a 1-D scene whose TF is `tf` (a "paraview" object).
  Expected<io::LoadedScene> load(const std::string& presetText, Json tf) {
    test::writeText(dir.file("preset.json"), presetText);
    Json scene = {{"peakcast", 1},
                  {"volume", {{"generator", "ramp"}, {"dims", {4, 4, 4}}}},
                  {"tf_space", Json::array({Json{{"channel", "value"}}})},
                  {"camera", {{"eye", {10, 10, 10}}, {"size", {2, 2}}}}};
    tf["type"] = "paraview";
    if (!tf.contains("file")) tf["file"] = "preset.json";
    scene["transfer_function"] = tf;
    test::writeText(dir.file("scene.json"), scene.dump(2));
    return io::loadScene(dir.file("scene.json"));
  }
  static const TextureTf& texture(const Expected<io::LoadedScene>& s) { return std::get<TextureTf>(s->scene.tf); }
  static double alphaAt(const TextureTf& t, int i) { return t.texels[4 * i + 3]; }
  static double colorAt(const TextureTf& t, int i, int c) { return t.texels[4 * i + c] / t.texels[4 * i + 3]; }
};

TEST_F(TfTypesParaView, LinearPresetWithAndWithoutRescale) {
  // x from −1 to 3; red 0 → 1, opacity 0 → 1 (midpoint ½, sharpness 0: linear).
  const std::string preset = R"([{"Name": "ramp", "ColorSpace": "RGB",
      "RGBPoints": [-1, 0, 0.2, 1,  3, 1, 0.2, 0],
      "Points": [-1, 0, 0.5, 0,  3, 1, 0.5, 0]}])";
  auto s = load(preset, {{"resolution", 4}});
  ASSERT_TRUE(s) << s.status().message();
  const TextureTf& t = texture(s);
  EXPECT_EQ(t.dims, 1);
  EXPECT_EQ(t.res[0], 4);
  EXPECT_EQ(t.alpha, AlphaMeaning::kOpacity);
  for (int i = 0; i < 4; ++i) {
    const double u = (i + 0.5) / 4;  // rescaled: x = −1 + 4u, so s = u
    EXPECT_NEAR(alphaAt(t, i), u, 1e-7);
    EXPECT_NEAR(colorAt(t, i, 0), u, 1e-6);
    EXPECT_NEAR(colorAt(t, i, 1), 0.2, 1e-6);
    EXPECT_NEAR(colorAt(t, i, 2), 1.0 - u, 1e-6);
  }
  EXPECT_EQ(s->resolved["transfer_function"]["rescale"], true);
  EXPECT_EQ(s->resolved["transfer_function"]["name"], "ramp");
  // Without rescale u is x itself: u ∈ [0, 1] lies in the first quarter of [−1, 3],
  // s = (u + 1)/4.
  auto r = load(preset, {{"resolution", 4}, {"rescale", false}});
  ASSERT_TRUE(r) << r.status().message();
  for (int i = 0; i < 4; ++i) {
    const double u = (i + 0.5) / 4;
    EXPECT_NEAR(alphaAt(texture(r), i), (u + 1.0) / 4.0, 1e-7);
    EXPECT_NEAR(colorAt(texture(r), i, 0), (u + 1.0) / 4.0, 1e-6);
  }
}

TEST_F(TfTypesParaView, MidpointAndSharpnessFollowVtkPiecewiseFunction) {
  // One interval, midpoint 0.25, sharpness 0.5 (the Hermite branch), on u ∈ [0, 1].
  const std::string preset = R"({"Name": "shaped", "RGBPoints": [0, 1, 1, 1, 1, 1, 1, 1],
      "Points": [0, 0, 0.25, 0.5,  1, 1, 0.5, 0]})";
  auto s = load(preset, {{"resolution", 8}});
  ASSERT_TRUE(s) << s.status().message();
  const TextureTf& t = texture(s);
  // By hand at W = 8, texel 1 (u = 3/16):
  // s = 3/16 < m → s = ½·(3/16)/¼ = 3/8; σ = ½ → p = 6; s < ½ → s = ½(3/4)^6;
  // y = h2 + ½(h3 + h4) = −s³ + 1.5 s² + ½ s (y1 = 0, y2 = 1, tangent ½).
  {
    const double sh = 0.5 * std::pow(0.75, 6.0);
    const double want = -sh * sh * sh + 1.5 * sh * sh + 0.5 * sh;
    EXPECT_NEAR(alphaAt(t, 1), want, 1e-7);
    EXPECT_NEAR(want, 0.05567, 1e-5);
  }
  // The same formula at u = 0.125 and 0.625, evaluated by hand (see the comment above).
  const std::vector<PiecewiseNode> nodes = {{0, 0, 0.25, 0.5}, {1, 1, 0.5, 0}};
  EXPECT_NEAR(vtkPiecewiseValue(nodes, 0.125), 0.003997325897216797, 1e-15);
  EXPECT_NEAR(vtkPiecewiseValue(nodes, 0.625), 0.9960026741027832, 1e-15);
  // And VTK itself agrees everywhere (several nodes, every branch: linear, Hermite, step,
  // extreme midpoints, constant beyond the ends).
  const std::vector<PiecewiseNode> many = {{0.1, 0.2, 0.5, 0.0},  {0.3, 0.9, 0.3, 0.4}, {0.5, 0.1, 0.8, 0.995},
                                           {0.6, 0.6, 0.0, 0.2},  {0.8, 0.3, 1.0, 0.7}, {0.9, 0.7, 0.6, 0.05}};
  vtkNew<vtkPiecewiseFunction> vtk;
  for (const PiecewiseNode& n : many) vtk->AddPoint(n.x, n.y, n.midpoint, n.sharpness);
  for (int i = 0; i <= 1000; ++i) {
    const double x = i / 1000.0;
    ASSERT_NEAR(vtkPiecewiseValue(many, x), vtk->GetValue(x), 1e-14) << "x = " << x;
  }
}

TEST_F(TfTypesParaView, ColourHermiteMatchesTheSameCurvePerChannel) {
  // vtkColorTransferFunction applies the piecewise curve per channel; RGBPoints carry no
  // midpoint/sharpness in presets, but the kernel supports them.
  const std::vector<ColorNode> nodes = {{0.0, {0.0, 1.0, 0.5}, 0.25, 0.5}, {1.0, {1.0, 0.0, 0.5}, 0.5, 0.0}};
  const std::vector<PiecewiseNode> red = {{0, 0, 0.25, 0.5}, {1, 1, 0.5, 0}};
  const std::vector<PiecewiseNode> green = {{0, 1, 0.25, 0.5}, {1, 0, 0.5, 0}};
  for (double x : {0.0, 0.125, 0.3, 0.625, 1.0}) {
    const glm::dvec3 c = vtkColorValue(nodes, x);
    EXPECT_NEAR(c.x, vtkPiecewiseValue(red, x), 1e-15);
    EXPECT_NEAR(c.y, vtkPiecewiseValue(green, x), 1e-15);
    EXPECT_NEAR(c.z, 0.5, 1e-15);
  }
}

TEST_F(TfTypesParaView, SceneOpacityReplacesMissingPointsAndNamePicksAPreset) {
  const std::string presets = R"([
      {"Name": "first", "ColorSpace": "RGB", "RGBPoints": [0, 1, 0, 0, 10, 1, 0, 0]},
      {"Name": "second", "ColorSpace": "RGB", "RGBPoints": [0, 0, 0, 1, 10, 0, 1, 0],
       "Points": [0, 1, 0.5, 0, 10, 1, 0.5, 0]}])";
  auto s = load(presets, {{"name", "first"}, {"resolution", 2}, {"opacity", {{0.0, 0.0}, {1.0, 0.5}}}});
  ASSERT_TRUE(s) << s.status().message();
  EXPECT_NEAR(alphaAt(texture(s), 0), 0.125, 1e-7);  // u = ¼ on the scene's line 0 → 0.5
  EXPECT_NEAR(alphaAt(texture(s), 1), 0.375, 1e-7);
  EXPECT_NEAR(colorAt(texture(s), 1, 0), 1.0, 1e-6);
  auto second = load(presets, {{"name", "second"}, {"resolution", 2}});
  ASSERT_TRUE(second) << second.status().message();
  EXPECT_NEAR(alphaAt(texture(second), 0), 1.0, 1e-7);
  EXPECT_NEAR(colorAt(texture(second), 0, 1), 0.25, 1e-6);  // green 0 → 1 over x ∈ [0, 10]
  // Without a name the file is ambiguous; the message lists the names.
  auto ambiguous = load(presets, {{"resolution", 2}});
  ASSERT_FALSE(ambiguous);
  EXPECT_NE(ambiguous.status().message().find("'first', 'second'"), std::string::npos)
      << ambiguous.status().message();
  EXPECT_NE(ambiguous.status().message().find("transfer_function"), std::string::npos);
  // Other colour spaces are refused, not silently interpolated in RGB.
  auto lab = load(R"({"Name": "x", "ColorSpace": "Diverging", "RGBPoints": [0, 0, 0, 1, 1, 1, 0, 0],
                      "Points": [0, 1, 0.5, 0, 1, 1, 0.5, 0]})",
                  Json::object());
  ASSERT_FALSE(lab);
  EXPECT_NE(lab.status().message().find("ColorSpace: 'Diverging' is not supported"), std::string::npos)
      << lab.status().message();
}

TEST(TfTypesColormap, RejectsNonFiniteAndOutOfRangeNodes) {
  const std::vector<ColorNode> c = {{0.0, {0, 0, 0}}, {1.0, {1, 1, 1}}};
  const std::vector<PiecewiseNode> o = {{0.0, 0.0}, {1.0, 1.0}};
  auto msg = [](const Expected<TextureTf>& t) { return t ? std::string() : t.status().message(); };
  std::vector<PiecewiseNode> inf = o;
  inf[1].y = std::numeric_limits<double>::infinity();
  EXPECT_NE(msg(makeVtkColormapTexture(c, inf, 8, TfFilter::kLinear, "c", "o", "tf")).find("o[1]: values must be finite"),
            std::string::npos);
  std::vector<ColorNode> nan = c;
  nan[0].rgb.y = std::nan("");
  EXPECT_NE(msg(makeVtkColormapTexture(nan, o, 8, TfFilter::kLinear, "c", "o", "tf")).find("c[0]: values must be finite"),
            std::string::npos);
  std::vector<PiecewiseNode> big = o;
  big[0].y = 1.5;
  EXPECT_NE(msg(makeVtkColormapTexture(c, big, 8, TfFilter::kLinear, "c", "o", "tf")).find("o[0]: opacity"),
            std::string::npos);
  EXPECT_NE(msg(makeVtkColormapTexture(c, o, 0, TfFilter::kLinear, "c", "o", "tf")).find("tf.resolution"),
            std::string::npos);
  // A repeated x is a step: the earlier node at and below it, the later one above.
  const std::vector<PiecewiseNode> step = {{0.0, 0.1}, {0.5, 0.2}, {0.5, 0.8}, {1.0, 0.8}};
  EXPECT_NEAR(vtkPiecewiseValue(step, 0.5), 0.2, 1e-15);
  EXPECT_NEAR(vtkPiecewiseValue(step, 0.25), 0.15, 1e-15);
  EXPECT_NEAR(vtkPiecewiseValue(step, std::nextafter(0.5, 1.0)), 0.8, 1e-15);
  EXPECT_NEAR(vtkPiecewiseValue(step, -3.0), 0.1, 0.0);  // clamped beyond the ends
  EXPECT_NEAR(vtkPiecewiseValue(step, 7.0), 0.8, 0.0);
}

}  // namespace
}  // namespace peakcast
