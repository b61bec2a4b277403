#include "oracle/feature_oracle.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <thread>
#include <type_traits>
#include <variant>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "core/interrupt.h"
#include "core/opacity.h"
#include "io/atomic_file.h"
#include "render/march.h"
#include "integrators/shading.h"
#include "tf/tf_eval.h"
#include "volume/sampler.h"

namespace peakcast::oracle {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Where the spectrum of a Gaussian exp(−x²/(2σ²)) falls to 10⁻³ of its peak, times σ:
/// sqrt(ln(1000)/(2π²)) (§12.1: 107 cycles per unit for S13's σ = 2^−7.5).
constexpr double kGaussianExtent = 0.59163;
/// Samples per cycle of the composite bandwidth (§13.1: h0 = 1/(8ν)).
constexpr double kSamplesPerCycle = 8.0;

/// ν_m(ρ) of TF-space axis m, cycles per unit u (FeatureStep).
double axisExtent(const TextureTf& tf, int m) {
  return tf.filter == TfFilter::kNearest ? double(tf.res[m]) : 0.5 * double(tf.res[m]);
}
double axisExtent(const LobesTf& tf, int m) {
  double nu = 0.0;
  for (const GaussianLobe& l : tf.lobes)
    if (l.height > 0.0 && l.sigma[std::size_t(m)] > 0.0) nu = std::max(nu, kGaussianExtent / l.sigma[std::size_t(m)]);
  return nu;
}
double axisExtent(const SupGaussianTf& tf, int) { return tf.height > 0.0 ? kGaussianExtent * std::sqrt(2.0 * tf.k) : 0.0; }
double axisExtent(const BoxTf& tf, int) { return double(tf.effectiveRes); }
double axisExtent(const ProductTf& tf, int m) {
  const ProductFactor& f = tf.factors[std::size_t(tf.owner[std::size_t(m)])];
  return std::visit([&](const auto& t) { return axisExtent(t, tf.local[std::size_t(m)]); }, f.tf);
}

/// What one ray needs: the scene's sampler and shader in double, and the grid geometry.
struct OracleSetup {
  const Scene& scene;
  const Volume& vol;
  TfSpaceSampler sampler;
  Shader shader;
  OpacityLaw law;
  glm::dvec3 boxLo, boxHi;
  std::vector<double> axisNu;   ///< ν_m(ρ) per TF axis
  std::vector<int> gridAxes;    ///< TF axes that read a grid channel's value (cubic per cell)
  bool anyNonGrid = false;      ///< analytic or derived axes: the global step applies
  NodeAddressing addr;
  std::vector<DiracPeak> diracs;

  explicit OracleSetup(const Scene& s)
      : scene(s), vol(*s.volume), sampler(*s.volume, s.tfSpace, s.render.volumeBox), shader(s) {
    law.kind = OpacityLawKind::kNative;
    law.dtRef = s.dtRef();
    boxLo = vol.boxLo(s.render.volumeBox);
    boxHi = vol.boxHi(s.render.volumeBox);
    addr = vol.addressing();
    const int M = s.tfSpace.dims();
    for (int m = 0; m < M; ++m) {
      axisNu.push_back(std::visit([&](const auto& tf) { return axisExtent(tf, m); }, s.tf));
      const TfAxis& a = s.tfSpace.axes[std::size_t(m)];
      if (!a.derived() && vol.channels[std::size_t(a.channelIndex)].kind == FieldKind::kGrid)
        gridAxes.push_back(m);
      else
        anyNonGrid = true;
    }
    if (M == 1) diracs = s.render.peak1d.diracs;
  }

