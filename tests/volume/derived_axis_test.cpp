// Derived TF-space axes (docs/algorithms.md §11.3): g = ‖∇f̂‖ on the fly in normalised value per
// voxel, ĝ = min(1, g/g_norm) or the given range, u = 1 − ĝ for the inverse axis; g_norm over
// the nodes, computed only when a derived axis exists; the resolved JSON records it; scenes
// with derived axes load, shade and render.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "core/json_reader.h"
#include "io/scene_io.h"
#include "peakcast/renderer.h"
#include "peakcast/scene.h"
#include "volume/analytic.h"
#include "volume/gradient_magnitude.h"
#include "volume/sampler.h"

namespace peakcast {
namespace {

using io::Json;

/// Exactness of the affine ramp under central differences: only rounding remains.
constexpr double kRampTol = 1e-9;

Expected<io::LoadedScene> load(const Json& j) { return io::loadSceneText(j.dump(2), "scene.json", ""); }

io::LoadedScene loadOk(const Json& j) {
  Expected<io::LoadedScene> r = load(j);
  EXPECT_TRUE(r) << r.status().message();
  return r.value();
}

/// A scene around `volume` with the given tf_space and a 1-D or 2-D texture TF.
Json scene(const Json& volume, const Json& tfSpace) {
  Json tf;
  if (tfSpace.size() == 1)
    tf = Json{{"type", "texture"}, {"resolution", {2}}, {"rgba", {1, 0, 0, 0.2, 0, 1, 0, 0.6}}};
  else if (tfSpace.size() == 2)
    tf = Json{{"type", "texture"},
              {"resolution", {2, 2}},
              {"rgba", {1, 0, 0, 0.1, 0, 1, 0, 0.2, 0, 0, 1, 0.3, 1, 1, 1, 0.4}}};
  else
    tf = Json{{"type", "texture"}, {"resolution", {1, 1, 1}}, {"rgba", {1, 1, 1, 0.5}}};
  return Json{{"peakcast", 1},
              {"volume", volume},
              {"tf_space", tfSpace},
              {"transfer_function", tf},
              {"camera", {{"eye", {60, 45, 30}}, {"size", {12, 10}}}}};
}

/// Deterministic points in the box shrunk by `margin` world units on every side.
std::vector<glm::dvec3> points(const Volume& v, glm::dvec3 margin, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<glm::dvec3> out;
  const glm::dvec3 lo = v.boxLo() + margin, hi = v.boxHi() - margin;
  for (int k = 0; k < n; ++k) {
    glm::dvec3 p;
    for (int m = 0; m < 3; ++m) p[m] = std::uniform_real_distribution<double>(lo[m], hi[m])(rng);
    out.push_back(p);
  }
  return out;
}

/// Face, edge and corner points of the box (where the differences are one-sided).
std::vector<glm::dvec3> facePoints(const Volume& v) {
  const glm::dvec3 lo = v.boxLo(), hi = v.boxHi(), mid = 0.5 * (lo + hi);
  std::vector<glm::dvec3> out;
  for (int m = 0; m < 3; ++m)
    for (double side : {lo[m], hi[m]}) {
      glm::dvec3 p = mid;
      p[m] = side;
      out.push_back(p);
      glm::dvec3 q = lo + 0.3 * (hi - lo);  // off-centre on the same face
      q[m] = side;
      out.push_back(q);
      glm::dvec3 r = p;  // a quarter voxel inside the face
      r[m] = side == lo[m] ? side + 0.25 * v.spacing[m] : side - 0.25 * v.spacing[m];
      out.push_back(r);
    }
  for (int c = 0; c < 8; ++c) out.push_back({(c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z});
  return out;
}

/// Node-centred gradient magnitude maximum by hand (one-sided at faces), per voxel, of
/// value(i, j, k) normalised by `range`.
template <class F>
double handGNorm(const glm::ivec3& n, double range, const F& value) {
  double best = 0.0;
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        const int ip = std::min(i + 1, n.x - 1), im = std::max(i - 1, 0);
        const int jp = std::min(j + 1, n.y - 1), jm = std::max(j - 1, 0);
        const int kp = std::min(k + 1, n.z - 1), km = std::max(k - 1, 0);
        const double gx = (value(ip, j, k) - value(im, j, k)) / (ip - im);
        const double gy = (value(i, jp, k) - value(i, jm, k)) / (jp - jm);
        const double gz = (value(i, j, kp) - value(i, j, km)) / (kp - km);
        best = std::max(best, std::sqrt(gx * gx + gy * gy + gz * gz) / range);
      }
  return best;
}

// --- the gradient magnitude g itself ------------------------------------------------------

struct RampCase {
  glm::dvec3 gradient, spacing, origin;
  glm::ivec3 dims;
};

TEST(DerivedAxisGradient, RampIsConstantPerVoxelInsideAndOnFaces) {
  const std::vector<RampCase> cases{
      {{1.0, 2.0, -0.5}, {0.5, 0.5, 0.5}, {1.0, -2.0, 3.0}, {9, 7, 6}},
      {{0.3, -1.0, 2.0}, {1.0, 1.0, 1.0}, {0.0, 0.0, 0.0}, {5, 8, 4}},
      {{1.0, 1.0, 1.0}, {0.25, 2.0, 1.0}, {-1.0, 0.0, 2.0}, {6, 5, 7}},  // anisotropic
  };
  for (const RampCase& c : cases) {
    const Json vol{{"generator", "ramp"},   {"gradient", {c.gradient.x, c.gradient.y, c.gradient.z}},
                   {"dims", {c.dims.x, c.dims.y, c.dims.z}}, {"spacing", {c.spacing.x, c.spacing.y, c.spacing.z}},
                   {"origin", {c.origin.x, c.origin.y, c.origin.z}}};
    // range [0, 10]: u = g/10 exactly, without the g_norm division.
    const io::LoadedScene s = loadOk(scene(vol, Json::parse(R"([{"gradient_magnitude_of": "value", "range": [0, 10]}])")));
    const Volume& v = *s.scene.volume;
    // C6: the ramp is normalised over the box corners, f̂ = (A·x − min)/(max − min).
    double vmin = INFINITY, vmax = -INFINITY;
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 x((k & 1) ? v.boxHi().x : v.boxLo().x, (k & 2) ? v.boxHi().y : v.boxLo().y,
                         (k & 4) ? v.boxHi().z : v.boxLo().z);
      vmin = std::min(vmin, glm::dot(c.gradient, x));
      vmax = std::max(vmax, glm::dot(c.gradient, x));
    }
    // ‖A‖/(max − min) per world unit, times the voxel size per axis.
    const glm::dvec3 perVoxel = c.gradient * c.spacing / (vmax - vmin);
    const double expected = std::sqrt(glm::dot(perVoxel, perVoxel));
    if (c.spacing.x == c.spacing.y && c.spacing.y == c.spacing.z) {
      EXPECT_NEAR(expected, std::sqrt(glm::dot(c.gradient, c.gradient)) / (vmax - vmin) * c.spacing.x, 1e-15);
    }

    const ChannelSampler direct(v, 0, 0.0, 1.0);
    const TfSpaceSampler sampler(v, s.scene.tfSpace);
    std::vector<glm::dvec3> ps = points(v, glm::dvec3(0.0), 50, 7);
    for (const glm::dvec3& p : facePoints(v)) ps.push_back(p);
    for (const glm::dvec3& p : ps) {
      EXPECT_NEAR(direct.gradientMagnitudePerVoxel(Vec3<double>::from(p)), expected, kRampTol);
      double u[kMaxTfDims];
      sampler.eval(Vec3<double>::from(p), u);
      EXPECT_NEAR(10.0 * u[0], expected, kRampTol) << p.x << " " << p.y << " " << p.z;
    }
    // g_norm over the nodes is the same constant.
    EXPECT_NEAR(s.scene.tfSpace.axes[0].gNorm, expected, kRampTol);
  }
}

TEST(DerivedAxisGradient, SphereIsOneOverRmaxAwayFromFaces) {
  // f = |x − c|/R_max: ‖∇f‖ = 1/R_max per world unit = per voxel at unit spacing. Central
  // differences along axis m err by (h²/6)·∂³f/∂x_m³, and |∂³r/∂x³| ≤ 2/(√3 r²), so the
  // relative error is below h²/(5 r²) per component; we allow (h/r)²/2.
  const int N = 49;
  const Json vol{{"generator", "sphere"}, {"dims", {N, N, N}}};
  const io::LoadedScene s = loadOk(scene(vol, Json::parse(R"([{"gradient_magnitude_of": "value", "range": [0, 1]}])")));
  const Volume& v = *s.scene.volume;
  const double rMax = std::sqrt(3.0) * 24.0;
  const TfSpaceSampler sampler(v, s.scene.tfSpace);
  std::mt19937 rng(3);
  int checked = 0;
  double worst = 0.0;
  for (int k = 0; k < 400; ++k) {
    glm::dvec3 p;
    for (int m = 0; m < 3; ++m) p[m] = std::uniform_real_distribution<double>(2.0, N - 3.0)(rng);
    const double r = glm::length(p - glm::dvec3(24.0));
    if (r < 6.0) continue;
    double u[kMaxTfDims];
    sampler.eval(Vec3<double>::from(p), u);
    const double rel = std::abs(u[0] * rMax - 1.0);
    EXPECT_LE(rel, 0.5 / (r * r)) << "r = " << r;
    worst = std::max(worst, rel * r * r);
    ++checked;
  }
  EXPECT_GT(checked, 200);
  EXPECT_GT(worst, 0.0);  // a real O(h²) error, not an accidental exact formula
}

// --- g_norm -----------------------------------------------------------------------------

TEST(DerivedAxisGNorm, SampledGridEqualsHandComputedNodeMaximum) {
  const Json vol{{"generator", "marschner-lobb"}, {"dims", {9, 8, 7}}, {"sampled", true}, {"spacing", {0.5, 1.0, 2.0}}};
  const io::LoadedScene s = loadOk(scene(vol, Json::parse(R"([{"channel": "value"}, {"gradient_magnitude_of": "value"}])")));
  const Volume& v = *s.scene.volume;
  const Channel& ch = v.channels[0];
  ASSERT_EQ(ch.kind, FieldKind::kGrid);
  const double hand = handGNorm(v.dims, ch.hi - ch.lo, [&](int i, int j, int k) {
    return double(ch.data[i + j * v.dims.x + std::size_t(k) * v.dims.x * v.dims.y]);
  });
  const TfAxis& a = s.scene.tfSpace.axes[1];
  EXPECT_GT(hand, 0.0);
  EXPECT_NEAR(a.gNorm, hand, 1e-13 * hand);
  EXPECT_EQ(a.lo, 0.0);
  EXPECT_EQ(a.hi, a.gNorm);
  EXPECT_TRUE(a.rangeFromData);
  EXPECT_EQ(a.baseLo, ch.lo);  // f̂ normalised like the value axis
  EXPECT_EQ(a.baseHi, ch.hi);
  EXPECT_DOUBLE_EQ(s.resolved["tf_space"][1]["g_norm"].get<double>(), a.gNorm);

  // §11.3: for a trilinear field the on-the-fly difference interpolates node differences, so
  // one voxel inside the faces g ≤ g_norm (ĝ < 1 without clamping).
  const ChannelSampler g(v, 0, ch.lo, ch.hi);
  for (const glm::dvec3& p : points(v, v.spacing, 300, 11))
    EXPECT_LE(g.gradientMagnitudePerVoxel(Vec3<double>::from(p)), a.gNorm * (1.0 + 1e-12));
}

TEST(DerivedAxisGNorm, AnalyticFieldUsesTheNodesOfItsGrid) {
  const Json vol{{"generator", "marschner-lobb"}, {"dims", {11, 9, 10}}};
  const io::LoadedScene s = loadOk(scene(vol, Json::parse(R"([{"inverse_gradient_magnitude_of": "value"}])")));
  const Volume& v = *s.scene.volume;
  ASSERT_NE(v.channels[0].kind, FieldKind::kGrid);
  const AnalyticField f(v, v.channels[0]);
  const double hand = handGNorm(v.dims, 1.0, [&](int i, int j, int k) {
    return f.eval(Vec3<double>::from(v.origin + glm::dvec3(i, j, k) * v.spacing));
  });
  EXPECT_NEAR(s.scene.tfSpace.axes[0].gNorm, hand, 1e-13 * hand);
  EXPECT_EQ(maxNodeGradientMagnitude(v, 0, 0.0, 1.0), s.scene.tfSpace.axes[0].gNorm);
  // The base range scales it: f̂ over [0, 2] halves every difference; an empty range gives 0.
  EXPECT_NEAR(maxNodeGradientMagnitude(v, 0, 0.0, 2.0), 0.5 * hand, 1e-13 * hand);
  EXPECT_EQ(maxNodeGradientMagnitude(v, 0, 1.0, 1.0), 0.0);
}

TEST(DerivedAxisGNorm, NotComputedWithoutADerivedAxis) {
  const Json vol{{"generator", "marschner-lobb"}, {"dims", {9, 9, 9}}};
  const io::LoadedScene s = loadOk(scene(vol, Json::parse(R"([{"channel": "value"}])")));
  const Json& a = s.resolved["tf_space"][0];
  EXPECT_EQ(a["kind"], "channel");
  EXPECT_FALSE(a.contains("g_norm"));
  EXPECT_FALSE(a.contains("base_channel"));
  EXPECT_FALSE(s.resolved.dump().find("g_norm") != std::string::npos);
  EXPECT_EQ(s.scene.tfSpace.axes[0].gNorm, 0.0);
  EXPECT_FALSE(TfSpaceSampler(*s.scene.volume, s.scene.tfSpace).hasDerivedAxes());
}

// --- ĝ, the inverse axis and the resolved record ---------------------------------------------

TEST(DerivedAxisNormalisation, InverseIsOneMinusGHatAndDefaultIsMinOneGOverGNorm) {
  const Json vol{{"generator", "marschner-lobb"}, {"dims", {13, 12, 11}}, {"sampled", true}};
  const Json space = Json::parse(R"([{"channel": "value"}, {"gradient_magnitude_of": "value"},
                                     {"inverse_gradient_magnitude_of": "value"}])");
  const io::LoadedScene s = loadOk(scene(vol, space));
  const Volume& v = *s.scene.volume;
  const TfSpace& ts = s.scene.tfSpace;
  ASSERT_EQ(ts.dims(), 3);
  EXPECT_EQ(ts.axes[1].kind, TfAxisKind::kGradientMagnitude);
  EXPECT_EQ(ts.axes[2].kind, TfAxisKind::kInverseGradientMagnitude);
  EXPECT_EQ(ts.axes[1].channelIndex, ts.axes[0].channelIndex);  // the base channel
  EXPECT_EQ(ts.axes[1].gNorm, ts.axes[2].gNorm);
  const double gNorm = ts.axes[1].gNorm;
  ASSERT_GT(gNorm, 0.0);

