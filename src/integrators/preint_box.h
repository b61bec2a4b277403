// peakcast — `preint-box`: the simplified Kraus-style box integral (docs/algorithms.md §5).
//
// Scope: the segment's TF-space box is the axis-aligned hull of its two endpoints; its mean
// extinction and emission come from summed-area tables of a 2-D nearest-texel texture. Kraus
// 2008's space-covering sampling across neighbouring rays (frustum footprints) is out of scope:
// it couples pixels, which the per-pixel reference forbids (§14.5).
#pragma once

#include <algorithm>
#include <cmath>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/memory_budget.h"
#include "integrators/mode_facts.h"
#include "integrators/segment.h"
#include "integrators/tf_quadrature.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast {

struct PreintBox {
  static constexpr std::string_view kName = "preint-box";
  static constexpr std::string_view kGlsl = "preint_box.glsl";
  // Never skipped: the summed-area differences round (§14.4).
  /// Texels, summed-area table, row and column prefix sums: 4 channels of doubles.
  static std::optional<std::uint64_t> tableBytes(const Scene& scene) {
    using memory::checkedProduct;
    if (tfDims(scene.tf) != 2) return 0;
    const std::uint64_t w0 = std::uint64_t(std::max(1, tfAxisResolution(scene.tf, 0)));
    const std::uint64_t w1 = std::uint64_t(std::max(1, tfAxisResolution(scene.tf, 1)));
    const std::optional<std::uint64_t> perChannel =
        memory::checkedAdd(checkedProduct({w0, w1}).value_or(~0ull), checkedProduct({3, w0 + 1, w1 + 1}).value_or(~0ull));
    if (!perChannel) return std::nullopt;
    return checkedProduct({*perChannel, 4, sizeof(double)});
  }
  static std::string tableField(const Scene&) { return "the preint-box tables (transfer_function.resolution)"; }

  /// ε_box of §5: a box narrower than this on an axis is treated as a line on it.
  static constexpr double kMinBoxWidth = 1e-9;
  /// §14.3: approximate variants clamp a ≤ 1 − 1e-6 before converting to τ.
  static constexpr double kMaxOpacity = 1.0 - 1e-6;

  /// Summed-area tables in double over the W0×W1 texels of κ = τ·dt_ref and κ·c:
  /// P[J][I] = (1/(W0 W1)) Σ_{i<I, j<J}, so S(x, y) = ∫0^x∫0^y is the bilinear interpolation of
  /// P at (x W0, y W1); plus per-row and per-column prefix sums for degenerate boxes.
  struct Tables {
    int w0 = 0, w1 = 0;
    std::vector<double> sat[4];   // κ, κr, κg, κb; (w0 + 1)·(w1 + 1) each, I fastest
    std::vector<double> rows[4];  // per row j: (1/W0) Σ_{i<I}, (w0 + 1) each
    std::vector<double> cols[4];  // per column i: (1/W1) Σ_{j<J}, (w1 + 1) each
    std::vector<double> texel[4];  // κ and κ·c per texel, for point boxes
  };

