// Scanline peak modes `peak-dda`, `peak-wu`, `peak-slab` (docs/algorithms.md §10): I6 per segment,
// C10's 1-D equality with the dense chord on the ray's last segment, §14.1 (f0 = f1: one
// texel), I10 (empty TF), I8 (threads/tiles), §12.3 (analytic TFs are rejected).
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "integrators/peak_dda.h"
#include "integrators/peak_slab.h"
#include "integrators/peak_wu.h"
#include "render/scene_builders.h"

namespace peakcast {
namespace {

using io::Json;
using test::renderOrDie;
using test::sceneFromJson;

// A random M-D nearest texture with res[m] texels per axis, opacity meaning, a ∈ [0, 0.9).
TextureTf randomTexture(int M, std::array<int, 3> res, std::mt19937_64& rng) {
  TextureTf tf;
  tf.dims = M;
  tf.res = {1, 1, 1};
  for (int m = 0; m < M; ++m) tf.res[m] = res[m];
  tf.filter = TfFilter::kNearest;
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const std::uint64_t n = std::uint64_t(tf.res[0]) * tf.res[1] * tf.res[2];
  for (std::uint64_t i = 0; i < n; ++i) {
    const float x = float(0.9 * U(rng));
    for (int c = 0; c < 3; ++c) tf.texels.push_back(float(U(rng)) * x);
    tf.texels.push_back(x);
  }
  return tf;
}

// I6 per segment: Bresenham's texel of each step lies in Wu's and the slab's sets, so
// ρ̄_dda ≤ ρ̄_wu and ρ̄_dda ≤ ρ̄_slab, both for the half-open scan (interior segments) and the
// closed one (the ray's last segment); the inequality is strict on some chords.
TEST(PeakScanSegment, I6DdaBelowWuAndSlabOnRandomChords) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int chords = 0, wuStrict = 0, slabStrict = 0, slabAboveWu = 0;
  for (int M : {2, 3}) {
    const TextureTf tf = randomTexture(M, M == 2 ? std::array<int, 3>{32, 24, 1} : std::array<int, 3>{12, 10, 8}, rng);
    for (int k = 0; k < 2000; ++k) {
      double f0[3], f1[3];
      const double len = k % 2 ? 1.0 : 0.2;  // long and short chords
      for (int m = 0; m < M; ++m) {
        f0[m] = U(rng);
        f1[m] = std::clamp(f0[m] + len * (2.0 * U(rng) - 1.0), 0.0, 1.0);
      }
      for (bool closed : {false, true}) {
        const auto d = PeakDda::scan<double>(tf, f0, f1, closed);
        const auto w = PeakWu::scan<double>(tf, f0, f1, closed);
        const auto s = PeakSlab::scan<double>(tf, f0, f1, closed);
        ASSERT_LE(d.best, w.best) << M << " " << k;
        ASSERT_LE(d.best, s.best) << M << " " << k;
        EXPECT_EQ(d.n, w.n);
        EXPECT_EQ(d.n, s.n);
        // The DDA visits exactly one texel per step: N (half-open, N ≥ 1) or N + 1 (closed).
        EXPECT_EQ(d.visited, std::uint64_t(closed ? d.n + 1 : std::max<std::int64_t>(d.n, 1)));
        EXPECT_GE(w.visited, d.visited);
        EXPECT_GE(s.visited, d.visited);
        EXPECT_LE(w.visited, d.visited << (M - 1));  // ≤ 2^{M−1} texels per step
        wuStrict += d.best < w.best;
        slabStrict += d.best < s.best;
        slabAboveWu += s.best > w.best;  // the slab set ⊆ Wu's set: never
        ++chords;
      }
    }
  }
  EXPECT_EQ(chords, 8000);
  EXPECT_GT(wuStrict, 100);
  EXPECT_GT(slabStrict, 100);
  EXPECT_EQ(slabAboveWu, 0);
  RecordProperty("wu_strict", wuStrict);
  RecordProperty("slab_strict", slabStrict);
  RecordProperty("slab_above_wu", slabAboveWu);
  std::printf("I6: %d chords, dda < wu on %d, dda < slab on %d, slab > wu on %d\n", chords, wuStrict, slabStrict,
              slabAboveWu);
}

// I6: for an axis-aligned chord all three visit the same texels: same ρ̄, j̄, texel and visits.
TEST(PeakScanSegment, I6AxisAlignedChordsAgree) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const TextureTf tf = randomTexture(3, {9, 11, 13}, rng);
  int nonTrivial = 0;
  for (int k = 0; k < 600; ++k) {
    double f0[3] = {U(rng), U(rng), U(rng)}, f1[3] = {f0[0], f0[1], f0[2]};
    f1[k % 3] = U(rng);
    for (bool closed : {false, true}) {
      const auto d = PeakDda::scan<double>(tf, f0, f1, closed);
      const auto w = PeakWu::scan<double>(tf, f0, f1, closed);
      const auto s = PeakSlab::scan<double>(tf, f0, f1, closed);
      EXPECT_EQ(d.best, w.best);
      EXPECT_EQ(d.best, s.best);
      EXPECT_EQ(d.jBest, w.jBest);
      EXPECT_EQ(d.jBest, s.jBest);
      EXPECT_EQ(d.visited, w.visited);
      EXPECT_EQ(d.visited, s.visited);
      for (int m = 0; m < 3; ++m) EXPECT_EQ(d.texel[m], s.texel[m]);
      nonTrivial += d.n >= 3;
    }
  }
  EXPECT_GT(nonTrivial, 500);
}

