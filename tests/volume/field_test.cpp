// Trilinear reconstruction, analytic fields (§12.4, C6), sanitising (§1.2) and gradients (§11.2).
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "peakcast/volume.h"
#include "volume/sampler.h"

namespace peakcast {
namespace {

Volume affineGrid(glm::ivec3 dims, glm::dvec3 spacing, glm::dvec3 origin) {
  Volume v;
  v.dims = dims;
  v.spacing = spacing;
  v.origin = origin;
  Channel c;
  c.name = "value";
  c.data.resize(v.nodeCount());
  std::size_t n = 0;
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) c.data[n++] = float(i + 2 * j + 3 * k);  // exact in float
  sanitizeChannel(c);
  v.channels.push_back(c);
  return v;
}

TEST(Trilinear, ReproducesAffineDataExactly) {
  const Volume v = affineGrid({5, 4, 3}, {0.5, 2.0, 1.5}, {-1.0, 3.0, 0.25});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int n = 0; n < 2000; ++n) {
    const glm::dvec3 idx(U(rng) * 4, U(rng) * 3, U(rng) * 2);
    const glm::dvec3 w = v.origin + idx * v.spacing;
    const double expect = idx.x + 2 * idx.y + 3 * idx.z;
    EXPECT_NEAR(evalChannel(v, v.channels[0], w), expect, 1e-12);
  }
  // The far corner uses i0 = N − 2, w = 1: the last node, no extrapolation.
  EXPECT_EQ(evalChannel(v, v.channels[0], v.boxHi()), 4 + 2 * 3 + 3 * 2);
  EXPECT_EQ(v.channels[0].lo, 0.0);
  EXPECT_EQ(v.channels[0].hi, 16.0);
}

TEST(AnalyticFields, MarschnerLobbValues) {
  Volume v;
  v.dims = {41, 41, 41};
  const Channel ml = makeAnalyticChannel("v", FieldKind::kMarschnerLobb, {});
  // At the centre x = y = z = 0: ρ_r(0) = cos(12π) = 1 → (1 − 0 + 0.25·2)/(2·1.25) = 0.6.
  EXPECT_NEAR(evalChannel(v, ml, {20, 20, 20}), 0.6, 1e-15);
  // At z = 1 (top face), r = 0: (1 − 1 + 0.5)/2.5 = 0.2.
  EXPECT_NEAR(evalChannel(v, ml, {20, 20, 40}), 0.2, 1e-15);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0.0, 40.0);
  for (int n = 0; n < 5000; ++n) {
    const double f = evalChannel(v, ml, {U(rng), U(rng), U(rng)});
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
  }
  // The permuted channel is ρ_ML(y, z, x) (C6).
  AnalyticParams p;
  p.permuteYZX = true;
  const Channel perm = makeAnalyticChannel("w", FieldKind::kMarschnerLobb, p);
  EXPECT_NEAR(evalChannel(v, perm, {40, 20, 20}), 0.2, 1e-15);  // x = 1 plays z's role
}

TEST(AnalyticFields, RampAndSphereAreNormalised) {
  Volume v;
  v.dims = {11, 21, 31};
  v.origin = {1, 2, 3};
  AnalyticParams p;
  p.rampGradient = {1, -2, 0.5};
  const Channel ramp = makeAnalyticChannel("r", FieldKind::kRamp, p);
  // Normalised by its min/max over the corners (C6): the corner values span [0, 1].
  double lo = 1e9, hi = -1e9;
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 w((c & 1) ? v.boxHi().x : v.boxLo().x, (c & 2) ? v.boxHi().y : v.boxLo().y,
                       (c & 4) ? v.boxHi().z : v.boxLo().z);
    lo = std::min(lo, evalChannel(v, ramp, w));
    hi = std::max(hi, evalChannel(v, ramp, w));
  }
  EXPECT_NEAR(lo, 0.0, 1e-15);
  EXPECT_NEAR(hi, 1.0, 1e-15);
  p.sphereCentre = {3, 4, 5};
  const Channel sphere = makeAnalyticChannel("s", FieldKind::kSphere, p);
  EXPECT_EQ(evalChannel(v, sphere, p.sphereCentre), 0.0);
  // R_max is the largest centre-to-corner distance: that corner has value 1.
  EXPECT_NEAR(evalChannel(v, sphere, v.boxHi()), 1.0, 1e-15);
}

