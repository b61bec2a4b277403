#include "eval/sweep/claims.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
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

std::vector<ClaimResult> evaluateClaims(const std::vector<ResultRow>& rows, const std::vector<SegmentStats>& segments) {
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
      ClaimResult{"H1", "t(peak-chord, Δt) / t(postclass, Δt) ∈ [1.10, 1.43] (Δs = 2)", "", ""},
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
  struct Equal {
    std::vector<double> kEq, speedups;
    std::size_t beyond = 0;
  };
  auto equalOf = [&](const std::vector<const ResultRow*>& chord) {
    Equal e;
    for (const ResultRow* r : chord) {
      const EqualQuality q = equalQualitySpeedup(*r, rows);
      if (q.kind == EqualQuality::Kind::kInterpolated) {
        e.kEq.push_back(r->dt / q.postclassDt);
        e.speedups.push_back(q.speedup);
      } else if (q.kind == EqualQuality::Kind::kBeyondFinest) {
        ++e.beyond;
      }
    }
    return e;
  };
  out.push_back(perRule(
      ClaimResult{"H2", "equivalent sampling factor k_eq ∈ [4, 16] (peak-chord vs postclass, RMSE vs gt)", "", ""},
      [&](ClaimResult& c, const std::vector<const ResultRow*>& chord) {
        const Equal e = equalOf(chord);
        judge(c, e.kEq, [](double k) { return k >= 4.0 && k <= 16.0; }, "k_eq = Δt / Δt*(postclass at equal RMSE)");
        if (e.beyond) c.measured += ", " + std::to_string(e.beyond) + " rows beat every swept postclass Δt (k_eq above the range)";
        c.why = c.verdict == Verdict::kNotMeasurable ? "needs peak-chord rows whose RMSE lies within the swept postclass range"
                                                     : "k_eq from log-log interpolation of postclass RMSE against Δt (§13 "
                                                       "uses k ∈ {1, 2, 4, …, 64}; the interpolation is finer)";
      }));
  out.push_back(perRule(ClaimResult{"H3", "t_postclass(Δt/k_eq) / t_peak(Δt) ≥ 8", "", ""},
                        [&](ClaimResult& c, const std::vector<const ResultRow*>& chord) {
                          judge(c, equalOf(chord).speedups, [](double s) { return s >= 8.0; }, "equal-quality speedup");
                          c.why = c.verdict == Verdict::kNotMeasurable ? "needs H2's k_eq"
                                                                       : "postclass time interpolated log-log at Δt*";
                        }));
  {  // H5
    ClaimResult c{"H5", "t(W = 1024) / t(W = 256) ≤ 1.15 at fixed Δs (expected to fail on the CPU: n ∝ W)", "", ""};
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
      ClaimResult{"H14", "E(peak-chord) < E(chord-integrate) and < E(preint-box) at equal Δt (RMSE vs gt)", "", ""},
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
      if (st.scene == scene && st.mode == mode) return &st;
    return nullptr;
  };
  {  // H6
    ClaimResult c{"H6", "DDA is faster than chord and its peak recall is ≥ chord's (256², 512² TFs; recall = share of "
                        "segments with ρ̄ ≥ 0.9 × the dense-chord supremum)", "", ""};
    std::size_t pass = 0, n = 0;
    for (const SegmentStats& dda : segments) {
      if (dda.mode != "peak-dda") continue;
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
                  ""};
    std::size_t checks = 0, pass = 0;
    std::vector<std::string> parts;
    for (const SegmentStats& slab : segments) {
      if (slab.mode != "peak-slab") continue;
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
  const std::vector<std::tuple<const char*, const char*, const char*>> others{
      {"H4", "the recommended setting (1024², chord, Δt 2, Δs 2) is within 10% of the best of equal or lower cost",
       "needs the H4 grid Δt ∈ {0.5,1,2,4} × Δs ∈ {0.5,1,2,4,8} × W ∈ {256,512,1024} (the paper sweep)"},
      {"H7", "chord on an analytic TF is faster than texture + DDA at equal error", "needs paired analytic/texture scenes"},
      {"H8", "Fig. 5 frame ratios; peak-chord error at Δt 4 within 10% of Δt 1", "needs the ftle_pair figure frames"},
      {"H9", "t_sep / t_peak1d ≤ 1.1; differences where both channels cross 0.5", "needs a per-segment double-crossing mask"},
      {"H10", "Fig. 7 frame-time ratios", "needs the cosmo_pair figure frames"},
      {"H11", "splines less aliased on noisy data, chord better at equal time on smooth data", "needs noisy and smooth scenes"},
      {"H13", "Fig. 8 paired frame-rate drops", "needs the ct_phantom figure frames"},
      {"H15", "Fig. 9 time ratio and feature recall", "needs the combustion4 figure frames"},
      {"H16", "feature mask IoU between Δs and Δs/2 ≥ 0.95", "needs the images of both Δs (mask comparison)"},
      {"H17", "mean TF samples per segment ≈ 1 + W E|f'| Δt/Δs", "needs E|f'| per ray (probe statistics)"},
      {"H18", "postclass error knee near Δt ≈ 1/(2ν)", "needs ν(ρ) of the scene's TF"},
      {"H19", "Fig. 1 uses Δs = 4, W = 1024", "a recorded scenario setting (eval/scenes/vortex_jet.json), no number"}};
  for (const auto& [id, h, why] : others) out.push_back({id, h, "–", why, Verdict::kNotMeasurable});
  std::sort(out.begin(), out.end(), [](const ClaimResult& a, const ClaimResult& b) {
    return std::stoi(a.id.substr(1)) < std::stoi(b.id.substr(1));
  });
  return out;
}

std::string renderClaims(const std::vector<ClaimResult>& claims) {
  std::ostringstream md;
  md << "# The paper's claims on this sweep\n\nALGORITHMS.md §16, evaluated on results.csv. Only ratios measured in "
        "this run on this machine count; absolute frame rates are not comparable with the paper's GTX 285.\n\n"
     << "| id | hypothesis | measured | verdict | why |\n| --- | --- | --- | --- | --- |\n";
  for (const ClaimResult& c : claims)
    md << "| " << c.id << " | " << c.hypothesis << " | " << (c.measured.empty() ? "–" : c.measured) << " | **"
       << verdictName(c.verdict) << "** | " << c.why << " |\n";
  return md.str();
}

}  // namespace peakcast::eval