// The DDA closed form reproduces the integer Bresenham line: consecutive texels differ by one
// major step and at most one texel per minor axis, from p0 to p1 (checked on a 1-texel-wide
// "probe" texture: the visited texel is the only one with a = 0.5).
TEST(PeakScanSegment, DdaEndsAtTheBackTexelAndSlabCoversDiagonals) {
  TextureTf tf;
  tf.dims = 2;
  tf.res = {8, 8, 1};
  tf.filter = TfFilter::kNearest;
  tf.texels.assign(4 * 64, 0.0f);
  tf.texels[4 * (7 + 8 * 5) + 3] = 0.5f;  // the texel of f1 = (7.5/8, 5.5/8)
  const double f0[2] = {0.5 / 8, 0.5 / 8}, f1[2] = {7.5 / 8, 5.5 / 8};
  const auto open = PeakDda::scan<double>(tf, f0, f1, false);
  const auto closed = PeakDda::scan<double>(tf, f0, f1, true);
  EXPECT_EQ(open.n, 7);
  EXPECT_EQ(open.best, 0.0);  // C5: the half-open scan stops before p1
  EXPECT_EQ(closed.best, double(0.5f));
  EXPECT_EQ(closed.jBest, 7);
  EXPECT_EQ(closed.texel[0], 7);
  EXPECT_EQ(closed.texel[1], 5);
  // Slab at step j = 3 of Δ = (7, 5): r ∈ [⌊(5·5 + 7)/14⌋, ⌈(5·7 − 7)/14⌉] = [2, 2]; step 2:
  // [⌊(15 + 7)/14⌋, ⌈(25 − 7)/14⌉] = [1, 2] — two texels. Total visits: Σ_j (r_hi − r_lo + 1).
  const auto slab = PeakSlab::scan<double>(tf, f0, f1, true);
  std::uint64_t expect = 0;
  for (int j = 0; j <= 7; ++j) {
    const int lo = j == 0 ? 0 : (5 * (2 * j - 1) + 7) / 14;
    const int hi = std::max(lo, (5 * (2 * j + 1) - 7 + 13) / 14);
    expect += std::uint64_t(hi - lo + 1);
  }
  EXPECT_EQ(slab.visited, expect);
  EXPECT_GT(slab.visited, 8u);
}

// §14.1: f0 = f1 gives N = 0 and exactly one texel, s_ρ̄ = 0, in every variant.
TEST(PeakScanSegment, EqualEndpointsVisitOneTexel) {
  std::mt19937_64 rng(3);
  const TextureTf tf = randomTexture(2, {16, 16, 1}, rng);
  const double f[2] = {0.37, 0.81};
  for (bool closed : {false, true}) {
    for (const auto& p : {PeakDda::scan<double>(tf, f, f, closed), PeakWu::scan<double>(tf, f, f, closed),
                          PeakSlab::scan<double>(tf, f, f, closed)}) {
      EXPECT_EQ(p.n, 0);
      EXPECT_EQ(p.visited, 1u);
      EXPECT_EQ(p.jBest, 0);
      EXPECT_EQ(p.texel[0], 5);
      EXPECT_EQ(p.texel[1], 12);
      EXPECT_EQ(p.best, double(tf.texels[4 * (5 + 16 * 12) + 3]));
    }
  }
}

