// peakcast — labelled mosaics of a sweep's images, as in the paper's Figs. 5, 7, 8 and 9:
// the ground truth first, then every configuration of a scene, each with its mode, Δt, Δs and
// time written under it (OpenImageIO draws the text).
#pragma once

#include <string>
#include <vector>

#include "peakcast/status.h"

namespace peakcast::eval {

struct MosaicTile {
  std::string image;  ///< a PNG (8-bit sRGB preview or heat map)
  std::string label;  ///< one or two lines under the tile
};

/// Writes `tiles` as a grid of at most `columns` per row into `path` (PNG, atomically). Every
/// tile must have the same size. Fails (without writing) if an image cannot be read or the
/// label font (DejaVu Sans, Debian fonts-dejavu-core) cannot be found.
Status writeMosaic(const std::vector<MosaicTile>& tiles, int columns, const std::string& path);

}  // namespace peakcast::eval