  const TfSpaceSampler sampler(v, ts);
  EXPECT_TRUE(sampler.hasDerivedAxes());
  const ChannelSampler g(v, 0, v.channels[0].lo, v.channels[0].hi);
  std::vector<glm::dvec3> ps = points(v, glm::dvec3(0.0), 200, 5);
  for (const glm::dvec3& p : facePoints(v)) ps.push_back(p);
  for (const glm::dvec3& p : ps) {
    double u[kMaxTfDims];
    sampler.eval(Vec3<double>::from(p), u);
    const double gHat = std::min(1.0, g.gradientMagnitudePerVoxel(Vec3<double>::from(p)) / gNorm);
    const double lo = v.channels[0].lo, hi = v.channels[0].hi;
    EXPECT_NEAR(u[0], (evalChannel(v, v.channels[0], p) - lo) / (hi - lo), 1e-12);  // value axis as before
    EXPECT_NEAR(u[1], gHat, 1e-15);
    EXPECT_EQ(u[2], 1.0 - u[1]);
    // float lane agrees with the double reference.
    float uf[kMaxTfDims];
    sampler.eval(Vec3<float>::from(p), uf);
    for (int m = 0; m < 3; ++m) EXPECT_NEAR(uf[m], u[m], 2e-4) << m;
  }

