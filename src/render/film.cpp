#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "peakcast/image.h"
#include "peakcast/metrics.h"

namespace peakcast {

void Film::resize(int w, int h) {
  width = w;
  height = h;
  rgba.assign(pixelCount() * 4, 0.0f);
  depth.assign(pixelCount(), std::numeric_limits<double>::infinity());
  samples.assign(pixelCount(), 0u);
  normal.clear();
  depthHit.clear();
}

ImageDiff compareRgba(const Film& a, const Film& b) {
  ImageDiff d;
  double sum = 0.0;
  const std::size_t n = std::min(a.rgba.size(), b.rgba.size());
  for (std::size_t i = 0; i < n; ++i) {
    const double e = std::abs(double(a.rgba[i]) - double(b.rgba[i]));
    if (std::memcmp(&a.rgba[i], &b.rgba[i], sizeof(double)) != 0) ++d.differingValues;
    sum += e * e;
    if (e > d.maxAbs) {
      d.maxAbs = e;
      d.worstPixel = i / 4;
    }
  }
  d.rmse = n ? std::sqrt(sum / double(n)) : 0.0;
  d.psnr = d.rmse > 0.0 ? -20.0 * std::log10(d.rmse) : std::numeric_limits<double>::infinity();
  return d;
}

}  // namespace peakcast

namespace peakcast {

DepthDiff compareDepth(const Film& test, const Film& reference) {
  DepthDiff d;
  const std::size_t n = std::min(test.depth.size(), reference.depth.size());
  d.pixels = n;
  double sum = 0.0, sumAbs = 0.0, sumSq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool a = std::isfinite(test.depth[i]), b = std::isfinite(reference.depth[i]);
    if (a && b) {
      ++d.hitBoth;
      const double e = test.depth[i] - reference.depth[i];
      sum += e;
      sumAbs += std::abs(e);
      sumSq += e * e;
      if (std::abs(e) > d.maxAbs || d.hitBoth == 1) {
        d.maxAbs = std::abs(e);
        d.worstPixel = i;
      }
    } else if (a) {
      ++d.testOnly;
    } else if (b) {
      ++d.referenceOnly;
    } else {
      ++d.neither;
    }
  }
  if (d.hitBoth) {
    d.meanSigned = sum / double(d.hitBoth);
    d.meanAbs = sumAbs / double(d.hitBoth);
    d.rms = std::sqrt(sumSq / double(d.hitBoth));
  }
  return d;
}

}  // namespace peakcast
