// `peak1d` (docs/algorithms.md §6): I11, I4, I20, I23, C5 and bad input.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "peakcast/metrics.h"
#include "render/scene_builders.h"
#include "test_util.h"
#include "tf/peak_table.h"
#include "volume/sampler.h"

namespace peakcast {
namespace {

using io::Json;
using test::renderOrDie;
using test::sceneFromJson;

using test::num;

// A ramp along +z (u = z/63 on [0, 63]) seen by a w×w orthographic camera from z = −10 (or
// from z = 73 looking down when `down`); transparent TF unless `tf` is given.
std::string zRamp(const std::string& render, bool down = false, int w = 3,
                  const std::string& tf = R"({"type": "piecewise-linear", "resolution": 64, "points": [[0.0, 0.0, [1, 1, 1]]]})") {
  return R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [0, 0, 1], "dims": [8, 8, 64]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": )" + tf + R"(,
    "camera": {"projection": "orthographic", "eye": [3.5, 3.5, )" + (down ? "73" : "-10") +
         R"(], "target": [3.5, 3.5, )" + (down ? "0" : "63") + R"(], "up": [0, 1, 0], "height": 1, "size": [)" +
         std::to_string(w) + ", " + std::to_string(w) + R"(]},
    "render": )" + render + "}";
}

// I11: no segment contains a peak (u ∈ [0.25, 0.5], the TF's only peak at 0.8) → postclass
// `back` bit for bit, colour, alpha and depth, shaded.
TEST(Peak1d, I11NoPeakEqualsPostclassBack) {
  const std::string text = R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [1, 2, 0.5], "dims": [24, 20, 16]},
    "tf_space": [{"channel": "value", "range": [-1, 3]}],
    "transfer_function": {"type": "piecewise-linear", "resolution": 256,
      "points": [[0.0, 0.02, [0.2, 0.4, 1]], [0.5, 0.1, [1, 0.5, 0.2]], [0.75, 0.1, [1, 1, 1]], [0.8, 0.9, [1, 0, 0]], [0.85, 0.1, [1, 1, 1]]]},
    "camera": {"eye": [70, 50, 40], "up": [0, 0, 1], "size": [20, 20]},
    "render": {"dt": 0.7, "shading": {"model": "blinn-phong"}}})";
  for (double dt : {0.37, 0.7, 3.0}) {
    const Json patch{{"render", {{"dt", dt}}}};
    const Film post = renderOrDie(sceneFromJson(text, patch));
    const Film peak = renderOrDie(sceneFromJson(text, Json{{"render", {{"dt", dt}, {"mode", "peak1d"}}}}));
    ASSERT_EQ(post.rgba.size(), peak.rgba.size());
    double alpha = 0.0;
    for (std::size_t i = 0; i < post.rgba.size(); ++i) {
      ASSERT_EQ(post.rgba[i], peak.rgba[i]) << "dt " << dt << " at " << i;
      if (i % 4 == 3) alpha += post.rgba[i];
    }
    for (std::size_t i = 0; i < post.pixelCount(); ++i) ASSERT_EQ(post.depth[i], peak.depth[i]);
    EXPECT_GT(alpha, 1.0);
  }
  // Sanity: widen the range so that u crosses the peak at 0.8; the images now differ.
  const Json wide{{"tf_space", Json::array({Json{{"channel", "value"}, {"range", {0, 1}}}})}};
  Json widePeak = wide;
  widePeak["render"] = Json{{"mode", "peak1d"}};
  EXPECT_GT(compareRgba(renderOrDie(sceneFromJson(text, wide)), renderOrDie(sceneFromJson(text, widePeak))).maxAbs, 1e-3);
}

