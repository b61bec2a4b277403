// The packet lane (volume/sampler_packet.h, DESIGN.md "Lanes"), under packet_math `libm` where
// a scene would classify in SIMD (postclass on a texture; packet_math_test.cpp holds `simd` to
// float by a tolerance): breakpoints reconstructed kPacketWidth at a time in SIMD are
// bit-identical to the scalar float lane's — for every ISA
// compiled in, every active-lane count 1…8, grid, analytic and derived axes, both volume
// boxes — and so are whole renders of every mode (every conformance scene), with and without
// skipping, for any packet width, thread count and tile size.
#include <algorithm>
#include <array>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "eval/conformance/conformance.h"
#include "io/scene_io.h"
#include "peakcast/probe.h"
#include "peakcast/renderer.h"
#include "render/render_helpers.h"
#include "test_util.h"
#include "volume/sampler.h"
#include "volume/sampler_packet.h"

namespace peakcast {
namespace {

using io::Json;

using test::merged;
using test::Rendered;
using test::renderWith;
using test::sameBits;
using test::TargetGuard;

const char* kLobes3 =
    R"({"type": "gaussian", "lobes": [{"mean": [0.5, 0.5, 0.5], "sigma": [0.1, 0.1, 0.1], "color": [1, 1, 1]}]})";

std::string fieldsScene(const test::TempDir& dir, const std::string& name, bool sampled, const std::string& tfSpace) {
  const std::string path = dir.file(name + ".json");
  test::writeText(path, R"({
    "peakcast": 1,
    "volume": {"dims": [21, 17, 13], "spacing": [1.0, 0.75, 1.25], "origin": [-3, 2, 0.5], "sampled": )" +
                            std::string(sampled ? "true" : "false") + R"(,
               "fields": [{"name": "ml", "generator": "marschner-lobb"},
                          {"name": "ml_yzx", "generator": "marschner-lobb", "permute": "yzx"}]},
    "tf_space": )" + tfSpace + R"(,
    "transfer_function": )" + kLobes3 + R"(,
    "camera": {"eye": [40, 30, -30], "target": [7, 8, 8], "up": [0, 1, 0], "fov_deg": 30, "size": [8, 8]}
  })");
  return path;
}

