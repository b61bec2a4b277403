// The isosurface-mesh oracle (src/oracle, docs/algorithms.md §15 I4): its own depth error on the
// ramp and sphere fields, I4 for peak1d / peak-chord / peak-spline against both the analytic
// depth and the oracle, the target resolution (render.isosurface), --compare-oracle through
// the CLI, misses and determinism.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "io/image_io.h"
#include "oracle/isosurface_mesh.h"
#include "oracle/isosurface_oracle.h"
#include "peakcast/metrics.h"
#include "render/scene_builders.h"
#include "test_util.h"

namespace peakcast {
namespace {

using io::Json;
using test::renderOrDie;
using test::sceneFromJson;

constexpr double kInf = std::numeric_limits<double>::infinity();

using test::num;
std::string vec(const glm::dvec3& v) { return "[" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + "]"; }

Film oracleOrDie(const Scene& scene, oracle::OracleStats* stats = nullptr) {
  auto f = oracle::renderIsosurface(scene, stats);
  if (!f) ADD_FAILURE() << f.status().message();
  return f ? f.value() : Film();
}

// Slab test of §1.4 (the tests' own, in double): false when the ray misses the box.
bool clip(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo, const glm::dvec3& hi, double& tIn, double& tOut) {
  return test::referenceSlab(o, d, lo, hi, tIn, tOut);
}

// ---------------------------------------------------------------------------------------
// Sphere field (C6): f = |x − c| / R_max. Its isosurface at v is the sphere of radius
// r = v·R_max; the analytic depth is the ray–sphere intersection.

struct SphereCase {
  glm::dvec3 centre{31.3, 32.2, 31.6};  // off the nodes and off the box centre
  int n = 64;                            // nodes per axis, spacing 1: 1 world unit = 1 voxel
  double r = 24.0;                       // voxels
  double rMax() const {
    double m = 0.0;
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 corner((k & 1) ? n - 1 : 0, (k & 2) ? n - 1 : 0, (k & 4) ? n - 1 : 0);
      m = std::max(m, glm::length(corner - centre));
    }
    return m;
  }
  double value() const { return r / rMax(); }  // channel units (the channel's range is [0, 1])
};

// `render` is the render block; the TF is transparent, so only Diracs / the oracle show. The
// axis range is [0, 1] also for the sampled field (whose data range is the nodes' min/max), so
// u = v in channel units either way.
std::string sphereScene(const SphereCase& c, const std::string& render, bool sampled = false, int size = 48) {
  const glm::dvec3 mid = c.centre;
  const glm::dvec3 eye = mid + glm::dvec3(88.0, 55.0, 36.0);
  return R"({"peakcast": 1,
    "volume": {"generator": "sphere", "dims": [)" + std::to_string(c.n) + ", " + std::to_string(c.n) + ", " +
         std::to_string(c.n) + R"(], "centre": )" + vec(c.centre) + R"(, "sampled": )" + (sampled ? "true" : "false") + R"(},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "piecewise-linear", "resolution": 16, "points": [[0.0, 0.0, [1, 1, 1]]]},
    "camera": {"eye": )" + vec(eye) + R"(, "target": )" + vec(mid) + R"(, "up": [0, 0, 1], "fov_deg": 28, "size": [)" +
         std::to_string(size) + ", " + std::to_string(size) + R"(]},
    "render": )" + render + "}";
}
std::string diracRender(const std::string& mode, double u, const std::string& extra = "") {
  return R"({"mode": ")" + mode + R"(", "dt": 1.0, "peak1d": {"diracs": [[)" + num(u) + R"(, 1.0, [0.9, 0.6, 0.3]]]})" +
         extra + "}";
}

// Analytic depth of pixel (p, q) on the sphere, and cos θ = |d·n| there (0 on a miss).
double sphereDepth(const Camera& cam, const SphereCase& c, int p, int q, double* cosTheta = nullptr) {
  glm::dvec3 o, d;
  cam.ray(p, q, o, d);
  const glm::dvec3 oc = o - c.centre;
  const double b = glm::dot(d, oc), disc = b * b - (glm::dot(oc, oc) - c.r * c.r);
  if (cosTheta) *cosTheta = disc > 0.0 ? std::sqrt(disc) / c.r : 0.0;
  if (!(disc > 0.0)) return kInf;
  const double t = -b - std::sqrt(disc);
  return t >= 0.0 ? t : kInf;
}

struct SphereErrors {
  double depthNonGrazing = 0.0;  ///< max |t − t*| over pixels hit by both with cos θ ≥ kCosNonGrazing
  double radial = 0.0;           ///< max ||R(t) − c| − r| over pixels hit by both
  double worstMismatchCos = 0.0; ///< max cos θ over pixels hit by only one of the two
  int both = 0, mismatched = 0;
};
// The depth error of a surface displaced by δ along its normal is δ/cos θ: bounded only away
// from the silhouette. 60° off the normal is the limit used for depth bounds below.
constexpr double kCosNonGrazing = 0.5;

SphereErrors sphereErrors(const Film& f, const Camera& cam, const SphereCase& c) {
  SphereErrors e;
  for (int q = 0; q < f.height; ++q)
    for (int p = 0; p < f.width; ++p) {
      double cosT = 0.0;
      const double tStar = sphereDepth(cam, c, p, q, &cosT);
      const double t = f.depth[std::size_t(q) * f.width + p];
      if (std::isfinite(t) != std::isfinite(tStar)) {
        ++e.mismatched;
        e.worstMismatchCos = std::max(e.worstMismatchCos, cosT);
        continue;
      }
      if (!std::isfinite(t)) continue;
      ++e.both;
      glm::dvec3 o, d;
      cam.ray(p, q, o, d);
      e.radial = std::max(e.radial, std::abs(glm::length(o + t * d - c.centre) - c.r));
      if (cosT >= kCosNonGrazing) e.depthNonGrazing = std::max(e.depthNonGrazing, std::abs(t - tStar));
    }
  return e;
}

// The oracle's own error on a sphere of radius r (voxels, h = 1). Both extractors place a
// vertex on a grid edge by linear interpolation of the node values of f·R_max = |x − c|,
// whose second derivative along any direction is ≤ 1/ρ: the interpolant overestimates the
// distance by ≤ h²/(8r), so vertices lie up to h²/(8r) inside the sphere (0.0052 at r = 24).
// Between vertices the flat triangles cut chords: a triangle of circumradius R_t lies up to
// R_t²/(2r) inside its vertices' sphere, and marching-cubes triangles span up to a face
// diagonal (R_t ≤ ~0.8h, 0.013 at r = 24). Float32 vertices add ~2e-6. Together ≲ 0.02 h
// radially at r = 24, which kOracleSphereRadial bounds with margin over the measured value
// (printed below). The depth error is radial/cos θ ≤ 2× that for cos θ ≥ ½.
constexpr double kOracleSphereRadial = 0.025;  // voxels, at r = 24
constexpr double kOracleSphereDepth = 2.0 * kOracleSphereRadial;

TEST(IsosurfaceOracle, OwnErrorOnSphereIsBounded) {
  const SphereCase c;
  for (const char* extractor : {"flying-edges", "marching-cubes"}) {
    const Scene s = sceneFromJson(sphereScene(
        c, R"({"mode": "isosurface-mesh", "isosurface": {"value": )" + num(c.value()) + R"(, "extractor": ")" + extractor + R"("}})"));
    oracle::OracleStats st;
    const Film f = oracleOrDie(s, &st);
    const SphereErrors e = sphereErrors(f, s.camera, c);
    std::printf("[oracle sphere r=%g %s] %llu triangles; max radial error %.5f voxel, max depth error (cos θ ≥ ½) %.5f voxel, "
                "%d pixels hit by both, %d by one (worst cos θ %.3f)\n",
                c.r, extractor, (unsigned long long)st.triangles, e.radial, e.depthNonGrazing, e.both, e.mismatched,
                e.worstMismatchCos);
    EXPECT_GT(st.triangles, 10000u) << extractor;
    EXPECT_GT(e.both, 1000) << extractor;  // the sphere fills most of the 48² image
    EXPECT_LE(e.radial, kOracleSphereRadial) << extractor;
    EXPECT_LE(e.depthNonGrazing, kOracleSphereDepth) << extractor;
    // The mesh lies inside the sphere by ≤ 0.025: only rays within a grazing sliver can hit
    // one and miss the other, cos θ ≤ √(2·0.025/24) ≈ 0.05.
    EXPECT_LE(e.worstMismatchCos, 0.06) << extractor;
    EXPECT_EQ(st.target.value, c.value());
  }
}

// I4 for the sphere: peak1d with a Dirac at v on the analytic field (evaluated exactly along
// the ray) is within 0.01 voxel of the analytic depth for r ≥ 20 voxels, and agrees with the
// oracle within the oracle's own error; on the sampled (trilinear) field too.
TEST(IsosurfaceOracle, I4SphereDepthPeak1dVsAnalyticAndOracle) {
  for (double r : {20.0, 24.0}) {
    SphereCase c;
    c.r = r;
    const std::string render = diracRender("peak1d", c.value());
    const Scene analytic = sceneFromJson(sphereScene(c, render));
    const Film peak = renderOrDie(analytic);
    const SphereErrors e = sphereErrors(peak, analytic.camera, c);
    std::printf("[peak1d sphere r=%g analytic field] max depth error (cos θ ≥ ½) %.3g voxel, radial %.3g, %d hit by both, %d by one\n",
                r, e.depthNonGrazing, e.radial, e.both, e.mismatched);
    EXPECT_GT(e.both, 1000);
    EXPECT_LT(e.depthNonGrazing, 0.01);  // I4
    EXPECT_LT(e.radial, 1e-6);  // the reference secant on the exact field: far tighter than I4
    EXPECT_LE(e.worstMismatchCos, 0.02);

    // Against the oracle (same camera, the Dirac's value derived by the oracle itself).
    Scene o = analytic;
    o.render.isosurfaceMesh = true;
    const Film mesh = oracleOrDie(o);
    const double oracleBound = r >= 24.0 ? kOracleSphereDepth : kOracleSphereDepth * 24.0 / 20.0;
    double worst = 0.0;
    int checked = 0;
    for (int q = 0; q < peak.height; ++q)
      for (int p = 0; p < peak.width; ++p) {
        double cosT = 0.0;
        sphereDepth(analytic.camera, c, p, q, &cosT);
        const std::size_t i = std::size_t(q) * peak.width + p;
        if (cosT < kCosNonGrazing) continue;
        ASSERT_TRUE(std::isfinite(peak.depth[i]) && std::isfinite(mesh.depth[i])) << p << "," << q;
        worst = std::max(worst, std::abs(peak.depth[i] - mesh.depth[i]));
        ++checked;
      }
    std::printf("[peak1d vs oracle sphere r=%g] max |t_peak1d − t_oracle| (cos θ ≥ ½) %.5f voxel over %d pixels\n", r, worst,
                checked);
    EXPECT_GT(checked, 600);
    EXPECT_LE(worst, oracleBound + 0.01);

    // The sampled field: peak1d finds the trilinear surface, the oracle's vertices lie exactly
    // on it (along edges), so the two differ only by the triangles' chords within cells.
    const Scene sampled = sceneFromJson(sphereScene(c, render, true));
    const Film peakS = renderOrDie(sampled);
    Scene oS = sampled;
    oS.render.isosurfaceMesh = true;
    const Film meshS = oracleOrDie(oS);
    const SphereErrors es = sphereErrors(peakS, sampled.camera, c);
    double worstS = 0.0;
    for (int q = 0; q < peakS.height; ++q)
      for (int p = 0; p < peakS.width; ++p) {
        double cosT = 0.0;
        sphereDepth(sampled.camera, c, p, q, &cosT);
        const std::size_t i = std::size_t(q) * peakS.width + p;
        if (cosT >= kCosNonGrazing) worstS = std::max(worstS, std::abs(peakS.depth[i] - meshS.depth[i]));
      }
    std::printf("[peak1d sphere r=%g sampled field] vs analytic: max depth error (cos θ ≥ ½) %.5f, radial %.5f; vs oracle %.5f voxel\n",
                r, es.depthNonGrazing, es.radial, worstS);
    // Trilinear reconstruction of |x − c| overestimates it by ≤ w(1 − w)h²/2 · f_mm per axis
    // (w(1 − w) ≤ ¼), f_mm ≤ 1/ρ and Σ_m f_mm = 2/ρ with ρ ≥ r − (√3/2)h in a cell at the
    // surface: ≤ h²/(4(r − √3/2)). It is nearly attained (measured 0.01250 at r = 20), so the
    // sampled field misses I4's 0.01 voxel at r = 20; I4 is about the exact field above.
    EXPECT_LE(es.radial, 1.0 / (4.0 * (r - std::sqrt(3.0) / 2.0)));
    EXPECT_LE(worstS, oracleBound);
  }
}

// ---------------------------------------------------------------------------------------
// Affine ramp (C6): f = (A·x − m)/(M − m), m, M = min/max of A·x over the box corners. Its
// trilinear reconstruction is exact, so the isosurface is the plane A·x = m + v(M − m) and the
// mesh is that plane (up to float32 node values and vertex coordinates).

struct RampCase {
  glm::ivec3 dims{32, 24, 40};
  glm::dvec3 spacing{0.5, 1.0, 0.75};  // voxel = 0.5 world units
  glm::dvec3 origin{-3.0, 2.0, 1.0};
  glm::dvec3 A{1.0, 2.0, 0.5};
  glm::dvec3 lo() const { return origin; }
  glm::dvec3 hi() const { return origin + glm::dvec3(dims - 1) * spacing; }
  double voxel() const { return std::min(spacing.x, std::min(spacing.y, spacing.z)); }
  void range(double& m, double& M) const {
    m = kInf;
    M = -kInf;
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 corner((k & 1) ? hi().x : lo().x, (k & 2) ? hi().y : lo().y, (k & 4) ? hi().z : lo().z);
      m = std::min(m, glm::dot(A, corner));
      M = std::max(M, glm::dot(A, corner));
    }
  }
  double f(const glm::dvec3& x) const {
    double m, M;
    range(m, M);
    return (glm::dot(A, x) - m) / (M - m);
  }
  // Analytic depth of the plane f = v along the ray, +∞ when the crossing lies outside the box
  // (by more than `margin` world units inside it counts as a hit; closer to a face: NaN, skip).
  double depth(const glm::dvec3& o, const glm::dvec3& d, double v, double margin = 1e-3) const {
    double m, M;
    range(m, M);
    const double t = (m + v * (M - m) - glm::dot(A, o)) / glm::dot(A, d);
    if (!(t >= 0.0)) return kInf;
    const glm::dvec3 x = o + t * d;
    bool inside = true, near = false;
    for (int k = 0; k < 3; ++k) {
      if (x[k] < lo()[k] - margin || x[k] > hi()[k] + margin) inside = false;
      if (std::abs(x[k] - lo()[k]) <= margin || std::abs(x[k] - hi()[k]) <= margin) near = true;
    }
    if (near && inside) return std::numeric_limits<double>::quiet_NaN();
    return inside ? t : kInf;
  }
};

