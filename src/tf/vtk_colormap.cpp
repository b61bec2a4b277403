#include "tf/vtk_colormap.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

namespace peakcast {

namespace {

// VTK keeps the midpoint away from 0 and 1 "to avoid degenerate math".
constexpr double kMinMidpoint = 0.00001;
// Sharpness above this is a step, below kLinearSharpness a straight line (VTK's thresholds).
constexpr double kStepSharpness = 0.99;
constexpr double kLinearSharpness = 0.01;

/// The reshaped interval parameter and which branch applies, for raw s ∈ [0, 1].
struct Shape {
  enum Kind { kStep, kLinear, kHermite } kind;
  double s;                       ///< after the midpoint (and, for Hermite, sharpness) remap
  double h1, h2, h3, h4;          ///< Hermite basis at s (kHermite only)
  double tangentScale;            ///< 1 − sharpness
};

Shape shapeOf(double s, double midpoint, double sharpness) {
  const double m = std::clamp(midpoint, kMinMidpoint, 1.0 - kMinMidpoint);
  s = s < m ? 0.5 * s / m : 0.5 + 0.5 * (s - m) / (1.0 - m);
  Shape sh{};
  sh.s = s;
  if (sharpness > kStepSharpness) {
    sh.kind = Shape::kStep;
    return sh;
  }
  if (sharpness < kLinearSharpness) {
    sh.kind = Shape::kLinear;
    return sh;
  }
  sh.kind = Shape::kHermite;
  const double p = 1.0 + 10.0 * sharpness;
  if (s < 0.5) s = 0.5 * std::pow(2.0 * s, p);
  else if (s > 0.5) s = 1.0 - 0.5 * std::pow(2.0 * (1.0 - s), p);
  const double ss = s * s, sss = ss * s;
  sh.s = s;
  sh.h1 = 2.0 * sss - 3.0 * ss + 1.0;
  sh.h2 = -2.0 * sss + 3.0 * ss;
  sh.h3 = sss - 2.0 * ss + s;
  sh.h4 = sss - ss;
  sh.tangentScale = 1.0 - sharpness;
  return sh;
}

/// One channel between y1 and y2; the Hermite branch is returned unclamped.
double interpolate(const Shape& sh, double y1, double y2) {
  switch (sh.kind) {
    case Shape::kStep: return sh.s < 0.5 ? y1 : y2;
    case Shape::kLinear: return (1.0 - sh.s) * y1 + sh.s * y2;
    case Shape::kHermite: {
      const double t = sh.tangentScale * (y2 - y1);  // one tangent for both ends
      return sh.h1 * y1 + sh.h2 * y2 + sh.h3 * t + sh.h4 * t;
    }
  }
  return y1;
}

/// Index of the first node with x_i ≥ x (VTK advances while x > x_i).
template <class Node>
std::size_t upperNode(const std::vector<Node>& nodes, double x) {
  return std::size_t(std::lower_bound(nodes.begin(), nodes.end(), x,
                                      [](const Node& n, double v) { return n.x < v; }) -
                     nodes.begin());
}

bool unitInterval(double v) { return v >= 0.0 && v <= 1.0; }

}  // namespace

double vtkPiecewiseValue(const std::vector<PiecewiseNode>& nodes, double x) {
  if (nodes.empty()) return 0.0;
  const std::size_t i = upperNode(nodes, x);
  if (i == nodes.size()) return nodes.back().y;  // beyond the last node (clamping)
  if (i == 0) return nodes.front().y;           // at or before the first node
  const PiecewiseNode& a = nodes[i - 1];
  const PiecewiseNode& b = nodes[i];
  const Shape sh = shapeOf((x - a.x) / (b.x - a.x), a.midpoint, a.sharpness);
  const double v = interpolate(sh, a.y, b.y);
  if (sh.kind != Shape::kHermite) return v;
  return std::clamp(v, std::min(a.y, b.y), std::max(a.y, b.y));
}

glm::dvec3 vtkColorValue(const std::vector<ColorNode>& nodes, double x) {
  if (nodes.empty()) return glm::dvec3(0.0);
  const std::size_t i = upperNode(nodes, x);
  if (i == nodes.size()) return nodes.back().rgb;
  if (i == 0) return nodes.front().rgb;
  const ColorNode& a = nodes[i - 1];
  const ColorNode& b = nodes[i];
  const Shape sh = shapeOf((x - a.x) / (b.x - a.x), a.midpoint, a.sharpness);
  glm::dvec3 c;
  for (int k = 0; k < 3; ++k) {
    c[k] = interpolate(sh, a.rgb[k], b.rgb[k]);
    if (sh.kind == Shape::kHermite) c[k] = std::clamp(c[k], 0.0, 1.0);
  }
  return c;
}

Expected<TextureTf> makeVtkColormapTexture(std::vector<ColorNode> color, std::vector<PiecewiseNode> opacity,
                                           int resolution, TfFilter filter, const std::string& colorWhere,
                                           const std::string& opacityWhere, const std::string& where,
                                           std::optional<PwlEvaluation> evaluation) {
  if (color.empty()) return Status::badInput(colorWhere + ": at least one colour point is needed");
  if (opacity.empty()) return Status::badInput(opacityWhere + ": at least one opacity point is needed");
  if (resolution < 1) {
    std::ostringstream s;
    s << where << ".resolution: = " << resolution << ": must be ≥ 1";
    return Status::badInput(s.str());
  }
  for (std::size_t i = 0; i < color.size(); ++i) {
    const ColorNode& n = color[i];
    std::ostringstream s;
    s << colorWhere << "[" << i << "]: ";
    if (!(std::isfinite(n.x) && std::isfinite(n.rgb.x) && std::isfinite(n.rgb.y) && std::isfinite(n.rgb.z)))
      return Status::badInput(s.str() + "values must be finite");
    if (!(unitInterval(n.rgb.x) && unitInterval(n.rgb.y) && unitInterval(n.rgb.z)))
      return Status::badInput(s.str() + "colour components must lie in [0, 1]");
    if (!(unitInterval(n.midpoint) && unitInterval(n.sharpness)))
      return Status::badInput(s.str() + "midpoint and sharpness must lie in [0, 1]");
  }
  for (std::size_t i = 0; i < opacity.size(); ++i) {
    const PiecewiseNode& n = opacity[i];
    std::ostringstream s;
    s << opacityWhere << "[" << i << "]: ";
    if (!(std::isfinite(n.x) && std::isfinite(n.y))) return Status::badInput(s.str() + "values must be finite");
    if (!unitInterval(n.y)) return Status::badInput(s.str() + "opacity must lie in [0, 1]");
    if (!(unitInterval(n.midpoint) && unitInterval(n.sharpness)))
      return Status::badInput(s.str() + "midpoint and sharpness must lie in [0, 1]");
  }
  // Stable, so that a repeated x keeps its file order (a step, see vtkPiecewiseValue).
  std::stable_sort(color.begin(), color.end(), [](const ColorNode& a, const ColorNode& b) { return a.x < b.x; });
  std::stable_sort(opacity.begin(), opacity.end(),
                   [](const PiecewiseNode& a, const PiecewiseNode& b) { return a.x < b.x; });
  std::vector<double> rgba(std::size_t(resolution) * 4);
  for (int i = 0; i < resolution; ++i) {
    const double u = (i + 0.5) / resolution;
    const glm::dvec3 c = vtkColorValue(color, u);
    rgba[4 * i + 0] = c.x;
    rgba[4 * i + 1] = c.y;
    rgba[4 * i + 2] = c.z;
    rgba[4 * i + 3] = vtkPiecewiseValue(opacity, u);
  }
  Expected<TextureTf> tf =
      makeTextureFromRgba(1, {resolution, 1, 1}, rgba, filter, AlphaMeaning::kOpacity, kDefaultTfMemoryBudget, where);
  if (!tf) return tf;
  // Linear nodes (midpoint ½, sharpness < 0.01, VTK's linear branch) make a C7 TF: its control
  // points are the union of both node lists, two at a step (left value, then right). The double
  // lane then evaluates it at the point (docs/algorithms.md §1.3); only at a step's exact
  // position does it differ from VTK, which takes the left value there.
  auto linear = [](double midpoint, double sharpness) { return midpoint == 0.5 && sharpness < 0.01; };
  const bool isLinear =
      std::all_of(color.begin(), color.end(), [&](const ColorNode& n) { return linear(n.midpoint, n.sharpness); }) &&
      std::all_of(opacity.begin(), opacity.end(), [&](const PiecewiseNode& n) { return linear(n.midpoint, n.sharpness); });
  if (evaluation == PwlEvaluation::kExact && !isLinear)
    return Status::badInput(where + ".evaluation: \"exact\" needs linear nodes (midpoint 0.5, sharpness 0) in both "
                                    "the colour and the opacity points; this preset shapes them (use \"texture\")");
  if (!isLinear) return tf;
  std::vector<double> xs;
  for (const ColorNode& n : color) xs.push_back(n.x);
  for (const PiecewiseNode& n : opacity) xs.push_back(n.x);
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  for (double x : xs) {
    // VTK's value at x is the left one at a step; just above x, the last node at x holds.
    auto lastAt = [x](const auto& nodes) {
      const std::size_t i = upperNode(nodes, std::nextafter(x, std::numeric_limits<double>::infinity()));
      return i > 0 && nodes[i - 1].x == x ? std::optional<std::size_t>(i - 1) : std::nullopt;
    };
    const double xl = vtkPiecewiseValue(opacity, x);
    const glm::dvec3 cl = vtkColorValue(color, x);
    const std::optional<std::size_t> oi = lastAt(opacity), ci = lastAt(color);
    const double xr = oi ? opacity[*oi].y : xl;
    const glm::dvec3 cr = ci ? color[*ci].rgb : cl;
    tf->controlPoints.push_back({x, xl, cl});
    if (xr != xl || cr != cl) tf->controlPoints.push_back({x, xr, cr});
  }
  tf->evaluation = evaluation.value_or(filter == TfFilter::kNearest ? PwlEvaluation::kTexture : PwlEvaluation::kExact);
  return tf;
}

}  // namespace peakcast