// I4: affine ramp, a Dirac (and a TF tent) at v: the depth AOV is t* = 10 + 63 v exactly up to
// the solver tolerance, for every Δt, ascending and descending.
TEST(Peak1d, I4DepthOnAffineField) {
  double worst = 0.0;
  for (bool down : {false, true})
    for (double v : {0.3, 0.5, 0.71}) {
      const double tStar = down ? 10.0 + 63.0 * (1.0 - v) : 10.0 + 63.0 * v;
      for (double dt : {0.13, 0.5, 1.0, 2.7, 100.0}) {
        for (const char* solver : {"reference", "gpu"}) {
          const std::string r = R"({"mode": "peak1d", "dt": )" + num(dt) + R"(, "peak1d": {"solver": ")" + solver +
                                R"(", "diracs": [[)" + num(v) + R"(, 0.5, [1, 0.5, 0.25]]]}})";
          const Film f = renderOrDie(sceneFromJson(zRamp(r, down)));
          for (std::size_t i = 0; i < f.pixelCount(); ++i) {
            worst = std::max(worst, std::abs(f.depth[i] - tStar));
            EXPECT_NEAR(f.depth[i], tStar, 1e-9) << "v " << v << " dt " << dt << " " << solver;
            EXPECT_NEAR(f.rgba[4 * i + 3], 0.5, 1e-15);
            EXPECT_NEAR(f.rgba[4 * i + 1], 0.25, 1e-15);
          }
        }
      }
    }
  // A piecewise-linear tent at 0.5 (C7 peak at the centre of its top run) over a transparent TF.
  const std::string tent = R"({"type": "piecewise-linear", "resolution": 1024, "points": [[0.0, 0.0, [1, 1, 1]], [0.4, 0.0, [1, 1, 1]], [0.45, 0.6, [1, 1, 1]], [0.55, 0.6, [1, 1, 1]], [0.6, 0.0, [1, 1, 1]]]})";
  const Film f = renderOrDie(sceneFromJson(zRamp(R"({"mode": "peak1d", "dt": 100})", false, 3, tent)));
  for (std::size_t i = 0; i < f.pixelCount(); ++i) {
    EXPECT_NEAR(f.depth[i], 10.0 + 63.0 * 0.5, 1e-9);
    EXPECT_NEAR(f.rgba[4 * i + 3], 0.6, 1e-6);  // constant opacity a(v) (texture lookup)
  }
  std::printf("[peak1d I4] worst |t_rho - t*| = %.3g\n", worst);
}

// I20: Dirac-only TF, a field crossing v once along every ray: the image does not depend on Δt.
TEST(Peak1d, I20DiracImageIndependentOfDt) {
  const std::string base = R"({"peakcast": 1,
    "volume": {"generator": "ramp", "gradient": [1, 2, 0.5], "dims": [24, 20, 16]},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "piecewise-linear", "resolution": 16, "points": [[0.0, 0.0, [1, 1, 1]]]},
    "camera": {"eye": [70, 50, 40], "up": [0, 0, 1], "size": [24, 24]},
    "render": {"mode": "peak1d", "shading": {"model": "blinn-phong"},
               "peak1d": {"diracs": [[0.42, 0.7, [0.9, 0.6, 0.3]]]}}})";
  const Film ref = renderOrDie(sceneFromJson(base, Json{{"render", {{"dt", 0.05}}}}));
  double hit = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < ref.pixelCount(); ++i) hit += ref.rgba[4 * i + 3] > 0.0;
  EXPECT_GT(hit, 50.0);
  for (double dt : {0.21, 1.0, 3.3, 1000.0}) {
    const Film f = renderOrDie(sceneFromJson(base, Json{{"render", {{"dt", dt}}}}));
    const ImageDiff d = compareRgba(ref, f);
    worst = std::max(worst, d.maxAbs);
    EXPECT_LE(d.maxAbs, 1e-9) << "dt " << dt;
  }
  std::printf("[peak1d I20] %g hit pixels, worst max |diff| over dt = %.3g\n", hit, worst);
}