  /// The u-range of grid axis m over the cell holding world point p: the eight corners,
  /// normalised and clamped as the sampler does (a trilinear value is their convex combination).
  double cellRange(int m, const glm::dvec3& p) const {
    const TfAxis& a = scene.tfSpace.axes[std::size_t(m)];
    const float* data = vol.channels[std::size_t(a.channelIndex)].data.data();
    std::int64_t c0[3], c1[3];
    for (int k = 0; k < 3; ++k) {
      const double g = (p[k] - vol.origin[k]) / vol.spacing[k];
      const std::int64_t n = vol.dims[k];
      const std::int64_t i = std::clamp<std::int64_t>(std::int64_t(std::floor(g)), 0, n - 2);
      c0[k] = addr.axis(k, i);
      c1[k] = addr.axis(k, std::min<std::int64_t>(i + 1, n - 1));
    }
    double lo = kInf, hi = -kInf;
    for (int corner = 0; corner < 8; ++corner) {
      const double v = data[(corner & 1 ? c1[0] : c0[0]) + (corner & 2 ? c1[1] : c0[1]) + (corner & 4 ? c1[2] : c0[2])];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    const double inv = a.hi > a.lo ? 1.0 / (a.hi - a.lo) : 0.0;
    const auto norm = [&](double q) { return std::clamp((q - a.lo) * inv, 0.0, 1.0); };
    return norm(hi) - norm(lo);
  }
};

template <class Tf>
class RayOracle {
 public:
  RayOracle(const OracleSetup& s, const Tf& tf, const glm::dvec3& o, const glm::dvec3& d)
      : s_(s), tf_(tf),
        ctx_{s.sampler, tf, s.shader, Vec3<double>::from(o), Vec3<double>::from(d), s.law.dtRef, s.scene.render, s.law, 1.0},
        o_(o), d_(d), M_(s.scene.tfSpace.dims()) {}

  /// A(t) and, when asked, u = F(t).
  double opacity(double t, double* u) const {
    double local[kMaxTfDims];
    double* v = u ? u : local;
    ctx_.point(t, v);
    const TfSample<double> smp = evalTf<double>(tf_, v);
    return -std::expm1(-smp.kappa);
  }

  /// `refine` multiplies the per-cell sample counts (the self-check's 2, with step / 2).
  std::vector<Feature> run(double tIn, double tOut, double step, double refine, const FeatureOracleOptions& opt) {
    refine_ = refine;
    sample(tIn, tOut, step);
    std::vector<Feature> out;
    findMaxima(opt, out);
    findDiracs(opt, out);
    std::stable_sort(out.begin(), out.end(), [](const Feature& a, const Feature& b) { return a.t < b.t; });
    return out;
  }

 private:
  /// The breakpoints of the pieces: t_in, every crossing of a node plane, t_out; each piece
  /// sampled with n equal steps: n ≥ length/step for analytic or derived axes, and
  /// n ≥ Σ_m range_m·8ν_m over the grid axes' cell ranges (FeatureStep).
  void sample(double tIn, double tOut, double step) {
    std::vector<double> cuts{tIn, tOut};
    if (!s_.gridAxes.empty()) {
      for (int k = 0; k < 3; ++k) {
        if (d_[k] == 0.0) continue;
        for (int i = 0; i < s_.vol.dims[k]; ++i) {
          const double t = (s_.vol.origin[k] + double(i) * s_.vol.spacing[k] - o_[k]) / d_[k];
          if (t > tIn && t < tOut) cuts.push_back(t);
        }
      }
      std::sort(cuts.begin(), cuts.end());
      cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    }
    t_.clear();
    a_.clear();
    f0_.clear();
    double u[kMaxTfDims];
    auto push = [&](double t) {
      t_.push_back(t);
      a_.push_back(opacity(t, u));
      f0_.push_back(u[0]);
    };
    push(cuts.front());
    for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
      const double a = cuts[c], b = cuts[c + 1], len = b - a;
      double n = 1.0;
      if (s_.anyNonGrid || s_.gridAxes.empty()) n = std::max(n, std::ceil(len / step));
      if (!s_.gridAxes.empty()) {
        const glm::dvec3 mid = o_ + d_ * (0.5 * (a + b));
        double cycles = 0.0;
        for (int m : s_.gridAxes) cycles += s_.cellRange(m, mid) * s_.axisNu[std::size_t(m)];
        n = std::max(n, std::ceil(cycles * kSamplesPerCycle * refine_));
      }
      n = std::min(n, 1e6);
      const std::int64_t steps = std::int64_t(n);
      for (std::int64_t j = 1; j < steps; ++j) push(a + len * (double(j) / double(steps)));
      push(b);
    }
  }

