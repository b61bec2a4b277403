#include "peakcast/transfer_function.h"
#include "core/memory_budget.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <type_traits>
#include <variant>

#include "tf/tf_eval.h"

namespace peakcast {

std::uint64_t TextureTf::texelCount() const {
  std::uint64_t n = 1;
  for (int m = 0; m < dims; ++m) n *= std::uint64_t(res[m]);
  return n;
}

int tfDims(const TransferFunction& tf) {
  return std::visit([](const auto& t) { return t.dims; }, tf);
}

namespace {

// W_m and emptiness per TF object; the variant functions below dispatch to these.
int axisResolution(const TextureTf& t, int m) { return t.res[m]; }
int axisResolution(const LobesTf& t, int) { return t.effectiveRes; }
int axisResolution(const SupGaussianTf& t, int) { return t.effectiveRes; }
int axisResolution(const BoxTf& t, int) { return t.effectiveRes; }
int axisResolution(const ProductTf& t, int m) { return productAxisResolution(t, m); }

// Empty only when every lane reads alpha 0: the float texels, the double texels, and C7
// where the double lane evaluates it (a spike between texel centres rasterises to zeros).
bool isEmpty(const TextureTf& t) {
  for (std::size_t i = 3; i < t.texels.size(); i += 4)
    if (t.texels[i] != 0.0f || t.texelDouble(i) != 0.0) return false;
  if (t.exactInDouble())
    return std::all_of(t.controlPoints.begin(), t.controlPoints.end(), [](const ControlPoint& p) { return p.x == 0.0; });
  return true;
}
bool isEmpty(const LobesTf& l) {
  return std::all_of(l.lobes.begin(), l.lobes.end(), [](const GaussianLobe& g) { return g.height == 0.0; });
}
bool isEmpty(const SupGaussianTf& g) { return g.height == 0.0; }
bool isEmpty(const BoxTf& b) {
  return std::all_of(b.boxes.begin(), b.boxes.end(), [](const TfBox& x) { return x.height == 0.0; });
}
// a = Π a_f: empty as soon as one factor is.
bool isEmpty(const ProductTf& p) {
  return std::any_of(p.factors.begin(), p.factors.end(), [](const ProductFactor& f) {
    return std::visit([](const auto& t) { return isEmpty(t); }, f.tf);
  });
}

}  // namespace

glm::dvec3 supGaussianDefaultColor(int axis) {
  if (axis == 0) return {1.0, 0.6, 0.1};
  if (axis == 1) return {0.1, 0.5, 1.0};
  return glm::dvec3(1.0);
}

int productAxisResolution(const ProductTf& tf, int m) {
  const int local = tf.local[m];
  return std::visit([local](const auto& t) { return axisResolution(t, local); }, tf.factors[tf.owner[m]].tf);
}

int tfAxisResolution(const TransferFunction& tf, int m) {
  return std::visit([m](const auto& t) { return axisResolution(t, m); }, tf);
}

bool tfIsEmpty(const TransferFunction& tf) {
  return std::visit([](const auto& t) { return isEmpty(t); }, tf);
}

Expected<ProductTf> makeProductTf(int dims, std::vector<ProductFactor> factors, const std::string& where) {
  if (dims < 1 || dims > kMaxTfDims) {
    std::ostringstream s;
    s << where << ": a product TF has 1 to " << kMaxTfDims << " axes, not " << dims;
    return Status::badInput(s.str());
  }
  if (factors.empty()) return Status::badInput(where + ".factors: at least one factor is needed");
  ProductTf p;
  p.dims = dims;
  p.owner.fill(-1);
  p.local.fill(-1);
  for (std::size_t i = 0; i < factors.size(); ++i) {
    const ProductFactor& f = factors[i];
    std::ostringstream at;
    at << where << ".factors[" << i << "].axes: ";
    if (f.axes.empty()) return Status::badInput(at.str() + "must list at least one axis");
    const int fd = std::visit([](const auto& t) { return t.dims; }, f.tf);
    if (fd != int(f.axes.size())) {
      std::ostringstream s;
      s << at.str() << "lists " << f.axes.size() << " axes but the factor's TF is " << fd << "-D";
      return Status::badInput(s.str());
    }
    for (std::size_t k = 0; k < f.axes.size(); ++k) {
      const int m = f.axes[k];
      if (m < 0 || m >= dims) {
        std::ostringstream s;
        s << at.str() << "axis " << m << " is not an axis of tf_space (0 to " << dims - 1 << ")";
        return Status::badInput(s.str());
      }
      if (p.owner[m] >= 0) {
        std::ostringstream s;
        s << at.str() << "axis " << m << " already belongs to factors[" << p.owner[m]
          << "] (every axis belongs to exactly one factor)";
        return Status::badInput(s.str());
      }
      p.owner[m] = int(i);
      p.local[m] = int(k);
    }
  }
  for (int m = 0; m < dims; ++m) {
    if (p.owner[m] < 0) {
      std::ostringstream s;
      s << where << ".factors: tf_space axis " << m << " belongs to no factor (every axis belongs to exactly one)";
      return Status::badInput(s.str());
    }
  }
  p.factors = std::move(factors);
  return p;
}

namespace {

/// Bytes per texel: RGBA in float32 and in double (TextureTf::texels, texelsD).
constexpr std::uint64_t kTexelBytes = 4 * (sizeof(float) + sizeof(double));

Status checkBudget(int dims, const std::array<int, 3>& res, std::uint64_t budget,
                   const std::string& where) {
  std::uint64_t bytes = kTexelBytes;
  for (int m = 0; m < dims; ++m) {
    if (res[m] < 1) {
      std::ostringstream s;
      s << where << ": resolution[" << m << "] = " << res[m] << ": must be ≥ 1";
      return Status::badInput(s.str());
    }
    if (bytes > budget / std::uint64_t(res[m]) + 1) bytes = budget + 1;
    else bytes *= std::uint64_t(res[m]);
  }
  if (bytes > budget) {
    std::ostringstream s;
    s << where << ": a " << dims << "-D texture of ";
    for (int m = 0; m < dims; ++m) s << (m ? "×" : "") << res[m];
    s << " RGBA texels (float and double, " << kTexelBytes << " bytes each) exceeds the TF memory budget of " << (budget >> 20)
      << " MiB (docs/algorithms.md §14.2); use an analytic TF or a smaller resolution";
    return Status::badInput(s.str());
  }
  // The process-wide budget (--max-memory) may be smaller than the TF's own.
  std::ostringstream s;
  s << where << ": a " << dims << "-D TF texture of ";
  for (int m = 0; m < dims; ++m) s << (m ? "×" : "") << res[m];
  s << " RGBA texels (float and double)";
  return memory::check(bytes, s.str());
}

}  // namespace

void evalPiecewiseLinear(const std::vector<ControlPoint>& points, double u, double& x, glm::dvec3& color) {
  // j: the last point with u_j ≤ u (so a repeated u resolves to its later point).
  const std::size_t ub = std::size_t(
      std::upper_bound(points.begin(), points.end(), u, [](double v, const ControlPoint& p) { return v < p.u; }) -
      points.begin());
  if (ub == 0) {  // before the first point: constant
    x = points.front().x;
    color = points.front().color;
  } else if (ub == points.size()) {  // at or beyond the last point: constant
    x = points.back().x;
    color = points.back().color;
  } else {
    const ControlPoint& a = points[ub - 1];
    const ControlPoint& b = points[ub];
    const double w = (u - a.u) / (b.u - a.u);
    x = a.x + w * (b.x - a.x);
    color = a.color + w * (b.color - a.color);
  }
}

double piecewiseLinearMax(const std::vector<ControlPoint>& points, double lo, double hi) {
  double x0, x1;
  glm::dvec3 c;
  evalPiecewiseLinear(points, lo, x0, c);
  evalPiecewiseLinear(points, hi, x1, c);
  double best = std::max(x0, x1);
  // x is linear between points, so its maximum over [lo, hi] is at an end or a point inside.
  auto it = std::upper_bound(points.begin(), points.end(), lo, [](double v, const ControlPoint& p) { return v < p.u; });
  for (; it != points.end() && it->u < hi; ++it) best = std::max(best, it->x);
  return best;
}

Expected<TextureTf> makePiecewiseLinearTexture(std::vector<ControlPoint> points, int resolution,
                                               TfFilter filter, AlphaMeaning alpha,
                                               const std::string& where, std::optional<PwlEvaluation> evaluation) {
  if (points.empty()) return Status::badInput(where + ".points: at least one control point is needed");
  if (Status s = checkBudget(1, {resolution, 1, 1}, kDefaultTfMemoryBudget, where + ".resolution"); !s)
    return s;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const ControlPoint& p = points[i];
    const bool finite = std::isfinite(p.u) && std::isfinite(p.x) && std::isfinite(p.color.x) &&
                        std::isfinite(p.color.y) && std::isfinite(p.color.z);
    std::ostringstream s;
    s << where << ".points[" << i << "]: ";
    if (!finite) return Status::badInput(s.str() + "values must be finite");
    if (p.u < 0.0 || p.u > 1.0) return Status::badInput(s.str() + "u must lie in [0, 1]");
    if (p.x < 0.0 || (alpha == AlphaMeaning::kOpacity && p.x > 1.0))
      return Status::badInput(s.str() + (alpha == AlphaMeaning::kOpacity
                                             ? "opacity must lie in [0, 1]"
                                             : "extinction must be ≥ 0"));
  }
  // C7: stable sort by u; at a repeated u the later point wins (a step).
  std::stable_sort(points.begin(), points.end(),
                   [](const ControlPoint& a, const ControlPoint& b) { return a.u < b.u; });
  TextureTf tf;
  tf.dims = 1;
  tf.res = {resolution, 1, 1};
  tf.filter = filter;
  tf.alpha = alpha;
  tf.controlPoints = points;
  tf.evaluation = evaluation.value_or(filter == TfFilter::kNearest ? PwlEvaluation::kTexture : PwlEvaluation::kExact);
  tf.texels.resize(std::size_t(resolution) * 4);
  tf.texelsD.resize(std::size_t(resolution) * 4);
  for (int i = 0; i < resolution; ++i) {
    double x;
    glm::dvec3 c;
    evalPiecewiseLinear(points, (i + 0.5) / resolution, x, c);
    const double premul[4] = {x * c.x, x * c.y, x * c.z, x};
    for (int k = 0; k < 4; ++k) {
      tf.texelsD[4 * std::size_t(i) + k] = premul[k];
      tf.texels[4 * std::size_t(i) + k] = float(premul[k]);
    }
  }
  return tf;
}