std::string rampScene(const RampCase& c, const std::string& tf, const std::string& render, int size = 48) {
  const glm::dvec3 mid = 0.5 * (c.lo() + c.hi());
  return R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": )" + vec(c.A) + R"(, "dims": [)" + std::to_string(c.dims.x) + ", " +
         std::to_string(c.dims.y) + ", " + std::to_string(c.dims.z) + R"(], "spacing": )" + vec(c.spacing) +
         R"(, "origin": )" + vec(c.origin) + R"(},
    "tf_space": [{"channel": "value"}],
    "transfer_function": )" + tf + R"(,
    "camera": {"eye": )" + vec(mid + glm::dvec3(45.0, 30.0, 30.0)) + R"(, "target": )" + vec(mid) +
         R"(, "up": [0, 0, 1], "fov_deg": 40, "size": [)" + std::to_string(size) + ", " + std::to_string(size) + R"(]},
    "render": )" + render + "}";
}
const char* kClearTf = R"({"type": "piecewise-linear", "resolution": 16, "points": [[0.0, 0.0, [1, 1, 1]]]})";

// cos θ between the ray and the plane's normal.
double rampCos(const RampCase& c, const glm::dvec3& d) { return std::abs(glm::dot(d, glm::normalize(c.A))); }

// The oracle on an affine field: the exact plane up to float32 rounding — node values (relative
// 2^-24 of f, i.e. ≲ 1e-6 voxel here) and VTK's float32 vertex coordinates (|x| ≤ 31 world
// units: ≲ 2e-6). The bound 1e-4 voxel on the depth for cos θ ≥ 0.2 leaves a wide margin.
constexpr double kOracleRampDepth = 1e-4;  // voxels, cos θ ≥ 0.2

