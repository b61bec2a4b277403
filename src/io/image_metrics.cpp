// Per-channel image statistics with OpenImageIO: computePixelStats already counts NaN/Inf and
// sums in batches (so a large image's mean does not lose its small values), and it is what
// `oiiotool --stats` prints, so a user can check the numbers by hand. Its float reads are no
// loss for a report of an EXR's range (the values are float).
#include "io/image_metrics.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <vector>

namespace peakcast::io {

Expected<std::array<ChannelStats, 4>> rgbaStats(const Film& film) {
  std::array<ChannelStats, 4> out{};
  if (film.pixelCount() == 0) return out;
  std::vector<float> pixels(film.rgba.begin(), film.rgba.end());
  const OIIO::ImageSpec spec(film.width, film.height, 4, OIIO::TypeDesc::FLOAT);
  const OIIO::ImageBuf buf(spec, pixels.data());
  const OIIO::ImageBufAlgo::PixelStats s = OIIO::ImageBufAlgo::computePixelStats(buf);
  if (s.min.size() != 4) return Status::failure("image statistics: " + buf.geterror());
  for (int c = 0; c < 4; ++c)
    out[c] = ChannelStats{s.min[c],      s.max[c],      s.avg[c],     s.stddev[c],
                          s.finitecount[c], s.nancount[c], s.infcount[c]};
  return out;
}

}  // namespace peakcast::io