  /// Golden-section search for the maximum of A on [lo, hi] (ties to the left: first maximum).
  double golden(double lo, double hi, double tol) const {
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double a = lo, b = hi;
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = opacity(c, nullptr), fd = opacity(d, nullptr);
    for (int it = 0; it < 200 && b - a > tol; ++it) {
      if (fc >= fd) {
        b = d;
        d = c;
        fd = fc;
        c = b - g * (b - a);
        fc = opacity(c, nullptr);
      } else {
        a = c;
        c = d;
        fc = fd;
        d = a + g * (b - a);
        fd = opacity(d, nullptr);
      }
    }
    return 0.5 * (a + b);
  }

  /// The smallest t in (lo, hi] with pred(t) (pred(lo) false, pred(hi) true), to tol.
  template <class Pred>
  static double bisect(double lo, double hi, double tol, Pred pred) {
    for (int it = 0; it < 200 && hi - lo > tol; ++it) {
      const double m = 0.5 * (lo + hi);
      if (m <= lo || m >= hi) break;
      (pred(m) ? hi : lo) = m;
    }
    return hi;
  }

  void findMaxima(const FeatureOracleOptions& opt, std::vector<Feature>& out) const {
    const std::size_t N = t_.size() - 1;
    const double tol = opt.tTolerance;
    for (std::size_t i = 0; i <= N;) {
      std::size_t j = i;
      while (j < N && a_[j + 1] == a_[i]) ++j;
      const bool leftLower = i == 0 || a_[i - 1] < a_[i];
      const bool rightLower = j == N || a_[j + 1] < a_[j];
      const std::size_t runStart = i;
      i = j + 1;
      if (!leftLower || !rightLower || (runStart == 0 && j == N)) continue;
      if (!(a_[runStart] >= 0.5 * opt.floor)) continue;  // refinement cannot lift it to the floor
      Feature f;
      // Equal samples are a plateau only where A is constant between them; otherwise (two
      // samples placed symmetrically about a symmetric maximum) the maximum lies inside.
      bool plateau = j > runStart;
      for (std::size_t k = runStart; plateau && k < j; ++k)
        plateau = opacity(0.5 * (t_[k] + t_[k + 1]), nullptr) == a_[runStart];
      if (plateau) {  // a plateau: its front point (C5)
        if (runStart == 0) {
          f.t = t_[0];
        } else {
          const double level = a_[runStart];
          f.t = bisect(t_[runStart - 1], t_[runStart], tol, [&](double t) { return opacity(t, nullptr) >= level; });
        }
      } else {
        const double lo = runStart > 0 ? t_[runStart - 1] : t_[runStart];
        const double hi = j < N ? t_[j + 1] : t_[j];
        f.t = golden(lo, hi, tol);
        // The bracket's ends are candidates too (a maximum at t_in or t_out).
        const double aT = opacity(f.t, nullptr);
        if (runStart == 0 && a_[0] >= aT) f.t = t_[0];
        if (j == N && a_[N] > std::max(aT, runStart == 0 ? a_[0] : -kInf)) f.t = t_[N];
      }
      double u[kMaxTfDims];
      f.opacity = opacity(f.t, u);
      f.opacity = std::max(f.opacity, a_[runStart]);  // never below the sample that bracketed it
      if (!(f.opacity >= opt.floor)) continue;
      const bool atStart = f.t <= t_[0], atEnd = f.t >= t_[N];
      f.boundary = atStart || atEnd;
      // Topographic prominence on the samples: to each side, the lowest value before a higher
      // point (ties stop the scan on the left only, so of two equal maxima the later is the
      // lower-ranked one).
      double left = kInf, right = kInf;
      if (!atStart) {
        double mn = f.opacity;
        for (std::size_t k = runStart; k-- > 0;) {
          if (a_[k] >= f.opacity) break;
          mn = std::min(mn, a_[k]);
        }
        left = f.opacity - mn;
      }
      if (!atEnd) {
        double mn = f.opacity;
        for (std::size_t k = j + 1; k <= N; ++k) {
          if (a_[k] > f.opacity) break;
          mn = std::min(mn, a_[k]);
        }
        right = f.opacity - mn;
      }
      f.prominence = std::min(left, right);
      if (!(f.prominence >= opt.prominence)) continue;
      f.u.assign(u, u + M_);
      const TfSample<double> smp = evalTf<double>(tf_, u);
      const Vec3<double> c = ctx_.shade(f.t, u, smp.color);
      f.color = glm::dvec3(c.x, c.y, c.z);
      out.push_back(std::move(f));
    }
  }

