// peakcast — `peak-slab`: scanline peak finding over the TF texture, slab, every texel the step's column covers
// (docs/algorithms.md §10; the shared scan is in peak_scanline.h).
#pragma once

#include "integrators/peak_scanline.h"

namespace peakcast {

struct PeakSlab : PeakScanline<ScanVariant::kSlab> {};

}  // namespace peakcast
