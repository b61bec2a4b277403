// `peak-spline` (docs/algorithms.md §9): equal to `peak-chord` on affine fields with κ = 1 (I13),
// the κ = 2 reparameterisation, the stencil on curved data, I10, I8.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "peakcast/metrics.h"
#include "render/scene_builders.h"

namespace peakcast {
namespace {

using io::Json;
using test::renderOrDie;
using test::sceneFromJson;

// An oblique affine ramp seen by a small perspective camera (first, interior and last
// segments of many lengths), sup-of-Gaussians TF over two axes of the same channel.
std::string obliqueRamp(double dt, double ds, const std::string& extra = "") {
  return R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [1, 2, 0.5], "dims": [24, 20, 16]},
    "tf_space": [{"channel": "value", "range": [-0.2, 1.1]}, {"channel": "value", "range": [0.1, 0.9]}],
    "transfer_function": {"type": "sup-gaussian"},
    "camera": {"eye": [70, 50, 40], "up": [0, 0, 1], "size": [24, 20]},
    "render": {"mode": "peak-spline", "dt": )" + std::to_string(dt) + R"(, "ds": )" + std::to_string(ds) + extra + "}}";
}

// I13: κ = 1 on an affine field: the tangents are f1 − f0 (also at the linear ghosts and on
// short boundary segments, by the non-uniform differences of S11), the spline is the chord
// and peak-spline equals peak-chord to 1e-12 — colour, alpha and depth.
TEST(PeakSpline, I13EqualsPeakChordOnAffineField) {
  for (double dt : {0.37, 1.0, 3.0}) {
    for (double ds : {0.5, 2.0}) {
      for (const char* rule : {"constant", "corrected"}) {
        const std::string extra = std::string(R"(, "peak_opacity": ")") + rule + "\"";
        RenderStats ss, cs;
        const Scene spline = sceneFromJson(obliqueRamp(dt, ds, extra));
        Scene chord = spline;
        chord.render.mode = Mode::kPeakChord;
        const Film a = renderOrDie(spline, &ss), b = renderOrDie(chord, &cs);
        EXPECT_LE(compareRgba(a, b).maxAbs, 1e-12) << dt << " " << ds << " " << rule;
        double depthDiff = 0.0, alpha = 0.0;
        for (std::size_t i = 0; i < a.pixelCount(); ++i) {
          alpha += a.rgba[4 * i + 3];
          if (std::isfinite(a.depth[i]) || std::isfinite(b.depth[i]))
            depthDiff = std::max(depthDiff, std::abs(a.depth[i] - b.depth[i]));
        }
        EXPECT_LE(depthDiff, 1e-12) << dt << " " << ds;
        EXPECT_GT(alpha, 1.0);
        EXPECT_EQ(ss.samples, cs.samples);  // the stencil's outer values are not TF samples
      }
    }
  }
}

// κ = 2 (`paper-literal`) traces the same line with speed φ(s) = 2s³ − 3s² + 2s: on the ramp
// the first contributing segment's depth moves by at most 0.0962ℓ (+ the sampling bound),
// and does move.
TEST(PeakSpline, PaperLiteralTangentsDisplaceDepth) {
  // As peak-chord's I4 scene: f = z/63 along +z, u = (f + 0.9)/2, t* = 16.3 in the first
  // segment [10, 18] (Δt = 9, ℓ = 8).
  auto text = [](const std::string& tangents) {
    return R"({"peakcast": 1,
      "volume": {"generator": "ramp", "gradient": [0, 0, 1], "dims": [8, 8, 64]},
      "tf_space": [{"channel": "value", "range": [-0.9, 1.1]}],
      "transfer_function": {"type": "sup-gaussian"},
      "camera": {"projection": "orthographic", "eye": [3.5, 3.5, -10], "target": [3.5, 3.5, 0],
                 "up": [0, 1, 0], "height": 1, "size": [1, 1]},
      "render": {"mode": "peak-spline", "dt": 9, "ds": 0.05, "spline_tangents": ")" + tangents + R"("}})";
  };
  const Film k1 = renderOrDie(sceneFromJson(text("catmull-rom")));
  const Film k2 = renderOrDie(sceneFromJson(text("paper-literal")));
  const double ell = 8.0, n = std::ceil(1024.0 * (ell / 63.0 / 2.0) / 0.05);
  EXPECT_LE(std::abs(k1.depth[0] - 16.3), ell / (2.0 * n) + 1e-9);
  // s* = 6.3/8: φ(s) = s* at s ≈ 0.871, t = 10 + 8s ≈ 16.97 (0.67 behind k1).
  EXPECT_GT(std::abs(k2.depth[0] - k1.depth[0]), 0.3);
  EXPECT_LE(std::abs(k2.depth[0] - k1.depth[0]), 0.0962 * ell + ell / n);
  EXPECT_NEAR(k2.rgba[3], k1.rgba[3], 1e-4);  // the same peak value, sampled elsewhere
}

