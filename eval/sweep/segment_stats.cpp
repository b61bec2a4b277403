#include "eval/sweep/segment_stats.h"

#include <algorithm>
#include <array>
#include <cmath>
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

/// Whether the dense reference's largest composited peak sits at an interior sample
/// s_j = j/n, 0 < j < n − 1, of its chord (n = max(1, ⌈texels/Δs⌉), S8/C5): not at the front
/// end (shared with the previous segment's excluded back end) nor at the last sample, where a
/// monotone tail whose maximum is the excluded back end peaks.
bool interiorSupremum(const ProbeSegment& s, double texels, double denseDs) {
  const ProbePeak* best = nullptr;
  for (const ProbePeak& p : s.peaks)
    if (!best || p.rho > best->rho) best = &p;
  if (!best) return false;
  const double n = std::max(1.0, std::ceil(texels / denseDs));
  const double j = std::round(best->s * n);
  return j > 0.0 && j < n - 1.0;
}

int largestTextureRes(const TransferFunction& tf) {
  if (const auto* t = std::get_if<TextureTf>(&tf)) return *std::max_element(t->res.begin(), t->res.end());
  return 0;
}

}  // namespace

Expected<SegmentStats> segmentPeakStats(const Scene& scene, const std::string& sceneName, const std::string& mode,
                                        double dt, std::optional<double> ds, const SegmentStatsOptions& options) {
  const std::optional<Mode> m = parseMode(mode);
  if (!m) return Status::badInput("segment statistics: '" + mode + "' is not a DVR mode");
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
  std::vector<ProbeResult> none;
  Expected<std::vector<ProbeResult>> b = options.dense ? probePixels(dense, pixels) : none;
  if (!b) return b.status();

  SegmentStats st;
  st.scene = sceneName;
  st.mode = mode;
  st.dt = dt;
  st.ds = ds;
  st.tfRes = largestTextureRes(scene.tf);
  st.dense = options.dense;
  const int M = scene.tfSpace.dims();
  // ‖W ⊙ (f1 − f0)‖₂ in texels (S8's chord length).
  const auto texels = [&](const ProbeSegment& s) {
    double sq = 0.0;
    for (int m = 0; m < M && std::size_t(m) < s.f0.size() && std::size_t(m) < s.f1.size(); ++m) {
      const double d = double(tfAxisResolution(scene.tf, m)) * (s.f1[std::size_t(m)] - s.f0[std::size_t(m)]);
      sq += d * d;
    }
    return std::sqrt(sq);
  };
  double sumN = 0.0, sumTexels = 0.0, sumClass = 0.0, sumSlope = 0.0;
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    const ProbeResult& pa = (*a)[k];
    if (!pa.hit) continue;
    ++st.rays;
    if (ds) {
      for (const ProbeSegment& s : pa.segments) {
        if (!s.skipped.empty() || s.f0.empty()) continue;
        const double len = texels(s);
        ++st.chordSegments;
        sumTexels += len;
        sumN += std::max(1.0, std::ceil(len / *ds));
        sumClass += double(s.tfSamples);
        double sq = 0.0;
        for (std::size_t m = 0; m < s.f0.size() && m < s.f1.size(); ++m) sq += (s.f1[m] - s.f0[m]) * (s.f1[m] - s.f0[m]);
        if (s.ell > 0.0) sumSlope += std::sqrt(sq) / s.ell;
      }
    }
    if (!options.dense) continue;
    const ProbeResult& pb = (*b)[k];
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
        if (!interiorSupremum(*it->second, texels(*it->second), options.denseDs)) {
          ++st.boundarySegments;
          continue;
        }
        ++st.featureSegments;
        if (rho >= options.recallFactor * sup) ++st.recalled;
      }
    }
  }
  if (st.chordSegments) {
    const double n = double(st.chordSegments);
    st.meanN = sumN / n;
    st.meanTexels = sumTexels / n;
    st.meanClassifications = sumClass / n;
    st.meanSlope = sumSlope / n;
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
          {"boundary_segments", s.boundarySegments},
          {"dense_reference", s.dense},
          {"chord_segments", s.chordSegments},
          {"mean_n", s.meanN},
          {"predicted_n", s.chordSegments && s.ds ? io::Json(s.predictedN()) : io::Json()},
          {"mean_texels", s.meanTexels},
          {"mean_classifications", s.meanClassifications},
          {"mean_slope", s.meanSlope},
          {"reference", {{"mode", "peak-chord"}, {"ds", o.denseDs}, {"rays_per_axis", o.raysPerAxis},
                         {"recall_factor", o.recallFactor}, {"false_margin", o.falseMargin}, {"floor", o.floor}}}};
}

}  // namespace peakcast::eval
