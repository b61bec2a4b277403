// peakcast — `peak-dda`: scanline peak finding over the TF texture, Bresenham, one texel per step
// (docs/algorithms.md §10; the shared scan is in peak_scanline.h).
#pragma once

#include <algorithm>
#include <cstdint>
#include <string_view>

#include "integrators/peak_scanline.h"

namespace peakcast {

/// The texels a step visits (PeakScanline's variant).
struct DdaScan {
  static constexpr std::string_view kName = "peak-dda";
  static constexpr std::string_view kGlsl = "peak_dda.glsl";
  static constexpr TfFootprint kFootprint = TfFootprint::kNearest;
  static void offsets(std::int64_t j, std::int64_t a, std::int64_t N, std::int64_t& lo, std::int64_t& hi) {
    lo = hi = scan_detail::floorDiv(2 * j * a + N, 2 * N);  // ⌊(2j|Δ| + N)/(2N)⌋
  }
};

struct PeakDda : PeakScanline<DdaScan> {};

}  // namespace peakcast
