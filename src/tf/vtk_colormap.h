// peakcast — 1-D colour maps with VTK's interpolation rules, for ParaView colour-map presets
// ("RGBPoints" + opacity "Points"). Behaviour follows VTK's vtkPiecewiseFunction::GetTable
// (Common/DataModel/vtkPiecewiseFunction.cxx) and vtkColorTransferFunction::GetTable
// (Rendering/Core/vtkColorTransferFunction.cxx), re-implemented here (no VTK dependency in
// peakcast_core).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "peakcast/status.h"
#include "peakcast/transfer_function.h"

namespace peakcast {

/// A vtkPiecewiseFunction node: value y at x; midpoint and sharpness (both in [0, 1]) shape
/// the interval from this node to the next.
struct PiecewiseNode {
  double x = 0.0, y = 0.0, midpoint = 0.5, sharpness = 0.0;
};
/// A vtkColorTransferFunction node (RGB colour space).
struct ColorNode {
  double x = 0.0;
  glm::dvec3 rgb{0.0};
  double midpoint = 0.5, sharpness = 0.0;
};

/// vtkPiecewiseFunction's value at x with clamping on, for nodes sorted by x (stable; a
/// repeated x is a step: at and below it the earlier node's value, above it the later's).
/// Between nodes i and i+1, with s = (x − x_i)/(x_{i+1} − x_i), midpoint m ∈ [1e-5, 1 − 1e-5]
/// and sharpness σ of node i: s ← s/(2m) below m, ½ + ½(s − m)/(1 − m) above; σ > 0.99 is a
/// step at s = ½, σ < 0.01 linear, otherwise s is compressed (s ← ½(2s)^{1+10σ} below ½,
/// mirrored above) and a cubic Hermite with both tangents (1 − σ)(y_{i+1} − y_i) is evaluated
/// and clamped to [min(y), max(y)].
double vtkPiecewiseValue(const std::vector<PiecewiseNode>& nodes, double x);

/// vtkColorTransferFunction's RGB-space value at x (clamping on): the same curve per channel,
/// the Hermite branch clamped to [0, 1].
glm::dvec3 vtkColorValue(const std::vector<ColorNode>& nodes, double x);

/// Rasterises colour and opacity nodes (both already in u ∈ [0, 1] coordinates) into a 1-D
/// `opacity`-meaning TextureTf of W texels, sampled at the texel centres (i + ½)/W. Checks
/// that every value is finite, colours and opacities lie in [0, 1], midpoint and sharpness in
/// [0, 1]; errors name `colorWhere` / `opacityWhere` (entry index appended).
/// Where every node is linear (midpoint ½, sharpness < 0.01) the colour map is piecewise
/// linear: the texture also carries C7 control points (the union of both node lists) and the
/// double lane evaluates it exactly unless `evaluation` is `texture` (default as for a
/// piecewise-linear TF: exact for a linear filter); `exact` on shaped nodes is refused.
Expected<TextureTf> makeVtkColormapTexture(std::vector<ColorNode> color, std::vector<PiecewiseNode> opacity,
                                           int resolution, TfFilter filter, const std::string& colorWhere,
                                           const std::string& opacityWhere, const std::string& where,
                                           std::optional<PwlEvaluation> evaluation = std::nullopt);

}  // namespace peakcast
