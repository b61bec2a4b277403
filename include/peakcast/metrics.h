// peakcast — image comparison metrics over linear, un-tonemapped floats (docs/algorithms.md §13).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "peakcast/image.h"
#include "peakcast/status.h"

namespace peakcast {

struct ImageDiff {
  double maxAbs = 0.0;  ///< over all pixels and RGBA channels
  double rmse = 0.0;    ///< over all pixels and RGBA channels
  double psnr = 0.0;    ///< peak 1; +∞ for identical images
  std::size_t worstPixel = 0;  ///< index of the pixel holding maxAbs
  std::size_t differingValues = 0;  ///< RGBA values that are not bit-identical
};

/// Compares the RGBA of two films of equal size (precondition).
ImageDiff compareRgba(const Film& a, const Film& b);

/// Depth AOVs compared pixel by pixel; a pixel is hit when its depth is finite. The error
/// statistics are over the pixels hit in both films, of test − reference, in world units
/// (all 0 when no pixel is hit in both).
struct DepthDiff {
  std::size_t pixels = 0;
  std::size_t hitBoth = 0;
  std::size_t testOnly = 0;       ///< hit in `test` only
  std::size_t referenceOnly = 0;  ///< hit in `reference` only
  std::size_t neither = 0;
  double meanSigned = 0.0, meanAbs = 0.0, rms = 0.0, maxAbs = 0.0;
  std::size_t worstPixel = 0;  ///< index of the pixel holding maxAbs (row-major)
};

/// Compares the depth of two films of equal size (precondition; extra pixels are ignored).
DepthDiff compareDepth(const Film& test, const Film& reference);

// ---------------------------------------------------------------------------------------------
// Image-quality metrics of a test image against a reference (docs/algorithms.md §13), computed in
// double precision by src/render/metrics.cpp.

/// Options of computeMetrics(). Defaults: the §13 recall thresholds, SSIM as in Wang, Bovik,
/// Sheikh & Simoncelli, "Image quality assessment: from error visibility to structural
/// similarity", IEEE TIP 13(4), 2004 (Gaussian 11×11 window, σ = 1.5, K1 = 0.01, K2 = 0.03).
struct MetricOptions {
  /// A pixel is "above" when any of its RGBA values differs from the reference by more than
  /// this (strictly greater). Finite, ≥ 0.
  double threshold = 1e-2;
  int ssimWindow = 11;       ///< window edge in pixels; odd, ≥ 1
  double ssimSigma = 1.5;    ///< Gaussian σ of the window weights, pixels; > 0
  double ssimK1 = 0.01, ssimK2 = 0.03;  ///< C1 = (K1 L)², C2 = (K2 L)²; > 0
  double ssimRange = 1.0;    ///< dynamic range L of the luminance; > 0
  /// Feature recall: reference pixels with alpha > recallReferenceAlpha count as features; a
  /// feature is recalled where the test image has alpha > recallTestAlpha.
  double recallReferenceAlpha = 0.1, recallTestAlpha = 0.05;
};

/// Every metric of one comparison. Errors are over all pixels and all four RGBA channels, of
/// |test − reference|. Two equal values (bitwise equal, or both NaN, or the same infinity)
/// differ by 0; a value pair with a non-finite member that is not equal differs by +∞ (so
/// maxAbs, meanAbs, rmse become +∞ and psnr −∞) and is counted in nonFinite.
struct ImageMetrics {
  int width = 0, height = 0;
  double maxAbs = 0.0;
  double meanAbs = 0.0;
  double rmse = 0.0;
  double psnr = 0.0;  ///< −20 log10(rmse): peak 1 (§13), whatever the images' range; +∞ when rmse = 0
  /// Mean SSIM over all pixels of the luminance Y = 0.2126 R + 0.7152 G + 0.0722 B of the
  /// linear RGB, each channel clamped to [0, 1] first (NaN → 0, +∞ → 1); alpha is not used (RGB
  /// is already composited over the background). The window is the Gaussian clipped at the
  /// image border and renormalised, so every pixel has an SSIM value and an image smaller than
  /// the window works. Exactly 1 for identical RGB, symmetric in its arguments, in [−1, 1].
  double ssim = 1.0;
  double threshold = 0.0;         ///< MetricOptions::threshold used
  std::size_t pixelsAbove = 0;    ///< pixels with some RGBA |difference| > threshold
  double fracAbove = 0.0;         ///< pixelsAbove / pixels (0 for an empty image)
  /// Recalled features / recallPixels; 1 when the reference has no feature pixel.
  double featureRecall = 1.0;
  std::size_t recallPixels = 0;   ///< reference pixels with alpha > recallReferenceAlpha
  std::size_t recalledPixels = 0; ///< of those, pixels with test alpha > recallTestAlpha
  std::size_t worstPixel = 0;     ///< row-major index of the first pixel holding maxAbs
  int worstChannel = 0;           ///< 0..3 = R, G, B, A of that value
  std::size_t nonFinite = 0;      ///< value pairs that differ and are not both finite
};

/// Compares `test` with `reference` (RGBA only; depth has compareDepth). Both films must have
/// the same width and height and 4 RGBA values per pixel, and `options` must be valid;
/// otherwise returns Status::badInput naming both sizes (test first) or the bad option.
Expected<ImageMetrics> computeMetrics(const Film& test, const Film& reference, const MetricOptions& options = {});

/// Per-pixel max over RGBA of |test − reference| (same rule for non-finite values as
/// ImageMetrics), row-major; empty if the sizes differ.
std::vector<double> perPixelMaxAbsError(const Film& test, const Film& reference);

/// The viridis colour map (matplotlib's, ten anchors interpolated linearly in sRGB), as
/// *linear* RGB so that writing the film to PNG (which sRGB-encodes) shows viridis: t ∈ [0, 1]
/// (clamped; NaN → 1, the worst colour).
std::array<double, 3> viridisLinear(double t);

/// An error heat map of perPixelMaxAbsError(): RGB = viridisLinear(error / scale) (errors ≥
/// scale saturate at the top colour, +∞/NaN included), alpha 1, depth +∞, samples 0; the
/// per-pixel error is also returned in `error` when not null. `scale` must be finite and > 0
/// and the sizes must match, else Status::badInput. The caller records the scale (the CLI
/// writes it as EXR metadata and JSON).
Expected<Film> errorHeatMap(const Film& test, const Film& reference, double scale,
                            std::vector<double>* error = nullptr);

}  // namespace peakcast
