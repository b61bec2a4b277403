// Image-quality metrics (include/peakcast/metrics.h): analytic values, SSIM properties, feature
// recall on constructed masks, the heat map, and OpenImageIO's ImageBufAlgo::compare /
// computePixelStats against the hand-rolled definitions where both exist.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "io/image_metrics.h"
#include "peakcast/metrics.h"

namespace peakcast {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A smooth, seeded RGBA test pattern with values (alpha included) in [0.2, 0.8].
Film pattern(int w, int h, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 6.28);
  const double p[4] = {phase(rng), phase(rng), phase(rng), phase(rng)};
  Film f;
  f.resize(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 4; ++c)
        f.rgba[4 * (std::size_t(y) * w + x) + c] =
            0.5 + 0.3 * std::sin(0.31 * x + 0.17 * y * (c + 1) + p[c]);
  return f;
}

Film constant(int w, int h, double r, double g, double b, double a) {
  Film f;
  f.resize(w, h);
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    f.rgba[4 * i] = r;
    f.rgba[4 * i + 1] = g;
    f.rgba[4 * i + 2] = b;
    f.rgba[4 * i + 3] = a;
  }
  return f;
}

ImageMetrics metricsOrDie(const Film& a, const Film& b, const MetricOptions& o = {}) {
  Expected<ImageMetrics> m = computeMetrics(a, b, o);
  EXPECT_TRUE(m) << m.status().message();
  return m ? *m : ImageMetrics{};
}

TEST(Metrics, IdenticalImages) {
  const Film a = pattern(37, 29);
  const ImageMetrics m = metricsOrDie(a, a);
  EXPECT_EQ(m.maxAbs, 0.0);
  EXPECT_EQ(m.meanAbs, 0.0);
  EXPECT_EQ(m.rmse, 0.0);
  EXPECT_EQ(m.psnr, kInf);
  EXPECT_EQ(m.ssim, 1.0);  // exactly
  EXPECT_EQ(m.pixelsAbove, 0u);
  EXPECT_EQ(m.fracAbove, 0.0);
  EXPECT_EQ(m.featureRecall, 1.0);
  EXPECT_EQ(m.recallPixels, a.pixelCount());  // every alpha of the pattern is > 0.1
  EXPECT_EQ(m.nonFinite, 0u);
  EXPECT_EQ(m.threshold, 1e-2);
  EXPECT_EQ(m.width, 37);
  EXPECT_EQ(m.height, 29);
}

TEST(Metrics, ConstantOffset) {
  const Film a = pattern(20, 16);
  for (double delta : {1e-4, 3e-3, 0.0625}) {
    Film b = a;
    for (double& v : b.rgba) v += delta;
    const ImageMetrics m = metricsOrDie(b, a);
    EXPECT_NEAR(m.maxAbs, delta, 1e-15) << delta;
    EXPECT_NEAR(m.meanAbs, delta, 1e-15) << delta;
    EXPECT_NEAR(m.rmse, delta, 1e-15) << delta;
    EXPECT_NEAR(m.psnr, -20.0 * std::log10(delta), 1e-9) << delta;
    EXPECT_EQ(m.pixelsAbove, delta > 1e-2 ? a.pixelCount() : 0u) << delta;
    EXPECT_EQ(m.fracAbove, delta > 1e-2 ? 1.0 : 0.0) << delta;
    // The existing compareRgba agrees where both are defined.
    const ImageDiff d = compareRgba(b, a);
    EXPECT_EQ(d.maxAbs, m.maxAbs);
    EXPECT_EQ(d.rmse, m.rmse);
    EXPECT_EQ(d.psnr, m.psnr);
  }
}

TEST(Metrics, ThresholdIsStrictAndPerValue) {
  // Dyadic values: every difference is exact, so "exactly at the threshold" is testable.
  const Film a = constant(4, 4, 0.25, 0.25, 0.25, 0.5);
  Film b = a;
  b.rgba[4 * 3 + 2] += 0.015625;  // pixel 3, B: exactly the threshold → not above
  b.rgba[4 * 7 + 3] += 0.03125;   // pixel 7, A: above
  b.rgba[4 * 9 + 0] -= 0.03125;   // pixel 9, R: above
  MetricOptions o;
  o.threshold = 0.015625;
  const ImageMetrics m = metricsOrDie(b, a, o);
  EXPECT_EQ(m.pixelsAbove, 2u);
  EXPECT_EQ(m.fracAbove, 2.0 / 16.0);
  EXPECT_EQ(m.maxAbs, 0.03125);
  EXPECT_EQ(m.worstPixel, 7u);  // the first pixel holding the max
  EXPECT_EQ(m.worstChannel, 3);
  o.threshold = 0.0;
  EXPECT_EQ(metricsOrDie(b, a, o).pixelsAbove, 3u);
}