// f = z/63 (or constant) over 8×8×64 seen along +z from z = −10 by a 3×3 orthographic camera.
Json rampDoc(const Json& tf, double lo, double hi, double dt, const char* mode, double gradZ = 1.0) {
  Json doc = Json::parse(R"({"peakcast": 1,
    "volume": {"generator": "ramp", "dims": [8, 8, 64]},
    "camera": {"projection": "orthographic", "eye": [3.5, 3.5, -10], "target": [3.5, 3.5, 0],
               "up": [0, 1, 0], "height": 1, "size": [3, 3]}})");
  doc["volume"]["gradient"] = {0.0, 0.0, gradZ};
  doc["tf_space"] = Json::array({Json{{"channel", "value"}, {"range", {lo, hi}}}});
  doc["transfer_function"] = tf;
  doc["render"] = Json{{"mode", mode}, {"dt", dt}};
  return doc;
}
Json texture1d(int W, std::mt19937_64& rng, double scale = 0.9) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Json rgba = Json::array();
  for (int i = 0; i < W; ++i) {
    rgba.push_back(U(rng));
    rgba.push_back(U(rng));
    rgba.push_back(U(rng));
    rgba.push_back(scale * U(rng));
  }
  return Json{{"type", "texture"}, {"resolution", {W}}, {"filter", "nearest"}, {"rgba", rgba}};
}

// C10 / I6: in 1D `peak-dda` equals the dense `peak-chord` (nearest texture, Δs = 0.01) on the
// ray's last segment: one segment per ray (Δt beyond the volume), rule `constant`, so the
// pixel is the composited peak itself. On interior segments ρ̄_dda ≤ ρ̄_chord (C10).
TEST(PeakScan1d, DdaEqualsDenseChordOnLastSegment) {
  std::mt19937_64 rng(99);
  int compared = 0;
  for (int trial = 0; trial < 8; ++trial) {
    const Json tf = texture1d(16 + 4 * trial, rng);
    const double lo = -0.5 + 0.1 * trial, hi = lo + 0.6 + 0.15 * trial;
    const Film dda = renderOrDie(sceneFromJson(rampDoc(tf, lo, hi, 1000.0, "peak-dda").dump()));
    Json chordDoc = rampDoc(tf, lo, hi, 1000.0, "peak-chord");
    chordDoc["render"]["ds"] = 0.01;
    const Film chord = renderOrDie(sceneFromJson(chordDoc.dump()));
    EXPECT_EQ(dda.rgba, chord.rgba) << trial;
    for (std::size_t i = 0; i < dda.pixelCount(); ++i) EXPECT_GT(dda.rgba[4 * i + 3], 0.0);
    ++compared;
  }
  EXPECT_EQ(compared, 8);
  // Segment level, half-open (interior segment): ρ̄_dda ≤ dense chord max over s ∈ [0, 1).
  TextureTf t;
  t.dims = 1;
  t.res = {32, 1, 1};
  t.filter = TfFilter::kNearest;
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int i = 0; i < 32; ++i) t.texels.insert(t.texels.end(), {0.5f, 0.5f, 0.5f, float(U(rng))});
  int strict = 0;
  for (int k = 0; k < 500; ++k) {
    const double f0[1] = {U(rng)}, f1[1] = {U(rng)};
    const auto d = PeakDda::scan<double>(t, f0, f1, false);
    double chordMax = -1.0;
    const int n = 4096;
    for (int j = 0; j < n; ++j) {
      const double u = f0[0] + (double(j) / n) * (f1[0] - f0[0]);
      chordMax = std::max(chordMax, -std::expm1(-evalTf<double>(t, &u).kappa));
    }
    EXPECT_LE(d.best, chordMax) << k;
    const auto c = PeakDda::scan<double>(t, f0, f1, true);
    const double back = -std::expm1(-evalTf<double>(t, f1).kappa);
    EXPECT_EQ(c.best, std::max(chordMax, back)) << k;  // closed: the dense chord incl. s = 1
    strict += d.best < chordMax;
  }
  EXPECT_GT(strict, 0);  // the half-open DDA stops before the texel of f1
}