TEST(IsosurfaceOracle, OwnErrorOnRampIsFloatRounding) {
  const RampCase c;
  for (double v : {0.3, 0.45, 0.62}) {
    for (const char* normals : {"vertex", "face"}) {
      const Scene s = sceneFromJson(rampScene(c, kClearTf, R"({"mode": "isosurface-mesh", "isosurface": {"value": )" + num(v) +
                                                              R"(, "normals": ")" + normals + R"("}})"));
      const Film f = oracleOrDie(s);
      double worst = 0.0, worstN = 0.0;
      int hits = 0, checked = 0;
      for (int q = 0; q < f.height; ++q)
        for (int p = 0; p < f.width; ++p) {
          glm::dvec3 o, d;
          s.camera.ray(p, q, o, d);
          const std::size_t i = std::size_t(q) * f.width + p;
          const double tStar = c.depth(o, d, v);
          if (std::isnan(tStar)) continue;  // the crossing is within 1e-3 of a box face
          ++checked;
          ASSERT_EQ(std::isfinite(f.depth[i]), std::isfinite(tStar)) << p << "," << q << " v " << v;
          if (!std::isfinite(tStar)) continue;
          ++hits;
          if (rampCos(c, d) >= 0.2) worst = std::max(worst, std::abs(f.depth[i] - tStar) / c.voxel());
          // The normal is the plane's, facing the camera.
          const glm::dvec3 n(f.normal[3 * i], f.normal[3 * i + 1], f.normal[3 * i + 2]);
          const glm::dvec3 nStar = glm::normalize(c.A) * (glm::dot(c.A, d) > 0.0 ? -1.0 : 1.0);
          worstN = std::max(worstN, glm::length(n - nStar));
        }
      std::printf("[oracle ramp v=%g normals %s] max depth error (cos θ ≥ 0.2) %.3g voxel, max normal error %.3g, %d hits\n", v,
                  normals, worst, worstN, hits);
      EXPECT_GT(hits, 300) << v;
      EXPECT_GT(checked, 2000) << v;
      EXPECT_LE(worst, kOracleRampDepth) << v << " " << normals;
      // Face normals of float32 triangles; vertex normals from VTK's central differences of an
      // affine field (exact up to float32).
      EXPECT_LE(worstN, 1e-4) << v << " " << normals;
    }
  }
}