  const Json& r = s.resolved["tf_space"];
  EXPECT_EQ(r[1]["kind"], "gradient-magnitude");
  EXPECT_EQ(r[2]["kind"], "inverse-gradient-magnitude");
  EXPECT_EQ(r[2]["base_channel"], "value");
  EXPECT_EQ(r[2]["range"], Json({0.0, gNorm}));
  EXPECT_EQ(r[2]["range_from_data"], true);
  EXPECT_EQ(r[2]["base_range"], Json({v.channels[0].lo, v.channels[0].hi}));
}

TEST(DerivedAxisNormalisation, GivenRangeClampsAndZeroGNormGivesZero) {
  const Json vol{{"generator", "marschner-lobb"}, {"dims", {10, 10, 10}}};
  const io::LoadedScene s = loadOk(scene(vol, Json::parse(R"([{"gradient_magnitude_of": "value", "range": [0.05, 0.15]},
                                                               {"inverse_gradient_magnitude_of": "value", "range": [0.05, 0.15]}])")));
  const Volume& v = *s.scene.volume;
  EXPECT_FALSE(s.scene.tfSpace.axes[0].rangeFromData);
  EXPECT_GT(s.resolved["tf_space"][0]["g_norm"].get<double>(), 0.0);  // recorded even with a range
  const TfSpaceSampler sampler(v, s.scene.tfSpace);
  const ChannelSampler g(v, 0, 0.0, 1.0);
  int low = 0, high = 0;
  for (const glm::dvec3& p : points(v, glm::dvec3(0.0), 300, 9)) {
    double u[kMaxTfDims];
    sampler.eval(Vec3<double>::from(p), u);
    const double gp = g.gradientMagnitudePerVoxel(Vec3<double>::from(p));
    EXPECT_NEAR(u[0], std::clamp((gp - 0.05) / 0.1, 0.0, 1.0), 1e-14);
    EXPECT_EQ(u[1], 1.0 - u[0]);
    low += u[0] == 0.0;
    high += u[0] == 1.0;
  }
  EXPECT_GT(low + high, 0);  // the clamp fires somewhere

  // A constant field (a ramp with A = 0): g_norm = 0, so ĝ ≡ 0 and the inverse axis ≡ 1.
  const Json flat{{"generator", "ramp"}, {"gradient", {0, 0, 0}}, {"dims", {5, 5, 5}}};
  const io::LoadedScene c = loadOk(scene(flat, Json::parse(R"([{"gradient_magnitude_of": "value"}, {"inverse_gradient_magnitude_of": "value"}])")));
  EXPECT_EQ(c.scene.tfSpace.axes[0].gNorm, 0.0);
  const TfSpaceSampler cs(*c.scene.volume, c.scene.tfSpace);
  double u[kMaxTfDims];
  cs.eval(Vec3<double>::from(glm::dvec3(1.5, 2.0, 3.25)), u);
  EXPECT_EQ(u[0], 0.0);
  EXPECT_EQ(u[1], 1.0);
}

TEST(DerivedAxisScene, BadAxesAreRejected) {
  const Json vol{{"generator", "marschner-lobb"}, {"dims", {8, 8, 8}}};
  auto expectBad = [&](const std::string& axes, const std::string& needle) {
    Expected<io::LoadedScene> r = load(scene(vol, Json::parse(axes)));
    ASSERT_FALSE(r) << axes;
    EXPECT_EQ(r.status().code(), ErrorCode::kBadInput);
    EXPECT_NE(r.status().message().find(needle), std::string::npos) << r.status().message();
  };
  expectBad(R"([{"channel": "value", "gradient_magnitude_of": "value"}])", "exactly one of");
  expectBad(R"([{"range": [0, 1]}])", "exactly one of");
  expectBad(R"([{"gradient_magnitude_of": "nope"}])", "'nope'");
  expectBad(R"([{"inverse_gradient_magnitude_of": "value", "range": [0.2, 0.2]}])", "lo must be < hi");
  expectBad(R"([{"gradient_magnitude_of": "value", "sigma": 2}])", "unknown key");
}

// --- rendering -------------------------------------------------------------------------------

TEST(DerivedAxisScene, ValueByInverseGradientMagnitudeRenders) {
  // 2-D texture TF over (value, 1 − ĝ): opaque only in the upper half of u1 (low gradient).
  Json j = scene(Json{{"generator", "marschner-lobb"}, {"dims", {24, 24, 24}}},
                 Json::parse(R"([{"channel": "value"}, {"inverse_gradient_magnitude_of": "value"}])"));
  j["transfer_function"] = Json::parse(R"({"type": "texture", "resolution": [4, 2],
      "rgba": [0, 0, 0, 0,  0, 0, 0, 0,  0, 0, 0, 0,  0, 0, 0, 0,
               1, 0.5, 0.2, 0.3,  0.2, 1, 0.5, 0.3,  0.5, 0.2, 1, 0.3,  1, 1, 1, 0.3]})");
  j["camera"] = Json{{"eye", {70, 50, 40}}, {"size", {16, 12}}};
  for (const std::string shading : {"none", "blinn-phong"}) {
    for (const std::string precision : {"double", "float"}) {
      Json k = j;
      k["render"] = Json{{"shading", {{"model", shading}}}, {"precision", precision}};
      const io::LoadedScene s = loadOk(k);
      EXPECT_GT(s.resolved["tf_space"][1]["g_norm"].get<double>(), 0.0);
      EXPECT_EQ(s.resolved["tf_space"][1]["kind"], "inverse-gradient-magnitude");
      EXPECT_EQ(s.resolved["tf_space"][1]["base_channel"], "value");
      RenderStats st;
      Expected<Film> f = render(s.scene, &st);
      ASSERT_TRUE(f) << f.status().message();
      double maxAlpha = 0.0;
      for (std::size_t p = 0; p < f->pixelCount(); ++p) {
        for (int c = 0; c < 4; ++c) EXPECT_TRUE(std::isfinite(f->rgba[4 * p + c]));
        maxAlpha = std::max(maxAlpha, f->rgba[4 * p + 3]);
      }
      EXPECT_GT(maxAlpha, 0.1) << shading << " " << precision;
      EXPECT_GT(st.samples, 0u);
    }
  }
}

