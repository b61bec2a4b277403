// peakcast — `peak-slab`: scanline peak finding over the TF texture, every texel the step's slab of the ideal line covers
// (docs/algorithms.md §10; the shared scan is in peak_scanline.h).
#pragma once

#include <algorithm>
#include <cstdint>
#include <string_view>

#include "integrators/peak_scanline.h"

namespace peakcast {

/// The texels a step visits (PeakScanline's variant).
struct SlabScan {
  static constexpr std::string_view kName = "peak-slab";
  static constexpr std::string_view kGlsl = "peak_slab.glsl";
  static constexpr TfFootprint kFootprint = TfFootprint::kNearest;
  static void offsets(std::int64_t j, std::int64_t a, std::int64_t N, std::int64_t& lo, std::int64_t& hi) {
    // ⌊(|Δ|(2j−1) + N)/(2N)⌋ (0 at j = 0) to ⌈(|Δ|(2j+1) − N)/(2N)⌉
    lo = j == 0 ? 0 : scan_detail::floorDiv(a * (2 * j - 1) + N, 2 * N);
    hi = std::max(lo, scan_detail::ceilDiv(a * (2 * j + 1) - N, 2 * N));
  }
};

struct PeakSlab : PeakScanline<SlabScan> {};

}  // namespace peakcast