  void findDiracs(const FeatureOracleOptions& opt, std::vector<Feature>& out) const {
    const std::size_t N = t_.size() - 1;
    for (const DiracPeak& dp : s_.diracs) {
      if (!(dp.alpha >= opt.floor)) continue;
      for (std::size_t k = 0; k < N; ++k) {
        const bool below0 = f0_[k] <= dp.value, below1 = f0_[k + 1] <= dp.value;
        if (below0 == below1) continue;
        const double t = bisect(t_[k], t_[k + 1], opt.tTolerance, [&](double tt) {
          double u[kMaxTfDims];
          ctx_.point(tt, u);
          return (u[0] <= dp.value) != below0;
        });
        Feature f;
        f.t = t;
        f.opacity = dp.alpha;
        f.prominence = dp.alpha;
        f.dirac = true;
        f.u = {dp.value};
        const double u[1] = {dp.value};
        const Vec3<double> c = ctx_.shade(t, u, Vec3<double>::from(dp.color));
        f.color = glm::dvec3(c.x, c.y, c.z);
        out.push_back(std::move(f));
      }
    }
  }

  const OracleSetup& s_;
  const Tf& tf_;
  mutable RayContext<double, Tf> ctx_;
  glm::dvec3 o_, d_;
  int M_;
  double refine_ = 1.0;
  std::vector<double> t_, a_, f0_;
};

std::vector<Feature> traceRay(const OracleSetup& s, int x, int y, double step, double refine,
                              const FeatureOracleOptions& opt) {
  glm::dvec3 o, d;
  s.scene.camera.ray(x, y, o, d);
  double tIn, tOut;
  if (!clipRay(o, d, s.boxLo, s.boxHi, tIn, tOut)) return {};
  return std::visit(
      [&](const auto& tf) {
        using Tf = std::decay_t<decltype(tf)>;
        RayOracle<Tf> r(s, tf, o, d);
        return r.run(tIn, tOut, step, refine, opt);
      },
      s.scene.tf);
}

Status checkOptions(const FeatureOracleOptions& o, const std::string& where) {
  if (!(o.floor > 0.0 && o.floor <= 1.0)) return Status::badInput(where + ": feature floor must lie in (0, 1]");
  if (!(o.prominence >= 0.0 && o.prominence <= 1.0)) return Status::badInput(where + ": feature prominence must lie in [0, 1]");
  if (!(o.tTolerance > 0.0 && std::isfinite(o.tTolerance))) return Status::badInput(where + ": feature t tolerance must be > 0");
  if (o.step && !(*o.step > 0.0 && std::isfinite(*o.step))) return Status::badInput(where + ": feature step must be > 0");
  if (!(o.minStepVoxels > 0.0)) return Status::badInput(where + ": feature min step must be > 0");
  return Status::ok();
}

}  // namespace