// I4 on the ramp: peak1d with a Dirac at v gives t = t* (to the reference solver's 1e-9ℓ);
// peak-chord on the 1-D sup-of-Gaussians TF (its peak at u = ½) and peak-spline (κ = 1) are
// within ℓ/(2n) of t*, here with one segment per ray (Δt beyond the box: the ray's last
// segment, so no C10 exception), and everything agrees with the oracle within its own error
// plus the mode's bound.
TEST(IsosurfaceOracle, I4RampDepthPeakModesVsAnalyticAndOracle) {
  const RampCase c;
  const double v = 0.45;
  // peak1d: the Dirac's value (u = v on the axis range [0, 1]) is what the oracle extracts.
  const Scene p1 = sceneFromJson(rampScene(c, kClearTf, diracRender("peak1d", v)));
  Scene o1 = p1;
  o1.render.isosurfaceMesh = true;
  const Film peak = renderOrDie(p1), mesh = oracleOrDie(o1);
  double worstPeak = 0.0, worstVsOracle = 0.0;
  int hits = 0;
  for (int q = 0; q < peak.height; ++q)
    for (int p = 0; p < peak.width; ++p) {
      glm::dvec3 o, d;
      p1.camera.ray(p, q, o, d);
      const std::size_t i = std::size_t(q) * peak.width + p;
      const double tStar = c.depth(o, d, v);
      if (std::isnan(tStar)) continue;
      ASSERT_EQ(std::isfinite(peak.depth[i]), std::isfinite(tStar)) << p << "," << q;
      if (!std::isfinite(tStar)) continue;
      ++hits;
      worstPeak = std::max(worstPeak, std::abs(peak.depth[i] - tStar));
      if (rampCos(c, d) >= 0.2) worstVsOracle = std::max(worstVsOracle, std::abs(peak.depth[i] - mesh.depth[i]) / c.voxel());
    }
  std::printf("[peak1d ramp] max |t − t*| %.3g world units; vs oracle %.3g voxel; %d hits\n", worstPeak, worstVsOracle, hits);
  EXPECT_GT(hits, 300);
  EXPECT_LE(worstPeak, 1e-9);
  EXPECT_LE(worstVsOracle, kOracleRampDepth + 1e-9);

  // peak-chord and peak-spline on the sup-of-Gaussians TF: the oracle derives v from its
  // centre (u = ½ → f = ½).
  const double vs = 0.5, ds = 0.5;
  const int W = 1024;
  for (const char* mode : {"peak-chord", "peak-spline"}) {
    const Scene s = sceneFromJson(rampScene(c, R"({"type": "sup-gaussian", "effective_resolution": 1024})",
                                            std::string(R"({"mode": ")") + mode + R"(", "dt": 1000, "ds": )" + num(ds) + "}"));
    Scene so = s;
    so.render.isosurfaceMesh = true;
    oracle::OracleStats st;
    const Film f = renderOrDie(s), m = oracleOrDie(so, &st);
    EXPECT_EQ(st.target.value, vs);
    EXPECT_EQ(std::string(isoValueSourceName(st.target.source)), "sup-gaussian");
    double worstRatio = 0.0, worstOracle = 0.0;
    int checked = 0;
    for (int q = 0; q < f.height; ++q)
      for (int p = 0; p < f.width; ++p) {
        glm::dvec3 o, d;
        s.camera.ray(p, q, o, d);
        const double tStar = c.depth(o, d, vs);
        if (!std::isfinite(tStar)) continue;
        double tIn, tOut;
        ASSERT_TRUE(clip(o, d, c.lo(), c.hi(), tIn, tOut));
        const double ell = tOut - tIn;
        const double du = std::abs(c.f(o + tOut * d) - c.f(o + tIn * d));
        const double n = std::max(1.0, std::ceil(W * du / ds));  // (S10)
        const double bound = ell / (2.0 * n);
        const std::size_t i = std::size_t(q) * f.width + p;
        ASSERT_TRUE(std::isfinite(f.depth[i])) << mode << " " << p << "," << q;
        const double e = std::abs(f.depth[i] - tStar);
        EXPECT_LE(e, bound + 1e-9) << mode << " " << p << "," << q << " n " << n;
        worstRatio = std::max(worstRatio, e / bound);
        if (rampCos(c, d) >= 0.2) {
          EXPECT_LE(std::abs(f.depth[i] - m.depth[i]), bound + kOracleRampDepth * c.voxel()) << mode << " " << p << "," << q;
          worstOracle = std::max(worstOracle, std::abs(f.depth[i] - m.depth[i]) - bound);
        }
        ++checked;
      }
    std::printf("[%s ramp] max |t − t*| / (ℓ/2n) = %.3f over %d pixels; max (|t − t_oracle| − ℓ/2n) %.3g world units\n", mode,
                worstRatio, checked, worstOracle);
    EXPECT_GT(checked, 300) << mode;
    EXPECT_GT(worstRatio, 0.05) << mode;  // the bound is not vacuous: errors of its order occur
  }
}

// ---------------------------------------------------------------------------------------
// Misses, AOVs, shading, determinism.

TEST(IsosurfaceOracle, MissesAreBackgroundAndHitsAreShadedSurfaces) {
  SphereCase c;
  c.r = 12.0;  // small in the frame: most pixels miss
  const Scene s = sceneFromJson(sphereScene(c, R"({"mode": "isosurface-mesh", "background": [0.2, 0.3, 0.4],
      "shading": {"model": "none", "ka": 0.1, "kd": 0.7, "ks": 0.3, "shininess": 16},
      "peak1d": {"diracs": [[)" + num(c.value()) + R"(, 1.0, [0.9, 0.6, 0.3]]]}})"));
  oracle::OracleStats st;
  const Film f = oracleOrDie(s, &st);
  ASSERT_EQ(f.normal.size(), 3 * f.pixelCount());
  EXPECT_EQ(st.target.colorSource, "dirac");
  int misses = 0, hits = 0;
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    const glm::dvec3 n(f.normal[3 * i], f.normal[3 * i + 1], f.normal[3 * i + 2]);
    EXPECT_EQ(f.samples[i], 0u);
    if (!std::isfinite(f.depth[i])) {
      ++misses;
      EXPECT_EQ(f.depth[i], kInf);
      EXPECT_EQ(f.rgba[4 * i + 0], 0.2);
      EXPECT_EQ(f.rgba[4 * i + 1], 0.3);
      EXPECT_EQ(f.rgba[4 * i + 2], 0.4);
      EXPECT_EQ(f.rgba[4 * i + 3], 0.0);
      EXPECT_EQ(n, glm::dvec3(0.0));
      continue;
    }
    ++hits;
    EXPECT_EQ(f.rgba[4 * i + 3], 1.0);
    EXPECT_NEAR(glm::length(n), 1.0, 1e-12);
    glm::dvec3 o, d;
    s.camera.ray(int(i % f.width), int(i / f.width), o, d);
    const double nv = -glm::dot(n, d);
    EXPECT_GT(nv, 0.0);  // faces the camera
    // (S12), headlight: k_a c + k_d c (n·V) + k_s (n·V)^p, clamped; the Dirac's colour.
    const glm::dvec3 base(0.9, 0.6, 0.3);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(f.rgba[4 * i + k], std::clamp(0.1 * base[k] + 0.7 * base[k] * nv + 0.3 * std::pow(nv, 16.0), 0.0, 1.0), 1e-12);
  }
  EXPECT_GT(misses, 1000);
  EXPECT_GT(hits, 100);
  EXPECT_EQ(st.rays, f.pixelCount());
  EXPECT_EQ(st.raysHit, std::uint64_t(hits));
}

