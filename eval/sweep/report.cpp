#include "eval/sweep/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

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

std::string renderReport(const SweepSpec& spec, const std::vector<ResultRow>& rows,
                         const std::vector<io::Json>& groundTruths, const io::Json& notApplicable,
                         const std::vector<io::Json>& featureTruths) {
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
  md << "## Ground truth\n\n| key | converged | final Δt | last max-abs diff | Richardson estimate | non-converged "
        "pixels | levels |\n| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const io::Json& g : groundTruths)
    md << "| " << g.value("key", "") << " | " << (g.value("converged", false) ? "yes" : "**no**") << " | "
       << fmt(g.value("final_dt", 0.0)) << " | " << fmt(g.value("last_max_abs_diff", 0.0)) << " | "
       << fmt(g.value("richardson_max_abs", 0.0)) << " | " << g.value("non_converged_pixels", 0) << " | "
       << g["levels"].size() << " |\n";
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