FeatureStep featureStep(const Scene& scene, const FeatureOracleOptions& options) {
  const OracleSetup s(scene);
  FeatureStep fs;
  const Volume& vol = *scene.volume;
  fs.voxel = std::min({vol.spacing.x, vol.spacing.y, vol.spacing.z});
  // max |∇u_m| per world unit on the node lattice (a bound for grid channels, an estimate with
  // a margin for analytic and derived axes); strided so a large volume costs at most ~2^21 nodes.
  const int M = scene.tfSpace.dims();
  const std::uint64_t nodes = vol.nodeCount();
  const int stride = std::max(1, int(std::cbrt(double(nodes) / double(1 << 21))));
  double nu = 0.0;
  for (int m = 0; m < M; ++m) {
    fs.tfBandwidth = std::max(fs.tfBandwidth, s.axisNu[std::size_t(m)]);
    const bool grid = std::find(s.gridAxes.begin(), s.gridAxes.end(), m) != s.gridAxes.end();
    double g2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      double best = 0.0;
      glm::ivec3 e(0);
      e[k] = 1;
      for (int z = 0; z + e.z < vol.dims.z; z += (k == 2 ? 1 : stride))
        for (int y = 0; y + e.y < vol.dims.y; y += (k == 1 ? 1 : stride))
          for (int x = 0; x + e.x < vol.dims.x; x += (k == 0 ? 1 : stride)) {
            const glm::dvec3 p0 = vol.origin + glm::dvec3(x, y, z) * vol.spacing;
            const glm::dvec3 p1 = vol.origin + glm::dvec3(x + e.x, y + e.y, z + e.z) * vol.spacing;
            double u0[kMaxTfDims], u1[kMaxTfDims];
            s.sampler.eval(Vec3<double>::from(p0), u0);
            s.sampler.eval(Vec3<double>::from(p1), u1);
            best = std::max(best, std::abs(u1[m] - u0[m]) / vol.spacing[k]);
          }
      g2 += best * best;
    }
    const double slope = std::sqrt(g2) * (grid ? 1.0 : 1.5);
    fs.maxSlope = std::max(fs.maxSlope, slope);
    nu = std::max(nu, s.axisNu[std::size_t(m)] * slope);
  }
  fs.bandwidth = nu;
  double h = fs.voxel / 8.0;
  if (nu > 0.0) h = std::min(h, 1.0 / (kSamplesPerCycle * nu));
  const double floorStep = fs.voxel * options.minStepVoxels;
  if (h < floorStep) {
    h = floorStep;
    fs.clamped = true;
  }
  if (options.step) {
    h = *options.step;
    fs.clamped = false;
  }
  fs.step = h;
  return fs;
}

double FeatureTruth::firstDepth(std::size_t pixel) const {
  return rays[pixel].empty() ? kInf : rays[pixel].front().t;
}

Expected<std::vector<Feature>> rayFeatures(const Scene& scene, int x, int y, double step,
                                           const FeatureOracleOptions& options) {
  const std::string where = scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath;
  if (Status st = validateScene(scene, where); !st) return st;
  if (Status st = checkOptions(options, where); !st) return st;
  if (!(step > 0.0)) return Status::badInput(where + ": feature step must be > 0");
  if (Status st = checkProbePixel(scene, x, y); !st) return st;
  const OracleSetup s(scene);
  return traceRay(s, x, y, step, 1.0, options);
}

Film featureImage(int width, int height, const std::vector<std::vector<Feature>>& rays,
                  const glm::dvec3& background) {
  Film film;
  film.resize(width, height);
  film.depthHit.assign(film.pixelCount(), kInf);
  for (std::size_t i = 0; i < film.pixelCount() && i < rays.size(); ++i) {
    glm::dvec3 C(0.0);
    double T = 1.0;
    for (const Feature& f : rays[i]) {
      C += T * f.opacity * f.color;
      T *= 1.0 - f.opacity;
      if (film.depthHit[i] == kInf && 1.0 - T >= kHitAlpha) film.depthHit[i] = f.t;
    }
    const glm::dvec3 rgb = C + T * background;
    film.rgba[4 * i + 0] = rgb.x;
    film.rgba[4 * i + 1] = rgb.y;
    film.rgba[4 * i + 2] = rgb.z;
    film.rgba[4 * i + 3] = 1.0 - T;
    if (!rays[i].empty()) film.depth[i] = rays[i].front().t;
    film.samples[i] = std::uint32_t(rays[i].size());
  }
  return film;
}

