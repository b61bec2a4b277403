#include "eval/sweep/ambiguity.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <variant>

#include "integrators/peak_separable.h"
#include "peakcast/probe.h"
#include "peakcast/renderer.h"
#include "tf/peak_table.h"

namespace peakcast::eval {

double AmbiguityStats::shareInDouble() const {
  return differPixels ? double(differInDouble) / double(differPixels) : std::nan("");
}

double AmbiguityStats::lift() const {
  const std::size_t outside = pixels - doublePixels, differOutside = differPixels - differInDouble;
  if (doublePixels == 0 || outside == 0 || differPixels == 0) return std::nan("");
  const double in = double(differInDouble) / double(doublePixels);
  if (differOutside == 0) return std::numeric_limits<double>::infinity();
  return in / (double(differOutside) / double(outside));
}

AmbiguityStats ambiguityFromMasks(const AmbiguityMasks& m) {
  AmbiguityStats s;
  for (std::size_t p = 0; p < m.hit.size(); ++p) {
    if (!m.hit[p]) continue;
    ++s.pixels;
    const bool d = m.doubleCrossing[p], x = m.differs[p];
    s.doublePixels += d;
    s.differPixels += x;
    s.differInDouble += d && x;
    const bool r = p < m.regularSample.size() && m.regularSample[p];
    s.regularPixels += r;
    s.differInRegularOnly += r && x && !d;
  }
  return s;
}

Expected<AmbiguityStats> separableAmbiguity(const Scene& scene, const std::string& sceneName, double dt,
                                            const AmbiguityOptions& options, AmbiguityMasks* masksOut) {
  const std::string where = (scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath) +
                            ": H9's double-crossing mask";
  const auto* sup = std::get_if<SupGaussianTf>(&scene.tf);
  if (!sup || scene.tfSpace.dims() < 2)
    return Status::badInput(where + " needs a sup-gaussian transfer_function over M ≥ 2 tf_space axes (docs/algorithms.md "
                                    "§7: the separable TF with several channels)");
  Scene sep = scene, chord = scene;
  sep.render.mode = Mode::kPeakSeparable;
  sep.render.dt = dt;
  chord.render.mode = Mode::kPeakChord;
  chord.render.dt = dt;
  chord.render.ds = options.chordDs;
  chord.render.maxTfSamples = std::max<std::int64_t>(chord.render.maxTfSamples, 1 << 20);
  Expected<Film> a = render(sep);
  if (!a) return a.status();
  Expected<Film> b = render(chord);
  if (!b) return b.status();
  // §7's candidate channels, by the integrator's own tables and half-open rule.
  Expected<PeakSeparable::Tables> tables = PeakSeparable::buildTables(sep, *sup);
  if (!tables) return tables.status();
  const int M = scene.tfSpace.dims();

  const int w = scene.camera.width, h = scene.camera.height;
  AmbiguityMasks masks;
  masks.hit.assign(std::size_t(w) * std::size_t(h), 0);
  masks.doubleCrossing.assign(masks.hit.size(), 0);
  masks.differs.assign(masks.hit.size(), 0);
  masks.regularSample.assign(masks.hit.size(), 0);
  AmbiguityStats counts;
  // One image row per probe call bounds the traces held at once.
  for (int y = 0; y < h; ++y) {
    std::vector<std::array<int, 2>> pixels;
    for (int x = 0; x < w; ++x) pixels.push_back({x, y});
    Expected<std::vector<ProbeResult>> traces = probePixels(sep, pixels);
    if (!traces) return traces.status();
    for (int x = 0; x < w; ++x) {
      const ProbeResult& r = (*traces)[std::size_t(x)];
      const std::size_t p = std::size_t(y) * std::size_t(w) + std::size_t(x);
      masks.hit[p] = r.hit;
      if (!r.hit) continue;
      for (const ProbeSegment& s : r.segments) {
        if (int(s.f0.size()) < M || int(s.f1.size()) < M) continue;
        ++counts.segments;
        int candidates = 0;
        for (int m = 0; m < M; ++m) {
          const PeakTable& pt = tables->channels[std::size_t(m)];
          int idx[kMaxPeaksPerSegment];
          if (!pt.peaks.empty() && detectPeaksExact(pt, s.f0[std::size_t(m)], s.f1[std::size_t(m)], s.last, idx) > 0)
            ++candidates;
        }
        if (!s.last && 1.0 - std::exp(-evalTf(scene.tf, s.f1.data()).kappa) >= options.regularFloor)
          masks.regularSample[p] = 1;
        if (candidates >= 2) {
          ++counts.doubleSegments;
          masks.doubleCrossing[p] = 1;
        }
      }
      double d = 0.0;
      for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(a->rgba[4 * p + std::size_t(c)] - b->rgba[4 * p + std::size_t(c)]));
      masks.differs[p] = d > options.differ;
    }
  }
  AmbiguityStats st = ambiguityFromMasks(masks);
  st.scene = sceneName;
  st.dt = dt;
  st.chordDs = options.chordDs;
  st.differ = options.differ;
  st.regularFloor = options.regularFloor;
  st.segments = counts.segments;
  st.doubleSegments = counts.doubleSegments;
  if (masksOut) *masksOut = std::move(masks);
  return st;
}

io::Json ambiguityJson(const AmbiguityStats& s) {
  const auto num = [](double v) { return std::isfinite(v) ? io::Json(v) : io::Json(std::isnan(v) ? "nan" : "inf"); };
  return {{"scene", s.scene},
          {"dt", s.dt},
          {"reference", {{"mode", "peak-chord"}, {"ds", s.chordDs}}},
          {"differ_threshold", s.differ},
          {"regular_floor", s.regularFloor},
          {"pixels", s.pixels},
          {"double_crossing_pixels", s.doublePixels},
          {"differing_pixels", s.differPixels},
          {"differing_in_double_crossing", s.differInDouble},
          {"segments", s.segments},
          {"double_crossing_segments", s.doubleSegments},
          {"share_in_double_crossing", num(s.shareInDouble())},
          {"regular_sample_pixels", s.regularPixels},
          {"differing_in_regular_sample_only", s.differInRegularOnly},
          {"lift", num(s.lift())}};
}

}  // namespace peakcast::eval