  template <class Tf>
  static Expected<Tables> buildTables(const Scene& scene, const Tf& tf) {
    const std::string where = scene.sourcePath + ": render.mode = preint-box";
    if constexpr (!std::is_same_v<Tf, TextureTf>) {
      return Status::badInput(where + ": needs a 2-D texture transfer function (it integrates texels)");
    } else {
      if (tf.dims != 2)
        return Status::badInput(where + ": needs a 2-D transfer function, this one is " + std::to_string(tf.dims) + "-D");
      if (tf.filter != TfFilter::kNearest)
        return Status::badInput(where + ": integrates the piecewise-constant (nearest) texture; set "
                                        "transfer_function.filter to \"nearest\"");
      Tables t;
      t.w0 = tf.res[0];
      t.w1 = tf.res[1];
      const std::size_t n = std::size_t(t.w0) * t.w1;
      for (int c = 0; c < 4; ++c) t.texel[c].resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        const double x = tf.texelDouble(4 * i + 3);
        double kappa;
        if (tf.alpha == AlphaMeaning::kOpacity) kappa = -std::log1p(-std::min(x, kMaxOpacity));
        else kappa = std::min(x, -std::log1p(-kMaxOpacity));
        t.texel[0][i] = kappa;
        for (int c = 0; c < 3; ++c) t.texel[1 + c][i] = x > 0.0 ? kappa * (tf.texelDouble(4 * i + std::size_t(c)) / x) : 0.0;
      }
      const double inv = 1.0 / (double(t.w0) * t.w1);
      for (int c = 0; c < 4; ++c) {
        std::vector<double>& P = t.sat[c];
        P.assign(std::size_t(t.w0 + 1) * (t.w1 + 1), 0.0);
        for (int J = 1; J <= t.w1; ++J) {
          double row = 0.0;
          for (int I = 1; I <= t.w0; ++I) {
            row += t.texel[c][std::size_t(J - 1) * t.w0 + (I - 1)] * inv;
            P[std::size_t(J) * (t.w0 + 1) + I] = P[std::size_t(J - 1) * (t.w0 + 1) + I] + row;
          }
        }
        t.rows[c].assign(std::size_t(t.w1) * (t.w0 + 1), 0.0);
        for (int j = 0; j < t.w1; ++j)
          for (int I = 1; I <= t.w0; ++I)
            t.rows[c][std::size_t(j) * (t.w0 + 1) + I] =
                t.rows[c][std::size_t(j) * (t.w0 + 1) + I - 1] + t.texel[c][std::size_t(j) * t.w0 + I - 1] / t.w0;
        t.cols[c].assign(std::size_t(t.w0) * (t.w1 + 1), 0.0);
        for (int i = 0; i < t.w0; ++i)
          for (int J = 1; J <= t.w1; ++J)
            t.cols[c][std::size_t(i) * (t.w1 + 1) + J] =
                t.cols[c][std::size_t(i) * (t.w1 + 1) + J - 1] + t.texel[c][std::size_t(J - 1) * t.w0 + i] / t.w1;
      }
      return t;
    }
  }

  template <class L, class Tf>
  static SegmentResult<L> integrate(Segment<L, Tf>& seg, const Tables& t) {
    auto& ctx = seg.ctx();
    const L* f0 = seg.f0();
    const L* f1 = seg.f1();
    const double x0 = std::min(double(f0[0]), double(f1[0])), x1 = std::max(double(f0[0]), double(f1[0]));
    const double y0 = std::min(double(f0[1]), double(f1[1])), y1 = std::max(double(f0[1]), double(f1[1]));
    double mean[4];
    boxMean(t, x0, x1, y0, y1, mean);
    ++ctx.samples;  // one box lookup per segment
    SegmentResult<L> r;
    if (!(mean[0] > 0.0)) return r;
    r.alpha = ctx.segmentAlpha(L(mean[0]), seg.ell);  // α = 1 − exp(−τ̄ℓ)
    if (r.alpha == L(0)) return r;
    // C = α·ē/τ̄.
    r.color = Vec3<L>(L(mean[1] / mean[0]), L(mean[2] / mean[0]), L(mean[3] / mean[0])) * r.alpha;
    L mid[kMaxTfDims] = {};  // M = 2 (checked in buildTables)
    for (int m = 0; m < 2; ++m) mid[m] = (f0[m] + f1[m]) * L(0.5);
    shadeSegment(ctx, r, (seg.t0 + seg.t1) * L(0.5), mid);
    return r;
  }

  /// Box means of κ, κr, κg, κb over [x0,x1]×[y0,y1] ⊂ [0,1]² (§5): SAT differences when the
  /// box spans several texels on both axes (and both widths exceed ε_box), a line mean from
  /// row/column prefix sums when it spans one texel row or column, else the texel value.
  static void boxMean(const Tables& t, double x0, double x1, double y0, double y1, double* out) {
    // A box inside one texel row (column) has the row's (column's) line mean exactly, since
    // the texture is constant across the row; computing it so avoids the SAT's cancellation
    // for tiny boxes (the difference of four sums of size O(1) for an O(area) result).
    const int i0 = std::min(int(x0 * t.w0), t.w0 - 1), i1 = std::min(int(x1 * t.w0), t.w0 - 1);
    const int j0 = std::min(int(y0 * t.w1), t.w1 - 1), j1 = std::min(int(y1 * t.w1), t.w1 - 1);
    const bool wideX = x1 - x0 > kMinBoxWidth && i0 != i1;
    const bool wideY = y1 - y0 > kMinBoxWidth && j0 != j1;
    for (int c = 0; c < 4; ++c) {
      if (wideX && wideY) {
        const double s = sat(t, c, x1, y1) - sat(t, c, x0, y1) - sat(t, c, x1, y0) + sat(t, c, x0, y0);
        out[c] = s / ((x1 - x0) * (y1 - y0));
      } else if (wideX) {
        const double* row = &t.rows[c][std::size_t(j0) * (t.w0 + 1)];
        out[c] = (prefix(row, t.w0, x1) - prefix(row, t.w0, x0)) / (x1 - x0);
      } else if (wideY) {
        const double* col = &t.cols[c][std::size_t(i0) * (t.w1 + 1)];
        out[c] = (prefix(col, t.w1, y1) - prefix(col, t.w1, y0)) / (y1 - y0);
      } else {
        out[c] = t.texel[c][std::size_t(j0) * t.w0 + i0];
      }
    }
  }

 private:
  // Linear interpolation of a prefix-sum array of W + 1 entries at coordinate x·W.
  static double prefix(const double* p, int W, double x) {
    const double g = std::clamp(x, 0.0, 1.0) * W;
    const int k = std::min(int(g), W - 1);
    return p[k] + (g - k) * (p[k + 1] - p[k]);
  }
  // S(x, y): bilinear interpolation of the SAT at (x W0, y W1).
  static double sat(const Tables& t, int c, double x, double y) {
    const double gx = std::clamp(x, 0.0, 1.0) * t.w0, gy = std::clamp(y, 0.0, 1.0) * t.w1;
    const int i = std::min(int(gx), t.w0 - 1), j = std::min(int(gy), t.w1 - 1);
    const double wx = gx - i, wy = gy - j;
    const std::vector<double>& P = t.sat[c];
    const std::size_t s = std::size_t(t.w0 + 1);
    const double a = P[j * s + i] + wx * (P[j * s + i + 1] - P[j * s + i]);
    const double b = P[(j + 1) * s + i] + wx * (P[(j + 1) * s + i + 1] - P[(j + 1) * s + i]);
    return a + wy * (b - a);
  }
};

}  // namespace peakcast