// evalPacket against eval<float> lane by lane, bit for bit: random rays through (and past)
// the box, n = 1…8 breakpoints, on every ISA this CPU runs; a grid-only TF space, and a mixed
// one (grid axis, analytic axis, gradient-magnitude axis) whose non-grid axes go lane by
// lane; and the half-texel box, whose clamp-to-edge lives in the index clamp.
TEST(PacketLane, SamplerMatchesScalarFloatForEveryTargetAndLaneCount) {
  TargetGuard guard;
  test::TempDir dir;
  const std::string space3 =
      R"([{"channel": "ml", "range": [0.05, 0.9]}, {"channel": "ml_yzx"}, {"gradient_magnitude_of": "ml"}])";
  Expected<io::LoadedScene> grid = io::loadScene(fieldsScene(dir, "grid", true, space3));
  Expected<io::LoadedScene> analytic = io::loadScene(fieldsScene(dir, "analytic", false, space3));
  ASSERT_TRUE(grid) << grid.status().message();
  ASSERT_TRUE(analytic) << analytic.status().message();
  Volume mixed = *grid->scene.volume;
  const int yzx = mixed.findChannel("ml_yzx");
  ASSERT_GE(yzx, 0);
  mixed.channels[std::size_t(yzx)] = analytic->scene.volume->channels[std::size_t(yzx)];

  TfSpace gridOnly = grid->scene.tfSpace;
  gridOnly.axes.resize(2);  // ml (range [0.05, 0.9]) and ml_yzx, both grids
  struct Case {
    const char* name;
    const Volume* volume;
    const TfSpace* space;
    VolumeBox box;
  };
  const std::vector<Case> cases = {
      {"grid axes", grid->scene.volume.get(), &gridOnly, VolumeBox::kNode},
      {"grid axes, half-texel box", grid->scene.volume.get(), &gridOnly, VolumeBox::kOpenGlHalfTexel},
      {"grid + analytic + gradient magnitude", &mixed, &grid->scene.tfSpace, VolumeBox::kNode},
      {"grid + analytic + gradient magnitude, half-texel box", &mixed, &grid->scene.tfSpace,
       VolumeBox::kOpenGlHalfTexel},
  };
  const std::vector<std::string> targets = simdTargets();
  ASSERT_FALSE(targets.empty());
  int compared = 0;
  for (const std::string& target : targets) {
    ASSERT_TRUE(setSimdTarget(target)) << target;
    EXPECT_EQ(simdTarget(), target);
    for (const Case& c : cases) {
      const TfSpaceSampler sampler(*c.volume, *c.space, c.box);
      ASSERT_TRUE(sampler.packetCapable()) << c.name;
      const int M = c.space->dims();
      std::mt19937 rng(7);
      std::uniform_real_distribution<float> u(-1.0f, 1.0f);
      for (int ray = 0; ray < 200; ++ray) {
        const Vec3<float> o{7.0f + 30.0f * u(rng), 8.0f + 30.0f * u(rng), 8.0f + 30.0f * u(rng)};
        const Vec3<float> target3{7.0f + 8.0f * u(rng), 8.0f + 6.0f * u(rng), 8.0f + 7.0f * u(rng)};
        const Vec3<float> d = target3 - o;
        for (int n = 1; n <= kPacketWidth; ++n) {
          float t[kPacketWidth];
          const float t0 = 0.3f + 0.2f * u(rng), step = 0.05f + 0.04f * u(rng);
          for (int j = 0; j < n; ++j) t[j] = t0 + step * float(j);  // some lanes lie outside the box
          float packet[kPacketWidth][kMaxTfDims];
          sampler.evalPacket(o, d, t, n, packet);
          for (int j = 0; j < n; ++j) {
            float scalar[kMaxTfDims];
            sampler.eval(o + d * t[j], scalar);
            for (int m = 0; m < M; ++m) {
              ASSERT_TRUE(sameBits(packet[j][m], scalar[m]))
                  << target << ", " << c.name << ": ray " << ray << ", n " << n << ", lane " << j << ", axis " << m
                  << ": packet " << packet[j][m] << " vs float " << scalar[m];
              ++compared;
            }
          }
        }
      }
    }
  }
  EXPECT_GT(compared, 10000);
}

