// Image-quality metrics (docs/algorithms.md §13): max-abs, mean-abs, RMSE, PSNR (peak 1), the
// fraction of pixels above a threshold, SSIM and feature recall; and the error heat map.
//
// Why by hand and not with OpenImageIO's ImageBufAlgo (peakcast_core does not link OIIO, but
// that is not the only reason; src/io/image_metrics.cpp uses OIIO where it fits):
//  * ImageBufAlgo::compare reads pixels through float iterators and subtracts in float, so a
//    double film (the reference lane, held to 1e-12 by the tests) would be compared after
//    rounding to float;
//  * its PSNR peak is max(1, largest value in either image), §13's is 1;
//  * it lets NaN match NaN but a finite/non-finite pair only sets maxerror (not the mean, RMS
//    or failure count), and its threshold is a float;
//  * it has no SSIM and no feature recall.
// Where the definitions coincide (finite float data in [0, 1] whose differences are exact in
// float) its max, mean and RMS error and its failure count equal ours; tests/render/
// metrics_test.cpp checks that.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "peakcast/metrics.h"

namespace peakcast {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string sizeText(const Film& f) { return std::to_string(f.width) + "x" + std::to_string(f.height); }

bool wellFormed(const Film& f) {
  return f.width >= 0 && f.height >= 0 && f.rgba.size() == 4 * f.pixelCount();
}

/// |a − b| with ImageMetrics' rule for non-finite values.
double absDiff(double a, double b) {
  if (std::isfinite(a) && std::isfinite(b)) return std::abs(a - b);
  if (a == b || (std::isnan(a) && std::isnan(b))) return 0.0;
  return kInf;
}

Status validate(const MetricOptions& o) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!std::isfinite(o.threshold) || o.threshold < 0.0)
    return Status::badInput("threshold: must be finite and >= 0, got " + std::to_string(o.threshold));
  if (o.ssimWindow < 1 || o.ssimWindow % 2 == 0)
    return Status::badInput("ssim window: must be odd and >= 1, got " + std::to_string(o.ssimWindow));
  if (!positive(o.ssimSigma) || !positive(o.ssimK1) || !positive(o.ssimK2) || !positive(o.ssimRange))
    return Status::badInput("ssim sigma, K1, K2 and L: must be finite and > 0");
  if (!std::isfinite(o.recallReferenceAlpha) || !std::isfinite(o.recallTestAlpha))
    return Status::badInput("recall alpha thresholds: must be finite");
  return Status::ok();
}

Status checkSizes(const Film& test, const Film& reference) {
  if (!wellFormed(test) || !wellFormed(reference))
    return Status::badInput("image sizes: an image's RGBA does not hold 4 values per pixel");
  if (test.width != reference.width || test.height != reference.height)
    return Status::badInput("image sizes differ: test is " + sizeText(test) + ", reference is " +
                            sizeText(reference));
  return Status::ok();
}

/// The SSIM luminance: Y (Rec. 709 / sRGB primaries) of the RGB clamped to [0, 1].
std::vector<double> luminance(const Film& f) {
  auto unit = [](double v) { return v > 1.0 ? 1.0 : (v >= 0.0 ? v : 0.0); };  // NaN → 0
  std::vector<double> y(f.pixelCount());
  for (std::size_t i = 0; i < y.size(); ++i)
    y[i] = 0.2126 * unit(f.rgba[4 * i]) + 0.7152 * unit(f.rgba[4 * i + 1]) + 0.0722 * unit(f.rgba[4 * i + 2]);
  return y;
}

/// Filters the row-major w×h image `in` with the separable, border-clipped, renormalised
/// Gaussian window `g` (odd length, centre at g.size()/2): out(x, y) = Σ g_i g_j in(x+i, y+j) /
/// Σ g_i g_j over the offsets inside the image.
std::vector<double> gaussianFilter(const std::vector<double>& in, int w, int h, const std::vector<double>& g) {
  const int r = int(g.size()) / 2;
  std::vector<double> tmp(in.size()), out(in.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0, n = 0.0;
      for (int i = std::max(-r, -x); i <= std::min(r, w - 1 - x); ++i) {
        s += g[r + i] * in[std::size_t(y) * w + (x + i)];
        n += g[r + i];
      }
      tmp[std::size_t(y) * w + x] = s / n;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0, n = 0.0;
      for (int j = std::max(-r, -y); j <= std::min(r, h - 1 - y); ++j) {
        s += g[r + j] * tmp[std::size_t(y + j) * w + x];
        n += g[r + j];
      }
      out[std::size_t(y) * w + x] = s / n;
    }
  return out;
}

