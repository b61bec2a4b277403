// peakcast — docs/algorithms.md §16 H9, the paper's "shading ambiguity" of separable peak finding
// (Sec. 4.1, §7): where two channels of a separable TF both have a peak in one segment, the shared
// bisection returns one of the roots (the left-most it can see) and the pixel may show another
// channel's colour than a dense chord through TF space would. This measures whether the pixels
// where peak-separable and peak-chord (Δs → 0) differ concentrate in the pixels whose ray has such
// a double-crossing segment.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast::eval {

struct AmbiguityOptions {
  double chordDs = 0.25;  ///< Δs of the peak-chord reference, texels ("Δs → 0", as segment_stats.h's dense chord)
  /// A pixel differs when max over r, g, b, α of |sep − chord| exceeds this (≈ 5/255 of the preview).
  double differ = 0.02;
  double regularFloor = 0.05;  ///< a(f1) = 1 − e^{−κ(f1)} at or above this marks a visible regular sample
};

/// Per-pixel masks over the image, row-major: the ray hit the volume, its trace has a
/// double-crossing segment (≥ 2 channels with a peak in the segment by §7's candidate rule,
/// §6.2 half-open, C5), the two renders differ.
struct AmbiguityMasks {
  std::vector<std::uint8_t> hit, doubleCrossing, differs;
  /// Rays with a non-last segment whose regular sample at t1 (which peak-separable composites
  /// after the peak, §7, and peak-chord does not, §8) has a(f1) ≥ AmbiguityOptions::regularFloor:
  /// the other cause of a difference, reported beside the mask.
  std::vector<std::uint8_t> regularSample;
};

/// The counts H9 reads, over the pixels whose ray hit the volume.
struct AmbiguityStats {
  std::string scene;
  double dt = 0.0, chordDs = 0.0, differ = 0.0, regularFloor = 0.0;
  std::size_t pixels = 0;          ///< rays that hit the volume
  std::size_t doublePixels = 0;    ///< of those, rays with a double-crossing segment before termination
  std::size_t differPixels = 0;    ///< pixels where the two renders differ
  std::size_t differInDouble = 0;  ///< differing pixels inside the double-crossing mask
  std::size_t doubleSegments = 0, segments = 0;  ///< over every probed ray
  std::size_t regularPixels = 0;      ///< rays with a visible regular sample (AmbiguityMasks::regularSample)
  std::size_t differInRegularOnly = 0;  ///< differing pixels in the regular-sample mask and not the double-crossing one
  /// P(double | differ): the share of the differing pixels that lie in the mask (NaN: none differ).
  double shareInDouble() const;
  /// P(differ | double) / P(differ | not double): how much likelier a difference is in the mask
  /// (+∞ when no pixel outside it differs and some inside do; NaN when a side is empty or nothing differs).
  double lift() const;
};

/// The counts from masks of one image (pure; the masks must have one size).
AmbiguityStats ambiguityFromMasks(const AmbiguityMasks& masks);

/// Renders `scene` (its camera, volume, TF, options) under peak-separable at `dt` and under
/// peak-chord at `dt` with Δs = options.chordDs, and traces every pixel's peak-separable ray to
/// mark the double-crossing segments. kBadInput when the TF is not a sup-of-Gaussians TF with
/// M ≥ 2 (the only separable TF with several channels, §7) or a mode refuses the scene.
Expected<AmbiguityStats> separableAmbiguity(const Scene& scene, const std::string& sceneName, double dt,
                                            const AmbiguityOptions& options = {}, AmbiguityMasks* masks = nullptr);

io::Json ambiguityJson(const AmbiguityStats& s);

}  // namespace peakcast::eval
