#include "eval/sweep/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <tuple>

namespace peakcast::eval {

namespace {

std::string fmt(double x, const char* f = "%.4g") {
  if (std::isinf(x)) return x > 0 ? "∞" : "−∞";
  if (std::isnan(x)) return "–";
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

double lerpLog(double x, double x0, double x1, double y0, double y1) {
  const double a = (std::log(x) - std::log(x0)) / (std::log(x1) - std::log(x0));
  return std::exp(std::log(y0) + a * (std::log(y1) - std::log(y0)));
}

}  // namespace

EqualQuality equalQualitySpeedup(const ResultRow& row, const std::vector<ResultRow>& postRows) {
  EqualQuality q;
  std::vector<const ResultRow*> post;
  for (const ResultRow& p : postRows)
    if (p.mode == "postclass" && p.scene == row.scene && p.precision == row.precision && p.backend == row.backend &&
        p.tfRes == row.tfRes &&
        p.width == row.width && p.height == row.height && p.rmse > 0.0 && p.timeMedian > 0.0)
      post.push_back(&p);
  if (post.empty() || !(row.timeMedian > 0.0)) return q;
  std::sort(post.begin(), post.end(), [](const ResultRow* a, const ResultRow* b) { return a->dt < b->dt; });
  const double e = row.rmse;
  if (e < post.front()->rmse) {  // even the finest postclass is worse: a lower bound
    q.kind = EqualQuality::Kind::kBeyondFinest;
    q.postclassDt = post.front()->dt;
    q.postclassTime = post.front()->timeMedian;
  } else if (e >= post.back()->rmse) {
    q.kind = EqualQuality::Kind::kBeyondCoarsest;
    q.postclassDt = post.back()->dt;
    q.postclassTime = post.back()->timeMedian;
  } else {
    q.kind = EqualQuality::Kind::kInterpolated;
    for (std::size_t i = 0; i + 1 < post.size(); ++i) {
      const ResultRow& a = *post[i];
      const ResultRow& b = *post[i + 1];
      if ((a.rmse <= e && e <= b.rmse) || (b.rmse <= e && e <= a.rmse)) {
        // log E linear in log Δt between the bracketing points, then log t linear in log Δt.
        const double s = a.rmse == b.rmse ? 0.0 : (std::log(e) - std::log(a.rmse)) / (std::log(b.rmse) - std::log(a.rmse));
        q.postclassDt = std::exp(std::log(a.dt) + s * (std::log(b.dt) - std::log(a.dt)));
        q.postclassTime = lerpLog(q.postclassDt, a.dt, b.dt, a.timeMedian, b.timeMedian);
        break;
      }
    }
  }
  q.speedup = q.postclassTime / row.timeMedian;
  return q;
}

const char* qualityMetricName(QualityMetric m) {
  switch (m) {
    case QualityMetric::kRmse: return "RMSE vs gt";
    case QualityMetric::kFlip: return "FLIP vs gt";
    case QualityMetric::kF1: return "feature F1";
  }
  return "?";
}

double qualityOf(const ResultRow& r, QualityMetric m) {
  switch (m) {
    case QualityMetric::kRmse: return r.rmse;
    case QualityMetric::kFlip: return r.flipGt;
    case QualityMetric::kF1: return r.featF1;
  }
  return std::nan("");
}

EqualQualityK equalQualityK(const ResultRow& row, const std::vector<ResultRow>& rows, QualityMetric metric) {
  EqualQualityK q;
  const double e = qualityOf(row, metric);
  if (std::isnan(e) || !(row.timeMedian > 0.0)) return q;
  const bool higherBetter = metric == QualityMetric::kF1;
  const ResultRow* finest = nullptr;
  int finestK = 0;
  for (int k = 1; k <= 64; k *= 2) {
    const ResultRow* post = nullptr;
    for (const ResultRow& p : rows)
      if (p.mode == "postclass" && p.scene == row.scene && p.precision == row.precision && p.backend == row.backend &&
          p.tfRes == row.tfRes && p.width == row.width && p.height == row.height && p.timeMedian > 0.0 &&
          std::abs(p.dt * k - row.dt) <= 1e-12 * row.dt && !std::isnan(qualityOf(p, metric)))
        post = &p;
    if (!post) continue;
    finest = post;
    finestK = k;
    const double v = qualityOf(*post, metric);
    if (higherBetter ? v >= e : v <= e) {
      q.kind = EqualQualityK::Kind::kFound;
      q.k = k;
      q.postclassDt = post->dt;
      q.postclassTime = post->timeMedian;
      q.speedup = post->timeMedian / row.timeMedian;
      return q;
    }
  }
  if (!finest) return q;
  q.kind = EqualQualityK::Kind::kBeyondFinest;
  q.k = finestK;
  q.postclassDt = finest->dt;
  q.postclassTime = finest->timeMedian;
  q.speedup = finest->timeMedian / row.timeMedian;
  return q;
}

namespace {

std::string kCell(const EqualQualityK& q) {
  switch (q.kind) {
    case EqualQualityK::Kind::kFound: return std::to_string(q.k) + " (" + fmt(q.speedup, "%.3g") + "×)";
    case EqualQualityK::Kind::kBeyondFinest: return "> " + std::to_string(q.k) + " (≥ " + fmt(q.speedup, "%.3g") + "×)";
    case EqualQualityK::Kind::kNoPostclass: return "–";
  }
  return "–";
}

}  // namespace

TruthConvergence truthConvergence(const io::Json& record) {
  TruthConvergence cv;
  std::vector<double> d;
  if (record.contains("levels") && record["levels"].is_array())
    for (const io::Json& l : record["levels"])
      if (l.contains("max_abs_diff_to_previous") && l["max_abs_diff_to_previous"].is_number())
        d.push_back(l["max_abs_diff_to_previous"].get<double>());
  for (std::size_t k = 1; k < d.size(); ++k)
    if (d[k] > 0.0 && d[k - 1] > 0.0) cv.orders.push_back(std::log2(d[k - 1] / d[k]));
  if (!cv.orders.empty() && cv.orders.back() > 0.0) cv.remaining = d.back() / (std::exp2(cv.orders.back()) - 1.0);
  return cv;
}

std::vector<FixedCost> fixedFrameCosts(const std::vector<ResultRow>& rows) {
  std::map<std::tuple<std::string, std::string, std::string, std::string, std::optional<double>, std::optional<int>,
                      std::optional<std::string>, int, int>,
           std::vector<const ResultRow*>>
      groups;
  for (const ResultRow& r : rows)
    if (r.timeMedian > 0.0)
      groups[{r.scene, r.mode, r.backend, r.precision, r.ds, r.tfRes, r.peakOpacity, r.width, r.height}].push_back(&r);
  std::vector<FixedCost> out;
  for (const auto& [key, list] : groups) {
    if (list.size() < 3) continue;
    // Least squares on x = 1/Δt: t = a + b x.
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = double(list.size());
    for (const ResultRow* r : list) {
      const double x = 1.0 / r->dt, y = r->timeMedian;
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
    const double den = n * sxx - sx * sx;
    if (!(std::abs(den) > 0.0)) continue;
    FixedCost c;
    c.b = (n * sxy - sx * sy) / den;
    c.a = (sy - c.b * sx) / n;
    const ResultRow* coarsest = *std::max_element(list.begin(), list.end(), [](auto* p, auto* q) { return p->dt < q->dt; });
    c.scene = coarsest->scene;
    c.mode = coarsest->mode;
    c.ds = coarsest->ds;
    c.tfRes = coarsest->tfRes;
    c.peakOpacity = coarsest->peakOpacity.value_or("");
    c.points = int(list.size());
    c.shareAtLargestDt = c.a / coarsest->timeMedian;
    for (const ResultRow* r : list)
      c.maxRelResidual = std::max(c.maxRelResidual, std::abs(c.a + c.b / r->dt - r->timeMedian) / r->timeMedian);
    out.push_back(c);
  }
  return out;
}

io::Json oneSegmentJson(const OneSegmentCost& c) {
  return {{"scene", c.scene}, {"mode", c.mode}, {"ds", c.ds ? io::Json(*c.ds) : io::Json()}, {"dt", c.dt},
          {"time_median_s", c.timeMedian}, {"segments", c.segments}, {"rays_hit", c.raysHit}};
}

std::string renderReport(const SweepSpec& spec, const std::vector<ResultRow>& rows,
                         const std::vector<io::Json>& groundTruths, const io::Json& notApplicable,
                         const std::vector<io::Json>& featureTruths,
                         const std::vector<OneSegmentCost>& oneSegment) {
  std::ostringstream md;
  md << "# Sweep `" << spec.name << "`\n\n"
     << "Spec: `" << spec.path << "`. " << rows.size() << " configurations; times are the median of " << spec.repeats
     << " renders after " << spec.warmup << " warm-up (rays only, no loading or tables), on " << "this machine; "
     << "errors are against the converged ground truth (postclass, rule mid, double; docs/algorithms.md §13) over "
        "linear RGBA. `above` = share of pixels with some RGBA error > "
     << fmt(spec.threshold) << "; α-recall = §13's pixel recall (reference α > 0.1 shown with α > 0.05). Against the "
        "feature truth (docs/algorithms.md §13.1, one surface per local maximum of the TF opacity along each ray): F1, "
        "precision P and the mean first-feature depth error (voxels) of each render's Z_hit, τ_z = max(Δt, 1 voxel). "
        "FLIP = mean LDR-FLIP of the sRGB previews against the postclass truth (gt) and the feature image (feat). "
        "k_eq = the smallest k ∈ {1, 2, …, 64} with postclass at Δt/k at least as good under that metric, with the "
        "speed-up t(postclass at Δt/k) / t(row).\n\n";
  std::map<std::string, std::vector<const ResultRow*>> byScene;
  for (const ResultRow& r : rows) byScene[r.scene].push_back(&r);
  for (auto& [scene, list] : byScene) {
    md << "## " << scene << "\n\n"
       << "| mode | precision | Δt | Δs | W | peak α | time (s) | samples/s | RMSE | PSNR | max | SSIM | above | α-recall | "
          "F1 | P | depth err | FLIP gt | FLIP feat | k_eq F1 | k_eq FLIP | k_eq RMSE | equal-RMSE speedup (interpolated) |\n"
       << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
          "| --- | --- | --- | --- |\n";
    std::sort(list.begin(), list.end(), [](const ResultRow* a, const ResultRow* b) {
      return std::tie(a->mode, a->backend, a->precision, a->dt, a->ds, a->tfRes) <
             std::tie(b->mode, b->backend, b->precision, b->dt, b->ds, b->tfRes);
    });
    for (const ResultRow* r : list) {
      std::string speed = "";
      if (r->mode != "postclass") {
        const EqualQuality q = equalQualitySpeedup(*r, rows);
        switch (q.kind) {
          case EqualQuality::Kind::kInterpolated:
            speed = fmt(q.speedup, "%.3g") + "× (postclass Δt " + fmt(q.postclassDt, "%.3g") + ")";
            break;
          case EqualQuality::Kind::kBeyondFinest:
            speed = "≥ " + fmt(q.speedup, "%.3g") + "× (finer than postclass Δt " + fmt(q.postclassDt, "%.3g") + ")";
            break;
          case EqualQuality::Kind::kBeyondCoarsest:
            speed = "worse than postclass Δt " + fmt(q.postclassDt, "%.3g");
            break;
          case EqualQuality::Kind::kNoPostclass:
            speed = "no postclass rows";
            break;
        }
      }
      md << "| " << r->mode << " | " << r->precision << (r->backend == "gpu" ? ", GLSL" : "") << " | " << fmt(r->dt) << " | " << (r->ds ? fmt(*r->ds) : "")
         << " | " << (r->tfRes ? std::to_string(*r->tfRes) : "scene") << " | " << (r->peakOpacity ? *r->peakOpacity : "")
         << " | " << fmt(r->timeMedian) << " | " << fmt(r->samplesPerSecond, "%.3g") << " | " << fmt(r->rmse) << " | "
         << fmt(r->psnr, "%.2f") << " | " << fmt(r->maxAbs) << " | " << fmt(r->ssim, "%.4f") << " | "
         << fmt(r->fracAbove, "%.3f") << " | " << fmt(r->featureRecall, "%.3f") << " | " << fmt(r->featF1, "%.3f") << " | "
         << fmt(r->featPrecision, "%.3f") << " | " << fmt(r->depthErrMean, "%.3g") << " | " << fmt(r->flipGt, "%.4f")
         << " | " << fmt(r->flipFeat, "%.4f") << " | "
         << (r->mode == "postclass" ? "" : kCell(equalQualityK(*r, rows, QualityMetric::kF1))) << " | "
         << (r->mode == "postclass" ? "" : kCell(equalQualityK(*r, rows, QualityMetric::kFlip))) << " | "
         << (r->mode == "postclass" ? "" : kCell(equalQualityK(*r, rows, QualityMetric::kRmse))) << " | " << speed
         << " |\n";
    }
    md << "\n";
  }
  md << "## Ground truth\n\n| key | method | per-pixel error bound reached | asked | final Δt | samples | pieces at "
        "min_piece | last max-abs diff | measured order p per level | non-converged pixels | levels |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const io::Json& g : groundTruths) {
    const TruthConvergence cv = truthConvergence(g);
    std::string orders;
    for (double p : cv.orders) orders += (orders.empty() ? "" : ", ") + fmt(p, "%.2f");
    const bool adaptive = g.value("method", std::string("halving")) == "adaptive";
    // adaptive: the estimate the refinement certified; halving: the remaining error at the
    // measured order (an estimate from the last two levels, not a certificate).
    const double reached = adaptive ? g.value("achieved_bound", 0.0) : cv.remaining;
    md << "| " << g.value("key", "") << " | " << g.value("method", std::string("halving")) << " | " << fmt(reached)
       << (adaptive || g.value("converged", false) ? "" : " (not converged)") << " | "
       << (adaptive ? fmt(g.value("bound", 0.0)) : std::string("–")) << " | " << fmt(g.value("final_dt", 0.0)) << " | "
       << (adaptive ? std::to_string(g.value("samples", std::uint64_t(0))) : std::string("–")) << " | "
       << (adaptive ? std::to_string(g.value("pieces_at_min_piece", std::uint64_t(0))) : std::string("–")) << " | "
       << (adaptive ? std::string("–") : fmt(g.value("last_max_abs_diff", 0.0))) << " | "
       << (orders.empty() ? "–" : orders) << " | " << g.value("non_converged_pixels", 0) << " | " << g["levels"].size()
       << " |\n";
  }
  md << "\nadaptive: one render of adaptive postclass (render.postclass) on the δ0 lattice, every segment split at "
        "the grid planes and refined per ray; the bound reached is the largest per-pixel sum of the pieces' "
        "|halves − whole| (max over RGBA), a certificate wherever refinement converges at order ≥ 1. halving: the "
        "measured order p = log2(d_{k−1} / d_k) of consecutive max-abs differences d_k; the bound reached is the "
        "remaining error of the finest level at the last p, d_last / (2^p − 1) (at p = 2 the Richardson estimate "
        "d_last / 3; at p = 1 d_last itself).\n";
  // The Δt-independent cost per frame: t(Δt) = a + b/Δt fitted per mode and setting.
  const std::vector<FixedCost> fixed = fixedFrameCosts(rows);
  if (!fixed.empty()) {
    md << "\n## Δt-independent cost per frame\n\nLeast-squares fit t(Δt) = a + b / Δt of the median frame times over "
          "the swept Δt (≥ 3 of them) per scene, mode, Δs, W and peak opacity: a is the cost no world-space sample "
          "count explains: for postclass, ray set-up, entry and exit, per-pixel writes and thread start-up; for the "
          "modes that march in TF space (chord-integrate, peak-chord, peak-spline) it also holds their TF samples, "
          "whose total over a ray, about W·Σ‖Δf‖/Δs, does not depend on Δt (H17). **one segment** is the cost "
          "measured directly: the same mode with Δt longer than every ray (at most two segments per ray, "
          "one_segment.json); where it is far below a, the intercept is not overhead but a per-sample cost that grows "
          "with Δt (fewer samples share a cache line).\n\n"
          "| scene | mode | Δs | W | peak α | Δt swept | a (ms) | a / t(largest Δt) | b (ms·Δt) | max rel. residual | one "
          "segment (ms) |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const FixedCost& c : fixed) {
      std::string measured = "–";
      for (const OneSegmentCost& o : oneSegment)
        if (o.scene == c.scene && o.mode == c.mode && o.ds == c.ds && !c.tfRes &&
            (c.peakOpacity.empty() || c.peakOpacity == "constant"))
          measured = fmt(o.timeMedian * 1e3, "%.3g");
      md << "| " << c.scene << " | " << c.mode << " | " << (c.ds ? fmt(*c.ds) : "") << " | "
         << (c.tfRes ? std::to_string(*c.tfRes) : "scene") << " | " << c.peakOpacity << " | " << c.points << " | "
         << fmt(c.a * 1e3, "%.3g") << " | " << fmt(c.shareAtLargestDt, "%.2f") << " | " << fmt(c.b * 1e3, "%.3g")
         << " | " << fmt(c.maxRelResidual, "%.2f") << " | " << measured << " |\n";
    }
  }
  if (!featureTruths.empty()) {
    md << "\n## Feature truth\n\n| key | rays with a feature | features | step h0 | voxel | ν (cycles/unit) | "
          "self-check rays | changed at h0/2 | max shift | seconds |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const io::Json& f : featureTruths) {
      const io::Json sc = f.value("self_check", io::Json::object());
      md << "| " << f.value("key", "") << " | " << f.value("feature_rays", 0) << " | " << f.value("features", 0) << " | "
         << fmt(f.value("step", 0.0)) << (f.value("step_clamped", false) ? " (clamped)" : "") << " | "
         << fmt(f.value("voxel", 0.0)) << " | " << fmt(f.value("bandwidth", 0.0)) << " | " << sc.value("rays", 0) << " | "
         << (sc.value("changed", 0) == 0 ? std::string("0") : "**" + std::to_string(sc.value("changed", 0)) + "**")
         << " | " << fmt(sc.value("max_shift", 0.0)) << " | " << fmt(f.value("seconds", 0.0), "%.3g") << " |\n";
    }
  }
  if (!notApplicable.empty()) {
    md << "\n## Not applicable\n\nConfigurations whose mode refused the scene (no row):\n\n";
    for (const io::Json& n : notApplicable)
      md << "* `" << n.value("key", "") << "`: " << n.value("reason", "") << "\n";
  }
  md << "\nEqual-quality speedup: the Δt at which postclass reaches the row's RMSE (log-log interpolation between "
        "the bracketing postclass rows of the same scene, precision, W and size), postclass's median time there "
        "(log-log), divided by the row's time. `≥` marks rows more accurate than every swept postclass Δt (a lower "
        "bound).\n";
  return md.str();
}

}  // namespace peakcast::eval