// I23: table detection ⊆ exact detection on random segments; equal when P_max covers the
// peaks of the union range.
TEST(Peak1d, I23TableSubsetOfExact) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::uint64_t checked = 0, equalCases = 0, strict = 0;
  for (int W : {1, 4, 16, 256})
    for (int P = 1; P <= 4; ++P) {
      Peak1dOptions o;
      o.maxPeaks = P;
      o.detection = PeakDetection::kTable;
      o.tableResolution = W;
      o.tfPeaks = false;
      for (int k = 0; k < 9; ++k) o.diracs.push_back({U(rng), 0.5, glm::dvec3(1.0)});
      o.diracs.push_back({0.5, 0.5, glm::dvec3(1.0)});
      o.diracs.push_back({1.0, 0.5, glm::dvec3(1.0)});
      o.diracs.push_back({0.0, 0.5, glm::dvec3(1.0)});
      o.diracs.push_back({0.25, 0.5, glm::dvec3(1.0)});  // on a bin edge for W = 4, 16, 256
      const Expected<PeakTable> t = buildPeakTable(TransferFunction(TextureTf{}), o, "test");
      ASSERT_TRUE(t) << t.status().message();
      std::vector<double> pool;  // endpoint values: random, peaks, bin edges
      for (const Peak& p : t->peaks) pool.push_back(p.value);
      for (int b = 0; b <= W; ++b) pool.push_back(double(b) / W);
      for (int trial = 0; trial < 4000; ++trial) {
        const double sf = trial % 3 == 0 ? pool[rng() % pool.size()] : U(rng);
        const double sb = trial % 5 == 0 ? pool[rng() % pool.size()] : U(rng);
        const bool last = trial % 2 == 0;
        int ex[4], tb[4];
        const int ne = detectPeaksExact(*t, sf, sb, last, ex);
        const int nt = detectPeaksTable(*t, sf, sb, last, tb);
        // Exact detection is the brute-force rule: every peak on the segment, first P_max in order.
        std::vector<int> brute;
        for (int i = 0; i < int(t->peaks.size()); ++i)
          if (peakOnSegment(t->peaks[i].value, sf, sb, last)) brute.push_back(i);
        if (sf > sb) std::reverse(brute.begin(), brute.end());
        ASSERT_EQ(ne, std::min<int>(P, int(brute.size())));
        for (int k = 0; k < ne; ++k) ASSERT_EQ(t->peaks[ex[k]].value, t->peaks[brute[k]].value);
        // ⊆ (by value, multiset) and ray order.
        std::vector<double> all;
        for (int i : brute) all.push_back(t->peaks[i].value);
        for (int k = 0; k < nt; ++k) {
          ASSERT_TRUE(std::find(all.begin(), all.end(), t->peaks[tb[k]].value) != all.end());
          if (k > 0) {
            ASSERT_TRUE(sf < sb ? t->peaks[tb[k]].value >= t->peaks[tb[k - 1]].value
                                : t->peaks[tb[k]].value <= t->peaks[tb[k - 1]].value);
          }
        }
        ASSERT_LE(nt, ne);
        // Peaks in the union range of the bins.
        const int i = peakBin(sf, W), j = peakBin(sb, W);
        const double lo = double(std::min(i, j)) / W, hi = double(std::max(i, j) + 1) / W;
        int inUnion = 0;
        for (const Peak& p : t->peaks) inUnion += p.value >= lo && (p.value < hi || (std::max(i, j) == W - 1));
        if (inUnion <= P) {
          ++equalCases;
          ASSERT_EQ(nt, ne) << "sf " << sf << " sb " << sb << " W " << W << " P " << P;
          for (int k = 0; k < nt; ++k) ASSERT_EQ(t->peaks[tb[k]].value, t->peaks[ex[k]].value);
        }
        strict += nt < ne;
        ++checked;
      }
    }
  std::printf("[peak1d I23] %llu segments, %llu with P_max covering the union (equal), %llu strict subsets\n",
              (unsigned long long)checked, (unsigned long long)equalCases, (unsigned long long)strict);
}

