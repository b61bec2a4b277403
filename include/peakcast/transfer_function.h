// peakcast — TF space and transfer functions (ALGORITHMS.md §1.2, §1.3, C7, C8).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include <glm/vec3.hpp>

#include "peakcast/status.h"

namespace peakcast {

inline constexpr int kMaxTfDims = 4;

/// One TF-space axis: a channel mapped to [0,1] by clamp((f − lo)/(hi − lo), 0, 1) after
/// interpolation; lo = hi maps to 0 (§1.2 [S]).
struct TfAxis {
  std::string channel;
  int channelIndex = -1;  ///< resolved index into Volume::channels
  double lo = 0.0, hi = 1.0;
  bool rangeFromData = true;  ///< range defaulted to the channel's finite min/max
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
enum class TfFilter { kNearest, kLinear };

const char* alphaMeaningName(AlphaMeaning a);
const char* tfFilterName(TfFilter f);

/// An M-D texture (M ≤ 3) of res[0]×…×res[M−1] texels, axis 0 fastest. Texel i of an axis
/// covers [i/W, (i+1)/W) (§1.3). Texels are stored premultiplied (x·r, x·g, x·b, x) so that
/// multilinear lookup interpolates premultiplied values, as §1.3 requires.
struct TextureTf {
  int dims = 1;
  std::array<int, 3> res{1, 1, 1};
  std::vector<float> texels;  ///< 4 floats per texel
  TfFilter filter = TfFilter::kLinear;
  AlphaMeaning alpha = AlphaMeaning::kOpacity;
  std::uint64_t texelCount() const;
};

/// x = h·exp(−½ Σ_m ((u_m − μ_m)/σ_m)²) with colour c (C8).
struct GaussianLobe {
  std::vector<double> mean, sigma;
  double height = 1.0;
  glm::dvec3 color{1.0};
};
enum class LobeCombine { kMax, kSum };
const char* lobeCombineName(LobeCombine c);

/// Analytic M-D Gaussian lobes, evaluated exactly (no texture). `effectiveRes` is W_eff of
/// §1.3, used only to turn Δs into a TF-space step.
struct LobesTf {
  int dims = 1;
  std::vector<GaussianLobe> lobes;
  LobeCombine combine = LobeCombine::kMax;
  AlphaMeaning alpha = AlphaMeaning::kExtinction;
  int effectiveRes = 1024;
};

using TransferFunction = std::variant<TextureTf, LobesTf>;

int tfDims(const TransferFunction& tf);
/// W_m of axis m: the texture resolution, or the effective resolution W_eff of an analytic
/// TF (§1.3). Used to turn Δs into TF-space steps and for §11.2's δ_m = 1/W_m.
int tfAxisResolution(const TransferFunction& tf, int m);
/// True when the TF's alpha is zero everywhere (I10; every mode returns the background).
bool tfIsEmpty(const TransferFunction& tf);

/// A control point (u, x, rgb) of a piecewise-linear 1D TF (C7).
struct ControlPoint {
  double u = 0.0, x = 0.0;
  glm::dvec3 color{0.0};
};

/// Default limit on texture memory, bytes (§14.2). Larger textures are refused before any
/// allocation.
inline constexpr std::uint64_t kDefaultTfMemoryBudget = std::uint64_t(1) << 30;

/// Rasterises a piecewise-linear TF (C7: sorted by u, stable; a repeated u is a step where
/// the later point wins; constant beyond the ends) at the W texel centres (i + ½)/W.
Expected<TextureTf> makePiecewiseLinearTexture(std::vector<ControlPoint> points, int resolution,
                                               TfFilter filter, AlphaMeaning alpha,
                                               const std::string& where);

/// Rasterises analytic lobes into a texture of `resolution` per axis (dims ≤ 3), at texel
/// centres; refuses textures above `budgetBytes`.
Expected<TextureTf> rasterizeLobes(const LobesTf& lobes, int resolution, TfFilter filter,
                                   std::uint64_t budgetBytes, const std::string& where);

/// Builds a texture from non-premultiplied RGBA texels (axis 0 fastest); rejects non-finite
/// or out-of-range values, naming `where`.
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
