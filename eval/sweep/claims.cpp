#include "eval/sweep/claims.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "eval/sweep/report.h"

namespace peakcast::eval {

namespace {

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

/// Rows that differ only in mode (and the parameters the mode adds) share this.
std::string setting(const ResultRow& r) {
  std::ostringstream s;
  s.precision(17);
  s << r.scene << "|" << r.backend << "|" << r.precision << "|" << r.dt << "|" << (r.tfRes ? std::to_string(*r.tfRes) : "-") << "|"
    << r.width << "x" << r.height;
  return s.str();
}

/// A verdict over a list of measured values: every value satisfies `ok` → confirmed; some
/// does not → refuted; none → not measurable.
template <class Ok>
void judge(ClaimResult& c, const std::vector<double>& values, Ok ok, const std::string& what) {
  if (values.empty()) {
    c.verdict = Verdict::kNotMeasurable;
    return;
  }
  std::vector<double> v = values;
  std::sort(v.begin(), v.end());
  const std::size_t pass = std::size_t(std::count_if(values.begin(), values.end(), ok));
  c.measured = what + ": " + std::to_string(values.size()) + " values, min " + fmt(v.front()) + ", median " +
               fmt(v[v.size() / 2]) + ", max " + fmt(v.back()) + "; " + std::to_string(pass) + " satisfy it";
  c.verdict = pass == values.size() ? Verdict::kConfirmed : Verdict::kRefuted;
}

}  // namespace

const char* verdictName(Verdict v) {
  switch (v) {
    case Verdict::kConfirmed: return "confirmed";
    case Verdict::kRefuted: return "refuted";
    case Verdict::kNotMeasurable: return "not measurable";
  }
  return "?";
}

ErrorKnee errorKnee(const std::vector<double>& dt, const std::vector<double>& error, double minSlope) {
  ErrorKnee k;
  std::vector<std::pair<double, double>> pts;
  for (std::size_t i = 0; i < dt.size() && i < error.size(); ++i)
    if (dt[i] > 0.0 && error[i] > 0.0 && std::isfinite(error[i])) pts.push_back({dt[i], error[i]});
  std::sort(pts.begin(), pts.end());
  if (pts.size() < 2) return k;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i)
    k.slopes.push_back(std::log(pts[i + 1].second / pts[i].second) / std::log(pts[i + 1].first / pts[i].first));
  std::size_t n = 0;  // pairs converging from the smallest Δt up
  while (n < k.slopes.size() && k.slopes[n] >= minSlope) ++n;
  if (n == 0) {
    k.where = ErrorKnee::Where::kBelow;
    k.dt = pts.front().first;
  } else if (n == k.slopes.size()) {
    k.where = ErrorKnee::Where::kAbove;
    k.dt = pts.back().first;
  } else {
    k.where = ErrorKnee::Where::kInside;
    k.dt = pts[n].first;
  }
  return k;
}

