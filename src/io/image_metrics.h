// peakcast — image statistics through OpenImageIO (ImageBufAlgo::computePixelStats), for the
// `compare` command's report of each input. The comparison metrics themselves are computed by
// hand in peakcast_core (include/peakcast/metrics.h; src/render/metrics.cpp says why).
#pragma once

#include <array>
#include <cstddef>

#include "peakcast/image.h"
#include "peakcast/status.h"

namespace peakcast::io {

/// Statistics of one channel over all pixels. min, max, mean and stddev are over the finite
/// values only (0 when there are none), in float precision (OIIO's iterators read float; an
/// EXR's values are float anyway); stddev is the population standard deviation.
struct ChannelStats {
  double min = 0.0, max = 0.0, mean = 0.0, stddev = 0.0;
  std::size_t finite = 0, nan = 0, inf = 0;
};

/// R, G, B, A statistics of `film` (precondition: 4 RGBA values per pixel). An empty film
/// gives all zeros; an OIIO failure is Status::failure.
Expected<std::array<ChannelStats, 4>> rgbaStats(const Film& film);

}  // namespace peakcast::io