Expected<FeatureTruth> featureTruth(const Scene& scene, const FeatureOracleOptions& options) {
  const std::string where = scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath;
  if (Status st = validateScene(scene, where); !st) return st;
  if (Status st = checkOptions(options, where); !st) return st;
  const auto start = std::chrono::steady_clock::now();
  FeatureTruth truth;
  truth.options = options;
  truth.width = scene.camera.width;
  truth.height = scene.camera.height;
  truth.step = featureStep(scene, options);
  const OracleSetup s(scene);
  const int W = truth.width, H = truth.height;
  truth.rays.assign(std::size_t(W) * std::size_t(H), {});
  const int threads = options.threads > 0 ? options.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, H), [&](const tbb::blocked_range<int>& rows) {
      for (int y = rows.begin(); y < rows.end(); ++y) {
        if (interruptRequested()) return;
        for (int x = 0; x < W; ++x)
          truth.rays[std::size_t(y) * W + x] = traceRay(s, x, y, truth.step.step, 1.0, options);
      }
    });
  });
  if (interruptRequested()) return interruptedStatus();
  for (const auto& r : truth.rays) {
    truth.features += r.size();
    truth.featureRays += r.empty() ? 0 : 1;
  }
  truth.image = featureImage(W, H, truth.rays, scene.render.background);

  // Self-check (§13.1): the same rays at h0/2 must find the same features.
  if (options.selfCheckRays > 0) {
    const int nx = std::min(W, options.selfCheckRays), ny = std::min(H, options.selfCheckRays);
    // 10⁻⁵ voxel: golden section on a flat top resolves t only to about √ε times the peak's
    // width (the demo scenes' refinements differ by up to 2·10⁻⁶ voxel), far below any τ_z.
    truth.selfCheckTolerance = 1e-5 * truth.step.voxel;
    std::vector<std::array<int, 2>> pixels;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) pixels.push_back({int((2 * std::int64_t(i) + 1) * W / (2 * nx)), int((2 * std::int64_t(j) + 1) * H / (2 * ny))});
    std::vector<std::vector<Feature>> finer(pixels.size());
    arena.execute([&] {
      tbb::parallel_for(std::size_t(0), pixels.size(), [&](std::size_t k) {
        if (interruptRequested()) return;
        finer[k] = traceRay(s, pixels[k][0], pixels[k][1], 0.5 * truth.step.step, 2.0, options);
      });
    });
    if (interruptRequested()) return interruptedStatus();
    for (std::size_t k = 0; k < pixels.size(); ++k) {
      const auto& a = truth.rays[std::size_t(pixels[k][1]) * W + pixels[k][0]];
      const auto& b = finer[k];
      ++truth.selfCheckRays;
      bool changed = a.size() != b.size();
      for (std::size_t f = 0; !changed && f < a.size(); ++f) {
        const double shift = std::abs(a[f].t - b[f].t);
        truth.selfCheckMaxShift = std::max(truth.selfCheckMaxShift, shift);
        if (shift > truth.selfCheckTolerance) changed = true;
      }
      truth.selfCheckChanged += changed ? 1 : 0;
    }
  }
  truth.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return truth;
}

