// peakcast — `preclass`: classify at the grid nodes, interpolate the classified field
// (docs/algorithms.md §2, optional baseline; invariant I18).
#pragma once

#include <cmath>
#include <string_view>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/memory_budget.h"
#include "integrators/mode_facts.h"
#include "core/opacity.h"
#include "integrators/segment.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"
#include "volume/sampler.h"

namespace peakcast {

struct Preclass {
  static constexpr std::string_view kName = "preclass";
  static constexpr std::string_view kGlsl = "preclass.glsl";
  /// Classified at the nodes inside the apron: empty space only (§14.4).
  static SkipPolicy skipPolicy(const Scene&) { return SkipPolicy::emptyOnly(); }
  /// 4 doubles per node.
  static std::optional<std::uint64_t> tableBytes(const Scene& scene) {
    return memory::checkedProduct({scene.volume->nodeCount(), 32});
  }
  static std::string tableField(const Scene&) { return "the preclass node table (volume.dims)"; }

  /// Per node v: (a_v, a_v·c_v) in double, interleaved (4 values per node). The only table
  /// proportional to the volume, so it is built only for this mode.
  struct Tables {
    GridView grid;
    std::vector<double> nodes;
  };

  /// Memory limit of the node table, bytes (1 GiB: 32 bytes per node, 2^25 nodes).
  static constexpr std::uint64_t kMaxTableBytes = std::uint64_t(1) << 30;

  template <class Tf>
  static Expected<Tables> buildTables(const Scene& scene, const Tf& tf) {
    const Volume& v = *scene.volume;
    if (v.storageCount() * 32 > kMaxTableBytes)
      return Status::badInput(scene.sourcePath + ": render.mode = preclass: the node table (" +
                              std::to_string(v.storageCount() * 32 >> 20) +
                              " MiB) exceeds the 1 GiB budget; use postclass");
    Tables t;
    t.grid = GridView(v);
    t.nodes.resize(v.storageCount() * 4);  // in the channels' layout, so a cell's corners are theirs
    const TfSpaceSampler sampler(v, scene.tfSpace, scene.render.volumeBox);  // derived axes' stencils
    const int nx = v.dims.x, ny = v.dims.y;
    // A slab (#22) fills its stored nodes but the outermost ghost layer, whose derived-axis
    // stencils would leave the slab (never read: the ghosts are wider than a cell).
    const int z0 = v.slab.whole() ? 0 : std::max(0, v.zBegin() + (v.zBegin() > 0 ? 1 : 0));
    const int z1 = v.slab.whole() ? v.dims.z : v.zEnd() - (v.zEnd() < v.dims.z ? 1 : 0);
    tbb::parallel_for(tbb::blocked_range<int>(z0, z1), [&](const tbb::blocked_range<int>& r) {
      double u[kMaxTfDims];
      for (int k = r.begin(); k != r.end(); ++k)
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) {
            const glm::dvec3 w = v.origin + glm::dvec3(i, j, k) * v.spacing;
            sampler.eval(Vec3<double>::from(w), u);
            const TfSample<double> s = evalTf<double>(tf, u);
            const double a = -std::expm1(-s.kappa);  // reference opacity of the node
            double* out = &t.nodes[std::size_t(4 * t.grid.address(i, j, k))];
            out[0] = a;
            out[1] = a * s.color.x;
            out[2] = a * s.color.y;
            out[3] = a * s.color.z;
          }
    });
    return t;
  }

  /// At t* (tag rule as postclass): â, p̂ interpolated trilinearly from the node table;
  /// α_seg = corr(â, ℓ), C_seg = p̂·α_seg/â (0 if â = 0), shaded at R(t*).
  template <class L, class Tf>
  static SegmentResult<L> integrate(Segment<L, Tf>& seg, const Tables& tables) {
    using std::log1p;
    auto& ctx = seg.ctx();
    const L tStar = ctx.options.tagRule == TagRule::kBack ? seg.t1 : (seg.t0 + seg.t1) * L(0.5);
    const Vec3<L> p = ctx.position(tStar);
    const TrilinearCell<L> cell(tables.grid, p);
    L q[4];
    const double* d = tables.nodes.data() + 4 * cell.base;
    const std::int64_t sx = 4 * cell.dx, sy = 4 * cell.dy, sz = 4 * cell.dz;
    for (int c = 0; c < 4; ++c) {
      auto at = [&](std::int64_t off) { return L(d[off + c]); };
      const L c00 = at(0) + cell.wx * (at(sx) - at(0));
      const L c10 = at(sy) + cell.wx * (at(sy + sx) - at(sy));
      const L c01 = at(sz) + cell.wx * (at(sz + sx) - at(sz));
      const L c11 = at(sy + sz) + cell.wx * (at(sy + sz + sx) - at(sy + sz));
      const L c0 = c00 + cell.wy * (c10 - c00);
      const L c1 = c01 + cell.wy * (c11 - c01);
      q[c] = c0 + cell.wz * (c1 - c0);
    }
    ++ctx.samples;  // one classification (a table lookup) per segment
    SegmentResult<L> r;
    const L a = q[0];
    if (!(a > L(0))) return r;
    const L kappa = a >= L(1) ? std::numeric_limits<L>::infinity() : -log1p(-a);
    r.alpha = ctx.segmentAlpha(kappa, seg.ell);
    if (r.alpha == L(0)) return r;
    const Vec3<L> color(q[1] / a, q[2] / a, q[3] / a);
    Vec3<L> shaded = color;
    if (ctx.shader.enabled()) {
      L u[kMaxTfDims];
      ctx.point(tStar, u);
      shaded = ctx.shade(tStar, u, color);
    }
    r.color = shaded * r.alpha;
    r.tShade = tStar;
    return r;
  }
};

}  // namespace peakcast
