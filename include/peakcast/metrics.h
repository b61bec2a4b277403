// peakcast — image comparison metrics over linear, un-tonemapped floats (ALGORITHMS.md §13).
#pragma once

#include <cstddef>

#include "peakcast/image.h"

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

}  // namespace peakcast