// Every mode: each conformance scene rendered in the packet lane is the float lane's image
// bit for bit (RGBA and depth), with the same segment, sample and skip counts, at the full
// width and at widths 3 and 1 (other active-lane counts: the test below and the one above).
// The scenes' volumes are grids (generated and sampled, or converted), so the SIMD kernel
// runs on each.
TEST(PacketLane, ConformanceScenesBitIdenticalToFloat) {
  Expected<eval::ConformanceSuite> suite = eval::loadConformanceSuite(std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance");
  ASSERT_TRUE(suite) << suite.status().message();
  int packetScenes = 0;
  std::vector<std::string> modes;
  for (const eval::ConformanceScene& c : suite->scenes) {
    const Rendered ref = renderWith(c.sceneFile, Json{{"render", {{"precision", "float"}}}});
    EXPECT_TRUE(ref.stats.simdTarget.empty()) << c.name;
    for (int width : {8, 3, 1}) {
      const Rendered p = renderWith(
          c.sceneFile, Json{{"render", {{"precision", "packet"}, {"packet_math", "libm"}, {"packet_width", width}}}});
      EXPECT_EQ(test::filmBitDifferences(ref.film, p.film), 0) << c.name << " width " << width;
      EXPECT_EQ(ref.stats.segments, p.stats.segments) << c.name;
      EXPECT_EQ(ref.stats.samples, p.stats.samples) << c.name;
      EXPECT_EQ(ref.stats.segmentsSkippedEmpty, p.stats.segmentsSkippedEmpty) << c.name;
      EXPECT_EQ(ref.stats.segmentsSkippedMonotonic, p.stats.segmentsSkippedMonotonic) << c.name;
      if (width == 8 && !p.stats.simdTarget.empty()) {
        ++packetScenes;
        EXPECT_EQ(p.stats.simdTarget, simdTarget());
      }
    }
  }
  EXPECT_EQ(packetScenes, int(suite->scenes.size())) << "a conformance scene did not run the SIMD kernel";
}

// Every packet width 1…8 (so every active-lane count of a packet's last call), every ISA, on a
// peak-spline scene (its stencil reads b_{i−1} and b_{i+2}, the cache's widest reach) and a
// postclass scene, with skipping on and off: the float lane's image bit for bit.
TEST(PacketLane, EveryWidthAndTargetBitIdenticalToFloat) {
  TargetGuard guard;
  const std::string dir = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/";
  for (const char* scene : {"peak_spline_2d_texture", "postclass_1d_pwl_shaded"}) {
    for (bool skip : {false, true}) {
      const Json base{{"render", {{"skipping", {{"empty", skip}, {"monotonic", skip}, {"macrocell", 4}}}}}};
      const Rendered ref = renderWith(dir + scene + ".json", merged(base, Json{{"render", {{"precision", "float"}}}}));
      for (const std::string& target : simdTargets()) {
        ASSERT_TRUE(setSimdTarget(target)) << target;
        for (int width = 1; width <= kPacketWidth; ++width) {
          if (test::kUnderAsan && width != 1 && width != 3 && width != kPacketWidth) continue;  // 1, 3, 8 there
          const Rendered p = renderWith(
              dir + scene + ".json",
              merged(base, Json{{"render", {{"precision", "packet"}, {"packet_math", "libm"}, {"packet_width", width}}}}));
          EXPECT_EQ(test::filmBitDifferences(ref.film, p.film), 0)
              << scene << ", " << target << ", width " << width << ", skipping " << skip;
          EXPECT_EQ(p.stats.simdTarget, target);
        }
      }
    }
  }
}

// A TF space with derived axes (§11.3: ĝ and 1 − ĝ of one base channel, sharing a gradient)
// and shading: the packet image is the float image bit for bit, at widths 8 and 3.
TEST(PacketLane, GradientMagnitudeAxesBitIdenticalToFloat) {
  const std::string file = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/postclass_2d_lobes.json";
  const Json space = Json::parse(R"({"tf_space": [{"channel": "ml", "range": [0, 1]}, {"gradient_magnitude_of": "ml"},
      {"inverse_gradient_magnitude_of": "ml"}],
      "transfer_function": {"type": "gaussian", "lobes": [{"mean": [0.5, 0.3, 0.7], "sigma": [0.15, 0.2, 0.2], "color": [1, 0.6, 0.2]}]},
      "render": {"shading": {"model": "blinn-phong"}}})");
  const Rendered f = renderWith(file, merged(space, Json{{"render", {{"precision", "float"}}}}));
  double maxAlpha = 0.0;
  for (std::size_t i = 3; i < f.film.rgba.size(); i += 4) maxAlpha = std::max(maxAlpha, f.film.rgba[i]);
  EXPECT_GT(maxAlpha, 0.1) << "the scene must show something for the comparison to mean anything";
  for (int width : {8, 3}) {
    const Rendered p = renderWith(file, merged(space, Json{{"render", {{"precision", "packet"}, {"packet_width", width}}}}));
    EXPECT_EQ(test::filmBitDifferences(f.film, p.film), 0) << "width " << width;
    EXPECT_FALSE(p.stats.simdTarget.empty());
  }
}

// Thread count and tile size never change a packet pixel (I8).
TEST(PacketLane, DeterministicAcrossThreadsAndTiles) {
  const std::string file = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/peak_chord_2d_lobes_corrected.json";
  const Rendered a = renderWith(file, Json{{"render", {{"precision", "packet"}, {"threads", 1}, {"tile", 5}}}});
  const Rendered b = renderWith(file, Json{{"render", {{"precision", "packet"}, {"threads", 2}, {"tile", 64}}}});
  EXPECT_EQ(test::filmBitDifferences(a.film, b.film), 0);
  EXPECT_EQ(a.stats.samples, b.stats.samples);
}