// C5: a crossing exactly at a breakpoint is composited once (α = a, not 1 − (1 − a)²), in both
// directions, at t_in and at t_out; the same with table detection.
TEST(Peak1d, C5CrossingAtBreakpointCountedOnce) {
  for (bool down : {false, true}) {
    const Scene probe = sceneFromJson(zRamp(R"({"mode": "peak1d"})", down, 1));
    const TfSpaceSampler sampler(*probe.volume, probe.tfSpace);
    const double eyeZ = down ? 73.0 : -10.0, dz = down ? -1.0 : 1.0;
    // t = 31 is a lattice point for Δt = 1 and 0.5; t = 10 is t_in, t = 73 is t_out.
    for (double t : {31.0, 10.0, 73.0}) {
      double u = 0.0;
      sampler.eval(Vec3<double>(3.5, 3.5, eyeZ + dz * t), &u);
      for (double dt : {1.0, 0.5})
        for (const char* det : {"exact", "table"}) {
          const std::string r = R"({"mode": "peak1d", "dt": )" + num(dt) + R"(, "peak1d": {"detection": ")" + det +
                                R"(", "diracs": [[)" + num(u) + R"(, 0.5, [1, 1, 1]]]}})";
          const Film f = renderOrDie(sceneFromJson(zRamp(r, down, 1)));
          EXPECT_EQ(f.rgba[3], 0.5) << "t " << t << " down " << down << " dt " << dt << " " << det;
          EXPECT_EQ(f.depth[0], t) << "t " << t << " down " << down << " dt " << dt << " " << det;
        }
    }
  }
}

// P_max and peak_replaces_regular: two Diracs in one long segment, regular extinction around.
TEST(Peak1d, MaxPeaksAndReplacesRegular) {
  const std::string tf = R"({"type": "piecewise-linear", "resolution": 16, "points": [[0.0, 0.1, [0, 0, 1]]]})";
  auto render = [&](int P, bool replaces) {
    const std::string r = R"({"mode": "peak1d", "dt": 1000, "peak1d": {"max_peaks": )" + std::to_string(P) +
                          R"(, "peak_replaces_regular": )" + (replaces ? "true" : "false") +
                          R"(, "diracs": [[0.3, 0.5, [1, 0, 0]], [0.6, 0.5, [0, 1, 0]]]}})";
    return renderOrDie(sceneFromJson(zRamp(r, false, 1, tf)));
  };
  const double ar = 1.0 - std::pow(1.0 - 0.1, 63.0);  // one regular sample over ℓ = 63 (C7, exact)
  const Film one = render(1, false), two = render(2, false), rep = render(2, true);
  EXPECT_NEAR(one.rgba[3], 1.0 - 0.5 * (1.0 - ar), 1e-14);
  EXPECT_NEAR(two.rgba[3], 1.0 - 0.25 * (1.0 - ar), 1e-14);
  EXPECT_NEAR(two.rgba[0], 0.5, 1e-14);
  EXPECT_NEAR(two.rgba[1], 0.25, 1e-14);
  EXPECT_NEAR(two.rgba[2], 0.25 * ar, 1e-14);
  EXPECT_NEAR(rep.rgba[3], 0.75, 1e-14);
  EXPECT_EQ(rep.rgba[2], 0.0);
  EXPECT_NEAR(two.depth[0], 10.0 + 63.0 * 0.3, 1e-9);
}