TEST(Metrics, SsimDecreasesWithNoise) {
  const Film a = pattern(48, 40);
  double previous = 1.0;
  for (double sigma : {0.005, 0.02, 0.05, 0.15}) {
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, sigma);
    Film b = a;
    for (double& v : b.rgba) v += noise(rng);
    const double s = metricsOrDie(b, a).ssim;
    EXPECT_LT(s, previous) << sigma;
    EXPECT_GT(s, -1.0);
    previous = s;
  }
  EXPECT_LT(previous, 0.9);
}

/// Mean SSIM by the definition, with a direct (not separable) 2-D window sum per pixel.
double directSsim(const Film& a, const Film& b) {
  auto y = [](const Film& f, int x, int yy) {
    const double* p = &f.rgba[4 * (std::size_t(yy) * f.width + x)];
    auto u = [](double v) { return std::clamp(v, 0.0, 1.0); };
    return 0.2126 * u(p[0]) + 0.7152 * u(p[1]) + 0.0722 * u(p[2]);
  };
  const double c1 = 1e-4, c2 = 9e-4;
  double sum = 0.0;
  for (int py = 0; py < a.height; ++py)
    for (int px = 0; px < a.width; ++px) {
      double w = 0, mx = 0, my = 0, xx = 0, yy = 0, xy = 0;
      for (int j = -5; j <= 5; ++j)
        for (int i = -5; i <= 5; ++i) {
          const int x = px + i, yv = py + j;
          if (x < 0 || yv < 0 || x >= a.width || yv >= a.height) continue;
          const double g = std::exp(-(i * i + j * j) / (2 * 1.5 * 1.5)), va = y(a, x, yv), vb = y(b, x, yv);
          w += g;
          mx += g * va;
          my += g * vb;
          xx += g * va * va;
          yy += g * vb * vb;
          xy += g * va * vb;
        }
      mx /= w, my /= w, xx /= w, yy /= w, xy /= w;
      sum += (2 * mx * my + c1) * (2 * (xy - mx * my) + c2) /
             ((mx * mx + my * my + c1) * (xx - mx * mx + yy - my * my + c2));
    }
  return sum / double(a.pixelCount());
}

TEST(Metrics, SsimMatchesTheDirectDefinition) {
  for (auto [w, h] : {std::pair{31, 17}, std::pair{4, 9}}) {
    const Film a = pattern(w, h, 8);
    Film b = pattern(w, h, 9);
    b.rgba[0] = 1.7;  // clamped
    EXPECT_NEAR(metricsOrDie(a, b).ssim, directSsim(a, b), 1e-12) << w << "x" << h;
  }
}

TEST(Metrics, SsimIsSymmetric) {
  const Film a = pattern(23, 31, 3), b = pattern(23, 31, 4);
  const double ab = metricsOrDie(a, b).ssim, ba = metricsOrDie(b, a).ssim;
  EXPECT_EQ(ab, ba);  // bit for bit
  EXPECT_LT(ab, 1.0);
}

TEST(Metrics, SsimOfConstantImagesIsTheLuminanceTerm) {
  // σ = 0 everywhere: SSIM = (2 μx μy + C1) / (μx² + μy² + C1), whatever the window.
  const double c1 = 0.01 * 0.01;
  for (auto [w, h] : {std::pair{1, 1}, std::pair{3, 2}, std::pair{30, 20}}) {
    const Film a = constant(w, h, 0.5, 0.5, 0.5, 1.0), b = constant(w, h, 0.6, 0.6, 0.6, 1.0);
    const double ya = 0.2126 * 0.5 + 0.7152 * 0.5 + 0.0722 * 0.5, yb = 0.2126 * 0.6 + 0.7152 * 0.6 + 0.0722 * 0.6;
    EXPECT_NEAR(metricsOrDie(a, b).ssim, (2 * ya * yb + c1) / (ya * ya + yb * yb + c1), 1e-12) << w << "x" << h;
  }
}

