// peakcast — `peak-wu`: scanline peak finding over the TF texture, Wu, both texels straddling the ideal line per step
// (docs/algorithms.md §10; the shared scan is in peak_scanline.h).
#pragma once

#include <algorithm>
#include <cstdint>
#include <string_view>

#include "integrators/peak_scanline.h"

namespace peakcast {

/// The texels a step visits (PeakScanline's variant).
struct WuScan {
  static constexpr std::string_view kName = "peak-wu";
  static constexpr std::string_view kGlsl = "peak_wu.glsl";
  static constexpr TfFootprint kFootprint = TfFootprint::kNearestWidened;
  static void offsets(std::int64_t j, std::int64_t a, std::int64_t N, std::int64_t& lo, std::int64_t& hi) {
    lo = scan_detail::floorDiv(j * a, N);  // ⌊j|Δ|/N⌋, and the next texel when there is a remainder
    hi = (j * a) % N != 0 ? lo + 1 : lo;
  }
};

struct PeakWu : PeakScanline<WuScan> {};

}  // namespace peakcast