// §6.2, §6.4: a zero-opacity Dirac keeps its slot among the first P_max peaks of a segment and
// composites as a no-op. With P_max = 1 a zero Dirac at 0.3 ahead of a visible one at 0.6 (one
// segment over the ramp) takes the slot: only the regular sample is composited; with
// peak_replaces_regular the segment has a peak (the zero one), so it drops its regular sample.
TEST(Peak1d, ZeroOpacityPeaksKeepTheirSlot) {
  const std::string tf = R"({"type": "piecewise-linear", "resolution": 16, "points": [[0.0, 0.1, [0, 0, 1]]]})";
  auto render = [&](int P, bool replaces) {
    const std::string r = R"({"mode": "peak1d", "dt": 1000, "peak1d": {"max_peaks": )" + std::to_string(P) +
                          R"(, "peak_replaces_regular": )" + (replaces ? "true" : "false") +
                          R"(, "diracs": [[0.3, 0.0, [1, 0, 0]], [0.6, 0.5, [0, 1, 0]]]}})";
    return renderOrDie(sceneFromJson(zRamp(r, false, 1, tf)));
  };
  const double ar = 1.0 - std::pow(1.0 - 0.1, 63.0);  // the regular sample over ℓ = 63 (C7, exact)
  const Film one = render(1, false), two = render(2, false), rep = render(1, true);
  EXPECT_NEAR(one.rgba[3], ar, 1e-14);  // the zero Dirac took the one slot
  EXPECT_EQ(one.rgba[1], 0.0);
  EXPECT_NEAR(two.rgba[3], 1.0 - 0.5 * (1.0 - ar), 1e-14);  // both slots: the visible one composites
  EXPECT_NEAR(two.rgba[1], 0.5, 1e-14);
  EXPECT_EQ(rep.rgba[3], 0.0);  // a peak segment without its regular sample, and the peak is zero
  Peak1dOptions o;
  o.tfPeaks = false;
  o.diracs = {{0.3, 0.0, glm::dvec3(1.0)}};
  Expected<PeakTable> built = buildPeakTable(TransferFunction(TextureTf{}), o, "t");
  ASSERT_TRUE(built) << built.status().message();
  ASSERT_EQ(built->peaks.size(), 1u);  // kept, not dropped
  EXPECT_EQ(built->peaks[0].alpha, 0.0);
}

// Float lanes: same depths and opacities to float precision, table detection included.
TEST(Peak1d, FloatLanesMatchDouble) {
  for (const char* det : {"exact", "table"}) {
    const std::string r = std::string(R"({"mode": "peak1d", "dt": 0.7, "precision": "float", "peak1d": {"detection": ")") +
                          det + R"(", "diracs": [[0.37, 0.5, [1, 0.5, 0.25]]]}})";
    const Film f = renderOrDie(sceneFromJson(zRamp(r)));
    for (std::size_t i = 0; i < f.pixelCount(); ++i) {
      EXPECT_NEAR(f.depth[i], 10.0 + 63.0 * 0.37, 1e-4) << det;
      EXPECT_NEAR(f.rgba[4 * i + 3], 0.5, 1e-7) << det;
    }
  }
}

// I8: threads and tiles do not change a bit (TF peaks and Diracs, table detection, shaded).
TEST(Peak1d, I8ThreadsAndTilesBitIdentical) {
  const std::string text = R"({"peakcast": 1,
    "volume": {"generator": "marschner-lobb", "dims": [24, 24, 24]},
    "tf_space": [{"channel": "value"}],
    "transfer_function": {"type": "piecewise-linear", "resolution": 256,
      "points": [[0.0, 0.0, [1, 1, 1]], [0.45, 0.0, [1, 1, 1]], [0.5, 0.7, [1, 0.5, 0.2]], [0.55, 0.0, [1, 1, 1]]]},
    "camera": {"eye": [60, 45, 35], "up": [0, 0, 1], "size": [24, 24]},
    "render": {"mode": "peak1d", "dt": 0.8, "shading": {"model": "blinn-phong"},
               "peak1d": {"detection": "table", "max_peaks": 3, "diracs": [[0.7, 0.4, [0.2, 0.6, 1]]]}}})";
  const Film ref = renderOrDie(sceneFromJson(text, Json{{"render", {{"threads", 1}, {"tile", 1}}}}));
  double alpha = 0.0;
  for (std::size_t i = 0; i < ref.pixelCount(); ++i) alpha += ref.rgba[4 * i + 3];
  EXPECT_GT(alpha, 10.0);
  for (int threads : {2, 4})
    for (int tile : {16, 64}) {
      const Film f = renderOrDie(sceneFromJson(text, Json{{"render", {{"threads", threads}, {"tile", tile}}}}));
      ASSERT_EQ(f.rgba, ref.rgba);
      ASSERT_EQ(f.depth, ref.depth);
    }
}

