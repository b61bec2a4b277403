// peakcast — `peak-wu`: scanline peak finding over the TF texture, Wu, the texels straddling the ideal line
// (docs/algorithms.md §10; the shared scan is in peak_scanline.h).
#pragma once

#include "integrators/peak_scanline.h"

namespace peakcast {

struct PeakWu : PeakScanline<ScanVariant::kWu> {};

}  // namespace peakcast