namespace {

/// The 1-D raster's alpha at u in double, through the texture's filter.
double rasterAlpha(const TextureTf& tf, double u) {
  double acc[4];
  textureLookup(tf, &u, acc);
  return acc[3];
}

}  // namespace

double piecewiseLinearRasterError(const TextureTf& tf) {
  if (tf.controlPoints.empty() || tf.dims != 1) return 0.0;
  const std::vector<ControlPoint>& pts = tf.controlPoints;
  const int W = tf.res[0];
  double worst = 0.0;
  auto exact = [&](double u) {
    double x;
    glm::dvec3 c;
    evalPiecewiseLinear(pts, u, x, c);
    return x;
  };
  auto against = [&](double xExact, double xRaster) { worst = std::max(worst, std::abs(xExact - xRaster)); };
  // The control points (and the left side of a step: the earlier point's x at the same u).
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const double r = rasterAlpha(tf, pts[k].u);
    against(exact(pts[k].u), r);
    against(pts[k].x, r);  // the value reached from the left (C7 is continuous except at steps)
  }
  against(exact(0.0), rasterAlpha(tf, 0.0));
  against(exact(1.0), rasterAlpha(tf, 1.0));
  for (int i = 0; i < W; ++i) {
    const double xi = tf.texelDouble(4 * std::size_t(i) + 3);
    if (tf.filter == TfFilter::kLinear) {
      const double c = (i + 0.5) / W;
      against(exact(c), rasterAlpha(tf, c));
    } else {  // texel i is constant over [i/W, (i+1)/W): both ends against it
      against(exact(double(i) / W), xi);
      against(exact(double(i + 1) / W), xi);
    }
  }
  return worst;
}

