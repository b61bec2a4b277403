// peakcast GPU bundle (gpu/device/README.md) — images as Portable Float Maps, the one float
// image format simple enough to carry without OpenImageIO: "PF" (RGB) or "Pf" (one channel),
// width and height, a scale whose sign is the byte order (negative: little-endian), then
// 32-bit floats row by row from the bottom row up. A film is two files: STEM.pfm (RGB,
// composited over the background, as the EXR's R G B) and STEM.alpha.pfm (A = 1 − T), so
// tev, OpenImageIO and ImageMagick read both.
#pragma once

#include <string>
#include <vector>

#include "peakcast/image.h"
#include "peakcast/status.h"

namespace peakcast::bundle {

/// A float image: `channels` (1 or 3) values per pixel, channel fastest, row 0 at the top.
struct PfmImage {
  int width = 0, height = 0, channels = 3;
  std::vector<float> pixels;
};

/// Writes `image` little-endian (scale −1). Failure (kFailure) names the path.
Status writePfm(const std::string& path, const PfmImage& image);

/// Reads a PFM of either byte order. A missing file, a bad header (not PF/Pf, sizes that are
/// not positive integers below 2^16, a zero or non-finite scale) or a short payload is
/// Status::badInput naming the path.
Expected<PfmImage> readPfm(const std::string& path);

/// STEM.pfm and STEM.alpha.pfm of a film's RGBA, each value rounded to float once.
Status writeFilmPfm(const Film& film, const std::string& stem);

/// The film of STEM.pfm and STEM.alpha.pfm (both present, same size); depth +∞ and samples 0,
/// which PFM does not carry.
Expected<Film> readFilmPfm(const std::string& stem);

}  // namespace peakcast::bundle