std::vector<ClaimResult> evaluateClaims(const std::vector<ResultRow>& rows, const ClaimEvidence& evidence) {
  const std::vector<SegmentStats>& segments = evidence.segments;
  const std::vector<FigureEvidence>& figures = evidence.figures;
  const std::vector<SceneBandwidth>& bandwidths = evidence.bandwidths;
  std::vector<ClaimResult> out;
  std::map<std::string, std::vector<const ResultRow*>> bySetting;
  for (const ResultRow& r : rows) bySetting[setting(r)].push_back(&r);
  auto find = [&](const ResultRow& like, const std::string& mode) -> const ResultRow* {
    for (const ResultRow* r : bySetting[setting(like)])
      if (r->mode == mode && (!r->ds || *r->ds == 2.0)) return r;
    return nullptr;
  };
  // H1, H2, H3 and H14 are judged per peak-opacity rule: the verdict is the default rule's
  // (`constant`, or the only rule swept), and every rule's numbers are listed.
  std::vector<std::string> rules;
  for (const ResultRow& r : rows)
    if (r.mode == "peak-chord" && r.peakOpacity && std::find(rules.begin(), rules.end(), *r.peakOpacity) == rules.end())
      rules.push_back(*r.peakOpacity);
  std::sort(rules.begin(), rules.end());  // "constant" < "corrected": the default first
  if (rules.empty()) rules.push_back("constant");
  auto chordRows = [&](const std::string& rule) {
    std::vector<const ResultRow*> v;
    for (const ResultRow& r : rows)
      if (r.mode == "peak-chord" && r.ds && *r.ds == 2.0 && r.peakOpacity.value_or("constant") == rule) v.push_back(&r);
    return v;
  };
  // One claim over every rule: judge(rule) fills a ClaimResult; the first rule's verdict counts.
  auto perRule = [&](ClaimResult c, auto judgeRule) {
    for (std::size_t k = 0; k < rules.size(); ++k) {
      ClaimResult one = c;
      judgeRule(one, chordRows(rules[k]));
      if (k == 0) c.verdict = one.verdict;
      if (!one.measured.empty())
        c.measured += (c.measured.empty() ? "" : "; ") + ("peak_opacity " + rules[k] + ": ") + one.measured;
      if (k == 0) c.why = one.why;
    }
    if (rules.size() > 1) c.why += " (verdict under peak_opacity " + rules[0] + ")";
    return c;
  };

  out.push_back(perRule(
      ClaimResult{"H1", "t(peak-chord, Δt) / t(postclass, Δt) ∈ [1.10, 1.43] (Δs = 2)", "", "", Verdict::kNotMeasurable,
                  "median frame time"},
      [&](ClaimResult& c, const std::vector<const ResultRow*>& chord) {
        // §16: on the GLSL path first (closest to the paper), the CPU path as a separate result.
        std::map<std::string, std::vector<double>> ratios;
        for (const ResultRow* r : chord)
          if (const ResultRow* p = find(*r, "postclass"); p && p->timeMedian > 0.0)
            ratios[r->backend].push_back(r->timeMedian / p->timeMedian);
        const std::string decides = ratios.count("gpu") ? "gpu" : "cpu";
        judge(c, ratios[decides], [](double x) { return x >= 1.10 && x <= 1.43; }, decides + " time ratio at equal Δt");
        if (decides == "gpu" && !ratios["cpu"].empty()) {
          ClaimResult cpu;
          judge(cpu, ratios["cpu"], [](double x) { return x >= 1.10 && x <= 1.43; }, "cpu time ratio");
          c.measured += "; " + cpu.measured;
        }
        c.why = c.verdict == Verdict::kNotMeasurable ? "needs peak-chord (Δs = 2) and postclass rows at the same Δt"
                : decides == "gpu" ? "median frame times of one run on this machine, verdict on the GLSL path (here "
                                     "whatever GL renderer the sweep ran on; the paper's is a GTX 285)"
                                   : "median frame times of one run on this machine (CPU path; the paper's numbers are "
                                     "GLSL on a GTX 285)";
      }));
  // H2 and H3, one verdict per metric and rule (§13.1): the headline is feature F1 for peak
  // opacity `constant` (a surface model, not a converging integral) and RMSE for `corrected`
  // (which converges to I_post, I21); FLIP is reported for both.
  for (QualityMetric metric : {QualityMetric::kF1, QualityMetric::kFlip, QualityMetric::kRmse}) {
    for (const std::string& rule : rules) {
      const std::vector<const ResultRow*> chord = chordRows(rule);
      std::vector<double> ks, speedups;
      std::size_t beyond = 0, beyondBelow8 = 0;
      std::string used;
      for (const ResultRow* r : chord) {
        const EqualQualityK q = equalQualityK(*r, rows, metric);
        if (q.kind == EqualQualityK::Kind::kNoPostclass) continue;
        used += (used.empty() ? "" : ", ") + r->scene + " Δt " + fmt(r->dt) + ": k " +
                (q.kind == EqualQualityK::Kind::kFound ? std::to_string(q.k) : "> " + std::to_string(q.k)) + ", " +
                (q.kind == EqualQualityK::Kind::kFound ? "" : "≥ ") + fmt(q.speedup) + "×";
        if (q.kind == EqualQualityK::Kind::kFound) {
          ks.push_back(double(q.k));
          speedups.push_back(q.speedup);
        } else {
          ++beyond;
          ks.push_back(std::numeric_limits<double>::infinity());  // above every swept k
          if (q.speedup >= 8.0)
            speedups.push_back(q.speedup);  // a lower bound that already satisfies H3
          else
            ++beyondBelow8;
        }
      }
      const bool headline = (metric == QualityMetric::kF1 && rule == "constant") ||
                            (metric == QualityMetric::kRmse && rule == "corrected");
      const std::string label = std::string(qualityMetricName(metric)) + ", peak_opacity " + rule +
                                (headline ? " (headline)" : "");
      ClaimResult h2{"H2", "\"equivalent sampling factor\" k_eq ∈ [4, 16]: peak-chord (Δs = 2) at Δt as good as postclass at "
                           "Δt/k_eq",
                     "", "", Verdict::kNotMeasurable, label};
      judge(h2, ks, [](double k) { return k >= 4.0 && k <= 16.0; }, "k_eq");
      if (!used.empty()) h2.measured += " — rows: " + used;
      h2.why = h2.verdict == Verdict::kNotMeasurable
                   ? "needs peak-chord (Δs = 2) rows with postclass rows at Δt/k, k ∈ {1, 2, …, 64}, carrying the metric"
                   : std::to_string(beyond) + " rows better than every swept postclass Δt/k (k_eq above the swept range: "
                                              "counted as outside [4, 16], i.e. better than claimed where k > 16)";
      out.push_back(h2);
      ClaimResult h3{"H3", "\"equal-quality speed-up\" t_postclass(Δt/k_eq) / t_peak-chord(Δt) ≥ 8", "", "",
                     Verdict::kNotMeasurable, label};
      judge(h3, speedups, [](double x) { return x >= 8.0; }, "speed-up");
      if (!used.empty()) h3.measured += " — rows: " + used;
      h3.why = h3.verdict == Verdict::kNotMeasurable
                   ? "needs H2's k_eq under this metric"
                   : "median frame times of one run on this machine (CPU); a row beyond the finest postclass counts with "
                     "its lower bound when that is ≥ 8" +
                         (beyondBelow8 ? ", " + std::to_string(beyondBelow8) + " such rows with a lower bound < 8 left out"
                                       : std::string());
      out.push_back(h3);
    }
  }
  {  // H5
    ClaimResult c{"H5", "t(W = 1024) / t(W = 256) ≤ 1.15 at fixed Δs (expected to fail on the CPU: n ∝ W)", "", "",
                  Verdict::kNotMeasurable, "median frame time"};
    std::map<std::string, std::vector<double>> ratios;
    for (const ResultRow& r : rows) {
      if (!r.tfRes || *r.tfRes != 1024) continue;
      for (const ResultRow& s : rows)
        if (s.tfRes && *s.tfRes == 256 && s.mode == r.mode && s.scene == r.scene && s.dt == r.dt && s.ds == r.ds &&
            s.precision == r.precision && s.backend == r.backend && s.width == r.width && s.timeMedian > 0.0)
          ratios[r.backend].push_back(r.timeMedian / s.timeMedian);
    }
    const std::string decides = ratios.count("gpu") ? "gpu" : "cpu";
    judge(c, ratios[decides], [](double x) { return x <= 1.15; }, decides + " time ratio W 1024 / 256");
    if (decides == "gpu" && !ratios["cpu"].empty()) {
      ClaimResult cpu;
      judge(cpu, ratios["cpu"], [](double x) { return x <= 1.15; }, "cpu time ratio");
      c.measured += "; " + cpu.measured;
    }
    c.why = c.verdict == Verdict::kNotMeasurable ? "needs rows at tf_res 256 and 1024 with the same mode, Δt and Δs"
            : decides == "gpu" ? "verdict on the GLSL path (the paper's claim is about GPU texture lookups)"
                               : "CPU path only (n ∝ W, so expected to fail); add backend \"gpu\" for the GLSL path";
    out.push_back(c);
  }
  out.push_back(perRule(
      ClaimResult{"H14", "E(peak-chord) < E(chord-integrate) and < E(preint-box) at equal Δt (RMSE vs gt)", "", "",
                  Verdict::kNotMeasurable, "RMSE vs gt"},
      [&](ClaimResult& c, const std::vector<const ResultRow*>& chord) {
        std::vector<double> margins;  // E(other) / E(peak-chord): > 1 confirms
        for (const ResultRow* r : chord)
          for (const char* other : {"chord-integrate", "preint-box"})
            if (const ResultRow* o = find(*r, other); o && r->rmse > 0.0) margins.push_back(o->rmse / r->rmse);
        judge(c, margins, [](double m) { return m > 1.0; }, "E(other) / E(peak-chord)");
        c.why = c.verdict == Verdict::kNotMeasurable
                    ? "needs peak-chord and chord-integrate / preint-box rows at the same Δt"
                    : "all scenes of the sweep, not only the ridge (Enzo-like) scenario the claim names";
      }));
  // The row of `mode` on `scene` at `dt` (double, Δs 2 where the mode uses it, the scene's W,
  // peak_opacity constant where it applies).
  auto rowAt = [&](const std::string& scene, const std::string& mode, double dt) -> const ResultRow* {
    for (const ResultRow& r : rows)
      if (r.scene == scene && r.mode == mode && r.dt == dt && r.precision == "double" && !r.tfRes &&
          (!r.ds || *r.ds == 2.0) && (!r.peakOpacity || *r.peakOpacity == "constant"))
        return &r;
    return nullptr;
  };
  auto statsOf = [&](const std::string& scene, const std::string& mode) -> const SegmentStats* {
    for (const SegmentStats& st : segments)
      if (st.scene == scene && st.mode == mode && st.dense) return &st;
    return nullptr;
  };
  {  // H6
    ClaimResult c{"H6", "DDA is faster than chord and its peak recall is ≥ chord's (256², 512² TFs; recall = share of "
                        "segments with ρ̄ ≥ 0.9 × the dense-chord supremum)", "", "", Verdict::kNotMeasurable,
                  "per-segment peak recall; median frame time"};
    std::size_t pass = 0, n = 0;
    for (const SegmentStats& dda : segments) {
      if (dda.mode != "peak-dda" || !dda.dense) continue;
      const SegmentStats* chordStats = statsOf(dda.scene, "peak-chord");
      const ResultRow* tD = rowAt(dda.scene, "peak-dda", dda.dt);
      const ResultRow* tC = rowAt(dda.scene, "peak-chord", dda.dt);
      if (!chordStats || !tD || !tC || tC->timeMedian <= 0.0) continue;
      ++n;
      const double ratio = tD->timeMedian / tC->timeMedian;
      const bool ok = ratio < 1.0 && dda.recall() >= chordStats->recall();
      pass += ok;
      c.measured += (c.measured.empty() ? "" : "; ") + dda.scene + " (W " + std::to_string(dda.tfRes) + ", Δt " +
                    fmt(dda.dt) + "): recall dda " + fmt(dda.recall()) + " vs chord " + fmt(chordStats->recall()) +
                    ", t dda/chord " + fmt(ratio);
    }
    c.verdict = n == 0 ? Verdict::kNotMeasurable : pass == n ? Verdict::kConfirmed : Verdict::kRefuted;
    c.why = n == 0 ? "needs peak-dda and peak-chord rows and their per-segment statistics (segment_stats.json) on a "
                     "texture TF"
                   : "per-segment recall over a 16×16 ray grid against peak-chord at Δs = 0.25 texel (segment_stats.json); "
                     "times from results.csv; every scene's own W, which the paper's 256²/512² condition may not match";
    out.push_back(c);
  }
  {  // H12
    ClaimResult c{"H12", "|E_dda − E_chord| / E_chord ≤ 0.1; slab false-peak rate > 0; t_wu > t_dda and E_wu ≥ 0.95 E_dda", "",
                  "", Verdict::kNotMeasurable, "RMSE vs gt; per-segment false peaks; median frame time"};
    std::size_t checks = 0, pass = 0;
    std::vector<std::string> parts;
    for (const SegmentStats& slab : segments) {
      if (slab.mode != "peak-slab" || !slab.dense) continue;
      ++checks;
      pass += slab.falsePeaks > 0;
      parts.push_back(slab.scene + ": slab false-peak rate " + fmt(slab.falseRate()));
    }
    std::vector<double> relErr, wuTime, wuErr;
    for (const ResultRow& d : rows) {
      if (d.mode != "peak-dda" || d.precision != "double" || d.tfRes || (d.peakOpacity && *d.peakOpacity != "constant"))
        continue;
      if (const ResultRow* ch = rowAt(d.scene, "peak-chord", d.dt); ch && ch->rmse > 0.0)
        relErr.push_back(std::abs(d.rmse - ch->rmse) / ch->rmse);
      if (const ResultRow* wu = rowAt(d.scene, "peak-wu", d.dt); wu && d.timeMedian > 0.0 && d.rmse > 0.0) {
        wuTime.push_back(wu->timeMedian / d.timeMedian);
        wuErr.push_back(wu->rmse / d.rmse);
      }
    }
    auto sub = [&](const std::vector<double>& v, auto ok, const std::string& what) {
      if (v.empty()) return;
      ClaimResult t;
      judge(t, v, ok, what);
      ++checks;
      pass += t.verdict == Verdict::kConfirmed;
      parts.push_back(t.measured);
    };
    sub(relErr, [](double x) { return x <= 0.1; }, "|E_dda − E_chord| / E_chord");
    sub(wuTime, [](double x) { return x > 1.0; }, "t_wu / t_dda");
    sub(wuErr, [](double x) { return x >= 0.95; }, "E_wu / E_dda");
    for (const std::string& p : parts) c.measured += (c.measured.empty() ? "" : "; ") + p;
    c.verdict = checks == 0 ? Verdict::kNotMeasurable : pass == checks ? Verdict::kConfirmed : Verdict::kRefuted;
    c.why = checks == 0 ? "needs peak-dda, peak-chord, peak-wu and peak-slab rows and segment statistics"
                        : std::to_string(pass) + " of " + std::to_string(checks) +
                              " sub-claims hold (false peaks: ρ̄ above the dense-chord supremum + 1e-6 per segment; errors "
                              "are RMSE vs gt at equal Δt)";
    out.push_back(c);
  }
  // The figure claims (§16 H8, H10, H11, H13, H15) from the rows of the sweep that render a
  // figure's frames: each names the scenes it reads by their stem (eval/scenes/<stem>.json,
  // "figure.hypotheses"); a frame whose TF is patched (Fig. 5 d, f) has no row and is left out.
  auto stemIs = [](const std::string& scene, const std::string& stem) { return scene.rfind(stem, 0) == 0; };
  std::vector<std::string> sceneList;
  for (const ResultRow& r : rows)
    if (std::find(sceneList.begin(), sceneList.end(), r.scene) == sceneList.end()) sceneList.push_back(r.scene);
  // The row of `mode` on `scene` at `dt` and `ds` (nullopt: a mode without Δs), double, the
  // scene's W, peak_opacity `rule` where the mode has one.
  auto rowWith = [&](const std::string& scene, const std::string& mode, double dt, std::optional<double> ds,
                     const std::string& rule = "constant") -> const ResultRow* {
    for (const ResultRow& r : rows)
      if (r.scene == scene && r.mode == mode && r.dt == dt && r.precision == "double" && !r.tfRes &&
          r.backend == "cpu" && (ds ? (r.ds && *r.ds == *ds) : !r.ds) && r.peakOpacity.value_or(rule) == rule)
        return &r;
    return nullptr;
  };
  // An error under `metric`, lower is better: 1 − F1 for feature F1, the value otherwise.
  auto errorOf = [](const ResultRow& r, QualityMetric m) {
    const double q = qualityOf(r, m);
    return m == QualityMetric::kF1 ? 1.0 - q : q;
  };
  // Per metric, the rules the rows have: F1 and FLIP for `constant`, RMSE for both.
  std::vector<std::pair<QualityMetric, std::string>> metricRules;
  for (const auto& [m, rule] : std::vector<std::pair<QualityMetric, std::string>>{
           {QualityMetric::kF1, "constant"}, {QualityMetric::kFlip, "constant"}, {QualityMetric::kRmse, "corrected"},
           {QualityMetric::kRmse, "constant"}})
    if (std::find(rules.begin(), rules.end(), rule) != rules.end()) metricRules.push_back({m, rule});
  auto metricLabel = [&](QualityMetric m, const std::string& rule) {
    const bool headline = (m == QualityMetric::kF1 && rule == "constant") || (m == QualityMetric::kRmse && rule == "corrected");
    return std::string(qualityMetricName(m)) + ", peak_opacity " + rule + (headline ? " (headline)" : "");
  };
  // Sub-claims of one verdict: every one measured and holding → confirmed; one fails →
  // refuted; none measured → not measurable.
  struct Parts {
    std::size_t measured = 0, pass = 0;
    std::string text;
    void add(bool ok, const std::string& what) {
      ++measured;
      pass += ok;
      text += (text.empty() ? "" : "; ") + what + (ok ? " ✓" : " ✗");
    }
    Verdict verdict() const {
      return measured == 0 ? Verdict::kNotMeasurable : pass == measured ? Verdict::kConfirmed : Verdict::kRefuted;
    }
    /// Fills c's numbers, verdict and why: `needs` when nothing was measured, else how many
    /// sub-claims hold and `note`.
    void finish(ClaimResult& c, const std::string& needs, const std::string& note) const {
      c.measured = text;
      c.verdict = verdict();
      c.why = c.verdict == Verdict::kNotMeasurable
                  ? needs
                  : std::to_string(pass) + " of " + std::to_string(measured) + " sub-claims hold" + note;
    }
  };
  {  // H8: Fig. 5 on ftle_pair
    for (const auto& [metric, rule] : metricRules) {
      ClaimResult c{"H8", "Fig. 5: (i) frame b (postclass Δt 0.25, 1.2 fps) is 8–29× slower than each other frame; (ii) "
                          "peak-chord error at Δt 4 within 10% of its error at Δt 1",
                    "", "", Verdict::kNotMeasurable, metricLabel(metric, rule) + "; median frame time"};
      Parts p;
      for (const std::string& scene : sceneList) {
        if (!stemIs(scene, "ftle_pair")) continue;
        const ResultRow* b = rowWith(scene, "postclass", 0.25, std::nullopt);
        const std::vector<std::tuple<std::string, const ResultRow*>> others{
            {"a postclass Δt 4", rowWith(scene, "postclass", 4.0, std::nullopt)},
            {"c peak-separable Δt 4", rowWith(scene, "peak-separable", 4.0, std::nullopt, rule)},
            {"e peak-chord Δt 4 Δs 2", rowWith(scene, "peak-chord", 4.0, 2.0, rule)},
            {"g peak-spline Δt 4 Δs 2", rowWith(scene, "peak-spline", 4.0, 2.0, rule)}};
        for (const auto& [name, o] : others)
          if (b && o && o->timeMedian > 0.0) {
            const double ratio = b->timeMedian / o->timeMedian;
            p.add(ratio >= 8.0 && ratio <= 29.0, scene + " t_b / t(" + name + ") " + fmt(ratio));
          }
        const ResultRow* c4 = rowWith(scene, "peak-chord", 4.0, 2.0, rule);
        const ResultRow* c1 = rowWith(scene, "peak-chord", 1.0, 2.0, rule);
        if (c4 && c1 && !std::isnan(errorOf(*c4, metric)) && !std::isnan(errorOf(*c1, metric))) {
          const double e4 = errorOf(*c4, metric), e1 = errorOf(*c1, metric);
          p.add(e4 <= 1.1 * e1, scene + " E(Δt 4) " + fmt(e4) + " vs 1.1 × E(Δt 1) " + fmt(1.1 * e1) +
                                    (metric == QualityMetric::kF1 ? " (E = 1 − F1)" : ""));
        }
      }
      p.finish(c,
               "needs ftle_pair rows: postclass Δt 0.25 and 4, peak-separable, peak-chord and peak-spline at Δt 4 "
               "(Δs 2) and peak-chord at Δt 1, carrying the metric",
               "; frames d and f (the TF rasterised at 1024², a patched scene) have no sweep row: "
               "`peakcast figure` renders them");
      out.push_back(c);
    }
  }
  {  // H10: Fig. 7 on cosmo_pair, frame c = peak-chord at the scene's Δt (2), b = postclass at Δt/16
    for (const auto& [metric, rule] : metricRules) {
      ClaimResult c{"H10", "Fig. 7: t_b / t_c ≈ 10.7 (≥ 8); E(c) ≤ E(postclass at Δt/16); frame-rate ratios to (c): "
                           "chord-integrate 0.83, spline 0.59, DDA 0.98, slab 0.66 (± 25%)",
                    "", "", Verdict::kNotMeasurable, metricLabel(metric, rule) + "; median frame time"};
      Parts p;
      for (const std::string& scene : sceneList) {
        if (!stemIs(scene, "cosmo_pair")) continue;
        for (double dt : {2.0}) {
          const ResultRow* cc = rowWith(scene, "peak-chord", dt, 2.0, rule);
          const ResultRow* b = rowWith(scene, "postclass", dt / 16.0, std::nullopt);
          if (!cc || !(cc->timeMedian > 0.0)) continue;
          if (b) {
            const double ratio = b->timeMedian / cc->timeMedian;
            p.add(ratio >= 8.0, scene + " t_b / t_c " + fmt(ratio));
            const double ec = errorOf(*cc, metric), eb = errorOf(*b, metric);
            if (!std::isnan(ec) && !std::isnan(eb))
              p.add(ec <= eb, scene + " E(c) " + fmt(ec) + " vs E(b) " + fmt(eb) +
                                  (metric == QualityMetric::kF1 ? " (E = 1 − F1)" : ""));
          }
          const std::vector<std::tuple<std::string, const ResultRow*, double>> ratios{
              {"chord-integrate", rowWith(scene, "chord-integrate", dt, 2.0), 0.83},
              {"peak-spline", rowWith(scene, "peak-spline", dt, 2.0, rule), 0.59},
              {"peak-dda", rowWith(scene, "peak-dda", dt, std::nullopt, rule), 0.98},
              {"peak-slab", rowWith(scene, "peak-slab", dt, std::nullopt, rule), 0.66}};
          for (const auto& [name, o, paper] : ratios)
            if (o && o->timeMedian > 0.0) {
              const double fpsRatio = cc->timeMedian / o->timeMedian;
              p.add(std::abs(fpsRatio / paper - 1.0) <= 0.25,
                    scene + " fps(" + name + ") / fps(c) " + fmt(fpsRatio) + " (paper " + fmt(paper) + ")");
            }
        }
      }
      p.finish(c,
               "needs cosmo_pair rows: peak-chord at Δt 2 (Δs 2), postclass at Δt 0.125, chord-integrate, "
               "peak-spline, peak-dda and peak-slab at Δt 2",
               " (CPU times of one run; the paper's are a GTX 285's)");
      out.push_back(c);
    }
  }
  {  // H11: splines on noisy data (cosmo_pair, high-frequency) and on smooth data (vortex_jet, ftle_pair)
    for (const auto& [metric, rule] : metricRules) {
      ClaimResult c{"H11", "splines less aliased on noisy data (E_spline < E_chord at equal Δt), chord with a smaller Δt "
                           "better on smooth data at equal time",
                    "", "", Verdict::kNotMeasurable, metricLabel(metric, rule) + "; median frame time"};
      Parts p;
      for (const std::string& scene : sceneList) {
        const bool noisy = stemIs(scene, "cosmo_pair");
        const bool smooth = stemIs(scene, "vortex_jet") || stemIs(scene, "ftle_pair");
        if (!noisy && !smooth) continue;
        std::vector<const ResultRow*> chord, spline;
        for (const ResultRow& r : rows) {
          if (r.scene != scene || r.precision != "double" || r.tfRes || r.backend != "cpu" || !r.ds || *r.ds != 2.0 ||
              r.peakOpacity.value_or(rule) != rule || std::isnan(errorOf(r, metric)) || !(r.timeMedian > 0.0))
            continue;
          if (r.mode == "peak-chord") chord.push_back(&r);
          if (r.mode == "peak-spline") spline.push_back(&r);
        }
        if (noisy) {
          for (const ResultRow* sp : spline)
            for (const ResultRow* ch : chord)
              if (ch->dt == sp->dt)
                p.add(errorOf(*sp, metric) < errorOf(*ch, metric),
                      scene + " Δt " + fmt(sp->dt) + ": E_spline " + fmt(errorOf(*sp, metric)) + " vs E_chord " +
                          fmt(errorOf(*ch, metric)));
        } else {
          // Chord's error at the spline row's time, log-linear between the two chord rows whose
          // times bracket it; only where chord at that time runs a smaller Δt.
          std::sort(chord.begin(), chord.end(), [](auto* a, auto* b) { return a->timeMedian < b->timeMedian; });
          for (const ResultRow* sp : spline) {
            for (std::size_t k = 0; k + 1 < chord.size(); ++k) {
              const ResultRow *lo = chord[k], *hi = chord[k + 1];
              if (!(lo->timeMedian <= sp->timeMedian && sp->timeMedian <= hi->timeMedian)) continue;
              const double w = hi->timeMedian > lo->timeMedian
                                   ? (std::log(sp->timeMedian) - std::log(lo->timeMedian)) /
                                         (std::log(hi->timeMedian) - std::log(lo->timeMedian))
                                   : 0.0;
              const double e = errorOf(*lo, metric) + w * (errorOf(*hi, metric) - errorOf(*lo, metric));
              const double dtEq = std::exp(std::log(lo->dt) + w * (std::log(hi->dt) - std::log(lo->dt)));
              if (!(dtEq < sp->dt)) break;
              p.add(e < errorOf(*sp, metric), scene + " spline Δt " + fmt(sp->dt) + ": E " + fmt(errorOf(*sp, metric)) +
                                                  " vs chord at equal time (Δt ≈ " + fmt(dtEq) + ") " + fmt(e));
              break;
            }
          }
        }
      }
      p.finish(c,
               "needs peak-chord and peak-spline rows (Δs 2) on cosmo_pair (noisy) and vortex_jet or ftle_pair "
               "(smooth)",
               "; noisy = cosmo_pair (high-frequency data), smooth = vortex_jet, ftle_pair");
      out.push_back(c);
    }
  }
  {  // H13: Fig. 8 on ct_phantom, postclass vs peak-dda at the same Δt
    ClaimResult c{"H13", "Fig. 8: DDA peak finding costs 10–30% in frame rate at the same Δt (time ratio ∈ [1.10, 1.43])",
                  "", "", Verdict::kNotMeasurable, "median frame time"};
    std::vector<double> ratios;
    std::string used;
    for (const ResultRow& r : rows) {
      if (!stemIs(r.scene, "ct_phantom") || r.mode != "peak-dda" || r.precision != "double" || r.tfRes ||
          r.backend != "cpu" || r.peakOpacity.value_or("constant") != "constant")
        continue;
      const ResultRow* post = rowWith(r.scene, "postclass", r.dt, std::nullopt);
      if (!post || !(post->timeMedian > 0.0)) continue;
      ratios.push_back(r.timeMedian / post->timeMedian);
      used += (used.empty() ? "" : ", ") + r.scene + " Δt " + fmt(r.dt) + ": " + fmt(ratios.back());
    }
    judge(c, ratios, [](double x) { return x >= 1.10 && x <= 1.43; }, "t(peak-dda) / t(postclass)");
    if (!used.empty()) c.measured += " — rows: " + used;
    c.why = c.verdict == Verdict::kNotMeasurable ? "needs ct_phantom rows of peak-dda and postclass at the same Δt"
                                                 : "CPU median frame times of one run (the paper's pairs: 1.13, 1.33, 1.26)";
    out.push_back(c);
  }
  {  // H9: separable peak finding, cost on one channel and the shading ambiguity on two
    ClaimResult c{"H9", "separable 1D peak finding is about as fast as 1D peak finding (t_sep / t_peak1d ≤ 1.1, one channel) "
                        "and shows ambiguities where both channels peak (the pixels where it differs from peak-chord, "
                        "Δs → 0, concentrate where both channels cross 0.5 in one segment)",
                  "", "", Verdict::kNotMeasurable,
                  "median frame time; pixel-difference mask vs per-segment double-crossing mask"};
    Parts p;
    // (i) every scene with rows of both modes at one Δt: peak1d refuses M ≥ 2, so these are
    // one-channel scenes, where both solve the same root.
    for (const ResultRow& r : rows) {
      if (r.mode != "peak1d" || r.precision != "double" || r.tfRes || r.backend != "cpu" ||
          r.peakOpacity.value_or("constant") != "constant" || !(r.timeMedian > 0.0))
        continue;
      const ResultRow* sep = rowWith(r.scene, "peak-separable", r.dt, std::nullopt);
      if (!sep || !(sep->timeMedian > 0.0)) continue;
      const double ratio = sep->timeMedian / r.timeMedian;
      p.add(ratio <= 1.1, r.scene + " Δt " + fmt(r.dt) + ": t_sep / t_peak1d " + fmt(ratio));
    }
    // (ii) concentration: most differing pixels lie in the mask (P(double | differ) ≥ 0.5) and
    // a pixel in it differs at least twice as often as one outside (lift ≥ 2).
    for (const AmbiguityStats& a : evidence.ambiguity) {
      const double share = a.shareInDouble(), lift = a.lift();
      std::ostringstream what;
      what << a.scene << " Δt " << fmt(a.dt) << ": " << a.differPixels << " of " << a.pixels << " pixels differ, "
           << a.doublePixels << " in the double-crossing mask; P(double | differ) " << fmt(share) << ", lift "
           << (std::isinf(lift) ? std::string("∞") : fmt(lift)) << "; " << a.differInRegularOnly
           << " differing pixels lie only in the regular-sample mask (" << a.regularPixels << " rays)";
      if (std::isnan(share)) {
        what << " (no pixel differs: no ambiguity shows)";
        p.add(false, what.str());
        continue;
      }
      p.add(share >= 0.5 && (std::isinf(lift) || lift >= 2.0), what.str());
    }
    p.finish(c,
             "needs peak1d and peak-separable rows of a one-channel scene (eval/scenes/ftle_forward.json) and the "
             "ambiguity statistics of a sup-gaussian scene with M ≥ 2 (ambiguity.json: spec modes peak-separable "
             "and peak-chord)",
             "; a pixel differs when max |Δ| over RGBA > the threshold in ambiguity.json; concentrated: P(double | differ) "
             "≥ 0.5 and lift P(differ | double) / P(differ | not double) ≥ 2; the regular-sample mask: rays with a "
             "segment whose sample at t1, which peak-separable composites after its peak (§7) and peak-chord does not "
             "(§8), has a(f1) ≥ 0.05 — the other cause of a difference");
    out.push_back(c);
  }
  {  // H15: Fig. 9 on combustion4, postclass Δt 0.5 vs peak-chord Δt 1 Δs 2
    ClaimResult c{"H15", "Fig. 9: t(peak-chord, Δt 1, Δs 2) / t(postclass, Δt 0.5) ∈ [0.9, 1.2] and feature recall of "
                         "peak-chord > postclass's",
                  "", "", Verdict::kNotMeasurable, "median frame time; feature recall (vs the feature truth)"};
    Parts p;
    for (const std::string& scene : sceneList) {
      if (!stemIs(scene, "combustion4")) continue;
      const ResultRow* peak = rowWith(scene, "peak-chord", 1.0, 2.0);
      const ResultRow* post = rowWith(scene, "postclass", 0.5, std::nullopt);
      if (!peak || !post || !(post->timeMedian > 0.0)) continue;
      const double ratio = peak->timeMedian / post->timeMedian;
      p.add(ratio >= 0.9 && ratio <= 1.2, scene + " time ratio " + fmt(ratio));
      if (!std::isnan(peak->featRecall) && !std::isnan(post->featRecall))
        p.add(peak->featRecall > post->featRecall,
              scene + " feature recall " + fmt(peak->featRecall) + " vs " + fmt(post->featRecall));
    }
    p.finish(c, "needs combustion4 rows of peak-chord (Δt 1, Δs 2, peak_opacity constant) and postclass (Δt 0.5)",
             "");
    out.push_back(c);
  }
  {  // H17: TF samples per segment from the probe (segment_stats.json, peak-chord, Δs 2)
    ClaimResult c{"H17", "mean TF samples n per segment ≈ 1 + W E|f'| Δt/Δs (within 25%), tending to 1 as Δt → 0", "",
                  "", Verdict::kNotMeasurable, "mean n per segment over a 16×16 ray grid"};
    Parts p;
    std::map<std::string, std::vector<const SegmentStats*>> byScene;
    for (const SegmentStats& st : segments)
      if (st.mode == "peak-chord" && st.ds && *st.ds == 2.0 && st.chordSegments > 0) byScene[st.scene].push_back(&st);
    for (auto& [scene, list] : byScene) {
      std::sort(list.begin(), list.end(), [](auto* a, auto* b) { return a->dt < b->dt; });
      for (const SegmentStats* st : list)
        p.add(std::abs(st->meanN / st->predictedN() - 1.0) <= 0.25,
              scene + " Δt " + fmt(st->dt) + ": n " + fmt(st->meanN) + " vs " + fmt(st->predictedN()) +
                  " (classified " + fmt(st->meanClassifications) + ")");
      if (list.size() >= 2) {
        bool monotone = true;
        for (std::size_t k = 0; k + 1 < list.size(); ++k) monotone = monotone && list[k]->meanN <= list[k + 1]->meanN;
        p.add(monotone && list.front()->meanN - 1.0 < list.back()->meanN - 1.0,
              scene + " n − 1 falls with Δt: " + fmt(list.back()->meanN - 1.0) + " at Δt " + fmt(list.back()->dt) +
                  " → " + fmt(list.front()->meanN - 1.0) + " at Δt " + fmt(list.front()->dt));
      }
    }
    p.finish(c, "needs peak-chord segment statistics (segment_stats.json) at Δs 2",
             "; n = max(1, ⌈‖W ⊙ Δf‖/Δs⌉) per segment, W E|f'| Δt measured as E‖W ⊙ Δf‖; "
             "'classified' counts what monotonic skipping leaves");
    out.push_back(c);
  }
  {  // H4: the recommended setting against every row of equal or lower time on its scene
    for (const auto& [metric, rule] : metricRules) {
      ClaimResult c{"H4", "recommended setting: 1024² TF, chord marching, Δt 2, Δs 2 — its error within 10% of the best "
                          "setting of equal or lower cost on the sweep",
                    "", "", Verdict::kNotMeasurable, metricLabel(metric, rule) + "; median frame time"};
      Parts p;
      for (const std::string& scene : sceneList) {
        const ResultRow* rec = nullptr;
        for (const ResultRow& r : rows)
          if (r.scene == scene && r.mode == "peak-chord" && r.tfRes && *r.tfRes == 1024 && r.dt == 2.0 && r.ds &&
              *r.ds == 2.0 && r.precision == "double" && r.backend == "cpu" && r.peakOpacity.value_or(rule) == rule &&
              !std::isnan(errorOf(r, metric)) && r.timeMedian > 0.0)
            rec = &r;
        if (!rec) continue;
        const ResultRow* best = nullptr;
        std::size_t candidates = 0;
        for (const ResultRow& r : rows) {
          if (r.scene != scene || r.precision != "double" || r.backend != "cpu" || r.width != rec->width ||
              r.peakOpacity.value_or(rule) != rule || !(r.timeMedian > 0.0) || r.timeMedian > rec->timeMedian ||
              std::isnan(errorOf(r, metric)))
            continue;
          ++candidates;
          if (!best || errorOf(r, metric) < errorOf(*best, metric)) best = &r;
        }
        const double e = errorOf(*rec, metric), eb = errorOf(*best, metric);
        std::ostringstream what;
        what << scene << ": E(recommended) " << fmt(e) << " at " << fmt(rec->timeMedian * 1e3) << " ms; best of "
             << candidates << " rows at ≤ that time: " << best->mode << " Δt " << fmt(best->dt)
             << (best->ds ? " Δs " + fmt(*best->ds) : std::string()) << " W "
             << (best->tfRes ? std::to_string(*best->tfRes) : std::string("scene's")) << ", E " << fmt(eb) << " at "
             << fmt(best->timeMedian * 1e3) << " ms" << (metric == QualityMetric::kF1 ? " (E = 1 − F1)" : "");
        p.add(e <= 1.1 * eb, what.str());
      }
      p.finish(c,
               "needs the H4 grid: peak-chord rows at tf_res 1024, Δt 2, Δs 2 (and the other settings), as the paper "
               "spec's grid \"H4/H5\" renders them",
               "; grid rows of every W are scored against the scene's own truth (its TF at the scene's W)");
      out.push_back(c);
    }
  }
  {  // H7: Fig. 5's analytic chord frame against its rasterised DDA frame
    ClaimResult c{"H7", "for analytic TFs, chord marching is more efficient than texture + DDA (t_chord,analytic < "
                        "t_dda,1024² at equal error)",
                  "", "", Verdict::kNotMeasurable, "median frame time; RMSE vs the figure's reference frame"};
    // Errors within 5 % of each other count as equal: then time alone decides.
    constexpr double kEqualErrorRel = 0.05;
    std::size_t faster = 0, noWorse = 0, noBetter = 0, pairs = 0;
    for (const FigureEvidence& fig : figures)
      for (const FigureFrameEvidence& ch : fig.frames) {
        if (ch.mode != "peak-chord" || ch.tfPatched || !(ch.timeMedian > 0.0)) continue;
        for (const FigureFrameEvidence& dd : fig.frames) {
          if (dd.mode != "peak-dda" || !dd.tfPatched || dd.dt != ch.dt || !(dd.timeMedian > 0.0)) continue;
          ++pairs;
          faster += ch.timeMedian < dd.timeMedian;
          const double tol = kEqualErrorRel * std::max(ch.rmseVsReference, dd.rmseVsReference);
          noWorse += ch.rmseVsReference <= dd.rmseVsReference + tol;
          noBetter += ch.rmseVsReference >= dd.rmseVsReference - tol;
          c.measured += (c.measured.empty() ? "" : "; ") + fig.scene + " frames " + ch.label + " (chord, analytic) vs " +
                        dd.label + " (DDA, rasterised TF), Δt " + fmt(ch.dt) + ": t " + fmt(ch.timeMedian * 1e3) +
                        " vs " + fmt(dd.timeMedian * 1e3) + " ms, RMSE vs frame " + fig.reference + " " +
                        fmt(ch.rmseVsReference) + " vs " + fmt(dd.rmseVsReference);
        }
      }
    if (pairs > 0) {
      // Faster and no worse (within 5 %): faster at equal error. Slower and no better: slower at
      // equal error. A trade (faster but worse, or slower but better) needs a Δt sweep of both.
      c.verdict = faster == pairs && noWorse == pairs ? Verdict::kConfirmed
                  : faster == 0 && noBetter == pairs ? Verdict::kRefuted
                                                     : Verdict::kNotMeasurable;
      c.why = c.verdict == Verdict::kConfirmed ? "chord on the analytic TF is faster and no worse (errors within 5 % count "
                                                 "as equal), so faster at equal error"
              : c.verdict == Verdict::kRefuted ? "chord on the analytic TF is slower and no better (errors within 5 % "
                                                 "count as equal), so slower at equal error"
                                               : "one is faster, the other more accurate by more than 5 %: equal error "
                                                 "needs a Δt sweep of both frames";
    } else {
      c.why = "needs a figure with a peak-chord frame on the analytic TF and a peak-dda frame on the TF rasterised "
              "(Fig. 5, eval/scenes/ftle_pair.json, frames e and f; spec key \"figures\")";
    }
    out.push_back(c);
  }
  {  // H16: feature masks at Δs and Δs/2 from a figure's frames
    ClaimResult c{"H16", "features found by peak finding persist when Δs is refined: feature-mask IoU between Δs and Δs/2 "
                         "≥ 0.95",
                  "", "", Verdict::kNotMeasurable, "IoU of the masks alpha > 0.05"};
    std::vector<double> ious;
    for (const FigureEvidence& fig : figures)
      for (const FigureFrameEvidence& a : fig.frames)
        for (const FigureFrameEvidence& b : fig.frames) {
          if (a.mode != b.mode || a.dt != b.dt || !a.ds || !b.ds || *a.ds != 2.0 * *b.ds || a.tfPatched != b.tfPatched ||
              a.mask.empty() || a.mask.size() != b.mask.size())
            continue;
          std::size_t both = 0, either = 0;
          for (std::size_t i = 0; i < a.mask.size(); ++i) {
            both += a.mask[i] && b.mask[i];
            either += a.mask[i] || b.mask[i];
          }
          if (either == 0) continue;
          ious.push_back(double(both) / double(either));
          c.measured += (c.measured.empty() ? "" : "; ") + fig.scene + " frames " + a.label + " (Δs " + fmt(*a.ds) +
                        ") and " + b.label + " (Δs " + fmt(*b.ds) + "), " + a.mode + " Δt " + fmt(a.dt) + ": IoU " +
                        fmt(ious.back()) + " (" + std::to_string(either) + " pixels in either mask)";
        }
    if (!ious.empty()) {
      const std::string rows_ = c.measured;
      judge(c, ious, [](double x) { return x >= 0.95; }, "IoU");
      c.measured += " — " + rows_;
      c.why = "masks of the figure's EXRs (alpha > 0.05), at the sweep's size";
    } else {
      c.why = "needs a figure with two frames of one peak mode and Δt at Δs and Δs/2 (Fig. 9, "
              "eval/scenes/combustion4_*.json, frames peak and peak-ds1; spec key \"figures\")";
    }
    out.push_back(c);
  }
  {  // H18: the knee of postclass's error against Δt, predicted at 1/(2ν)
    for (QualityMetric metric : {QualityMetric::kRmse, QualityMetric::kFlip}) {
      ClaimResult c{"H18", "composite sampling needs ν = ν(ρ)·max|f'| (Bergner): postclass error vs Δt has its knee near "
                           "Δt ≈ 1/(2ν)",
                    "", "", Verdict::kNotMeasurable,
                    std::string(qualityMetricName(metric)) + " of postclass against Δt (knee: slope ≥ 0.75 below it)"};
      Parts p;
      for (const SceneBandwidth& bw : bandwidths) {
        if (!stemIs(bw.scene, "ftle_pair") || !(bw.bandwidth > 0.0)) continue;
        std::vector<double> dts, errs;
        for (const ResultRow& r : rows)
          if (r.scene == bw.scene && r.mode == "postclass" && r.precision == "double" && !r.tfRes && r.backend == "cpu" &&
              !std::isnan(qualityOf(r, metric))) {
            dts.push_back(r.dt);
            errs.push_back(qualityOf(r, metric));
          }
        const ErrorKnee k = errorKnee(dts, errs);
        if (k.where == ErrorKnee::Where::kUnknown) continue;
        const double predicted = 1.0 / (2.0 * bw.bandwidth);
        std::vector<double> sorted = dts;
        std::sort(sorted.begin(), sorted.end());
        std::ostringstream what;
        what << bw.scene << ": ν(ρ) " << fmt(bw.tfBandwidth) << " /u × max|f'| " << fmt(bw.maxSlope) << " u per unit = ν "
             << fmt(bw.bandwidth) << " per world unit, predicted knee Δt " << fmt(predicted) << "; slopes";
        for (std::size_t i = 0; i < k.slopes.size(); ++i) what << (i ? ", " : " ") << fmt(k.slopes[i]);
        bool ok = false;
        if (k.where == ErrorKnee::Where::kInside) {
          what << "; measured knee Δt " << fmt(k.dt);
          ok = std::abs(std::log2(k.dt / predicted)) <= 1.0;
        } else if (k.where == ErrorKnee::Where::kBelow) {
          what << "; no converging pair: knee below the smallest swept Δt " << fmt(sorted.front());
          ok = predicted <= 2.0 * sorted.front();
        } else {
          what << "; every pair converges: knee above the largest swept Δt " << fmt(sorted.back());
          ok = predicted >= 0.5 * sorted.back();
        }
        p.add(ok, what.str());
      }
      p.finish(c,
               "needs postclass rows of ftle_pair (the sup-of-Gaussians scene) at several Δt and its feature truth's "
               "bandwidth",
               "; within a factor 2 counts as near; ν from the feature truth (oracle::featureStep: the TF's spectral "
               "extent where its spectrum falls to 1e-3, times the largest node gradient of u)");
      out.push_back(c);
    }
  }
  const std::vector<std::tuple<const char*, const char*, const char*>> others{
      {"H19", "Fig. 1 uses Δs = 4, W = 1024", "a recorded scenario setting (eval/scenes/vortex_jet.json), no number"}};
  for (const auto& [id, h, why] : others) out.push_back({id, h, "–", why, Verdict::kNotMeasurable, "–"});
  std::stable_sort(out.begin(), out.end(), [](const ClaimResult& a, const ClaimResult& b) {
    return std::stoi(a.id.substr(1)) < std::stoi(b.id.substr(1));
  });
  // A verdict on errors against the ground truth (a "vs gt" metric) is only as good as the
  // truth: every unconverged one it may rest on is named beside it (#24). A claim that names
  // its rows' scenes rests on those; one that names none, on every scene.
  std::map<std::string, double> unconverged;  // scene → the largest gt_last_diff of its rows
  for (const ResultRow& r : rows)
    if (!r.gtConverged && !r.gtKey.empty()) unconverged[r.scene] = std::max(unconverged[r.scene], r.gtLastDiff);
  if (!unconverged.empty()) {
    std::set<std::string> allScenes;
    for (const ResultRow& r : rows) allScenes.insert(r.scene);
    for (ClaimResult& c : out) {
      if (c.metric.find("vs gt") == std::string::npos || c.verdict == Verdict::kNotMeasurable) continue;
      bool namesAny = false;
      for (const std::string& sc : allScenes) namesAny = namesAny || c.measured.find(sc) != std::string::npos;
      std::string which;
      for (const auto& [scene, diff] : unconverged)
        if (!namesAny || c.measured.find(scene) != std::string::npos)
          which += (which.empty() ? "" : ", ") + scene + " (last diff or bound reached " + fmt(diff) + ")";
      if (which.empty()) continue;
      c.caveat = "the ground truth did not converge for " + which +
                 ": errors below that are not resolved, and the verdict may change against a converged truth "
                 "(report.md, ground-truth table)";
      c.why += (c.why.empty() ? "" : "; ") + ("caveat: " + c.caveat);
    }
  }
  return out;
}

