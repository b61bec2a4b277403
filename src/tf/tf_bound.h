// peakcast — upper bounds of a transfer function's opacity over a box of TF space, for exact
// empty-space and monotonic-segment skipping (docs/algorithms.md §14.4).
//
// maxOpacity(box) bounds the reference opacity a = 1 − e^{−κ} that the lanes it was built for
// can compute at any point of the box, through the lookup rule the mode uses (the texture's own filter,
// nearest texels, or nearest texels widened by one for a scan that visits the texels
// straddling the line). Textures keep a max-mipmap of their alpha; a query takes at most 2^M
// entries of the level where the box spans two entries per axis, so it is conservative (never
// below the true maximum) and O(1). Analytic
// TFs are bounded in closed form; products multiply their factors' bounds. The bound includes
// a margin for the float lane's rounding, and it is exactly 0 only where every lookup the
// lanes can make returns exactly 0.
#pragma once

#include <array>
#include <memory>
#include <variant>
#include <vector>

#include "peakcast/transfer_function.h"

namespace peakcast {

enum class TfFootprint {
  kFilter,          ///< the TF as evaluated at a point (a texture's own filter)
  kNearest,         ///< nearest texels (a scan that visits one texel column per step)
  kNearestWidened,  ///< nearest texels and one more on each side (both texels straddling the line)
};

/// How far a TF-space box is widened before it is bounded (peak_chord.h, peak_scanline.h): the
/// lanes round the curve's points by at most a few float ulps of [0, 1], far below this.
inline constexpr double kBoundBoxMargin = 1e-6;

class TfBound {
 public:
  /// `doubleLane`: the bound also covers the double lane's exact piecewise-linear evaluation
  /// (C7 at the point, whose maximum may lie between texel centres); false for a render in the
  /// float lanes, which read the raster only, so the texels' maximum is already exact (#19: the
  /// control-point scan was a fifth of a band render's skipping cost there).
  explicit TfBound(const TransferFunction& tf, bool doubleLane = true);
  TfBound(const TfBound&) = delete;
  TfBound& operator=(const TfBound&) = delete;
  ~TfBound();

  int dims() const { return dims_; }
  /// Upper bound of a over the box [lo, hi] ⊂ [0,1]^M (§14.4), in [0, 1].
  double maxOpacity(const double* lo, const double* hi, TfFootprint footprint) const;

  /// A texture's max-mipmap (public for tests): the largest stored alpha x over the texel
  /// index box [a_m, b_m] (inclusive, clamped), never below the true maximum; exact in 1-D
  /// (a sparse table), and at most the maximum over a 4^M-entry cover at a coarser level.
  struct Mip {
    int dims = 1;
    std::vector<std::array<int, 3>> res;  ///< per level
    std::vector<std::vector<float>> levels;
    std::vector<std::vector<float>> sparse;  ///< 1-D only: exact range maxima
    explicit Mip(const TextureTf& tf);
    float maxOver(const int* a, const int* b) const;
  };

 private:
  struct TextureFactor {
    const TextureTf* tf;
    Mip mip;
  };
  using Factor = std::variant<TextureFactor, const LobesTf*, const SupGaussianTf*, const BoxTf*>;
  struct Part {
    std::vector<int> axes;
    std::unique_ptr<Factor> factor;
  };
  double factorBound(const Part& p, const double* lo, const double* hi, TfFootprint footprint) const;

  int dims_ = 1;
  bool product_ = false;
  bool doubleLane_ = true;
  std::vector<Part> parts_;
};

}  // namespace peakcast
