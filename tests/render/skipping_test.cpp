// Exact skipping (docs/algorithms.md §14.4): macrocell ranges contain every value either lane
// reconstructs, TF bounds are never below the true maximum, and images are bit-identical with
// empty-space and monotonic-segment skipping on and off (I7) — on every conformance scene in
// both lanes, and on scenes built to be mostly empty, where most segments are skipped.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <glm/common.hpp>

#include "eval/conformance/conformance.h"
#include "io/scene_io.h"
#include "peakcast/probe.h"
#include "peakcast/renderer.h"
#include "render/skipping.h"
#include "render/render_helpers.h"
#include "test_util.h"
#include "tf/tf_bound.h"
#include "tf/tf_eval.h"
#include "volume/macrocells.h"
#include "volume/sampler.h"

namespace peakcast {
namespace {

using io::Json;

Json skipping(bool empty, bool monotonic, int macrocell = 8) {
  return Json{{"render", {{"skipping", {{"empty", empty}, {"monotonic", monotonic}, {"macrocell", macrocell}}}}}};
}

using test::merged;
using test::Rendered;
using test::renderWith;

int bitDifferences(const Film& a, const Film& b) { return test::filmBitDifferences(a, b); }

// I7 on every conformance scene, both lanes: skipping on (both kinds, macrocells of 4 so that
// the small volumes have many) against off, bit for bit. Skipping must also actually happen:
// empty space in 7 scenes and monotonic segments in the two 1-D peak scenes when this was
// written (an M-D chord's bounding box is much larger than the chord, so its bound rarely
// drops to a(f0)).
TEST(Skipping, ConformanceScenesBitIdenticalOnAndOff) {
  Expected<eval::ConformanceSuite> suite = eval::loadConformanceSuite(std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance");
  ASSERT_TRUE(suite) << suite.status().message();
  int scenesWithEmpty = 0, scenesWithMonotonic = 0;
  for (const eval::ConformanceScene& c : suite->scenes) {
    for (const char* precision : {"double", "float"}) {
      if (test::kUnderAsan && std::string(precision) == "float") continue;  // ASan: the double lane (same code)
      const Json lane{{"render", {{"precision", precision}}}};
      const Rendered off = renderWith(c.sceneFile, merged(lane, skipping(false, false)));
      const Rendered on = renderWith(c.sceneFile, merged(lane, skipping(true, true, 4)));
      EXPECT_EQ(bitDifferences(off.film, on.film), 0) << c.name << " (" << precision << ")";
      EXPECT_EQ(off.stats.segments, on.stats.segments) << c.name;
      EXPECT_EQ(off.stats.segmentsSkippedEmpty + off.stats.segmentsSkippedMonotonic, 0u) << c.name;
      EXPECT_LE(on.stats.samples, off.stats.samples) << c.name << ": skipping never adds a TF sample";
      if (std::string(precision) == "double") {
        scenesWithEmpty += on.stats.segmentsSkippedEmpty > 0 ? 1 : 0;
        scenesWithMonotonic += on.stats.segmentsSkippedMonotonic > 0 ? 1 : 0;
      }
    }
  }
  EXPECT_GE(scenesWithEmpty, 5) << "empty-space skipping fired on too few conformance scenes";
  EXPECT_GE(scenesWithMonotonic, 2) << "monotonic skipping fired on too few conformance scenes";
}

// A sphere-shell volume (grid) under a TF that is zero outside [0.2, 0.32]: most of the box is
// empty.
std::string shellScene(const test::TempDir& dir, const std::string& mode, const std::string& tf) {
  const std::string path = dir.file("shell_" + mode + ".json");
  test::writeText(path, R"({
    "peakcast": 1,
    "volume": {"generator": "sphere", "dims": [48, 40, 36], "sampled": true},
    "tf_space": [{"channel": "value"}],
    "transfer_function": )" + tf + R"(,
    "camera": {"eye": [90, 70, -60], "target": [23.5, 19.5, 17.5], "up": [0, 1, 0], "fov_deg": 30, "size": [48, 40]},
    "render": {"mode": ")" + mode + R"(", "dt": 0.5, "ds": 1.0}
  })");
  return path;
}

const char* kShellTf =
    R"({"type": "piecewise-linear", "alpha": "opacity", "resolution": 64, "points": [[0.0, 0.0, [1, 1, 1]], [0.2, 0.0, [1, 0.5, 0.2]], [0.26, 0.8, [1, 0.5, 0.2]], [0.32, 0.0, [1, 1, 1]], [1.0, 0.0, [1, 1, 1]]]})";

// Mostly empty scenes: a large share of segments is skipped (about half: the rest lie in the
// shell or in macrocells whose apron reaches it), images stay bit-identical for
// every macrocell size, and the stats count what was skipped.
TEST(Skipping, MostlyEmptySceneSkipsMostSegmentsForEveryMacrocellSize) {
  test::TempDir dir;
  for (const std::string mode : {"postclass", "peak-chord", "peak-spline", "peak-dda", "peak-wu", "preint", "chord-integrate"}) {
    const std::string file = shellScene(dir, mode, kShellTf);
    const Rendered off = renderWith(file, skipping(false, false));
    for (int size : {1, 3, 8, 16}) {
      const Rendered on = renderWith(file, skipping(true, true, size));
      EXPECT_EQ(bitDifferences(off.film, on.film), 0) << mode << " macrocell " << size;
      const double share = double(on.stats.segmentsSkippedEmpty) / double(std::max<std::uint64_t>(1, on.stats.segments));
      // peak-spline's box widens by κr/3 with the run's union width r, so its runs are short.
      if (size == 8) {
        EXPECT_GT(share, mode == "peak-spline" ? 0.08 : 0.4) << mode << ": empty share " << share;
      }
    }
  }
}

// A probe skips as the render does and marks what it skipped: its pixel and TF samples are
// the render's, skipped segments classify nothing and have α = 0, and the marks agree with
// the stats' kinds.
TEST(Skipping, ProbeMarksSkippedSegmentsAndMatchesThePixel) {
  test::TempDir dir;
  const std::string file = shellScene(dir, "peak-chord", kShellTf);
  Expected<io::LoadedScene> l = io::loadScene(file);
  ASSERT_TRUE(l) << l.status().message();
  Expected<Film> film = render(l->scene);
  ASSERT_TRUE(film) << film.status().message();
  int empty = 0, monotonic = 0;
  for (const std::array<int, 2> px : {std::array<int, 2>{24, 20}, std::array<int, 2>{20, 14}, std::array<int, 2>{30, 25}}) {
    Expected<ProbeResult> p = probePixel(l->scene, px[0], px[1]);
    ASSERT_TRUE(p) << p.status().message();
    std::uint64_t samples = 0;
    for (const ProbeSegment& s : p->segments) {
      samples += s.tfSamples;
      if (s.skipped == "empty") {
        ++empty;
        EXPECT_EQ(s.tfSamples, 0u);
        EXPECT_EQ(s.alpha, 0.0);
      } else if (s.skipped == "monotonic") {
        ++monotonic;
        EXPECT_LE(s.tfSamples, 1u);  // the first sample only (none when the bound is 0)
      } else {
        EXPECT_EQ(s.skipped, "");
      }
    }
    const std::size_t i = std::size_t(px[1]) * film->width + px[0];
    EXPECT_EQ(samples, film->samples[i]);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(p->rgba[std::size_t(c)], film->rgba[4 * i + c]);
  }
  EXPECT_GT(empty, 0);
  EXPECT_GT(monotonic, 0);
}

// Under §1.2's half-texel box rays also cross the half-voxel shell outside the node hull,
// where reconstruction clamps to the faces: the boundary macrocells cover it, and images stay
// bit-identical, in both lanes and for peak-spline's stencil too.
TEST(Skipping, HalfTexelBoxBitIdenticalOnAndOff) {
  test::TempDir dir;
  for (const std::string mode : {"postclass", "peak-chord", "peak-spline", "peak-wu"})
    for (const char* precision : {"double", "float"}) {
      const std::string file = shellScene(dir, mode, kShellTf);
      const Json box{{"render", {{"volume_box", "opengl-half-texel"}, {"precision", precision}}}};
      const Rendered off = renderWith(file, merged(box, skipping(false, false)));
      const Rendered on = renderWith(file, merged(box, skipping(true, true, 4)));
      EXPECT_EQ(bitDifferences(off.film, on.film), 0) << mode << " " << precision;
      EXPECT_GT(on.stats.segmentsSkippedEmpty, 0u) << mode;
    }
}

// Thread count and tile size do not change a skipped image either (I8 with I7).
TEST(Skipping, DeterministicAcrossThreadsAndTiles) {
  test::TempDir dir;
  const std::string file = shellScene(dir, "peak-chord", kShellTf);
  const Rendered a = renderWith(file, merged(skipping(true, true), Json{{"render", {{"threads", 1}, {"tile", 7}}}}));
  const Rendered b = renderWith(file, merged(skipping(true, true), Json{{"render", {{"threads", 2}, {"tile", 32}}}}));
  EXPECT_EQ(bitDifferences(a.film, b.film), 0);
  EXPECT_EQ(a.stats.segmentsSkippedEmpty, b.stats.segmentsSkippedEmpty);
  EXPECT_EQ(a.stats.segmentsSkippedMonotonic, b.stats.segmentsSkippedMonotonic);
}

// The max-mipmap never undercuts the brute-force maximum of a texel box, and a box of one
// texel returns that texel exactly.
TEST(Skipping, TextureMipBoundsEveryBox) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> val(0.0f, 1.0f);
  for (int dims = 1; dims <= 3; ++dims) {
    TextureTf tf;
    tf.dims = dims;
    tf.res = {dims == 1 ? 37 : 13, dims >= 2 ? 9 : 1, dims == 3 ? 6 : 1};
    const int n = tf.res[0] * tf.res[1] * tf.res[2];
    tf.texels.resize(std::size_t(4 * n));
    for (int i = 0; i < n; ++i) tf.texels[std::size_t(4 * i + 3)] = (i % 5 == 0) ? 0.0f : val(rng);
    const TfBound::Mip mip(tf);
    for (int trial = 0; trial < 400; ++trial) {
      int a[3] = {0, 0, 0}, b[3] = {0, 0, 0};
      for (int m = 0; m < dims; ++m) {
        std::uniform_int_distribution<int> pick(0, tf.res[m] - 1);
        a[m] = pick(rng);
        b[m] = trial % 4 == 0 ? a[m] : pick(rng);
        if (a[m] > b[m]) std::swap(a[m], b[m]);
      }
      float brute = 0.0f;
      for (int z = a[2]; z <= b[2]; ++z)
        for (int y = a[1]; y <= b[1]; ++y)
          for (int x = a[0]; x <= b[0]; ++x)
            brute = std::max(brute, tf.texels[std::size_t(4 * ((z * tf.res[1] + y) * tf.res[0] + x) + 3)]);
      const float q = mip.maxOver(a, b);
      EXPECT_GE(q, brute);
      if (trial % 4 == 0 || dims == 1) EXPECT_EQ(q, brute) << "a single texel, and every 1-D box, is exact";
    }
  }
}

// Every analytic TF: the bound over a box is ≥ a dense sampling's maximum of a = 1 − e^{−κ}
// as both lanes compute it, and not absurdly loose at the box containing a lobe's peak.
TEST(Skipping, AnalyticBoundsNeverUndercutSampledOpacity) {
  LobesTf lobes;
  lobes.dims = 2;
  lobes.lobes = {GaussianLobe{{0.3, 0.6}, {0.05, 0.1}, 2.0, glm::dvec3(1.0)},
                 GaussianLobe{{0.8, 0.2}, {0.02, 0.04}, 0.7, glm::dvec3(1.0)}};
  SupGaussianTf sup;
  sup.dims = 2;
  sup.centres = {0.4, 0.7};
  sup.colors = {glm::dvec3(1.0), glm::dvec3(1.0)};
  BoxTf boxes;
  boxes.dims = 2;
  boxes.boxes = {TfBox{{0.1, 0.1}, {0.3, 0.5}, 0.4, glm::dvec3(1.0)}, TfBox{{0.6, 0.0}, {0.7, 1.0}, 2.5, glm::dvec3(1.0)}};
  std::vector<TransferFunction> tfs = {lobes, sup, boxes};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (const TransferFunction& tf : tfs) {
    const TfBound bound(tf);
    for (int trial = 0; trial < 200; ++trial) {
      double lo[2], hi[2];
      for (int m = 0; m < 2; ++m) {
        const double a = u01(rng), w = 0.2 * u01(rng);
        lo[m] = std::max(0.0, a - w);
        hi[m] = std::min(1.0, a + w);
      }
      const double B = bound.maxOpacity(lo, hi, TfFootprint::kFilter);
      double sampled = 0.0;
      for (int i = 0; i <= 24; ++i)
        for (int j = 0; j <= 24; ++j) {
          const double u[2] = {lo[0] + (hi[0] - lo[0]) * i / 24.0, lo[1] + (hi[1] - lo[1]) * j / 24.0};
          const float uf[2] = {float(u[0]), float(u[1])};
          std::visit(
              [&](const auto& t) {
                sampled = std::max(sampled, -std::expm1(-evalTf<double>(t, u).kappa));
                sampled = std::max(sampled, double(-std::expm1(-evalTf<float>(t, uf).kappa)));
              },
              tf);
        }
      EXPECT_GE(B, sampled) << "trial " << trial;
      EXPECT_LE(B, 1.0);
    }
  }
  // At a lobe's mean the bound is the lobe's own opacity (to the margin).
  const TfBound lb(tfs[0]);
  const double lo[2] = {0.29, 0.59}, hi[2] = {0.31, 0.61};
  EXPECT_NEAR(lb.maxOpacity(lo, hi, TfFootprint::kFilter), -std::expm1(-2.0), 1e-4);
  // Far from every box the box TF is exactly zero; the empty case skipping relies on.
  const TfBound bb(tfs[2]);
  const double flo[2] = {0.4, 0.2}, fhi[2] = {0.5, 0.9};
  EXPECT_EQ(bb.maxOpacity(flo, fhi, TfFootprint::kFilter), 0.0);
}

// Macrocell ranges contain every normalised value either lane reconstructs anywhere in the
// macrocell — plain and gradient-magnitude axes, sampled at random points and on faces.
TEST(Skipping, MacrocellRangesContainReconstructedValues) {
  test::TempDir dir;
  const std::string path = dir.file("g.json");
  test::writeText(path, R"({
    "peakcast": 1,
    "volume": {"generator": "marschner-lobb", "dims": [29, 23, 19], "sampled": true},
    "tf_space": [{"channel": "value"}, {"gradient_magnitude_of": "value"}],
    "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.5, 0.5], "sigma": [0.1, 0.1], "color": [1, 1, 1]}]},
    "camera": {"eye": [60, 50, -40], "target": [14, 11, 9], "up": [0, 1, 0], "fov_deg": 30, "size": [8, 8]}
  })");
  Expected<io::LoadedScene> l = io::loadScene(path);
  ASSERT_TRUE(l) << l.status().message();
  const Scene& scene = l->scene;
  const Volume& v = *scene.volume;
  for (int size : {1, 4, 8}) {
    const MacrocellGrid cells(v, scene.tfSpace, size);
    ASSERT_TRUE(cells.informative());
    const TfSpaceSampler sampler(v, scene.tfSpace);
    std::mt19937 rng(size);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    int checked = 0;
    for (int trial = 0; trial < 3000; ++trial) {
      glm::dvec3 idx;
      for (int a = 0; a < 3; ++a) {
        idx[a] = u01(rng) * (v.dims[a] - 1);
        if (trial % 7 == a) idx[a] = std::round(idx[a] / size) * size;  // on a macrocell face
        idx[a] = std::min(idx[a], double(v.dims[a] - 1));
      }
      const glm::dvec3 p = v.origin + idx * v.spacing;
      const glm::ivec3 c = glm::min(glm::ivec3(glm::floor(idx / double(size))), cells.count() - 1);
      const std::int64_t ci = cells.index(c.x, c.y, c.z);
      double ud[kMaxTfDims];
      float uf[kMaxTfDims];
      sampler.eval(Vec3<double>::from(p), ud);
      sampler.eval(Vec3<float>::from(p), uf);
      for (int m = 0; m < 2; ++m) {
        EXPECT_GE(ud[m], cells.lo(ci)[m]) << "axis " << m;
        EXPECT_LE(ud[m], cells.hi(ci)[m]) << "axis " << m;
        EXPECT_GE(double(uf[m]), cells.lo(ci)[m]) << "axis " << m;
        EXPECT_LE(double(uf[m]), cells.hi(ci)[m]) << "axis " << m;
      }
      ++checked;
    }
    EXPECT_EQ(checked, 3000);
  }
}

}  // namespace
}  // namespace peakcast