// On curved data (Marschner–Lobb) the stencil matters: spline ≠ chord; polygon-length takes
// at least as many samples as the chord length.
TEST(PeakSpline, CurvedFieldDiffersFromChord) {
  const Json patch{{"render", {{"mode", "peak-spline"}, {"dt", 2.0}}}};
  Scene spline = test::smallDemo(24, 24, patch);
  Scene chord = spline;
  chord.render.mode = Mode::kPeakChord;
  EXPECT_GT(compareRgba(renderOrDie(spline), renderOrDie(chord)).maxAbs, 1e-3);
  RenderStats a, b;
  renderOrDie(spline, &a);
  spline.render.splineLength = SplineLength::kPolygon;
  renderOrDie(spline, &b);
  EXPECT_GE(b.samples, a.samples);
}

// I10 and I8 for peak-spline.
TEST(PeakSpline, EmptyTfAndDeterminism) {
  Scene e = sceneFromJson(obliqueRamp(0.7, 2.0, R"(, "background": [0.2, 0.3, 0.4])"),
                          Json{{"transfer_function", {{"height", 0}}}});
  const Film f = renderOrDie(e);
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    EXPECT_EQ(f.rgba[4 * i + 0], 0.2);
    EXPECT_EQ(f.rgba[4 * i + 3], 0.0);
  }
  Scene base = test::smallDemo(40, 33, Json{{"render", {{"mode", "peak-spline"}, {"dt", 0.8}}}});
  base.render.threads = 1;
  base.render.tileSize = 1;
  const Film ref = renderOrDie(base);
  for (int threads : {2, 0}) {
    for (int tile : {16, 64}) {
      Scene s = base;
      s.render.threads = threads;
      s.render.tileSize = tile;
      const Film g = renderOrDie(s);
      EXPECT_EQ(g.rgba, ref.rgba);
      EXPECT_EQ(g.depth, ref.depth);
    }
  }
}

}  // namespace
}  // namespace peakcast

namespace peakcast {
namespace {

// §14.5: float lanes against the double reference, by the fraction of pixels differing by
// more than 10⁻³ (a near-tie may flip j̄), for both peak modes.
TEST(PeakSpline, FloatLanesMatchDoubleMostly) {
  for (const char* mode : {"peak-chord", "peak-spline"}) {
    // The double lane on the same raster (`evaluation: texture`): the lanes differ by rounding.
    Scene d = test::smallDemo(32, 32, io::Json{{"render", {{"mode", mode}, {"dt", 0.8}}},
                                               {"transfer_function", {{"evaluation", "texture"}}}});
    Scene f = d;
    f.render.precision = Precision::kFloat;
    const Film a = test::renderOrDie(d), b = test::renderOrDie(f);
    std::size_t off = 0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i)
      for (int c = 0; c < 4; ++c)
        if (std::abs(a.rgba[4 * i + c] - b.rgba[4 * i + c]) > 1e-3) {
          ++off;
          break;
        }
    EXPECT_LE(double(off), 0.05 * double(a.pixelCount())) << mode;
  }
}

}  // namespace
}  // namespace peakcast