TEST(Metrics, SsimUsesClampedLuminanceOnly) {
  const Film a = pattern(16, 12);
  Film b = a;
  for (std::size_t i = 0; i < b.pixelCount(); ++i) b.rgba[4 * i + 3] = 0.0;  // alpha is not used
  EXPECT_EQ(metricsOrDie(b, a).ssim, 1.0);
  Film c = a, d = a;
  c.rgba[0] = 1.0;  // 1 and 3 both clamp to 1; −2, NaN and 0 all to 0
  d.rgba[0] = 3.0;
  c.rgba[5] = 0.0;
  d.rgba[5] = -2.0;
  c.rgba[10] = 0.0;
  d.rgba[10] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(metricsOrDie(c, d).ssim, 1.0);
  // A swap of R and B changes Y, so SSIM drops.
  Film e = a;
  for (std::size_t i = 0; i < e.pixelCount(); ++i) std::swap(e.rgba[4 * i], e.rgba[4 * i + 2]);
  EXPECT_LT(metricsOrDie(e, a).ssim, 1.0);
}

TEST(Metrics, SsimOfImagesSmallerThanTheWindow) {
  for (auto [w, h] : {std::pair{1, 1}, std::pair{2, 5}, std::pair{10, 10}, std::pair{11, 3}}) {
    const Film a = pattern(w, h, 5), b = pattern(w, h, 6);
    EXPECT_EQ(metricsOrDie(a, a).ssim, 1.0) << w << "x" << h;
    const double s = metricsOrDie(a, b).ssim;
    EXPECT_TRUE(std::isfinite(s));
    EXPECT_LE(s, 1.0);
    EXPECT_GE(s, -1.0);
  }
  const Film empty = constant(0, 0, 0, 0, 0, 0);
  const ImageMetrics m = metricsOrDie(empty, empty);
  EXPECT_EQ(m.ssim, 1.0);
  EXPECT_EQ(m.rmse, 0.0);
  EXPECT_EQ(m.fracAbove, 0.0);
  EXPECT_EQ(m.featureRecall, 1.0);
}

TEST(Metrics, FeatureRecallOnConstructedMasks) {
  // 10×10: reference alpha 0.5 on 40 pixels (features), 0.1 exactly elsewhere (not > 0.1).
  // The test image has alpha 0.06 on 30 of the 40, exactly 0.05 (not > 0.05) on the other 10,
  // and 1 on every non-feature pixel (which does not count).
  Film ref = constant(10, 10, 0.2, 0.2, 0.2, 0.1), test = constant(10, 10, 0.2, 0.2, 0.2, 1.0);
  for (int i = 0; i < 40; ++i) {
    const std::size_t p = std::size_t(i) * 2 + 10;
    ref.rgba[4 * p + 3] = 0.5;
    test.rgba[4 * p + 3] = i < 30 ? 0.06 : 0.05;
  }
  const ImageMetrics m = metricsOrDie(test, ref);
  EXPECT_EQ(m.recallPixels, 40u);
  EXPECT_EQ(m.recalledPixels, 30u);
  EXPECT_EQ(m.featureRecall, 0.75);
  // Recall is not symmetric: the test image's alpha defines no features.
  const ImageMetrics swapped = metricsOrDie(ref, test);
  EXPECT_EQ(swapped.recallPixels, 60u);  // the 60 pixels where the test image has alpha 1
  // No feature in the reference: recall 1 by definition.
  const Film clear = constant(10, 10, 0.2, 0.2, 0.2, 0.0);
  const ImageMetrics none = metricsOrDie(clear, clear);
  EXPECT_EQ(none.recallPixels, 0u);
  EXPECT_EQ(none.featureRecall, 1.0);
  MetricOptions o;
  o.recallReferenceAlpha = 0.05;
  o.recallTestAlpha = 0.055;
  EXPECT_EQ(metricsOrDie(test, ref, o).recallPixels, 100u);
}