TEST(IsosurfaceOracle, SameBitsForAnyThreadCountAndTileSize) {
  const SphereCase c;
  const Scene base = sceneFromJson(
      sphereScene(c, R"({"mode": "isosurface-mesh", "isosurface": {"value": )" + num(c.value()) + "}}", false, 40));
  Scene one = base;
  one.render.threads = 1;
  one.render.tileSize = 16;
  const Film ref = oracleOrDie(one);
  for (int threads : {1, 2}) {
    for (int tile : {1, 7, 64}) {
      Scene s = base;
      s.render.threads = threads;
      s.render.tileSize = tile;
      const Film f = oracleOrDie(s);
      EXPECT_EQ(f.rgba, ref.rgba) << threads << " threads, tile " << tile;
      EXPECT_EQ(f.depth, ref.depth) << threads << " threads, tile " << tile;
      EXPECT_EQ(f.normal, ref.normal) << threads << " threads, tile " << tile;
    }
  }
}

// The DVR renderer refuses the oracle's mode; extraction refuses an empty surface.
TEST(IsosurfaceOracle, RendererRefusesTheModeAndEmptySurfacesAreBadInput) {
  const SphereCase c;
  const Scene s = sceneFromJson(sphereScene(c, R"({"mode": "isosurface-mesh", "isosurface": {"value": 0.5}})"));
  const Expected<Film> f = render(s);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(f.status().message().find("oracle"), std::string::npos) << f.status().message();
  // The oracle is not a Mode: the parser marks the scene, and no mode has its name.
  EXPECT_TRUE(s.render.isosurfaceMesh);
  EXPECT_FALSE(parseMode(kIsosurfaceMeshName));
  EXPECT_FALSE(sceneFromJson(sphereScene(c, R"({"mode": "peak-chord"})")).render.isosurfaceMesh);

  // The centre is off the nodes: the nearest node has f = 0.54/R_max ≈ 0.0099, so v = 0.001
  // lies inside the channel's range [0, 1] but below every node value.
  Scene e = s;
  e.render.isosurface.value = 0.001;
  const Expected<Film> empty = oracle::renderIsosurface(e);
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(empty.status().message().find("render.isosurface.value"), std::string::npos) << empty.status().message();
  EXPECT_NE(empty.status().message().find("empty"), std::string::npos) << empty.status().message();
}