// C6 as written: the sphere is r / R_max and the ramp (v − min) / (max − min), each one
// correctly rounded division, not a product with a rounded reciprocal (which differs by an
// ulp on a share of the points: enough to move a tangent ray's crossing across a breakpoint).
TEST(AnalyticFields, C6DividesAsWritten) {
  Volume v;
  v.dims = {11, 21, 31};
  v.origin = {1, 2, 3};
  AnalyticParams p;
  p.sphereCentre = {3.1, 4.3, 5.7};
  p.rampGradient = {1, -2, 0.5};
  const Channel sphere = makeAnalyticChannel("s", FieldKind::kSphere, p);
  const Channel ramp = makeAnalyticChannel("r", FieldKind::kRamp, p);
  double rmax = 0.0, vmin = 1e300, vmax = -1e300;
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 w((c & 1) ? v.boxHi().x : v.boxLo().x, (c & 2) ? v.boxHi().y : v.boxLo().y,
                       (c & 4) ? v.boxHi().z : v.boxLo().z);
    const glm::dvec3 d = w - p.sphereCentre;
    rmax = std::max(rmax, std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z));
    const double r = p.rampGradient.x * w.x + p.rampGradient.y * w.y + p.rampGradient.z * w.z;
    vmin = std::min(vmin, r);
    vmax = std::max(vmax, r);
  }
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int differsFromReciprocal = 0;
  for (int n = 0; n < 4000; ++n) {
    const glm::dvec3 w = v.boxLo() + glm::dvec3(U(rng), U(rng), U(rng)) * (v.boxHi() - v.boxLo());
    const glm::dvec3 d = w - p.sphereCentre;
    const double r = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    EXPECT_EQ(evalChannel(v, sphere, w), r / rmax);
    differsFromReciprocal += r / rmax != r * (1.0 / rmax);
    const double g = p.rampGradient.x * w.x + p.rampGradient.y * w.y + p.rampGradient.z * w.z;
    EXPECT_EQ(evalChannel(v, ramp, w), (g - vmin) / (vmax - vmin));
  }
  EXPECT_GT(differsFromReciprocal, 0);  // the two roundings do differ on this box
}

TEST(Sanitize, ReplacesNonFiniteAndCounts) {
  Channel c;
  c.data = {1.0f, std::nanf(""), -std::numeric_limits<float>::infinity(), 5.0f,
            std::numeric_limits<float>::infinity(), std::nanf(""), 3.0f};
  sanitizeChannel(c);
  EXPECT_EQ(c.sanitized.nan, 2u);
  EXPECT_EQ(c.sanitized.negInf, 1u);
  EXPECT_EQ(c.sanitized.posInf, 1u);
  EXPECT_EQ(c.lo, 1.0);
  EXPECT_EQ(c.hi, 5.0);
  EXPECT_EQ(c.data[1], 1.0f);
  EXPECT_EQ(c.data[2], 1.0f);
  EXPECT_EQ(c.data[4], 5.0f);
  Channel allBad;
  allBad.data = {std::nanf(""), std::numeric_limits<float>::infinity()};
  sanitizeChannel(allBad);
  EXPECT_EQ(allBad.lo, 0.0);
  EXPECT_EQ(allBad.hi, 0.0);
  EXPECT_EQ(allBad.data[0], 0.0f);
  EXPECT_EQ(allBad.data[1], 0.0f);
}

TEST(Gradient, CentralDifferencesOnAffineData) {
  const Volume v = affineGrid({6, 6, 6}, {0.5, 1.0, 2.0}, {0, 0, 0});
  // Normalised by the channel range [0, 5 + 2·5 + 3·5 = 30]; d/dx = 1/0.5 = 2 per world unit, etc.
  const ChannelSampler s(v, 0, v.channels[0].lo, v.channels[0].hi);
  const double r = 30.0;
  for (const glm::dvec3 p : {glm::dvec3(1.2, 2.5, 4.1), glm::dvec3(0.0, 0.0, 0.0), glm::dvec3(2.5, 5.0, 10.0)}) {
    const Vec3<double> g = s.gradient(Vec3<double>::from(p));  // one-sided at the faces
    EXPECT_NEAR(g.x, 2.0 / r, 1e-12);
    EXPECT_NEAR(g.y, 2.0 / r, 1e-12);
    EXPECT_NEAR(g.z, 1.5 / r, 1e-12);
  }
}

TEST(Geometry, RejectsBadDims) {
  EXPECT_EQ(validateGeometry({1, 4, 4}, glm::dvec3(1), glm::dvec3(0), "v").code(), ErrorCode::kBadInput);
  EXPECT_EQ(validateGeometry({2000000000, 2000000000, 2000000000}, glm::dvec3(1), glm::dvec3(0), "v").code(),
            ErrorCode::kBadInput);
  EXPECT_EQ(validateGeometry({4, 4, 4}, {1, 0, 1}, glm::dvec3(0), "v").code(), ErrorCode::kBadInput);
  EXPECT_TRUE(validateGeometry({2, 2, 2}, glm::dvec3(1), glm::dvec3(0), "v").isOk());
}

}  // namespace
}  // namespace peakcast
