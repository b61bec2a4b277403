// Per-ray probe traces (include/peakcast/probe.h, `peakcast probe`): for every DVR mode and
// both lanes, the probe's final accumulation is the rendered pixel bit for bit, and its
// segment records are consistent with the march loop (§1.4–§1.6) and the mode's peak rule.
#include <cmath>
#include <array>
#include <limits>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "io/scene_io.h"
#include "peakcast/modes.h"
#include "peakcast/probe.h"
#include "render/march.h"
#include "render/scene_builders.h"
#include "test_util.h"

namespace peakcast {
namespace {

using io::Json;

constexpr int kW = 12, kH = 10;

bool isPeakMarching(Mode m) {
  return m == Mode::kPeakChord || m == Mode::kPeakSpline || m == Mode::kPeakDda || m == Mode::kPeakWu ||
         m == Mode::kPeakSlab;
}

// The demo scene (Marschner–Lobb, sharp 1-D texture TF, shaded) at kW×kH, or for
// peak-separable a two-channel ML with the separable sup-of-Gaussians TF.
Scene sceneFor(Mode mode, const std::string& precision) {
  const Json render{{"mode", std::string(modeName(mode))}, {"dt", 3.0}, {"ds", 4.0}, {"precision", precision}};
  if (mode != Mode::kPeakSeparable && mode != Mode::kPreintBox) return test::smallDemo(kW, kH, Json{{"render", render}});
  std::string text = R"({"peakcast": 1,
    "volume": {"dims": [48, 48, 48],
               "fields": [{"name": "ml", "generator": "marschner-lobb"},
                          {"name": "ml_yzx", "generator": "marschner-lobb", "permute": "yzx"}]},
    "tf_space": [{"channel": "ml", "range": [0, 1]}, {"channel": "ml_yzx", "range": [0, 1]}],
    "transfer_function": {"type": "sup-gaussian"},
    "camera": {"eye": [115, 85, 100], "target": [23.5, 23.5, 23.5], "up": [0, 0, 1], "fov_deg": 30, "size": [12, 10]},
    "render": {"mode": "peak-separable", "shading": {"model": "blinn-phong"}}})";
  Json patch{{"render", render}};
  if (mode == Mode::kPreintBox) {  // a 16×16 nearest texture: a bright ridge where u0 + u1 ≈ 1
    Json rgba = Json::array();
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i) {
        const double d = std::abs(i + j - 15) / 15.0;
        for (double v : {0.3 + 0.04 * i, 0.9 - 0.04 * j, 0.5, 0.6 * std::exp(-40.0 * d * d)}) rgba.push_back(v);
      }
    patch["transfer_function"] = {{"type", "texture"}, {"resolution", {16, 16}}, {"filter", "nearest"}, {"rgba", rgba}};
  }
  return test::sceneFromJson(text, patch);
}