// §14.1 at render level: a constant field (f0 = f1 on every segment) puts the depth at t_in.
TEST(PeakScanRender, ConstantFieldDepthAtFirstSegmentStart) {
  std::mt19937_64 rng(5);
  for (const char* mode : {"peak-dda", "peak-wu", "peak-slab"}) {
    Json doc = rampDoc(texture1d(8, rng), 0.0, 1.0, 3.0, mode, 0.0);
    RenderStats st;
    const Film f = renderOrDie(sceneFromJson(doc.dump()), &st);
    for (std::size_t i = 0; i < f.pixelCount(); ++i) {
      EXPECT_EQ(f.depth[i], 10.0) << mode;
      EXPECT_GT(f.rgba[4 * i + 3], 0.0) << mode;
    }
    // One texel per segment: 22 segments over 63 units (Δt = 3, 21 steps + the partial end).
    EXPECT_EQ(st.samples, st.segments) << mode;
  }
}

// I10: the empty TF gives the background bit-exactly, alpha 0 (shading on).
TEST(PeakScanRender, I10EmptyTfGivesBackground) {
  Json rgba = Json::array();
  for (int i = 0; i < 16; ++i) rgba.insert(rgba.end(), {0.7, 0.2, 0.1, 0.0});
  const Json tf{{"type", "texture"}, {"resolution", {16}}, {"filter", "nearest"}, {"rgba", rgba}};
  for (const char* mode : {"peak-dda", "peak-wu", "peak-slab"}) {
    Json doc = rampDoc(tf, 0.0, 1.0, 0.7, mode);
    doc["render"]["background"] = {0.2, 0.3, 0.4};
    doc["render"]["shading"] = Json{{"model", "blinn-phong"}};
    const Film f = renderOrDie(sceneFromJson(doc.dump()));
    for (std::size_t i = 0; i < f.pixelCount(); ++i) {
      EXPECT_EQ(f.rgba[4 * i + 0], 0.2) << mode;
      EXPECT_EQ(f.rgba[4 * i + 1], 0.3) << mode;
      EXPECT_EQ(f.rgba[4 * i + 2], 0.4) << mode;
      EXPECT_EQ(f.rgba[4 * i + 3], 0.0) << mode;
    }
  }
}

// I8: threads and tiles do not change a bit (shaded demo scene, a 1024-texel texture).
TEST(PeakScanRender, I8ThreadsAndTilesBitIdentical) {
  for (const char* mode : {"peak-dda", "peak-wu", "peak-slab"}) {
    Scene base = test::smallDemo(40, 33, Json{{"render", {{"mode", mode}, {"dt", 0.8}}}});
    base.render.threads = 1;
    base.render.tileSize = 1;
    const Film ref = renderOrDie(base);
    double alpha = 0.0;
    for (std::size_t i = 0; i < ref.pixelCount(); ++i) alpha += ref.rgba[4 * i + 3];
    EXPECT_GT(alpha, 10.0) << mode;
    test::expectSameAcrossThreadsAndTiles(base, ref, mode);
  }
}

// §12.3: DDA-family modes always use the texture; an analytic TF is rejected with kBadInput
// naming render.mode.
TEST(PeakScanRender, RejectsAnalyticTf) {
  for (const char* mode : {"peak-dda", "peak-wu", "peak-slab"}) {
    const Json doc = rampDoc(Json{{"type", "sup-gaussian"}}, 0.0, 1.0, 1.0, mode);
    auto r = render(sceneFromJson(doc.dump()));
    ASSERT_FALSE(r) << mode;
    EXPECT_EQ(r.status().code(), ErrorCode::kBadInput) << mode;
    EXPECT_NE(r.status().message().find(std::string("render.mode = ") + mode), std::string::npos)
        << r.status().message();
  }
}

}  // namespace
}  // namespace peakcast
