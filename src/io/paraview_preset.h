// peakcast — ParaView colour-map preset files (the JSON that ParaView's "Save preset" writes:
// an array of presets, or one preset object, each with "Name", "ColorSpace", "RGBPoints"
// [x, r, g, b, ...] and optionally opacity "Points" [x, y, midpoint, sharpness, ...]).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tf/vtk_colormap.h"

namespace peakcast::io {

struct ParaViewPreset {
  std::string name;                    ///< "Name" ("" when the preset has none)
  std::vector<ColorNode> color;        ///< from "RGBPoints", in data coordinates, file order
  std::vector<PiecewiseNode> opacity;  ///< from "Points"; empty when the preset has none
};

/// Reads `path` and returns the preset called `name`, or the only preset when `name` is not
/// given (several presets without `name` is an error that lists their names). Only the RGB
/// colour space is implemented: "ColorSpace" "Lab", "HSV", "Diverging", "Step", ... are
/// refused; a preset without "ColorSpace" is interpolated in RGB. Throws InputError whose
/// message starts with `where` and names the preset field at fault.
ParaViewPreset readParaViewPreset(const std::string& path, const std::optional<std::string>& name,
                                  const std::string& where);

}  // namespace peakcast::io
