#include "eval/sweep/segment_stats.h"

#include <algorithm>
#include <array>
#include <map>

#include "peakcast/modes.h"
#include "peakcast/probe.h"

namespace peakcast::eval {

namespace {

/// ρ̄ of a segment: the largest composited peak opacity (0 when none was composited).
double peakRho(const ProbeSegment& s) {
  double r = 0.0;
  for (const ProbePeak& p : s.peaks) r = std::max(r, p.rho);
  return r;
}

int largestTextureRes(const TransferFunction& tf) {
  if (const auto* t = std::get_if<TextureTf>(&tf)) return *std::max_element(t->res.begin(), t->res.end());
  return 0;
}

}  // namespace

Expected<SegmentStats> segmentPeakStats(const Scene& scene, const std::string& sceneName, const std::string& mode,
                                        double dt, std::optional<double> ds, const SegmentStatsOptions& options) {
  const std::optional<Mode> m = parseMode(mode);
  if (!m || !isDvrMode(*m)) return Status::badInput("segment statistics: '" + mode + "' is not a DVR mode");
  Scene test = scene, dense = scene;
  test.render.mode = *m;
  test.render.dt = dt;
  if (ds) test.render.ds = *ds;
  dense.render.mode = Mode::kPeakChord;
  dense.render.dt = dt;
  dense.render.ds = options.denseDs;
  dense.render.maxTfSamples = std::max<std::int64_t>(dense.render.maxTfSamples, 1 << 20);

  std::vector<std::array<int, 2>> pixels;
  const int n = std::max(1, options.raysPerAxis);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      pixels.push_back({int((i + 0.5) * scene.camera.width / n), int((j + 0.5) * scene.camera.height / n)});
  Expected<std::vector<ProbeResult>> a = probePixels(test, pixels);
  if (!a) return a.status();
  Expected<std::vector<ProbeResult>> b = probePixels(dense, pixels);
  if (!b) return b.status();

  SegmentStats st;
  st.scene = sceneName;
  st.mode = mode;
  st.dt = dt;
  st.ds = ds;
  st.tfRes = largestTextureRes(scene.tf);
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    const ProbeResult& pa = (*a)[k];
    const ProbeResult& pb = (*b)[k];
    if (!pa.hit) continue;
    ++st.rays;
    // Same Δt and anchored lattice: the segments agree by index; early termination may end
    // one trace sooner, so only segments present in both count.
    std::map<std::int64_t, const ProbeSegment*> ref;
    for (const ProbeSegment& s : pb.segments) ref[s.index] = &s;
    for (const ProbeSegment& s : pa.segments) {
      const auto it = ref.find(s.index);
      if (it == ref.end()) continue;
      ++st.segments;
      const double sup = peakRho(*it->second), rho = peakRho(s);
      if (rho > sup + options.falseMargin) ++st.falsePeaks;
      if (sup >= options.floor) {
        ++st.featureSegments;
        if (rho >= options.recallFactor * sup) ++st.recalled;
      }
    }
  }
  return st;
}

io::Json segmentStatsJson(const SegmentStats& s, const SegmentStatsOptions& o) {
  return {{"scene", s.scene},
          {"mode", s.mode},
          {"dt", s.dt},
          {"ds", s.ds ? io::Json(*s.ds) : io::Json()},
          {"tf_res", s.tfRes},
          {"rays", s.rays},
          {"segments", s.segments},
          {"feature_segments", s.featureSegments},
          {"recalled", s.recalled},
          {"recall", s.recall()},
          {"false_peaks", s.falsePeaks},
          {"false_peak_rate", s.falseRate()},
          {"reference", {{"mode", "peak-chord"}, {"ds", o.denseDs}, {"rays_per_axis", o.raysPerAxis},
                         {"recall_factor", o.recallFactor}, {"false_margin", o.falseMargin}, {"floor", o.floor}}}};
}

}  // namespace peakcast::eval