// The C7 / §6.1 peak rules.
TEST(Peak1d, TfPeakRules) {
  Expected<TextureTf> pl = makePiecewiseLinearTexture(
      {{0.0, 0.5, {1, 1, 1}}, {0.2, 0.9, {1, 1, 1}}, {0.3, 0.1, {1, 1, 1}}, {0.4, 0.6, {1, 1, 1}}, {0.5, 0.6, {1, 1, 1}},
       {0.6, 0.2, {1, 1, 1}}, {1.0, 1.0, {1, 1, 1}}},
      64, TfFilter::kLinear, AlphaMeaning::kOpacity, "tf");
  ASSERT_TRUE(pl);
  const auto p = findTfPeaks(TransferFunction(*pl), "tf");
  ASSERT_TRUE(p);
  ASSERT_EQ(p->size(), 2u);  // 0.2 and the run [0.4, 0.5]; the end at 1.0 is not a peak
  EXPECT_DOUBLE_EQ((*p)[0].value, 0.2);
  EXPECT_DOUBLE_EQ((*p)[1].value, 0.45);
  // Texel rule on a texture without control points: run [2, 3] of W = 8 → v = 6/16.
  TextureTf t;
  t.res = {8, 1, 1};
  const float a[8] = {0.1f, 0.2f, 0.7f, 0.7f, 0.3f, 0.3f, 0.5f, 0.5f};
  for (float x : a) t.texels.insert(t.texels.end(), {x, x, x, x});
  const auto q = findTfPeaks(TransferFunction(t), "tf");
  ASSERT_TRUE(q);
  ASSERT_EQ(q->size(), 1u);
  EXPECT_DOUBLE_EQ((*q)[0].value, 6.0 / 16.0);
  BoxTf box;
  EXPECT_EQ(findTfPeaks(TransferFunction(box), "tf").status().code(), ErrorCode::kBadInput);
}

// M = 2 is bad input naming render.mode; so are out-of-range options.
TEST(Peak1d, BadInput) {
  const std::string text = R"({"peakcast": 1,
    "volume": {"dims": [8, 8, 8], "fields": [{"name": "a", "generator": "ramp", "gradient": [1, 0, 0]},
                                             {"name": "b", "generator": "sphere"}]},
    "tf_space": [{"channel": "a"}, {"channel": "b"}],
    "transfer_function": {"type": "sup-gaussian"},
    "camera": {"eye": [20, 20, 20], "size": [2, 2]},
    "render": {"mode": "peak1d"}})";
  auto loaded = io::loadSceneText(text, "test-scene", "", Json());
  if (loaded) {
    auto f = render(loaded.value().scene);
    ASSERT_FALSE(f);
    EXPECT_EQ(f.status().code(), ErrorCode::kBadInput);
    EXPECT_NE(f.status().message().find("render.mode"), std::string::npos) << f.status().message();
  } else {
    ADD_FAILURE() << loaded.status().message();
  }
  auto bad = io::loadSceneText(zRamp(R"({"mode": "peak1d", "peak1d": {"max_peaks": 5}})"), "t", "", Json());
  EXPECT_FALSE(bad);
  auto badD = io::loadSceneText(zRamp(R"({"mode": "peak1d", "peak1d": {"diracs": [[1.5, 0.5, [1, 1, 1]]]}})"), "t", "", Json());
  EXPECT_FALSE(badD);
}

}  // namespace
}  // namespace peakcast
