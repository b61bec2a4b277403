// peakcast — TF space and transfer functions (docs/algorithms.md §1.2, §1.3, C7, C8).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <glm/vec3.hpp>

#include "peakcast/enum_names.h"
#include "peakcast/status.h"

namespace peakcast {

inline constexpr int kMaxTfDims = 4;

/// What a TF-space axis measures (§11.3).
enum class TfAxisKind {
  kChannel,                   ///< the channel's value f
  kGradientMagnitude,         ///< ĝ of the base channel, from g = ‖∇f̂‖ on the fly
  kInverseGradientMagnitude,  ///< u = 1 − ĝ (the paper's "inverse gradient magnitude")
};
/// "channel", "gradient-magnitude", "inverse-gradient-magnitude" (as recorded in outputs).
inline const char* tfAxisKindName(TfAxisKind k) {
  switch (k) {
    case TfAxisKind::kChannel: return "channel";
    case TfAxisKind::kGradientMagnitude: return "gradient-magnitude";
    case TfAxisKind::kInverseGradientMagnitude: return "inverse-gradient-magnitude";
  }
  return "?";
}

/// One TF-space axis: a quantity q mapped to [0,1] by clamp((q − lo)/(hi − lo), 0, 1) after
/// interpolation; lo = hi maps to 0 (§1.2 [S]). For a channel axis q is the channel's value
/// f. For a derived axis (§11.3) q is g = ‖∇f̂‖ of the base channel `channel` (central
/// differences of §11.2, in normalised value per voxel, f̂ = (f − baseLo)/(baseHi − baseLo)),
/// evaluated at each point on the fly; the default range [0, gNorm] gives ĝ = min(1, g/gNorm),
/// and an inverse axis then takes u = 1 − ĝ.
struct TfAxis {
  std::string channel;    ///< the channel, or the base channel of a derived axis
  int channelIndex = -1;  ///< resolved index into Volume::channels
  TfAxisKind kind = TfAxisKind::kChannel;
  double lo = 0.0, hi = 1.0;  ///< range of q (channel value, or g for a derived axis)
  bool rangeFromData = true;  ///< range defaulted to the channel's finite min/max, or [0, gNorm]
  double baseLo = 0.0, baseHi = 1.0;  ///< derived only: the range that normalises f to f̂
  double gNorm = 0.0;  ///< derived only: max node-centred gradient magnitude of f̂ (§11.3)