// render.isosurface resolution: the value from a Dirac-like TF, mapped back through the axis
// range; channel by name or axis; recorded in the resolved scene; errors name file and field.
TEST(IsosurfaceOracle, TargetResolutionAndErrors) {
  const RampCase c;
  auto load = [&](const std::string& tfSpace, const std::string& tf, const std::string& render) {
    std::string text = rampScene(c, tf, render);
    const std::string from = R"("tf_space": [{"channel": "value"}])";
    text.replace(text.find(from), from.size(), "\"tf_space\": " + tfSpace);
    return io::loadSceneText(text, "iso.json", "");
  };
  const std::string axis = R"([{"channel": "value", "range": [-1, 3]}])";
  {  // a Dirac at u = 0.4 on the range [−1, 3]: v = 0.6
    auto l = load(axis, kClearTf, R"({"mode": "isosurface-mesh", "peak1d": {"diracs": [[0.4, 1, [1, 0, 0]]]}})");
    ASSERT_TRUE(l) << l.status().message();
    const Json& iso = l->resolved["render"]["isosurface"];
    EXPECT_NEAR(iso["value"].get<double>(), 0.6, 1e-15);
    EXPECT_EQ(iso["value_source"], "dirac");
    EXPECT_EQ(iso["extractor"], "flying-edges");
    EXPECT_EQ(iso["normals"], "vertex");
    EXPECT_EQ(iso["channel"], "value");
    EXPECT_EQ(iso["color"], Json::array({1.0, 0.0, 0.0}));
  }
  {  // one Gaussian lobe at u = 0.3 on [−1, 3]: v = 0.2; axis index 0 names the channel
    auto l = load(axis, R"({"type": "gaussian", "lobes": [{"mean": [0.3], "sigma": [0.01], "color": [0, 1, 0]}]})",
                  R"({"mode": "isosurface-mesh", "isosurface": {"channel": 0, "extractor": "marching-cubes"}})");
    ASSERT_TRUE(l) << l.status().message();
    const Json& iso = l->resolved["render"]["isosurface"];
    EXPECT_NEAR(iso["value"].get<double>(), 0.2, 1e-15);
    EXPECT_EQ(iso["value_source"], "gaussian-lobe");
    EXPECT_EQ(iso["extractor"], "marching-cubes");
    EXPECT_EQ(iso["color_source"], "tf");
    EXPECT_EQ(iso["color"], Json::array({0.0, 1.0, 0.0}));
  }
  // Errors, each naming the file and the field.
  struct Bad {
    std::string tf, render, field;
  };
  const std::vector<Bad> bad{
      {kClearTf, R"({"mode": "isosurface-mesh"})", "render.isosurface.value"},  // not Dirac-like
      {kClearTf, R"({"mode": "isosurface-mesh", "peak1d": {"diracs": [[0.4, 1, [1, 0, 0]], [0.5, 1, [1, 0, 0]]]}})",
       "render.isosurface.value"},
      {kClearTf, R"({"mode": "isosurface-mesh", "isosurface": {"value": 3.5}})", "render.isosurface.value"},  // range [0, 1]
      {kClearTf, R"({"mode": "isosurface-mesh", "isosurface": {"value": 0.5, "channel": "density"}})",
       "render.isosurface.channel"},
      {kClearTf, R"({"mode": "isosurface-mesh", "isosurface": {"value": 0.5, "channel": 2}})", "render.isosurface.channel"},
      {kClearTf, R"({"mode": "isosurface-mesh", "isosurface": {"value": 0.5, "extractor": "dual-contouring"}})",
       "render.isosurface.extractor"},
      {kClearTf, R"({"mode": "isosurface-mesh", "isosurface": {"value": 0.5, "level": 1}})", "level"},
  };
  for (const Bad& b : bad) {
    auto l = load(R"([{"channel": "value"}])", b.tf, b.render);
    ASSERT_FALSE(l) << b.render;
    EXPECT_EQ(l.status().code(), ErrorCode::kBadInput) << b.render;
    EXPECT_NE(l.status().message().find("iso.json"), std::string::npos) << l.status().message();
    EXPECT_NE(l.status().message().find(b.field), std::string::npos) << l.status().message();
  }
}

