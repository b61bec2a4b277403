// peakcast — the 1D preintegration table of `preint` (docs/algorithms.md §3.1–§3.3): premultiplied
// (C, α) for every pair of node values (s_f, s_b), s_i = i/(W_pi − 1) (node-centred, §1.3),
// for segments of length ℓ = Δt.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec.h"
#include "peakcast/render_options.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"
#include "peakcast/transfer_function.h"

namespace peakcast {

/// Largest table (entries plus construction scratch) buildPreintTable allocates, bytes.
inline constexpr std::uint64_t kPreintTableBudget = std::uint64_t(1) << 30;
/// [S] of §3.1: the approximate colour rules (engel, normalised) clamp a ≤ 1 − 10⁻⁶ before
/// converting to τ, so their integral functions stay finite.
inline constexpr double kPreintMaxApproxOpacity = 1.0 - 1e-6;

/// One table entry: premultiplied colour and opacity.
struct PreintEntry {
  double color[3] = {0.0, 0.0, 0.0};
  double alpha = 0.0;
};

struct PreintTableParams {
  int resolution = 2;  ///< W_pi ≥ 2
  int substeps = 1;    ///< q ≥ 1
  double dt = 1.0;     ///< ℓ the table is built for (Δt)
  double dtRef = 1.0;
  OpacityCorrection correction = OpacityCorrection::kExact;
  PreintColor color = PreintColor::kFull;
  PreintBuilder builder = PreintBuilder::kSliding;
};

struct PreintTable {
  int resolution = 0;  ///< W_pi
  double dt = 0.0;     ///< ℓ the entries are for
  /// Entry (i, j) — front s_i, back s_j — at i·W_pi + j.
  std::vector<PreintEntry> entries;
  const PreintEntry& at(int i, int j) const { return entries[std::size_t(i) * resolution + j]; }
};

/// W_pi and q as resolved for a scene (§3.3 defaults): W_pi = render.preint.resolution, else
/// max(2, W) with W = tfAxisResolution(tf, 0); q = render.preint.substeps, else
/// max(1, ⌈4W/(W_pi − 1)⌉). Values are returned as given (buildPreintTable checks them).
int preintResolution(const Scene& scene);
int preintSubsteps(const Scene& scene);

/// Bytes buildPreintTable would allocate for W_pi and q (table plus scratch).
std::uint64_t preintTableBytes(int resolution, int substeps);

/// Builds the table (§3.3): `full` by the chosen builder (sliding windows or brute force; both
/// composite the same sub-samples σ_m = (m + ½)/(q(W_pi − 1)) with C4's (α, T) pair, never
/// dividing by 1 − α), `engel`/`engel-clamped`/`normalised` from integral functions (item 3).
/// Diagonal entries are one sample at the node, ℓ = Δt. Refuses W_pi < 2, q < 1 and tables
/// above kPreintTableBudget before allocating (bad input naming `where`.preint.resolution).
/// Deterministic for any thread count.
Expected<PreintTable> buildPreintTable(const TransferFunction& tf, const PreintTableParams& params,
                                       const std::string& where);

/// §3.2's preint_quadrature: K ≥ 1 midpoint sub-intervals from s_f to s_b, each of length
/// ℓ/K, composited front to back with C4's (α, T) pair (α = 1 exactly once T = 0). The
/// reference for tests (with large K it is the exact segment integral S5/S6).
PreintEntry preintQuadrature(const TransferFunction& tf, double sf, double sb, double ell,
                             std::int64_t K, double dtRef, OpacityCorrection correction);

/// Table lookup at x = s_f(W_pi − 1), y = s_b(W_pi − 1) (§3.3): bilinear interpolation of the
/// premultiplied pairs (a + w(b − a), so equal neighbours are returned exactly; α ≤ 1) or the
/// nearest node.
template <class L>
void lookupPreint(const PreintTable& t, L sf, L sb, PreintLookup lookup, L& alpha, Vec3<L>& C) {
  using std::floor;
  const int W = t.resolution;
  const L x = sf * L(W - 1), y = sb * L(W - 1);
  if (lookup == PreintLookup::kNearest) {
    const int i = std::clamp(int(floor(x + L(0.5))), 0, W - 1);
    const int j = std::clamp(int(floor(y + L(0.5))), 0, W - 1);
    const PreintEntry& e = t.at(i, j);
    alpha = L(e.alpha);
    C = Vec3<L>(L(e.color[0]), L(e.color[1]), L(e.color[2]));
    return;
  }
  const int i0 = std::clamp(int(floor(x)), 0, W - 2);
  const int j0 = std::clamp(int(floor(y)), 0, W - 2);
  const L wx = x - L(i0), wy = y - L(j0);
  const PreintEntry& e00 = t.at(i0, j0);
  const PreintEntry& e10 = t.at(i0 + 1, j0);
  const PreintEntry& e01 = t.at(i0, j0 + 1);
  const PreintEntry& e11 = t.at(i0 + 1, j0 + 1);
  auto bilerp = [&](double v00, double v10, double v01, double v11) {
    const L a = L(v00) + wx * (L(v10) - L(v00));
    const L b = L(v01) + wx * (L(v11) - L(v01));
    return a + wy * (b - a);
  };
  alpha = std::min(L(1), bilerp(e00.alpha, e10.alpha, e01.alpha, e11.alpha));
  for (int c = 0; c < 3; ++c) C[c] = bilerp(e00.color[c], e10.color[c], e01.color[c], e11.color[c]);
}

}  // namespace peakcast