// The probe of pixel (x, y) against the rendered film; returns whether the pixel contributed.
bool checkPixel(const Scene& scene, const Film& film, const ProbeResult& p, const std::string& label) {
  const int x = p.x, y = p.y;
  SCOPED_TRACE(label + " pixel " + std::to_string(x) + "," + std::to_string(y));
  const std::size_t idx = std::size_t(y) * std::size_t(film.width) + std::size_t(x);
  // Bit for bit: the same code path renders and probes.
  for (int c = 0; c < 4; ++c) EXPECT_EQ(p.rgba[c], film.rgba[4 * idx + c]) << "channel " << c;
  EXPECT_EQ(p.depth, film.depth[idx]);
  EXPECT_EQ(std::min<std::uint64_t>(p.samples, 0xffffffffu), film.samples[idx]);
  if (!p.hit) {
    EXPECT_TRUE(p.segments.empty());
    EXPECT_EQ(p.rgba[3], 0.0);
    return false;
  }
  // The segments are the lattice's (C2): k_last − k_first + 2 of them unless ERT stopped the ray.
  const std::int64_t expected = p.kLast >= p.kFirst ? p.kLast - p.kFirst + 2 : 1;
  EXPECT_FALSE(p.terminatedEarly);  // ε_ert = 0 in these scenes
  EXPECT_EQ(std::int64_t(p.segments.size()), expected);
  std::uint64_t samples = 0;
  double firstDepth = std::numeric_limits<double>::infinity();
  const bool isDouble = scene.render.precision == Precision::kDouble;
  for (std::size_t i = 0; i < p.segments.size(); ++i) {
    const ProbeSegment& s = p.segments[i];
    samples += s.tfSamples;
    EXPECT_EQ(s.index, std::int64_t(i));
    EXPECT_EQ(s.last, i + 1 == p.segments.size());
    EXPECT_EQ(s.f0.size(), std::size_t(scene.tfSpace.dims()));
    if (i > 0) {  // breakpoints and their values are shared with the previous segment (§1.6)
      EXPECT_EQ(s.t0, p.segments[i - 1].t1);
      EXPECT_EQ(s.f0, p.segments[i - 1].f1);
    }
    if (isDouble && i > 0 && i + 1 < p.segments.size())
      EXPECT_EQ(s.t0, double(p.kFirst + std::int64_t(i) - 1) * scene.render.dt);  // t_k = k·Δt, a product
    EXPECT_EQ(s.hasStencil, scene.render.mode == Mode::kPeakSpline);
    if (s.hasStencil && i > 0) EXPECT_EQ(s.fm1, p.segments[i - 1].f0);
    if (s.alpha != 0.0) {
      if (firstDepth == std::numeric_limits<double>::infinity()) firstDepth = s.tShade;
      EXPECT_GE(s.tShade, s.t0);
      EXPECT_LE(s.tShade, s.t1);
      if (scene.render.mode == Mode::kPeakSeparable) {
        // At most one peak (one bisection per segment, §7), then the regular `back` sample.
        EXPECT_LE(s.peaks.size(), 1u);
        if (!s.peaks.empty() && s.peaks[0].rho > 0.0) EXPECT_EQ(s.tShade, s.peaks[0].t);
      } else if (isPeakMarching(scene.render.mode)) {
        // One composited peak, shaded where it was found (S9): t = t0 + s·ℓ.
        EXPECT_EQ(s.peaks.size(), 1u);
        if (!s.peaks.empty()) {
          EXPECT_EQ(s.tShade, s.peaks[0].t);
          EXPECT_GT(s.peaks[0].rho, 0.0);
          if (isDouble)
            EXPECT_EQ(s.peaks[0].t, s.t0 + s.peaks[0].s * s.ell);
        }
      }
    }
    if (scene.render.mode == Mode::kPeak1d)
      for (const ProbePeak& pk : s.peaks) {
        EXPECT_GE(pk.t, s.t0);
        EXPECT_LE(pk.t, s.t1);
      }
  }
  EXPECT_EQ(samples, p.samples);
  EXPECT_EQ(firstDepth, p.depth);
  // The last record's accumulation is the pixel (background black: rgb = C exactly).
  const ProbeSegment& last = p.segments.back();
  for (int c = 0; c < 3; ++c) EXPECT_EQ(last.accColor[c], p.rgba[c]);
  if (isDouble) EXPECT_EQ(1.0 - last.transmittance, p.rgba[3]);
  else EXPECT_EQ(double(1.0f - float(last.transmittance)), p.rgba[3]);
  return p.rgba[3] > 0.0;
}

class ProbeEveryMode : public ::testing::TestWithParam<std::tuple<Mode, std::string>> {};

TEST_P(ProbeEveryMode, FinalAccumulationIsTheRenderedPixel) {
  const auto [mode, precision] = GetParam();
  const Scene scene = sceneFor(mode, precision);
  const Film film = test::renderOrDie(scene);
  ASSERT_EQ(film.width, kW);
  int hits = 0, misses = 0;
  // The corners (misses for this camera), the middle row and a few others.
  std::vector<std::array<int, 2>> pixels{{0, 0}, {kW - 1, kH - 1}, {5, 2}, {6, 7}};
  for (int x = 0; x < kW; ++x) pixels.push_back({x, kH / 2});
  const Expected<std::vector<ProbeResult>> probes = probePixels(scene, pixels);
  ASSERT_TRUE(probes.hasValue()) << probes.status().message();
  ASSERT_EQ(probes->size(), pixels.size());
  for (const ProbeResult& p : *probes) {
    if (checkPixel(scene, film, p, std::string(modeName(mode)) + "/" + precision)) ++hits;
    else ++misses;
  }
  // One pixel alone traces the same ray as in a batch.
  const Expected<ProbeResult> one = probePixel(scene, pixels[6][0], pixels[6][1]);
  ASSERT_TRUE(one.hasValue());
  EXPECT_EQ(one->rgba, (*probes)[6].rgba);
  EXPECT_EQ(one->segments.size(), (*probes)[6].segments.size());
  EXPECT_GE(misses, 2);
  EXPECT_GE(hits, 3) << "the probed pixels should mostly see the surface";
}

