// peakcast — `preint`: 1D preintegration, M = 1 (docs/algorithms.md §3). Variant `table` (default,
// C9) looks segments up in a (C, α) table over (s_f, s_b) built once for ℓ = Δt (§3.3);
// variant `exact` evaluates §3.2's TF-space quadrature per segment — the same code as
// `chord-integrate` (integrators/tf_quadrature.h), so the two agree bit for bit (I3).
#pragma once

#include <string>
#include <string_view>

#include "integrators/mode_facts.h"
#include "core/opacity.h"
#include "integrators/segment.h"
#include "integrators/tf_quadrature.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"
#include "tf/preint_table.h"

namespace peakcast {

struct Preint {
  static constexpr std::string_view kName = "preint";
  static constexpr std::string_view kGlsl = "preint.glsl";  // `exact` runs chord_integrate.glsl (I3)
  /// Empty space; a table entry at nodes s_i = i/(W−1) of the (bi)linear or nearest footprint
  /// of (s_f, s_b) composites sub-samples of a over [s_i, s_j] (exactly 0 where a is 0), so
  /// the box widens by one node spacing.
  static SkipPolicy skipPolicy(const Scene& scene) {
    SkipPolicy p = SkipPolicy::emptyOnly();
    if (scene.render.preint.variant != PreintVariant::kExact)
      p.widen = 1.0 / double(std::max(1, preintResolution(scene) - 1));
    return p;
  }
  static std::optional<std::uint64_t> tableBytes(const Scene& scene) {
    if (scene.render.preint.variant == PreintVariant::kExact || scene.tfSpace.dims() != 1) return 0;
    return preintTableBytes(preintResolution(scene), preintSubsteps(scene));
  }
  static std::string tableField(const Scene& scene) {
    return "the preint table (render.preint.resolution = " + std::to_string(preintResolution(scene)) + ", substeps " +
           std::to_string(preintSubsteps(scene)) + ")";
  }

  /// The table for ℓ = Δt (variant `table`); empty for `exact`.
  struct Tables {
    PreintTable table;
  };

  template <class Tf>
  static Expected<Tables> buildTables(const Scene& scene, const Tf&) {
    const std::string where = (scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath) + ": render";
    const RenderOptions& o = scene.render;
    if (scene.tfSpace.dims() != 1 || tfDims(scene.tf) != 1)
      return Status::badInput(where + ".mode = preint: 1-D preintegration needs a 1-D TF space (M = 1), this scene has M = " +
                              std::to_string(scene.tfSpace.dims()) + " (use chord-integrate for M-D TFs)");
    if (o.preint.resolution && *o.preint.resolution < 2)
      return Status::badInput(where + ".preint.resolution = " + std::to_string(*o.preint.resolution) +
                              ": a preintegration table needs W_pi ≥ 2 nodes (docs/algorithms.md §14.2)");
    if (o.preint.substeps && *o.preint.substeps < 1)
      return Status::badInput(where + ".preint.substeps = " + std::to_string(*o.preint.substeps) + ": must be ≥ 1");
    Tables t;
    if (o.preint.variant == PreintVariant::kExact) return t;
    if (o.opacityLaw != OpacityLawKind::kNative)
      return Status::badInput(where + ".opacity_law = " + opacityLawName(o.opacityLaw) +
                              ": the preint table is built with the native opacity correction (§1.5); use "
                              "render.preint.variant \"exact\" for a peer renderer's law");
    PreintTableParams p;
    p.resolution = preintResolution(scene);
    p.substeps = preintSubsteps(scene);
    p.dt = o.dt;
    p.dtRef = scene.dtRef();
    p.correction = o.correction;
    p.color = o.preint.color;
    p.builder = o.preint.builder;
    Expected<PreintTable> table = buildPreintTable(scene.tf, p, where);
    if (!table) return table.status();
    t.table = std::move(*table);
    return t;
  }

  /// `exact`: §3.2 with K = max(1, ⌈|s_b − s_f|·W/Δs⌉) ≤ max_tf_samples (counted per TF
  /// evaluation). `table`: one lookup (counted as one sample) at (s_f, s_b); short segments
  /// α' = 1 − (1 − α)^{ℓ/Δt}, C' = C·α'/α (§3.3) — applied to every segment, since interior
  /// ones equal Δt only up to rounding (C3). Zero opacity is an exact no-op; shading, if on,
  /// is one lighting factor at the segment midpoint (specular weighted by α_seg, §11.1).
  template <class L, class Tf>
  static SegmentResult<L> integrate(Segment<L, Tf>& seg, const Tables& tables) {
    auto& ctx = seg.ctx();
    if (ctx.options.preint.variant == PreintVariant::kExact) return integrateChordSegment(seg);
    const L* f0 = seg.f0();
    const L* f1 = seg.f1();
    ++ctx.samples;  // the table lookup is this segment's one TF sample
    SegmentResult<L> r;
    L alpha;
    Vec3<L> C;
    lookupPreint(tables.table, f0[0], f1[0], ctx.options.preint.lookup, alpha, C);
    if (alpha == L(0)) return r;  // zero-opacity no-op (§1.5)
    const L a = corrOpacity(alpha, seg.ell, L(tables.table.dt));
    if (a == L(0)) return r;
    r.alpha = a;
    r.color = C * (a / alpha);
    const L uMid[1] = {(f0[0] + f1[0]) * L(0.5)};
    shadeSegment(ctx, r, (seg.t0 + seg.t1) * L(0.5), uMid);
    return r;
  }
};

}  // namespace peakcast
