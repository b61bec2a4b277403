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

}  // namespace peakcast