TEST(DerivedAxisScene, ShadingUsesTheBaseChannel) {
  // A 1-D TF over ĝ alone, shaded: the single-channel shader takes axis 0's base channel.
  Json j = scene(Json{{"generator", "sphere"}, {"dims", {20, 20, 20}}},
                 Json::parse(R"([{"gradient_magnitude_of": "value", "range": [0, 0.2]}])"));
  j["render"] = Json{{"shading", {{"model", "blinn-phong"}}}};
  const io::LoadedScene s = loadOk(j);
  Expected<Film> shaded = render(s.scene);
  ASSERT_TRUE(shaded) << shaded.status().message();
  j["render"] = Json{{"shading", {{"model", "none"}}}};
  Expected<Film> flat = render(loadOk(j).scene);
  ASSERT_TRUE(flat);
  // Same opacity; headlight shading darkens grazing samples, so the colours differ.
  double dAlpha = 0.0, dColor = 0.0;
  for (std::size_t p = 0; p < flat->pixelCount(); ++p) {
    dAlpha = std::max(dAlpha, std::abs(flat->rgba[4 * p + 3] - shaded->rgba[4 * p + 3]));
    for (int c = 0; c < 3; ++c) dColor = std::max(dColor, std::abs(flat->rgba[4 * p + c] - shaded->rgba[4 * p + c]));
  }
  EXPECT_EQ(dAlpha, 0.0);
  EXPECT_GT(dColor, 1e-3);
  // An explicit gradient channel naming the base channel also works.
  j["render"] = Json{{"shading", {{"model", "blinn-phong"}, {"gradient", "value"}}}};
  Expected<Film> named = render(loadOk(j).scene);
  ASSERT_TRUE(named);
  EXPECT_EQ(named->rgba, shaded->rgba);
}

}  // namespace
}  // namespace peakcast
