// peakcast — the peaks of a 1-D TF and their detection on a segment, for `peak1d`
// (docs/algorithms.md §6.1, §6.2, C5, C7): the sorted peak list (exact, binary-search detection) and
// the Knoll-faithful W_p × W_p table over the endpoint bins, whose candidates are verified by
// the exact half-open rule, so table results ⊆ exact results (I23).
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "peakcast/render_options.h"
#include "peakcast/status.h"
#include "peakcast/transfer_function.h"

namespace peakcast {

inline constexpr int kMaxPeaksPerSegment = 4;

/// One peak isovalue v. A TF peak is classified where it is composited (its a(v), c(v) are the
/// TF's own values there); a Dirac carries (a_iso, c_iso) and has no regular extinction.
struct Peak {
  double value = 0.0;
  bool dirac = false;
  double alpha = 0.0;    ///< a(v) (TF peaks: as found at build time) or a_iso
  glm::dvec3 color{0.0};  ///< Diracs only
};

/// The peaks of a 1-D TF (§6.1), unsorted, in [0, 1]:
///  * piecewise-linear textures (control points kept): C7 — maximal runs of consecutive points
///    with equal x, strictly above both neighbouring points (so runs at either end never
///    count), at the run's centre (u_first + u_last)/2;
///  * other textures: §6.1's texel rule — maximal runs [p, q] of equal stored alpha with
///    a_{p−1} < a_p, a_{q+1} < a_q (out-of-range neighbours equal the edge texel), at
///    v = (p + q + 1)/(2W);
///  * Gaussian lobes: each lobe mean μ ∈ [0, 1] with h > 0; sup-of-Gaussians: μ_0 ∈ [0, 1];
///  * box and product TFs: rejected (kBadInput naming `where`): boxes are plateaus, not peaks
///    (give Diracs and set render.peak1d.tf_peaks false to render them with peak1d).
Expected<std::vector<Peak>> findTfPeaks(const TransferFunction& tf, const std::string& where);

/// The peak list of a scene (TF peaks with a(v) ≥ a_min, plus Diracs), sorted by value
/// (stable: TF peaks before Diracs of equal value).
struct PeakTable {
  std::vector<Peak> peaks;
  int maxPeaks = 1;
  /// Table detection: W_p × W_p entries of up to maxPeaks peak indices (−1: none), entry (i, j)
  /// at (i·W_p + j)·maxPeaks; empty for exact detection.
  int resolution = 0;
  std::vector<std::int32_t> entries;
};

/// Builds the table for `opts` (exact detection: the sorted list only). Errors name `where`.
Expected<PeakTable> buildPeakTable(const TransferFunction& tf, const Peak1dOptions& opts,
                                   const std::string& where);

/// §6.2 exact rule for one candidate v (in lane precision): ascending s_f < s_b: s_f ≤ v < s_b;
/// descending: s_b < v ≤ s_f; equal: never; the ray's last segment also accepts v = s_b.
template <class L>
inline bool peakOnSegment(L v, L sf, L sb, bool isLast) {
  if (sf < sb) return (sf <= v && v < sb) || (isLast && v == sb);
  if (sf > sb) return (sb < v && v <= sf) || (isLast && v == sb);
  return false;
}

/// Exact detection: the first ≤ maxPeaks peaks on the segment in ray order, as indices into
/// t.peaks; returns their count.
template <class L>
int detectPeaksExact(const PeakTable& t, L sf, L sb, bool isLast, int* out) {
  const auto& p = t.peaks;
  const int n = int(p.size());
  int count = 0;
  if (sf < sb) {
    int i = int(std::lower_bound(p.begin(), p.end(), sf, [](const Peak& a, L s) { return L(a.value) < s; }) - p.begin());
    for (; i < n && count < t.maxPeaks; ++i) {
      if (!peakOnSegment(L(p[i].value), sf, sb, isLast)) break;
      out[count++] = i;
    }
  } else if (sf > sb) {
    // Last index with v ≤ s_f, walking down.
    int i = int(std::upper_bound(p.begin(), p.end(), sf, [](L s, const Peak& a) { return s < L(a.value); }) - p.begin()) - 1;
    for (; i >= 0 && count < t.maxPeaks; --i) {
      if (!peakOnSegment(L(p[i].value), sf, sb, isLast)) break;
      out[count++] = i;
    }
  }
  return count;
}

/// Table bin β(s) = min(⌊s W_p⌋, W_p − 1), clamped at 0.
inline int peakBin(double s, int W) {
  const double g = s * W;
  if (!(g > 0.0)) return 0;
  return g >= double(W - 1) ? W - 1 : int(g);
}

/// Table detection (§6.2): the entry of (β(s_f), β(s_b)), each candidate verified by the exact
/// rule; returns the count of those kept, in ray order.
template <class L>
int detectPeaksTable(const PeakTable& t, L sf, L sb, bool isLast, int* out) {
  const int W = t.resolution;
  const int i = peakBin(double(sf), W), j = peakBin(double(sb), W);
  const std::int32_t* e = &t.entries[(std::size_t(i) * W + std::size_t(j)) * t.maxPeaks];
  int count = 0;
  for (int k = 0; k < t.maxPeaks && e[k] >= 0; ++k)
    if (peakOnSegment(L(t.peaks[e[k]].value), sf, sb, isLast)) out[count++] = e[k];
  // A diagonal entry is stored ascending (§6.2); a descending segment inside one bin
  // composites its peaks in ray order, so reverse them.
  if (i == j && sf > sb) std::reverse(out, out + count);
  return count;
}

}  // namespace peakcast
