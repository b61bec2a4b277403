// TF construction and lookup (§1.3, C7, C8).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "peakcast/transfer_function.h"
#include "tf/tf_eval.h"

namespace peakcast {
namespace {

TextureTf plTexture(std::vector<ControlPoint> pts, int W, TfFilter f = TfFilter::kNearest,
                    AlphaMeaning a = AlphaMeaning::kOpacity) {
  auto t = makePiecewiseLinearTexture(std::move(pts), W, f, a, "tf");
  EXPECT_TRUE(t) << t.status().message();
  return t.value();
}

double alphaOf(const TextureTf& t, int i) { return t.texels[4 * i + 3]; }

TEST(PiecewiseLinear, InterpolatesAtTexelCentresAndIsConstantBeyondEnds) {
  // x rises from 0 at u = 0.25 to 1 at u = 0.75; W = 4 has centres 0.125, 0.375, 0.625, 0.875.
  const TextureTf t = plTexture({{0.75, 1.0, {1, 0, 0}}, {0.25, 0.0, {0, 0, 1}}}, 4);  // unsorted on purpose
  EXPECT_DOUBLE_EQ(alphaOf(t, 0), 0.0);
  EXPECT_DOUBLE_EQ(alphaOf(t, 1), 0.25);
  EXPECT_DOUBLE_EQ(alphaOf(t, 2), 0.75);
  EXPECT_DOUBLE_EQ(alphaOf(t, 3), 1.0);
  // Colour is interpolated separately from x (C7): at u = 0.375, c = (0.25, 0, 0.75), stored ×x.
  EXPECT_FLOAT_EQ(t.texels[4 * 1 + 0], 0.25f * 0.25f);
  EXPECT_FLOAT_EQ(t.texels[4 * 1 + 2], 0.75f * 0.25f);
}

TEST(PiecewiseLinear, RepeatedUIsAStepWhereTheLaterPointWins) {
  const TextureTf t = plTexture({{0.0, 0.1, {1, 1, 1}}, {0.5, 0.2, {1, 1, 1}}, {0.5, 0.8, {1, 1, 1}}, {1.0, 0.8, {1, 1, 1}}}, 8);
  for (int i = 0; i < 4; ++i) EXPECT_LT(alphaOf(t, i), 0.2 + 1e-7);  // below the step: ramps 0.1 → 0.2
  for (int i = 4; i < 8; ++i) EXPECT_FLOAT_EQ(alphaOf(t, i), 0.8f);  // at and above: 0.8
}

TEST(PiecewiseLinear, RejectsBadPoints) {
  EXPECT_EQ(makePiecewiseLinearTexture({{0.5, 1.5, {1, 1, 1}}}, 4, TfFilter::kLinear, AlphaMeaning::kOpacity, "tf").status().code(),
            ErrorCode::kBadInput);
  EXPECT_EQ(makePiecewiseLinearTexture({{1.5, 0.5, {1, 1, 1}}}, 4, TfFilter::kLinear, AlphaMeaning::kOpacity, "tf").status().code(),
            ErrorCode::kBadInput);
  EXPECT_EQ(makePiecewiseLinearTexture({}, 4, TfFilter::kLinear, AlphaMeaning::kOpacity, "tf").status().code(),
            ErrorCode::kBadInput);
  const auto s = makePiecewiseLinearTexture({{0.5, 0.5, {1, 1, 1}}}, 0, TfFilter::kLinear, AlphaMeaning::kOpacity, "tf");
  EXPECT_NE(s.status().message().find("resolution"), std::string::npos);
}

TEST(TextureLookup, NearestAndLinearFollowTheTexelConvention) {
  // Texels: x = 0.1, 0.3, 0.5, 0.7 (opacity), colours red, green, blue, white.
  std::vector<float> rgba = {1, 0, 0, 0.1f, 0, 1, 0, 0.3f, 0, 0, 1, 0.5f, 1, 1, 1, 0.7f};
  auto made = makeTextureFromRgba(1, {4, 1, 1}, rgba, TfFilter::kNearest, AlphaMeaning::kOpacity, 1 << 20, "tf");
  ASSERT_TRUE(made);
  TextureTf t = made.value();
  auto alpha = [&](double u) { return -std::expm1(-evalTf<double>(t, &u).kappa); };
  EXPECT_NEAR(alpha(0.0), 0.1, 1e-7);
  EXPECT_NEAR(alpha(0.2499), 0.1, 1e-7);
  EXPECT_NEAR(alpha(0.25), 0.3, 1e-7);  // texel i covers [i/W, (i+1)/W)
  EXPECT_NEAR(alpha(1.0), 0.7, 1e-7);   // min(⌊uW⌋, W − 1)
  t.filter = TfFilter::kLinear;
  EXPECT_NEAR(alpha(0.375), 0.3, 1e-7);  // a texel centre returns the texel
  EXPECT_NEAR(alpha(0.5), 0.4, 1e-7);    // halfway between centres
  EXPECT_NEAR(alpha(0.05), 0.1, 1e-7);   // clamped below the first centre
  EXPECT_NEAR(alpha(0.99), 0.7, 1e-7);   // and above the last
  // Premultiplied interpolation: halfway between red (x 0.1) and green (x 0.3) the colour is
  // (0.05, 0.15)/0.2 = (0.25, 0.75), not (0.5, 0.5).
  const double u = 0.25;
  const TfSample<double> s = evalTf<double>(t, &u);
  EXPECT_NEAR(s.color.x, 0.25, 1e-6);
  EXPECT_NEAR(s.color.y, 0.75, 1e-6);
}

TEST(TextureLookup, BilinearIn2D) {
  // 2×2 texels, alpha 0, 0.2 / 0.4, 0.6 (axis 0 fastest).
  std::vector<float> rgba = {1, 1, 1, 0.0f, 1, 1, 1, 0.2f, 1, 1, 1, 0.4f, 1, 1, 1, 0.6f};
  auto t = makeTextureFromRgba(2, {2, 2, 1}, rgba, TfFilter::kLinear, AlphaMeaning::kExtinction, 1 << 20, "tf");
  ASSERT_TRUE(t);
  const double centre[2] = {0.5, 0.5};
  EXPECT_NEAR(evalTf<double>(t.value(), centre).kappa, 0.3, 1e-7);
  const double corner[2] = {0.25, 0.75};
  EXPECT_NEAR(evalTf<double>(t.value(), corner).kappa, 0.4, 1e-7);
}

TEST(TextureLookup, AlphaMeaning) {
  EXPECT_NEAR(kappaFromAlpha(0.5, AlphaMeaning::kOpacity), std::log(2.0), 1e-15);
  EXPECT_EQ(kappaFromAlpha(0.5, AlphaMeaning::kExtinction), 0.5);
  EXPECT_EQ(kappaFromAlpha(1.0, AlphaMeaning::kOpacity), std::numeric_limits<double>::infinity());
}

TEST(TextureLookup, RejectsNonFiniteTexelsAndHugeTextures) {
  std::vector<float> rgba = {1, 1, 1, std::nanf("")};
  EXPECT_EQ(makeTextureFromRgba(1, {1, 1, 1}, rgba, TfFilter::kLinear, AlphaMeaning::kOpacity, 1 << 20, "tf").status().code(),
            ErrorCode::kBadInput);
  LobesTf l;
  l.dims = 2;
  l.lobes.push_back({{0.5, 0.5}, {0.1, 0.1}, 1.0, {1, 1, 1}});
  // 2^14 × 2^14 RGBA float = 4 GiB: refused before allocation (§14.2).
  const auto big = rasterizeLobes(l, 1 << 14, TfFilter::kLinear, kDefaultTfMemoryBudget, "tf");
  EXPECT_EQ(big.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(big.status().message().find("budget"), std::string::npos);
}

TEST(GaussianLobes, MaxTakesTheFirstLobeAndSumWeights) {
  LobesTf l;
  l.dims = 1;
  l.lobes.push_back({{0.4}, {0.1}, 0.5, {1, 0, 0}});
  l.lobes.push_back({{0.6}, {0.1}, 0.5, {0, 0, 1}});
  const double mid = 0.5;  // both lobes equal here: max takes the first one's colour (C8)
  TfSample<double> s = evalTf<double>(l, &mid);
  EXPECT_NEAR(s.kappa, 0.5 * std::exp(-0.5), 1e-15);
  EXPECT_EQ(s.color.x, 1.0);
  l.combine = LobeCombine::kSum;
  s = evalTf<double>(l, &mid);
  EXPECT_NEAR(s.kappa, std::exp(-0.5), 1e-15);
  EXPECT_NEAR(s.color.x, 0.5, 1e-15);
  EXPECT_NEAR(s.color.z, 0.5, 1e-15);
  const double peak = 0.4;
  l.combine = LobeCombine::kMax;
  EXPECT_NEAR(evalTf<double>(l, &peak).kappa, 0.5, 1e-15);
}

}  // namespace
}  // namespace peakcast