std::vector<std::tuple<Mode, std::string>> everyDvrMode() {
  std::vector<std::tuple<Mode, std::string>> out;
  for (const ModeInfo& m : kModes) {
    if (m.name == "isosurface-mesh") continue;  // the mesh oracle is not a segment integrator
    out.emplace_back(m.mode, "double");
    out.emplace_back(m.mode, "float");
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(AllModes, ProbeEveryMode, ::testing::ValuesIn(everyDvrMode()),
                         [](const auto& info) {
                           std::string n = std::string(modeName(std::get<0>(info.param))) + "_" + std::get<1>(info.param);
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

TEST(Probe, PixelOutsideTheImageIsBadInput) {
  const Scene scene = test::smallDemo(kW, kH);
  for (auto [x, y] : {std::pair{-1, 0}, std::pair{0, kH}, std::pair{kW, 0}}) {
    Expected<ProbeResult> p = probePixel(scene, x, y);
    ASSERT_FALSE(p.hasValue());
    EXPECT_EQ(p.status().code(), ErrorCode::kBadInput);
    EXPECT_NE(p.status().message().find("pixel"), std::string::npos) << p.status().message();
  }
}

// ERT: the trace stops where the pixel stopped, and says so.
TEST(Probe, EarlyTerminationIsRecorded) {
  const Scene scene = test::smallDemo(kW, kH, Json{{"render", {{"dt", 0.5}, {"ert", 0.5}}}});
  const Film film = test::renderOrDie(scene);
  bool sawStop = false;
  for (int y = 0; y < kH && !sawStop; ++y)
    for (int x = 0; x < kW && !sawStop; ++x) {
      Expected<ProbeResult> p = probePixel(scene, x, y);
      ASSERT_TRUE(p.hasValue());
      const std::size_t idx = std::size_t(y) * kW + std::size_t(x);
      for (int c = 0; c < 4; ++c) ASSERT_EQ(p->rgba[c], film.rgba[4 * idx + c]);
      if (p->terminatedEarly) {
        sawStop = true;
        EXPECT_LE(p->segments.back().transmittance, 0.5);
        EXPECT_LT(std::int64_t(p->segments.size()), p->kLast - p->kFirst + 2);
        for (std::size_t i = 0; i + 1 < p->segments.size(); ++i)
          EXPECT_TRUE(p->segments[i].alpha == 0.0 || p->segments[i].transmittance > 0.5);
      }
    }
  EXPECT_TRUE(sawStop) << "no ray of the demo reached T ≤ 0.5";
}

// The CLI writes the same numbers, in round-trip decimal: parsed back, they are the bits.
TEST(Probe, CliJsonRoundTripsThePixel) {
  test::TempDir dir;
  const std::string out = dir.file("probe.json");
  const test::CliResult r = test::runCli("probe --pixel 6,5 --size 12x10 --dt 3 --mode peak-chord --precision float -o " + out);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Json j = Json::parse(test::readText(out));
  const Scene scene = test::smallDemo(kW, kH, Json{{"render", {{"dt", 3.0}, {"mode", "peak-chord"}, {"precision", "float"}}}});
  const Film film = test::renderOrDie(scene);
  const std::size_t idx = 5 * kW + 6;
  for (int c = 0; c < 4; ++c) EXPECT_EQ(j["result"]["rgba"][c].get<double>(), film.rgba[4 * idx + c]);
  EXPECT_EQ(j["mode"], "peak-chord");
  EXPECT_EQ(j["precision"], "float");
  EXPECT_EQ(j["render"]["peak_opacity"], "constant");  // the options used are recorded
  ASSERT_TRUE(j["ray"]["hit"].get<bool>());
  EXPECT_EQ(j["segments"].size(), j["ray"]["segment_count"].get<std::size_t>());
  const Json& back = j["segments"].back();
  for (int c = 0; c < 3; ++c) EXPECT_EQ(back["acc_color"][c].get<double>(), film.rgba[4 * idx + c]);

  const test::CliResult only = test::runCli("probe --pixel 6,5 --size 12x10 --dt 3 --only-contributing");
  ASSERT_EQ(only.exitCode, 0) << only.output;
  const Json k = Json::parse(only.output);
  for (const Json& s : k["segments"]) EXPECT_NE(s["alpha"].get<double>(), 0.0);
}

TEST(Probe, CliBadPixelIsExit2AndWritesNothing) {
  test::TempDir dir;
  for (const std::string& px : {"6", "6,5,1", "a,b", "600,5"}) {
    const test::CliResult r = test::runCli("probe --pixel " + px + " --size 12x10 -o " + dir.file("p.json"));
    EXPECT_EQ(r.exitCode, 2) << px << ": " << r.output;
    EXPECT_NE(r.output.find("pixel"), std::string::npos) << r.output;
  }
  EXPECT_EQ(test::countFiles(dir.path()), 0);
}

}  // namespace
}  // namespace peakcast