std::string renderClaims(const std::vector<ClaimResult>& claims) {
  std::ostringstream md;
  md << "# The paper's claims on this sweep\n\ndocs/algorithms.md §16, evaluated on results.csv. Only ratios measured in "
        "this run on this machine count; absolute frame rates are not comparable with the paper's GTX 285.\n\n"
     << "Every verdict names its metric (docs/algorithms.md §13.1): peak modes with peak_opacity `constant` model features "
        "(one surface per TF peak) and are judged first by feature F1 against the feature truth; `corrected` converges "
        "to the postclass integral and is judged first by RMSE against the converged truth.\n\n"
     << "| id | hypothesis (the paper's words) | metric | measured (and the rows it rests on) | verdict | why |\n"
        "| --- | --- | --- | --- | --- | --- |\n";
  // A '|' inside a cell (|E_dda − E_chord|, E|f'|) would end it: escaped.
  const auto cell = [](const std::string& text) {
    std::string out;
    for (char ch : text) {
      if (ch == '|') out += '\\';
      out += ch;
    }
    return out.empty() ? std::string("–") : out;
  };
  for (const ClaimResult& c : claims)
    md << "| " << c.id << " | " << cell(c.hypothesis) << " | " << cell(c.metric) << " | " << cell(c.measured) << " | **"
       << verdictName(c.verdict) << "**" << (c.caveat.empty() ? "" : " (caveat: truth not converged)") << " | "
       << cell(c.why) << " |\n";
  return md.str();
}

}  // namespace peakcast::eval
