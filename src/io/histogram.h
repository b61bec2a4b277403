// peakcast — joint histograms of two TF-space axes, binned and oriented exactly like a 2-D TF
// image (image_io.h), so that a TF can be painted over one and loaded back as
// {"type": "image"}. Backs `peakcast histogram`.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast::io {

/// Largest bin count accepted (8192²): the counts take 8 bytes a bin.
inline constexpr std::uint64_t kMaxHistogramBins = std::uint64_t(1) << 26;

/// Bin (i, j) counts the grid nodes whose TF-space point u has u_A in texel i and u_B in texel
/// j of a res[0] × res[1] texture (§1.3: texel i of W covers [i/W, (i+1)/W); u = 1 falls in the
/// last texel).
struct JointHistogram {
  int axisA = 0, axisB = 1;
  std::array<int, 2> res{256, 256};
  std::vector<std::uint64_t> counts;  ///< res[0]·res[1] raw counts, axis A fastest: j·res[0] + i
  std::uint64_t total = 0;            ///< Σ counts = the node count
  std::uint64_t maxCount = 0;

  std::uint64_t count(int i, int j) const { return counts[std::size_t(j) * res[0] + i]; }
  /// log(1 + count) / log(1 + maxCount) per bin, in [0, 1], same layout as `counts`; all 0
  /// when every count is 0.
  std::vector<float> logScaled() const;
};

/// Texel of u ∈ [0, 1] on an axis of W texels: min(⌊u·W⌋, W − 1), as the nearest TF lookup.
inline int histogramBin(double u, int W) {
  return int(std::clamp(std::floor(u * double(W)), 0.0, double(W - 1)));
}

/// Resolves an axis of `space` named on the command line: a 0-based index, or the name of the
/// axis's channel (a derived axis's base channel). When several axes name the channel, the one
/// plain channel axis among them wins; otherwise the name is ambiguous. Bad input otherwise,
/// with `where` prefixed.
Expected<int> resolveHistogramAxis(const TfSpace& space, const std::string& spec, const std::string& where);

/// The default resolution on axes A, B: the TF's texture resolution on those axes if it is a
/// texture, else 256 each.
std::array<int, 2> defaultHistogramResolution(const Scene& scene, int axisA, int axisB);

/// Counts one sample per grid node of `scene.volume`: the TF-space point the renderer's sampler
/// gives at the node's world position (normalised, derived axes included, §1.2, §11.3). Bad
/// input if an axis is out of range, A = B, a resolution is < 1 or the bin count exceeds
/// kMaxHistogramBins. Parallel; the counts do not depend on the thread count.
Expected<JointHistogram> computeJointHistogram(const Scene& scene, int axisA, int axisB, std::array<int, 2> res);

/// Where the nodes lie on one TF-space axis, in the axis's own units (channel values, or g of
/// §11.3 for a derived axis): the `lo` and `hi` quantiles of the node values within the
/// axis's range (values outside it count at its ends, as the sampler clamps them). Read from a
/// 65536-bin marginal, so exact to 1/65536 of the range. `histogram` prints them and, with
/// `--range auto`, bins over [lo quantile, hi quantile] instead (#24).
struct AxisSpread {
  double rangeLo = 0.0, rangeHi = 1.0;  ///< the axis's range, as resolved
  double lo = 0.0, hi = 1.0;            ///< the quantiles
  double quantileLo = 0.005, quantileHi = 0.995;
};
Expected<AxisSpread> axisSpread(const Scene& scene, int axis, double quantileLo = 0.005, double quantileHi = 0.995);

/// Writes the log-scaled histogram as a TF image that readTfImage reads back texel for texel:
/// column i ↔ bin i of axis A, the bottom row ↔ bin 0 of axis B; R = G = B = A = the log-scaled
/// value. `.exr`: 32-bit float RGBA, with every `metadata` entry as "peakcast:<key>". `.png`:
/// 8-bit RGBA, round(255·v), linear (no sRGB encoding), alpha unassociated. Any other
/// extension is bad input; write failures are failures. Writes `path` directly (callers wrap
/// it in AtomicOutputs).
Status writeHistogramImage(const JointHistogram& h, const std::string& path,
                           const std::map<std::string, std::string>& metadata = {});

}  // namespace peakcast::io