Expected<TextureTf> rasterizeLobes(const LobesTf& lobes, int resolution, TfFilter filter,
                                   std::uint64_t budgetBytes, const std::string& where) {
  if (lobes.dims < 1 || lobes.dims > 3)
    return Status::badInput(where + ": only 1-D to 3-D lobes can be rasterised into a texture");
  const std::array<int, 3> res{resolution, lobes.dims > 1 ? resolution : 1,
                               lobes.dims > 2 ? resolution : 1};
  if (Status s = checkBudget(lobes.dims, res, budgetBytes, where + ".resolution"); !s) return s;
  TextureTf tf;
  tf.dims = lobes.dims;
  tf.res = res;
  tf.filter = filter;
  tf.alpha = lobes.alpha;
  tf.texels.resize(tf.texelCount() * 4);
  tf.texelsD.resize(tf.texelCount() * 4);
  std::size_t idx = 0;
  for (int k = 0; k < res[2]; ++k)
    for (int j = 0; j < res[1]; ++j)
      for (int i = 0; i < res[0]; ++i, ++idx) {
        const double u[3] = {(i + 0.5) / res[0], (j + 0.5) / res[1], (k + 0.5) / res[2]};
        const TfSample<double> s = evalTf(lobes, u);
        // Store the alpha x itself (not κ): x = κ for extinction, x = 1 − e^{−κ} for opacity.
        const double x = lobes.alpha == AlphaMeaning::kExtinction ? s.kappa : -std::expm1(-s.kappa);
        const double premul[4] = {x * s.color.x, x * s.color.y, x * s.color.z, x};
        for (int k = 0; k < 4; ++k) {
          tf.texelsD[4 * idx + k] = premul[k];
          tf.texels[4 * idx + k] = float(premul[k]);
        }
      }
  return tf;
}