/// Mean SSIM (Wang et al. 2004, eq. 13 with the Gaussian-weighted local statistics of its
/// Sec. III-C), as documented at ImageMetrics::ssim. Identical inputs run the same operations
/// on both sides of every ratio, so they give exactly 1; every expression is symmetric in
/// (x, y) under IEEE arithmetic (a·b = b·a, a + b = b + a), so swapping the images gives the
/// same bits.
double meanSsim(const Film& test, const Film& reference, const MetricOptions& o) {
  const int w = test.width, h = test.height;
  const std::size_t n = test.pixelCount();
  if (n == 0) return 1.0;
  std::vector<double> g(std::size_t(o.ssimWindow));
  const int r = o.ssimWindow / 2;
  for (int i = -r; i <= r; ++i) g[r + i] = std::exp(-0.5 * double(i) * double(i) / (o.ssimSigma * o.ssimSigma));

  const std::vector<double> x = luminance(test), y = luminance(reference);
  std::vector<double> xx(n), yy(n), xy(n);
  for (std::size_t i = 0; i < n; ++i) {
    xx[i] = x[i] * x[i];
    yy[i] = y[i] * y[i];
    xy[i] = x[i] * y[i];
  }
  const std::vector<double> mx = gaussianFilter(x, w, h, g), my = gaussianFilter(y, w, h, g);
  const std::vector<double> exx = gaussianFilter(xx, w, h, g), eyy = gaussianFilter(yy, w, h, g),
                            exy = gaussianFilter(xy, w, h, g);
  const double c1 = (o.ssimK1 * o.ssimRange) * (o.ssimK1 * o.ssimRange);
  const double c2 = (o.ssimK2 * o.ssimRange) * (o.ssimK2 * o.ssimRange);
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double sxx = exx[i] - mx[i] * mx[i], syy = eyy[i] - my[i] * my[i], sxy = exy[i] - mx[i] * my[i];
    sum += ((2.0 * (mx[i] * my[i]) + c1) * (2.0 * sxy + c2)) /
           ((mx[i] * mx[i] + my[i] * my[i] + c1) * (sxx + syy + c2));
  }
  return sum / double(n);
}

}  // namespace

Expected<ImageMetrics> computeMetrics(const Film& test, const Film& reference, const MetricOptions& options) {
  if (Status s = validate(options); !s) return s;
  if (Status s = checkSizes(test, reference); !s) return s;
  ImageMetrics m;
  m.width = test.width;
  m.height = test.height;
  m.threshold = options.threshold;
  const std::size_t pixels = test.pixelCount();
  double sumAbs = 0.0, sumSq = 0.0;
  bool first = true;
  for (std::size_t p = 0; p < pixels; ++p) {
    bool above = false;
    for (int c = 0; c < 4; ++c) {
      const double a = test.rgba[4 * p + c], b = reference.rgba[4 * p + c];
      const double e = absDiff(a, b);
      if (!(std::isfinite(a) && std::isfinite(b)) && e > 0.0) ++m.nonFinite;
      sumAbs += e;
      sumSq += e * e;
      if (e > m.maxAbs || first) {
        m.maxAbs = e;
        m.worstPixel = p;
        m.worstChannel = c;
        first = false;
      }
      above = above || e > options.threshold;
    }
    if (above) ++m.pixelsAbove;
    if (reference.rgba[4 * p + 3] > options.recallReferenceAlpha) {
      ++m.recallPixels;
      if (test.rgba[4 * p + 3] > options.recallTestAlpha) ++m.recalledPixels;
    }
  }
  const double values = 4.0 * double(pixels);
  if (pixels) {
    m.meanAbs = sumAbs / values;
    m.rmse = std::sqrt(sumSq / values);
    m.fracAbove = double(m.pixelsAbove) / double(pixels);
  }
  m.psnr = m.rmse > 0.0 ? -20.0 * std::log10(m.rmse) : kInf;
  m.featureRecall = m.recallPixels ? double(m.recalledPixels) / double(m.recallPixels) : 1.0;
  m.ssim = meanSsim(test, reference, options);
  return m;
}

std::vector<double> perPixelMaxAbsError(const Film& test, const Film& reference) {
  if (!checkSizes(test, reference)) return {};
  std::vector<double> e(test.pixelCount(), 0.0);
  for (std::size_t p = 0; p < e.size(); ++p)
    for (int c = 0; c < 4; ++c) e[p] = std::max(e[p], absDiff(test.rgba[4 * p + c], reference.rgba[4 * p + c]));
  return e;
}

std::array<double, 3> viridisLinear(double t) {
  // matplotlib's viridis sampled at t = i/9 (sRGB, 8 bits): #440154 #482878 #3e4a89 #31688e
  // #26828e #1f9e89 #35b779 #6dcd59 #b4de2c #fde725.
  static constexpr unsigned char kAnchors[10][3] = {{68, 1, 84},    {72, 40, 120},  {62, 74, 137}, {49, 104, 142},
                                                    {38, 130, 142}, {31, 158, 137}, {53, 183, 121}, {109, 205, 89},
                                                    {180, 222, 44}, {253, 231, 37}};
  auto decode = [](double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); };
  if (!(t >= 0.0)) t = std::isnan(t) ? 1.0 : 0.0;
  t = std::min(t, 1.0) * 9.0;
  const int i = std::min(int(t), 8);
  const double f = t - double(i);
  std::array<double, 3> rgb{};
  for (int c = 0; c < 3; ++c)
    rgb[c] = decode(((1.0 - f) * kAnchors[i][c] + f * kAnchors[i + 1][c]) / 255.0);
  return rgb;
}

Expected<Film> errorHeatMap(const Film& test, const Film& reference, double scale, std::vector<double>* error) {
  if (!std::isfinite(scale) || !(scale > 0.0))
    return Status::badInput("heat-map scale: must be finite and > 0, got " + std::to_string(scale));
  if (Status s = checkSizes(test, reference); !s) return s;
  std::vector<double> e = perPixelMaxAbsError(test, reference);
  Film heat;
  heat.resize(test.width, test.height);
  for (std::size_t p = 0; p < e.size(); ++p) {
    const std::array<double, 3> rgb = viridisLinear(e[p] / scale);
    for (int c = 0; c < 3; ++c) heat.rgba[4 * p + c] = rgb[c];
    heat.rgba[4 * p + 3] = 1.0;
  }
  if (error) *error = std::move(e);
  return heat;
}

}  // namespace peakcast