// ---------------------------------------------------------------------------------------
// The CLI: `render` of an isosurface-mesh scene, and --compare-oracle.

TEST(IsosurfaceOracle, CliRendersTheOracleAndComparesDepth) {
  test::TempDir dir;
  SphereCase c;
  c.n = 48;
  c.centre = glm::dvec3(23.4, 24.1, 23.2);
  c.r = 20.0;
  const std::string scene = dir.file("sphere.json");
  test::writeText(scene, sphereScene(c, diracRender("peak1d", c.value()), false, 32));

  // --compare-oracle: peak1d (the scene's mode) against the oracle.
  const std::string out = dir.file("cmp.exr");
  const test::CliResult r = test::runCli("render " + scene + " -o " + out + " --compare-oracle --no-png");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("depth vs isosurface-mesh oracle"), std::string::npos) << r.output;
  const Json rec = Json::parse(test::readText(dir.file("cmp.json")));
  ASSERT_TRUE(rec.contains("depth_comparison")) << rec.dump(2);
  const Json& dc = rec["depth_comparison"];
  EXPECT_EQ(dc["mode"], "peak1d");
  EXPECT_EQ(dc["pixels"].get<int>(), 32 * 32);
  EXPECT_GT(dc["hit_both"].get<int>(), 400);
  EXPECT_EQ(dc["hit_both"].get<int>() + dc["hit_mode_only"].get<int>() + dc["hit_oracle_only"].get<int>() +
                dc["hit_neither"].get<int>(),
            32 * 32);
  EXPECT_LE(dc["hit_mode_only"].get<int>() + dc["hit_oracle_only"].get<int>(), 8);  // a grazing sliver at most
  // Mesh inside the sphere: the oracle is farther, the mode's signed error negative.
  EXPECT_LT(dc["voxels"]["mean_signed"].get<double>(), 0.0);
  EXPECT_LE(dc["voxels"]["mean_abs"].get<double>(), kOracleSphereDepth);
  EXPECT_GT(dc["voxels"]["mean_abs"].get<double>(), 1e-4);  // the mesh's chord error is visible
  EXPECT_GE(dc["voxels"]["max_abs"].get<double>(), dc["voxels"]["rms"].get<double>());
  EXPECT_GE(dc["voxels"]["rms"].get<double>(), dc["voxels"]["mean_abs"].get<double>());
  // Near the silhouette a radial error δ becomes up to √(2δr) of depth: ≤ 1 voxel here.
  EXPECT_LE(dc["voxels"]["max_abs"].get<double>(), 1.0);
  EXPECT_EQ(dc["voxel_size"].get<double>(), 1.0);
  EXPECT_EQ(rec["oracle"]["value_source"], "dirac");
  EXPECT_GT(rec["oracle"]["triangles"].get<int>(), 1000);
  for (const char* k : {"extraction_seconds", "bvh_seconds", "trace_seconds"}) EXPECT_TRUE(rec["oracle"].contains(k)) << k;
  EXPECT_EQ(rec["scene"]["render"]["isosurface"]["extractor"], "flying-edges");
  std::map<std::string, std::string> meta;
  Expected<Film> oracleImage = io::readExr(dir.file("cmp_oracle.exr"), &meta);
  ASSERT_TRUE(oracleImage) << oracleImage.status().message();
  EXPECT_EQ(meta["mode"], "isosurface-mesh");
  EXPECT_EQ(oracleImage->normal.size(), 3 * oracleImage->pixelCount());

  // Mode isosurface-mesh: the oracle is the render; its EXR has the normal AOV and records
  // the resolved isosurface block.
  const test::CliResult m = test::runCli("render " + scene + " -o " + dir.file("iso.exr") + " --mode isosurface-mesh -q");
  ASSERT_EQ(m.exitCode, 0) << m.output;
  meta.clear();
  Expected<Film> iso = io::readExr(dir.file("iso.exr"), &meta);
  ASSERT_TRUE(iso) << iso.status().message();
  EXPECT_EQ(meta["mode"], "isosurface-mesh");
  EXPECT_EQ(Json::parse(meta["scene"])["render"]["isosurface"]["value_source"], "dirac");
  EXPECT_EQ(iso->normal.size(), 3 * iso->pixelCount());
  EXPECT_EQ(Json::parse(test::readText(dir.file("iso.json")))["stats"]["rays"].get<int>(), 32 * 32);

  // Bad input: exit 2, the message naming the file and the field; nothing written.
  test::TempDir bad;
  const std::string o2 = bad.file("x.exr");
  for (const std::string& args : {std::string(" --compare-oracle --oracle-value 1.5"),    // outside [0, 1]
                                  std::string(" --compare-oracle --oracle-value 0.001"),  // empty surface
                                  std::string(" --compare-oracle --mode isosurface-mesh"),
                                  std::string(" --oracle-value 0.3")}) {  // without the oracle
    const test::CliResult b = test::runCli("render " + scene + " -o " + o2 + args);
    EXPECT_EQ(b.exitCode, 2) << args << "\n" << b.output;
    EXPECT_EQ(test::countFiles(bad.path()), 0) << args;
    if (args.find("0.3") == std::string::npos) {
      EXPECT_NE(b.output.find("sphere.json"), std::string::npos) << b.output;
      EXPECT_NE(b.output.find(args.find("mode") != std::string::npos ? "render.mode" : "render.isosurface.value"),
                std::string::npos)
          << b.output;
    }
  }
}

}  // namespace
}  // namespace peakcast