TEST(Metrics, NonFiniteValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Film a = constant(3, 1, 0.5, 0.5, 0.5, 1.0), b = a;
  a.rgba[0] = b.rgba[0] = nan;  // NaN = NaN: no error
  a.rgba[4] = b.rgba[4] = kInf;
  EXPECT_EQ(metricsOrDie(a, b).maxAbs, 0.0);
  EXPECT_EQ(metricsOrDie(a, b).nonFinite, 0u);
  b.rgba[9] = nan;  // pixel 2, G
  const ImageMetrics m = metricsOrDie(a, b);
  EXPECT_EQ(m.maxAbs, kInf);
  EXPECT_EQ(m.rmse, kInf);
  EXPECT_EQ(m.psnr, -kInf);
  EXPECT_EQ(m.nonFinite, 1u);
  EXPECT_EQ(m.pixelsAbove, 1u);
  EXPECT_EQ(m.worstPixel, 2u);
  EXPECT_EQ(m.worstChannel, 1);
}

TEST(Metrics, BadInputNamesBothSizes) {
  const Film a = constant(3, 2, 0, 0, 0, 0), b = constant(2, 3, 0, 0, 0, 0);
  Expected<ImageMetrics> m = computeMetrics(a, b);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(m.status().message().find("test is 3x2"), std::string::npos) << m.status().message();
  EXPECT_NE(m.status().message().find("reference is 2x3"), std::string::npos) << m.status().message();
  MetricOptions o;
  o.ssimWindow = 10;
  EXPECT_FALSE(computeMetrics(a, a, o));
  o = {};
  o.threshold = -1;
  EXPECT_FALSE(computeMetrics(a, a, o));
  EXPECT_FALSE(errorHeatMap(a, b, 1.0));
  EXPECT_FALSE(errorHeatMap(a, a, 0.0));
  EXPECT_TRUE(perPixelMaxAbsError(a, b).empty());
}

TEST(Metrics, HeatMap) {
  Film a = constant(4, 1, 0.5, 0.5, 0.5, 1.0), b = a;
  b.rgba[4 * 1 + 1] += 0.005;  // half the scale
  b.rgba[4 * 2 + 3] -= 0.01;   // the scale
  b.rgba[4 * 3 + 0] += 0.5;    // saturates
  std::vector<double> error;
  Expected<Film> heat = errorHeatMap(b, a, 0.01, &error);
  ASSERT_TRUE(heat) << heat.status().message();
  ASSERT_EQ(error.size(), 4u);
  EXPECT_EQ(error[0], 0.0);
  EXPECT_NEAR(error[1], 0.005, 1e-15);
  EXPECT_NEAR(error[2], 0.01, 1e-15);
  EXPECT_EQ(error, perPixelMaxAbsError(b, a));
  const std::array<double, 3> low = viridisLinear(0.0), mid = viridisLinear(0.5), top = viridisLinear(1.0);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(heat->rgba[c], low[c]);
    EXPECT_NEAR(heat->rgba[4 + c], mid[c], 1e-12);
    EXPECT_NEAR(heat->rgba[8 + c], top[c], 1e-12);
    EXPECT_EQ(heat->rgba[12 + c], top[c]);
  }
  for (int p = 0; p < 4; ++p) EXPECT_EQ(heat->rgba[4 * p + 3], 1.0);
  // viridis: dark purple (#440154) to yellow (#fde725), luminance increasing throughout.
  EXPECT_NEAR(low[0], std::pow((68 / 255.0 + 0.055) / 1.055, 2.4), 1e-12);
  EXPECT_NEAR(top[1], std::pow((231 / 255.0 + 0.055) / 1.055, 2.4), 1e-12);
  double previousY = -1.0;
  for (int i = 0; i <= 255; ++i) {
    const std::array<double, 3> rgb = viridisLinear(i / 255.0);
    const double y = 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
    EXPECT_GT(y, previousY) << i;
    previousY = y;
  }
  EXPECT_EQ(viridisLinear(std::numeric_limits<double>::quiet_NaN()), top);
  EXPECT_EQ(viridisLinear(-1.0), low);
}

// OpenImageIO's ImageBufAlgo::compare on float buffers. Its definitions equal ours for finite
// values ≤ 1 (its PSNR peak is max(1, largest value)) whose float differences are exact.
OIIO::ImageBufAlgo::CompareResults oiioCompare(const Film& a, const Film& b, double threshold) {
  std::vector<float> pa(a.rgba.begin(), a.rgba.end()), pb(b.rgba.begin(), b.rgba.end());
  const OIIO::ImageSpec spec(a.width, a.height, 4, OIIO::TypeDesc::FLOAT);
  const OIIO::ImageBuf ba(spec, pa.data()), bb(spec, pb.data());
  return OIIO::ImageBufAlgo::compare(ba, bb, float(threshold), float(threshold));
}