// A probe in the packet lane is the packet pixel (and so the float pixel), segment by segment
// the float probe's values.
TEST(PacketLane, ProbeMatchesPixelAndFloatProbe) {
  const std::string file = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/peak_spline_2d_texture.json";
  Expected<io::LoadedScene> f = io::loadScene(file, Json{{"render", {{"precision", "float"}}}});
  Expected<io::LoadedScene> p = io::loadScene(file, Json{{"render", {{"precision", "packet"}, {"packet_width", 5}}}});
  ASSERT_TRUE(f && p);
  Expected<Film> film = render(p->scene);
  ASSERT_TRUE(film) << film.status().message();
  for (const std::array<int, 2> px : {std::array<int, 2>{20, 30}, std::array<int, 2>{33, 31}, std::array<int, 2>{40, 22}}) {
    Expected<ProbeResult> a = probePixel(f->scene, px[0], px[1]);
    Expected<ProbeResult> b = probePixel(p->scene, px[0], px[1]);
    ASSERT_TRUE(a && b);
    ASSERT_EQ(a->segments.size(), b->segments.size());
    for (std::size_t k = 0; k < a->segments.size(); ++k) {
      EXPECT_EQ(a->segments[k].f0, b->segments[k].f0) << k;
      EXPECT_EQ(a->segments[k].f2, b->segments[k].f2) << k;
      EXPECT_EQ(a->segments[k].alpha, b->segments[k].alpha) << k;
    }
    const std::size_t i = std::size_t(px[1]) * film->width + px[0];
    for (int c = 0; c < 4; ++c) EXPECT_EQ(b->rgba[std::size_t(c)], film->rgba[4 * i + c]);
  }
}

// An analytic volume has nothing for the SIMD kernel: the packet lane runs as float (same
// bits) and says so by leaving simd_target empty.
TEST(PacketLane, AnalyticVolumeRunsAsFloat) {
  test::TempDir dir;
  const std::string file = fieldsScene(dir, "analytic", false, R"([{"channel": "ml"}, {"channel": "ml_yzx"}])");
  const Json tf2{{"transfer_function", Json::parse(R"({"type": "gaussian", "lobes": [{"mean": [0.5, 0.5], "sigma": [0.1, 0.1], "color": [1, 1, 1]}]})")}};
  const Rendered f = renderWith(file, merged(tf2, Json{{"render", {{"precision", "float"}}}}));
  const Rendered p = renderWith(file, merged(tf2, Json{{"render", {{"precision", "packet"}}}}));
  EXPECT_EQ(test::filmBitDifferences(f.film, p.film), 0);
  EXPECT_TRUE(p.stats.simdTarget.empty());
}

// The ISA override: every listed target can be chosen and is then the one reported; "auto"
// returns to the best (the first listed); an unknown name is refused with the list.
TEST(PacketLane, TargetOverride) {
  TargetGuard guard;
  const std::vector<std::string> targets = simdTargets();
  ASSERT_FALSE(targets.empty());
  for (const std::string& t : targets) {
    ASSERT_TRUE(setSimdTarget(t));
    EXPECT_EQ(simdTarget(), t);
    EXPECT_EQ(simdTargets(), targets) << "the list ignores the override";
  }
  ASSERT_TRUE(setSimdTarget("AUTO"));
  EXPECT_EQ(simdTarget(), targets.front());
  const Status bad = setSimdTarget("neon-on-x86");
  EXPECT_FALSE(bad);
  EXPECT_NE(bad.message().find("neon-on-x86"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find(targets.front()), std::string::npos) << bad.message();
  EXPECT_EQ(simdTarget(), targets.front()) << "a refused name changes nothing";
}

// The CLI: --simd pins the ISA and the stats name it; an unknown ISA is bad input (exit 2)
// naming the flag and the choices, and writes nothing.
TEST(PacketLane, CliSimdFlag) {
  test::TempDir dir;
  const std::string scene = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/postclass_2d_lobes.json";
  const std::string target = simdTargets().back();  // the least capable: always runnable
  const test::CliResult ok = test::runCli("render " + scene + " -o " + dir.file("a.exr") +
                                          " --precision packet --simd " + target + " -q");
  ASSERT_EQ(ok.exitCode, 0) << ok.output;
  const Json stats = Json::parse(test::readText(dir.file("a.json")));
  const Json* s = stats.contains("stats") ? &stats["stats"] : &stats;
  EXPECT_EQ((*s)["simd_target"], target) << stats.dump();

  test::TempDir empty;
  const test::CliResult bad = test::runCli("render " + scene + " -o " + empty.file("b.exr") +
                                           " --precision packet --simd avx9000 -q");
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_NE(bad.output.find("--simd"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find(simdTargets().front()), std::string::npos) << bad.output;
  EXPECT_EQ(test::countFiles(empty.path()), 0);
}

}  // namespace
}  // namespace peakcast