Expected<FeatureScore> scoreFeatures(const Film& test, const std::vector<std::vector<Feature>>& truth, int width,
                                     int height, double tauZ, double voxel) {
  if (test.width != width || test.height != height || truth.size() != test.pixelCount())
    return Status::badInput("feature score: the image is " + std::to_string(test.width) + "x" + std::to_string(test.height) +
                            ", the feature truth " + std::to_string(width) + "x" + std::to_string(height));
  if (test.depthHit.size() != test.pixelCount())
    return Status::badInput("feature score: the image has no Z_hit AOV (render it with the CPU renderer, whose EXR "
                            "carries the channel Zhit)");
  if (!(tauZ > 0.0) || !(voxel > 0.0)) return Status::badInput("feature score: tau_z and the voxel size must be > 0");
  FeatureScore sc;
  sc.tauZ = tauZ;
  sc.pixels = test.pixelCount();
  double sumErr = 0.0;
  for (std::size_t i = 0; i < sc.pixels; ++i) {
    const std::vector<Feature>& f = truth[i];
    const double z = test.depthHit[i];
    const bool shown = std::isfinite(z);
    sc.featureRays += f.empty() ? 0 : 1;
    sc.renderHits += shown ? 1 : 0;
    if (!shown) {
      sc.holes += f.empty() ? 0 : 1;
      continue;
    }
    if (!f.empty() && std::abs(z - f.front().t) <= tauZ) {
      ++sc.hits;
      const double e = std::abs(z - f.front().t) / voxel;
      sumErr += e;
      sc.depthErrorMax = std::max(sc.depthErrorMax, e);
      continue;
    }
    const bool near = std::any_of(f.begin(), f.end(), [&](const Feature& x) { return std::abs(z - x.t) <= tauZ; });
    if (near)
      ++sc.late;
    else
      ++sc.falseHits;
  }
  sc.recall = sc.featureRays ? double(sc.hits) / double(sc.featureRays) : 1.0;
  sc.precision = sc.hits + sc.falseHits ? double(sc.hits) / double(sc.hits + sc.falseHits) : 1.0;
  sc.f1 = sc.recall + sc.precision > 0.0 ? 2.0 * sc.recall * sc.precision / (sc.recall + sc.precision) : 0.0;
  sc.holeRate = sc.featureRays ? double(sc.holes) / double(sc.featureRays) : 0.0;
  sc.lateRate = sc.featureRays ? double(sc.late) / double(sc.featureRays) : 0.0;
  sc.falseRate = sc.renderHits ? double(sc.falseHits) / double(sc.renderHits) : 0.0;
  sc.depthErrorMean = sc.hits ? sumErr / double(sc.hits) : 0.0;
  return sc;
}

namespace {

void putU32(std::string& s, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) s.push_back(char((v >> (8 * b)) & 0xFF));
}
void putF64(std::string& s, double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, 8);
  for (int b = 0; b < 8; ++b) s.push_back(char((bits >> (8 * b)) & 0xFF));
}

}  // namespace

Status writeFeatureFile(const std::string& path, const FeatureTruth& truth) {
  std::string s = "PCFEAT1\n";
  putU32(s, std::uint32_t(truth.width));
  putU32(s, std::uint32_t(truth.height));
  for (const auto& r : truth.rays) {
    putU32(s, std::uint32_t(r.size()));
    for (const Feature& f : r) {
      putF64(s, f.t);
      putF64(s, f.opacity);
    }
  }
  return io::writeFileAtomic(path, s);
}

Expected<std::vector<std::vector<Feature>>> readFeatureFile(const std::string& path, int& width, int& height) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::badInput(path + ": cannot open the feature file");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t pos = 8;
  if (data.size() < 16 || data.compare(0, 8, "PCFEAT1\n") != 0)
    return Status::badInput(path + ": not a peakcast feature file (no PCFEAT1 header)");
  auto u32 = [&](std::uint32_t& v) {
    if (pos + 4 > data.size()) return false;
    v = 0;
    for (int b = 0; b < 4; ++b) v |= std::uint32_t(std::uint8_t(data[pos + std::size_t(b)])) << (8 * b);
    pos += 4;
    return true;
  };
  auto f64 = [&](double& v) {
    if (pos + 8 > data.size()) return false;
    std::uint64_t bits = 0;
    for (int b = 0; b < 8; ++b) bits |= std::uint64_t(std::uint8_t(data[pos + std::size_t(b)])) << (8 * b);
    std::memcpy(&v, &bits, 8);
    pos += 8;
    return true;
  };
  std::uint32_t w = 0, h = 0;
  u32(w);
  u32(h);
  const std::uint64_t pixels = std::uint64_t(w) * h;
  if (w == 0 || h == 0 || pixels * 4 > data.size()) return Status::badInput(path + ": truncated feature file (header)");
  std::vector<std::vector<Feature>> rays(pixels);
  for (auto& r : rays) {
    std::uint32_t n = 0;
    if (!u32(n) || std::uint64_t(n) * 16 > data.size() - pos) return Status::badInput(path + ": truncated feature file");
    r.resize(n);
    for (Feature& f : r)
      if (!f64(f.t) || !f64(f.opacity)) return Status::badInput(path + ": truncated feature file");
  }
  if (pos != data.size()) return Status::badInput(path + ": trailing bytes after the feature list");
  width = int(w);
  height = int(h);
  return rays;
}

}  // namespace peakcast::oracle