TEST(Metrics, OiioCompareEqualsHandRolledWhereBothExist) {
  // Values k/1024 in [0, 1]: every difference is exact in float, so both paths see the same
  // numbers; sums of squares of multiples of 2^-10 are exact in double too.
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> k(0, 1024), jitter(-12, 12);
  Film a;
  a.resize(67, 45);  // more pixels than OIIO's batch of 4096
  for (double& v : a.rgba) v = k(rng) / 1024.0;
  Film b = a;
  for (double& v : b.rgba) v = std::clamp(v + jitter(rng) / 1024.0, 0.0, 1.0);
  a.rgba[4 * 1234 + 2] = 0.5;  // one unique largest difference, so the worst pixel is unambiguous
  b.rgba[4 * 1234 + 2] = 0.5 + 20 / 1024.0;
  const ImageMetrics m = metricsOrDie(b, a);
  const OIIO::ImageBufAlgo::CompareResults r = oiioCompare(b, a, m.threshold);
  // (r.error is set whenever nfail > 0: it is not an API failure flag.)
  EXPECT_NEAR(r.maxerror, m.maxAbs, 1e-12);
  EXPECT_NEAR(r.meanerror, m.meanAbs, 1e-12);
  EXPECT_NEAR(r.rms_error, m.rmse, 1e-12);
  EXPECT_NEAR(r.PSNR, m.psnr, 1e-12);
  EXPECT_EQ(r.nfail, m.pixelsAbove);
  EXPECT_GT(m.pixelsAbove, 0u);
  EXPECT_EQ(std::size_t(r.maxy) * a.width + std::size_t(r.maxx), m.worstPixel);
  EXPECT_EQ(r.maxc, m.worstChannel);

  // Arbitrary float data: OIIO subtracts in float, so they agree to float rounding only.
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (double& v : a.rgba) v = u(rng);
  for (double& v : b.rgba) v = u(rng);
  const ImageMetrics m2 = metricsOrDie(b, a);
  const OIIO::ImageBufAlgo::CompareResults r2 = oiioCompare(b, a, 0.5);
  EXPECT_NEAR(r2.maxerror, m2.maxAbs, 1e-7);
  EXPECT_NEAR(r2.rms_error, m2.rmse, 1e-7);
}

TEST(Metrics, OiioPixelStatsEqualHandRolled) {
  const Film a = pattern(50, 30);
  Expected<std::array<io::ChannelStats, 4>> st = io::rgbaStats(a);
  ASSERT_TRUE(st) << st.status().message();
  for (int c = 0; c < 4; ++c) {
    double mn = kInf, mx = -kInf, sum = 0.0, sum2 = 0.0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i) {
      const double v = double(float(a.rgba[4 * i + c]));
      mn = std::min(mn, v);
      mx = std::max(mx, v);
      sum += v;
      sum2 += v * v;
    }
    const double n = double(a.pixelCount()), mean = sum / n;
    EXPECT_EQ((*st)[c].min, mn);
    EXPECT_EQ((*st)[c].max, mx);
    EXPECT_NEAR((*st)[c].mean, mean, 1e-7);  // OIIO returns float
    EXPECT_NEAR((*st)[c].stddev, std::sqrt(sum2 / n - mean * mean), 1e-6);
    EXPECT_EQ((*st)[c].finite, a.pixelCount());
    EXPECT_EQ((*st)[c].nan, 0u);
  }
  Film b = a;
  b.rgba[1] = std::numeric_limits<double>::quiet_NaN();
  b.rgba[5] = kInf;
  Expected<std::array<io::ChannelStats, 4>> sb = io::rgbaStats(b);
  ASSERT_TRUE(sb);
  EXPECT_EQ((*sb)[1].nan, 1u);
  EXPECT_EQ((*sb)[1].inf, 1u);
  EXPECT_EQ((*sb)[1].finite, a.pixelCount() - 2);
}

}  // namespace
}  // namespace peakcast
