// peakcast — `peak-dda`: scanline peak finding over the TF texture, Bresenham, one texel per step
// (docs/algorithms.md §10; the shared scan is in peak_scanline.h).
#pragma once

#include "integrators/peak_scanline.h"

namespace peakcast {

struct PeakDda : PeakScanline<ScanVariant::kDda> {};

}  // namespace peakcast