  bool derived() const { return kind != TfAxisKind::kChannel; }
  /// The range that normalises the channel's value: [lo, hi] of a channel axis, the base range
  /// of a derived one (what gradients of this axis's channel are scaled by, §11.2).
  double valueLo() const { return derived() ? baseLo : lo; }
  double valueHi() const { return derived() ? baseHi : hi; }
};

struct TfSpace {
  std::vector<TfAxis> axes;
  int dims() const { return int(axes.size()); }
};

/// Meaning of the stored alpha value x (§1.3 [S]).
enum class AlphaMeaning {
  kOpacity,     ///< a = x, τ = −ln(1 − x)/dt_ref (texture default)
  kExtinction,  ///< τ = x/dt_ref, a = 1 − e^{−x} (analytic default)
};
inline constexpr EnumName<AlphaMeaning> kAlphaMeaningNames[] = {{AlphaMeaning::kOpacity, "opacity"},
                                                              {AlphaMeaning::kExtinction, "extinction"}};
constexpr std::span<const EnumName<AlphaMeaning>> enumNames(AlphaMeaning) { return kAlphaMeaningNames; }
enum class TfFilter { kNearest, kLinear };
inline constexpr EnumName<TfFilter> kTfFilterNames[] = {{TfFilter::kNearest, "nearest"}, {TfFilter::kLinear, "linear"}};
constexpr std::span<const EnumName<TfFilter>> enumNames(TfFilter) { return kTfFilterNames; }

inline const char* alphaMeaningName(AlphaMeaning a) { return enumName(a).data(); }
inline const char* tfFilterName(TfFilter f) { return enumName(f).data(); }

/// How the double lane evaluates a piecewise-linear TF (docs/algorithms.md §1.3, C7) [S].
enum class PwlEvaluation {
  kExact,    ///< C7 at the point itself: x and colour interpolated between control points
  kTexture,  ///< the W-texel raster through the texture's filter, as the float lanes do
};
inline constexpr EnumName<PwlEvaluation> kPwlEvaluationNames[] = {{PwlEvaluation::kExact, "exact"},
                                                                  {PwlEvaluation::kTexture, "texture"}};
constexpr std::span<const EnumName<PwlEvaluation>> enumNames(PwlEvaluation) { return kPwlEvaluationNames; }
inline const char* pwlEvaluationName(PwlEvaluation e) { return enumName(e).data(); }

/// A control point (u, x, rgb) of a piecewise-linear 1D TF (C7).
struct ControlPoint {
  double u = 0.0, x = 0.0;
  glm::dvec3 color{0.0};
};

/// C7 at u: with j the last point whose u_j ≤ u, x and the non-premultiplied colour
/// interpolated linearly between points j and j + 1; constant before the first and from the
/// last point on (so at a repeated u the later point wins). `points` sorted stably by u.
void evalPiecewiseLinear(const std::vector<ControlPoint>& points, double u, double& x, glm::dvec3& color);
/// The largest x of C7 over [lo, hi]: the ends and the control points strictly inside.
double piecewiseLinearMax(const std::vector<ControlPoint>& points, double lo, double hi);

/// An M-D texture (M ≤ 3) of res[0]×…×res[M−1] texels, axis 0 fastest. Texel i of an axis
/// covers [i/W, (i+1)/W) (§1.3). Texels are stored premultiplied (x·r, x·g, x·b, x) so that
/// multilinear lookup interpolates premultiplied values, as §1.3 requires.
///
/// Two stores of the same texels: `texels` in float32 (the float and packet lanes, GLSL) and
/// `texelsD` premultiplied in double (the double lane: a texture given in double is not
/// rounded to float on the reference path). A texture assembled from float texels alone leaves
/// `texelsD` empty, and the double lane then reads the float texels, exactly.
struct TextureTf {
  int dims = 1;
  std::array<int, 3> res{1, 1, 1};
  std::vector<float> texels;    ///< 4 floats per texel
  std::vector<double> texelsD;  ///< 4 doubles per texel, or empty (then `texels` is the texture)
  TfFilter filter = TfFilter::kLinear;
  AlphaMeaning alpha = AlphaMeaning::kOpacity;
  /// The C7 control points a piecewise-linear texture was rasterised from, sorted stably by u
  /// (empty for other textures); `peak1d` finds C7 peaks on them (docs/algorithms.md §6.1).
  std::vector<ControlPoint> controlPoints;
  /// With control points: how the double lane evaluates the TF (scene default `exact` for a
  /// linear filter, `texture` for `nearest`, which asks for the piecewise-constant raster).
  PwlEvaluation evaluation = PwlEvaluation::kTexture;
  std::uint64_t texelCount() const;
  /// True when the double lane evaluates C7 at the point instead of the raster.
  bool exactInDouble() const { return evaluation == PwlEvaluation::kExact && !controlPoints.empty(); }
  /// Component i of the texel store in double: texelsD[i], or texels[i] when there is none.
  double texelDouble(std::size_t i) const { return texelsD.empty() ? double(texels[i]) : texelsD[i]; }
};

/// The largest |x_raster(u) − x_C7(u)| over u ∈ [0, 1] of a piecewise-linear texture: its
/// double texels through its own filter against C7 (both are linear between the texel centres
/// or boundaries and the control points, so the maximum is found exactly at those points, one-
/// sided at steps). This is what the float lanes' texture departs from the exact double lane
/// by, before float rounding; 0 for a texture without control points.
double piecewiseLinearRasterError(const TextureTf& tf);

/// x = h·exp(−½ Σ_m ((u_m − μ_m)/σ_m)²) with colour c (C8).
struct GaussianLobe {
  std::vector<double> mean, sigma;
  double height = 1.0;
  glm::dvec3 color{1.0};
};
enum class LobeCombine { kMax, kSum };
inline constexpr EnumName<LobeCombine> kLobeCombineNames[] = {{LobeCombine::kMax, "max"}, {LobeCombine::kSum, "sum"}};
constexpr std::span<const EnumName<LobeCombine>> enumNames(LobeCombine) { return kLobeCombineNames; }
inline const char* lobeCombineName(LobeCombine c) { return enumName(c).data(); }

/// Analytic M-D Gaussian lobes, evaluated exactly (no texture). `effectiveRes` is W_eff of
/// §1.3, used only to turn Δs into a TF-space step.
struct LobesTf {
  int dims = 1;
  std::vector<GaussianLobe> lobes;
  LobeCombine combine = LobeCombine::kMax;
  AlphaMeaning alpha = AlphaMeaning::kExtinction;
  int effectiveRes = 1024;
};

/// §12.1 (S13) generalised to M axes: ρ(u) = max_m h·exp(−k (u_m − μ_m)²); the colour is that
/// of the axis attaining the maximum, ties to the lowest index. Analytic, `extinction` by
/// default (C8); `effectiveRes` is W_eff of §1.3.
struct SupGaussianTf {
  int dims = 2;
  double k = 16384.0;                ///< 2^14
  std::vector<double> centres;       ///< μ_m, one per axis (default 0.5)
  double height = 1.0;               ///< h
  std::vector<glm::dvec3> colors;    ///< c_m, one per axis
  AlphaMeaning alpha = AlphaMeaning::kExtinction;
  int effectiveRes = 1024;
};
/// S13's default colours: axis 0 (1.0, 0.6, 0.1), axis 1 (0.1, 0.5, 1.0), further axes white.
glm::dvec3 supGaussianDefaultColor(int axis);

/// A closed axis-aligned box [lo, hi] ⊂ [0,1]^M with alpha `height` and colour `color`.
struct TfBox {
  std::vector<double> lo, hi;
  double height = 1.0;
  glm::dvec3 color{1.0};
};
/// x(u) = max over the boxes that contain u (closed), colour of the first box attaining it;
/// 0 outside every box. Analytic (`extinction` by default, C8).
struct BoxTf {
  int dims = 1;
  std::vector<TfBox> boxes;
  AlphaMeaning alpha = AlphaMeaning::kExtinction;
  int effectiveRes = 1024;
};

/// A factor of a ProductTf: any non-product TF over a subset of the TF-space axes.
using FactorTf = std::variant<TextureTf, LobesTf, SupGaussianTf, BoxTf>;
struct ProductFactor {
  std::vector<int> axes;  ///< TF-space axes this factor reads, in its own axis order
  FactorTf tf;            ///< tf's dims == axes.size()
};
/// §12.2 generalised to N ≥ 1 factors: a(u) = Π_f a_f(u_{axes_f}) of the factors' reference
/// opacities a_f = 1 − e^{−κ_f} (each factor applies its own alpha meaning first); colour
/// c = Σ a_f c_f / Σ a_f (0 when every a_f vanishes); κ = −ln(1 − a) (a = 1 → ∞). Every axis
/// belongs to exactly one factor; W_m of an axis is that of its owning factor. Nothing of size
/// Π W_m is ever built.
struct ProductTf {
  int dims = 2;
  std::vector<ProductFactor> factors;
  /// The factor owning each axis and the axis' index inside it (filled by makeProductTf).
  std::array<int, kMaxTfDims> owner{}, local{};
};
/// Checks that the factors partition the axes 0..dims−1 (each axis in exactly one factor,
/// each factor's dims matching its axis list) and fills owner/local. Errors name
/// `where`.factors[i].axes.
Expected<ProductTf> makeProductTf(int dims, std::vector<ProductFactor> factors,
                                  const std::string& where);

using TransferFunction = std::variant<TextureTf, LobesTf, SupGaussianTf, BoxTf, ProductTf>;

/// W_m of TF-space axis m of a product: that of the owning factor (§12.2).
int productAxisResolution(const ProductTf& tf, int m);

int tfDims(const TransferFunction& tf);
/// W_m of axis m: the texture resolution, or the effective resolution W_eff of an analytic
/// TF (§1.3). Used to turn Δs into TF-space steps and for §11.2's δ_m = 1/W_m.
int tfAxisResolution(const TransferFunction& tf, int m);
/// True when the TF's alpha is zero everywhere (I10; every mode returns the background).
bool tfIsEmpty(const TransferFunction& tf);

/// Default limit on texture memory, bytes (§14.2). Larger textures are refused before any
/// allocation.
inline constexpr std::uint64_t kDefaultTfMemoryBudget = std::uint64_t(1) << 30;

/// A piecewise-linear TF (C7: sorted by u, stable; a repeated u is a step where the later
/// point wins; constant beyond the ends), rasterised at the W texel centres (i + ½)/W for the
/// float lanes; the double lane evaluates C7 itself when `evaluation` is `exact` (the default
/// for a linear filter; `texture` for `nearest`, as in a scene file). W is the
/// TF's stated resolution: the W_m of n = ⌈‖W ⊙ Δf‖/Δs⌉ (§1.3) in every lane.
Expected<TextureTf> makePiecewiseLinearTexture(std::vector<ControlPoint> points, int resolution,
                                               TfFilter filter, AlphaMeaning alpha,
                                               const std::string& where,
                                               std::optional<PwlEvaluation> evaluation = std::nullopt);

/// Rasterises analytic lobes into a texture of `resolution` per axis (dims ≤ 3), at texel
/// centres; refuses textures above `budgetBytes`.
Expected<TextureTf> rasterizeLobes(const LobesTf& lobes, int resolution, TfFilter filter,
                                   std::uint64_t budgetBytes, const std::string& where);

/// Builds a texture from non-premultiplied RGBA texels (axis 0 fastest); rejects non-finite
/// or out-of-range values, naming `where`. The float texels are the float32 values multiplied
/// in float; the double texels are the given values multiplied in double.
Expected<TextureTf> makeTextureFromRgba(int dims, std::array<int, 3> res,
                                        const std::vector<double>& rgba, TfFilter filter,
                                        AlphaMeaning alpha, std::uint64_t budgetBytes,
                                        const std::string& where);
/// The same from float32 texels (TF images, tests): each widened to double exactly.
Expected<TextureTf> makeTextureFromRgba(int dims, std::array<int, 3> res,
                                        const std::vector<float>& rgba, TfFilter filter,
                                        AlphaMeaning alpha, std::uint64_t budgetBytes,
                                        const std::string& where);

/// Evaluates the TF at u ∈ [0,1]^M in double: returns the optical depth per dt_ref
/// κ = τ·dt_ref (so a = 1 − e^{−κ}) and the non-premultiplied colour.
struct TfValue {
  double kappa = 0.0;
  glm::dvec3 color{0.0};
};
TfValue evalTf(const TransferFunction& tf, const double* u);

}  // namespace peakcast
