#include "tf/peak_table.h"

#include <cmath>
#include <sstream>
#include <type_traits>
#include <variant>

#include "tf/tf_eval.h"

namespace peakcast {

namespace {

/// a(v) of the TF at v (its own lookup), a = 1 − e^{−κ}.
double tfOpacityAt(const TransferFunction& tf, double v) {
  const double k = std::visit([&](const auto& t) { return evalTf<double>(t, &v).kappa; }, tf);
  return -std::expm1(-k);
}

/// C7 on control points (sorted by u): maximal runs of equal x strictly above both neighbours.
void controlPointPeaks(const std::vector<ControlPoint>& pts, std::vector<Peak>& out) {
  const std::size_t n = pts.size();
  for (std::size_t p = 0; p < n;) {
    std::size_t q = p;
    while (q + 1 < n && pts[q + 1].x == pts[p].x) ++q;
    if (p > 0 && q + 1 < n && pts[p - 1].x < pts[p].x && pts[q + 1].x < pts[q].x) {
      Peak k;
      k.value = 0.5 * (pts[p].u + pts[q].u);
      out.push_back(k);
    }
    p = q + 1;
  }
}

/// §6.1 texel rule on a 1-D texture's stored alpha.
void texelPeaks(const TextureTf& tf, std::vector<Peak>& out) {
  const int W = tf.res[0];
  auto a = [&](int i) { return tf.texelDouble(4 * std::size_t(std::clamp(i, 0, W - 1)) + 3); };
  for (int p = 0; p < W;) {
    int q = p;
    while (q + 1 < W && a(q + 1) == a(p)) ++q;
    if (a(p - 1) < a(p) && a(q + 1) < a(q)) {
      Peak k;
      k.value = double(p + q + 1) / (2.0 * W);
      out.push_back(k);
    }
    p = q + 1;
  }
}

}  // namespace

Expected<std::vector<Peak>> findTfPeaks(const TransferFunction& tf, const std::string& where) {
  std::vector<Peak> out;
  if (const auto* t = std::get_if<TextureTf>(&tf)) {
    if (t->dims != 1) return Status::badInput(where + ": peak1d needs a 1-D TF");
    if (!t->controlPoints.empty())
      controlPointPeaks(t->controlPoints, out);
    else
      texelPeaks(*t, out);
  } else if (const auto* l = std::get_if<LobesTf>(&tf)) {
    for (const GaussianLobe& lobe : l->lobes)
      if (lobe.height > 0.0 && lobe.mean[0] >= 0.0 && lobe.mean[0] <= 1.0) {
        Peak k;
        k.value = lobe.mean[0];
        out.push_back(k);
      }
  } else if (const auto* g = std::get_if<SupGaussianTf>(&tf)) {
    if (g->height > 0.0 && g->centres[0] >= 0.0 && g->centres[0] <= 1.0) {
      Peak k;
      k.value = g->centres[0];
      out.push_back(k);
    }
  } else {
    return Status::badInput(where + ": peak1d finds peaks of piecewise-linear, texture, gaussian and sup-gaussian "
                                    "TFs; a " + std::string(std::holds_alternative<BoxTf>(tf) ? "box" : "product") +
                            " TF has no peaks (docs/algorithms.md §6.1) — give render.peak1d.diracs and set "
                            "render.peak1d.tf_peaks false");
  }
  for (Peak& p : out) p.alpha = tfOpacityAt(tf, p.value);
  return out;
}

Expected<PeakTable> buildPeakTable(const TransferFunction& tf, const Peak1dOptions& o, const std::string& where) {
  if (o.maxPeaks < 1 || o.maxPeaks > kMaxPeaksPerSegment)
    return Status::badInput(where + ".peak1d.max_peaks = " + std::to_string(o.maxPeaks) + ": must lie in [1, 4]");
  if (o.detection == PeakDetection::kTable && (o.tableResolution < 1 || o.tableResolution > 4096))
    return Status::badInput(where + ".peak1d.table_resolution = " + std::to_string(o.tableResolution) +
                            ": must lie in [1, 4096]");
  if (o.solver == PeakSolver::kGpu && (o.iterations < 1 || o.iterations > 64))
    return Status::badInput(where + ".peak1d.iterations = " + std::to_string(o.iterations) + ": must lie in [1, 64]");
  if (!(o.minOpacity >= 0.0 && o.minOpacity <= 1.0))
    return Status::badInput(where + ".peak1d.min_opacity must lie in [0, 1]");
  PeakTable t;
  t.maxPeaks = o.maxPeaks;
  if (o.tfPeaks) {
    Expected<std::vector<Peak>> found = findTfPeaks(tf, where + ".mode = peak1d");
    if (!found) return found.status();
    for (const Peak& p : *found)
      if (p.alpha >= o.minOpacity) t.peaks.push_back(p);  // §6.1: a ≥ a_min; a zero peak keeps its slot (§6.4)
  }
  for (std::size_t i = 0; i < o.diracs.size(); ++i) {
    const DiracPeak& d = o.diracs[i];
    const std::string key = where + ".peak1d.diracs[" + std::to_string(i) + "]";
    if (!(d.value >= 0.0 && d.value <= 1.0)) return Status::badInput(key + ": the value must lie in [0, 1]");
    if (!(d.alpha >= 0.0 && d.alpha <= 1.0)) return Status::badInput(key + ": the opacity must lie in [0, 1]");
    for (int c = 0; c < 3; ++c)
      if (!(d.color[c] >= 0.0 && d.color[c] <= 1.0)) return Status::badInput(key + ": colours must lie in [0, 1]");
    Peak p;
    p.value = d.value;
    p.dirac = true;
    p.alpha = d.alpha;
    p.color = d.color;
    t.peaks.push_back(p);  // a zero Dirac keeps its slot among the first P_max (§6.2, §6.4): a no-op composite
  }
  std::stable_sort(t.peaks.begin(), t.peaks.end(), [](const Peak& a, const Peak& b) { return a.value < b.value; });
  if (o.detection != PeakDetection::kTable) return t;

  const int W = o.tableResolution, P = o.maxPeaks;
  t.resolution = W;
  t.entries.assign(std::size_t(W) * W * P, -1);
  const auto& pk = t.peaks;
  for (int i = 0; i < W; ++i)
    for (int j = 0; j < W; ++j) {
      // Union range [min(i,j)/W, (max(i,j)+1)/W); the last bin is closed at 1 so that a
      // last-segment crossing at s_b = 1 can be found.
      const int lo = std::min(i, j), hi = std::max(i, j);
      const double a = double(lo) / W, b = double(hi + 1) / W;
      const int first = int(std::lower_bound(pk.begin(), pk.end(), a, [](const Peak& p, double s) { return p.value < s; }) -
                            pk.begin());
      int last = first;  // one past the range
      while (last < int(pk.size()) && (pk[last].value < b || (hi == W - 1 && pk[last].value <= 1.0))) ++last;
      std::int32_t* e = &t.entries[(std::size_t(i) * W + j) * P];
      int k = 0;
      if (j >= i)
        for (int m = first; m < last && k < P; ++m) e[k++] = m;
      else
        for (int m = last - 1; m >= first && k < P; --m) e[k++] = m;
    }
  return t;
}

}  // namespace peakcast
