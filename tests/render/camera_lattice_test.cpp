// Camera basis and pixel centres (C1, §1.4), box clipping and the anchored lattice (C2).
#include <cmath>
#include <limits>
#include <random>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "peakcast/camera.h"
#include "render/march.h"

namespace peakcast {
namespace {

TEST(Camera, BasisIsRightHandedLookAt) {
  Camera c;
  c.eye = {3, -2, 5};
  c.target = {1, 4, -1};
  c.up = {0.2, 0.1, 1};
  const Camera::Basis b = c.basis();
  const glm::dvec3 f = glm::normalize(c.target - c.eye);
  EXPECT_NEAR(glm::length(b.forward - f), 0.0, 1e-15);
  EXPECT_NEAR(glm::dot(b.right, b.forward), 0.0, 1e-15);
  EXPECT_NEAR(glm::dot(b.up, b.forward), 0.0, 1e-15);
  EXPECT_NEAR(glm::length(b.right), 1.0, 1e-15);
  EXPECT_NEAR(glm::length(b.up), 1.0, 1e-15);
  // e_u = e_r × e_f and e_u leans towards the given up vector.
  EXPECT_NEAR(glm::length(b.up - glm::cross(b.right, b.forward)), 0.0, 1e-15);
  EXPECT_GT(glm::dot(b.up, c.up), 0.0);
}

TEST(Camera, PerspectivePixelCentres) {
  Camera c;
  c.eye = {0, 0, 0};
  c.target = {0, 0, -1};
  c.up = {0, 1, 0};
  c.fovDeg = 90.0;  // tan(45°) = 1
  c.width = 4;
  c.height = 2;
  glm::dvec3 o, d;
  c.ray(0, 0, o, d);  // top-left: x = (2·0.5/4 − 1)·1·2 = −1.5, y = 1 − 2·0.5/2 = 0.5
  const glm::dvec3 expect = glm::normalize(glm::dvec3(-1.5, 0.5, -1.0));
  EXPECT_NEAR(glm::length(d - expect), 0.0, 1e-15);
  EXPECT_EQ(o, c.eye);
  c.ray(3, 1, o, d);  // bottom-right mirrors it
  EXPECT_NEAR(glm::length(d - glm::normalize(glm::dvec3(1.5, -0.5, -1.0))), 0.0, 1e-15);
}

TEST(Camera, OrthographicHalfExtents) {
  Camera c;
  c.projection = Projection::kOrthographic;
  c.eye = {0, 0, 10};
  c.target = {0, 0, 0};
  c.up = {0, 1, 0};
  c.orthoHalfHeight = 2.0;
  c.width = 8;
  c.height = 4;  // half-width = 2·8/4 = 4
  glm::dvec3 o, d;
  c.ray(0, 0, o, d);
  // e_f = −z, e_r = e_f × up = (1, 0, 0)... with e_f = (0,0,−1), up = (0,1,0): e_r = (1, 0, 0).
  EXPECT_NEAR(o.x, (2.0 * 0.5 / 8 - 1.0) * 4.0, 1e-15);
  EXPECT_NEAR(o.y, (1.0 - 2.0 * 0.5 / 4) * 2.0, 1e-15);
  EXPECT_EQ(d, glm::dvec3(0, 0, -1));
}

TEST(Camera, ValidationNamesTheField) {
  Camera c;
  c.fovDeg = 180.0;
  Status s = c.validate("x.json: camera");
  EXPECT_EQ(s.code(), ErrorCode::kBadInput);
  EXPECT_NE(s.message().find("camera.fov_deg"), std::string::npos);
  c.fovDeg = 30;
  c.width = 0;
  EXPECT_NE(c.validate("x.json: camera").message().find("camera.size"), std::string::npos);
  c.width = 4;
  c.up = glm::normalize(c.target - c.eye);
  EXPECT_NE(c.validate("x.json: camera").message().find("camera.up"), std::string::npos);
}

// camera.basis: the look-at camera's own basis given explicitly traces the same rays bit for
// bit (pinhole and orthographic); a basis is used as given — a right vector twice as long
// doubles x in d = normalize(e_f + x e_r + y e_u); a degenerate basis is refused naming it.
TEST(Camera, GivenBasisTracesTheSameRays) {
  for (Projection proj : {Projection::kPerspective, Projection::kOrthographic}) {
    Camera c;
    c.projection = proj;
    c.eye = {3, -2, 5};
    c.target = {1, 4, -1};
    c.up = {0.2, 0.1, 1};
    c.orthoHalfHeight = 3.0;
    c.width = 7;
    c.height = 5;
    Camera b = c;
    b.givenBasis = c.basis();
    b.target = b.up = glm::dvec3(std::nan(""));  // unused with a basis
    ASSERT_TRUE(b.validate("t"));
    for (int q = 0; q < c.height; ++q)
      for (int p = 0; p < c.width; ++p) {
        glm::dvec3 o0, d0, o1, d1;
        c.ray(p, q, o0, d0);
        b.ray(p, q, o1, d1);
        EXPECT_EQ(o0, o1);
        EXPECT_EQ(d0, d1);
      }
  }
  Camera g;
  g.eye = {0, 0, 0};
  g.fovDeg = 90.0;  // tan(45°) = 1
  g.width = 4;
  g.height = 2;
  g.givenBasis = Camera::Basis{{2, 0, 0}, {0, 1, 0}, {0, 0, -1}};  // right twice as long
  glm::dvec3 o, d;
  g.ray(0, 0, o, d);  // x = −1.5, y = 0.5: e_f + x·(2, 0, 0) + y·(0, 1, 0)
  EXPECT_NEAR(glm::length(d - glm::normalize(glm::dvec3(-3.0, 0.5, -1.0))), 0.0, 1e-15);
  g.givenBasis = Camera::Basis{{1, 0, 0}, {0, 1, 0}, {1, 1, 0}};  // forward in the right-up plane
  const Status bad = g.validate("x.json: camera");
  EXPECT_EQ(bad.code(), ErrorCode::kBadInput);
  EXPECT_NE(bad.message().find("camera.basis"), std::string::npos) << bad.message();
  g.givenBasis = Camera::Basis{{1, 0, 0}, {0, 0, 0}, {0, 0, -1}};
  EXPECT_NE(g.validate("x.json: camera").message().find("camera.basis.up"), std::string::npos);
}

TEST(ClipRay, SlabTestCases) {
  const glm::dvec3 lo(0, 0, 0), hi(10, 20, 30);
  double a, b;
  ASSERT_TRUE(clipRay({-5, 5, 5}, {1, 0, 0}, lo, hi, a, b));
  EXPECT_EQ(a, 5.0);
  EXPECT_EQ(b, 15.0);
  // d_m = 0 with the origin outside that slab: a miss, no 0·∞.
  EXPECT_FALSE(clipRay({-5, 25, 5}, {1, 0, 0}, lo, hi, a, b));
  // Camera inside the box: t_in = 0.
  ASSERT_TRUE(clipRay({5, 5, 5}, {0, 0, 1}, lo, hi, a, b));
  EXPECT_EQ(a, 0.0);
  EXPECT_EQ(b, 25.0);
  // A ray that only touches an edge has t_out = t_in: a miss.
  const glm::dvec3 dir = glm::normalize(glm::dvec3(1, 1, 0));
  EXPECT_FALSE(clipRay({-1, 19, 5}, {dir.x, dir.y, 0}, lo, hi, a, b));  // touches the corner (0, 20)
  // Pointing away.
  EXPECT_FALSE(clipRay({-5, 5, 5}, {-1, 0, 0}, lo, hi, a, b));
}

// C2: the breakpoints are exactly the lattice points strictly inside (t_in, t_out).
TEST(Lattice, BreakpointsAreStrictlyInside) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int onLattice = 0;
  for (int i = 0; i < 20000; ++i) {
    const double dt = std::exp(std::log(1e-3) + U(rng) * std::log(1e5));  // 1e-3 … 100
    double tIn = U(rng) * 500.0;
    if (i % 4 == 0) {  // start exactly on a lattice point
      tIn = std::floor(tIn / dt) * dt;
      ++onLattice;
    }
    const double tOut = tIn + U(rng) * 50.0 + 1e-9;
    std::int64_t kf, kl;
    latticeRange(tIn, tOut, dt, kf, kl);
    EXPECT_GT(double(kf) * dt, tIn);
    EXPECT_LE(double(kf - 1) * dt, tIn);
    if (kl >= kf) {
      EXPECT_LT(double(kl) * dt, tOut);
      EXPECT_GE(double(kl + 1) * dt, tOut);
    } else {
      EXPECT_EQ(kl, kf - 1);
      EXPECT_GE(double(kf) * dt, tOut);
    }
  }
  EXPECT_EQ(onLattice, 5000);
}

}  // namespace
}  // namespace peakcast