Expected<TextureTf> makeTextureFromRgba(int dims, std::array<int, 3> res,
                                        const std::vector<double>& rgba, TfFilter filter,
                                        AlphaMeaning alpha, std::uint64_t budgetBytes,
                                        const std::string& where) {
  if (dims < 1 || dims > 3) return Status::badInput(where + ": textures have 1 to 3 dimensions");
  for (int m = dims; m < 3; ++m) res[m] = 1;
  if (Status s = checkBudget(dims, res, budgetBytes, where); !s) return s;
  TextureTf tf;
  tf.dims = dims;
  tf.res = res;
  tf.filter = filter;
  tf.alpha = alpha;
  if (rgba.size() != tf.texelCount() * 4) {
    std::ostringstream s;
    s << where << ": expected " << tf.texelCount() * 4 << " values (RGBA per texel), got " << rgba.size();
    return Status::badInput(s.str());
  }
  tf.texels.resize(rgba.size());
  tf.texelsD.resize(rgba.size());
  for (std::size_t i = 0; i < tf.texelCount(); ++i) {
    const double* t = &rgba[4 * i];
    for (int c = 0; c < 4; ++c) {
      if (!std::isfinite(t[c]) || !std::isfinite(float(t[c]))) {
        std::ostringstream s;
        s << where << ": texel " << i << " has a non-finite value (§14.3)";
        return Status::badInput(s.str());
      }
    }
    if (t[3] < 0.0 || (alpha == AlphaMeaning::kOpacity && t[3] > 1.0)) {
      std::ostringstream s;
      s << where << ": texel " << i << " alpha " << t[3] << " is outside "
        << (alpha == AlphaMeaning::kOpacity ? "[0, 1] (opacity)" : "[0, ∞) (extinction)");
      return Status::badInput(s.str());
    }
    // Float texels as float32 arithmetic gives them; double texels premultiplied in double.
    const float af = float(t[3]);
    for (int c = 0; c < 3; ++c) {
      tf.texels[4 * i + c] = float(t[c]) * af;
      tf.texelsD[4 * i + c] = t[c] * t[3];
    }
    tf.texels[4 * i + 3] = af;
    tf.texelsD[4 * i + 3] = t[3];
  }
  return tf;
}

Expected<TextureTf> makeTextureFromRgba(int dims, std::array<int, 3> res, const std::vector<float>& rgba,
                                        TfFilter filter, AlphaMeaning alpha, std::uint64_t budgetBytes,
                                        const std::string& where) {
  return makeTextureFromRgba(dims, res, std::vector<double>(rgba.begin(), rgba.end()), filter, alpha, budgetBytes,
                             where);
}

TfValue evalTf(const TransferFunction& tf, const double* u) {
  const TfSample<double> s = std::visit([u](const auto& t) { return evalTf<double>(t, u); }, tf);
  return TfValue{s.kappa, glm::dvec3(s.color.x, s.color.y, s.color.z)};
}

}  // namespace peakcast
