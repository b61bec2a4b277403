// render.packet_math `simd` (tf/classify_packet.h): the packet lane classifies postclass's
// breakpoints a packet at a time, with the texture lookup bit-identical to evalTf<float> and
// vector transcendentals in the opacity, so it is held to the float lane by a tolerance —
// per sample (every law and correction, every ISA), per image (every width, skipping on and
// off), and against the double reference no worse than the float lane.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/opacity.h"
#include "eval/conformance/conformance.h"
#include "io/scene_io.h"
#include "peakcast/renderer.h"
#include "render/march.h"
#include "render/render_helpers.h"
#include "test_util.h"
#include "tf/classify_packet.h"
#include "tf/tf_eval.h"
#include "volume/sampler_packet.h"

namespace peakcast {
namespace {

using io::Json;
using test::merged;
using test::Rendered;
using test::renderWith;
using test::sameBits;
using test::TargetGuard;

/// A W₀×W₁×W₂ texture of `dims` axes with random premultiplied texels: opacities in [0, 1]
/// with exact zeros and ones among them (and colour ≤ opacity), so every branch is taken.
TextureTf randomTexture(int dims, TfFilter filter, AlphaMeaning meaning, std::mt19937& rng) {
  TextureTf tf;
  tf.dims = dims;
  const int res[3] = {37, 11, 5};
  for (int m = 0; m < 3; ++m) tf.res[std::size_t(m)] = m < dims ? res[m] : 1;
  tf.filter = filter;
  tf.alpha = meaning;
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  tf.texels.resize(std::size_t(4) * std::size_t(tf.res[0] * tf.res[1] * tf.res[2]));
  for (std::size_t i = 0; i < tf.texels.size(); i += 4) {
    const float r = u(rng);
    float a = r < 0.15f ? 0.0f : r > 0.9f ? 1.0f : u(rng);
    if (meaning == AlphaMeaning::kExtinction) a *= 6.0f;
    tf.texels[i + 3] = a;
    for (int c = 0; c < 3; ++c) tf.texels[i + std::size_t(c)] = a * u(rng);
  }
  return tf;
}

// The kernel against evalTf<float> + OpacityLaw::alpha<float>, sample by sample: colours bit
// for bit (the lookup and the division are the scalar lane's operations), opacity within
// 1e-6 absolute and 1e-5 relative, and exactly 0 (no-op segments, which skipping and the
// depth AOV rely on) and exactly 1 wherever the scalar lane gives 0 or 1. Every ISA, texture
// dimension, filter, alpha meaning, law and correction, n = 1…8 per call, ℓ = 0 included.
TEST(PacketMath, KernelMatchesScalarFloatClassification) {
  TargetGuard guard;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  struct LawCase {
    OpacityLawKind kind;
    OpacityCorrection correction;
  };
  const std::vector<LawCase> laws = {{OpacityLawKind::kNative, OpacityCorrection::kExact},
                                     {OpacityLawKind::kNative, OpacityCorrection::kPow},
                                     {OpacityLawKind::kNative, OpacityCorrection::kNone},
                                     {OpacityLawKind::kVtk, OpacityCorrection::kExact},
                                     {OpacityLawKind::kOspray, OpacityCorrection::kExact},
                                     {OpacityLawKind::kVoreen, OpacityCorrection::kExact},
                                     {OpacityLawKind::kInviwo, OpacityCorrection::kExact}};
  long compared = 0, zeros = 0, ones = 0;
  double worstAbs = 0.0;
  for (const std::string& target : simdTargets()) {
    ASSERT_TRUE(setSimdTarget(target)) << target;
    for (int dims = 1; dims <= 3; ++dims)
      for (TfFilter filter : {TfFilter::kLinear, TfFilter::kNearest})
        for (AlphaMeaning meaning : {AlphaMeaning::kOpacity, AlphaMeaning::kExtinction}) {
          const TextureTf tf = randomTexture(dims, filter, meaning, rng);
          ASSERT_TRUE(packetClassifiable(tf));
          for (const LawCase& lc : laws) {
            OpacityLaw law;
            law.kind = lc.kind;
            law.correction = lc.correction;
            law.dtRef = 0.7;
            law.unitDistance = 1.3;
            law.densityScale = 2.5;
            const float texScale = 0.011f;
            for (int call = 0; call < 40; ++call) {
              const int n = 1 + call % kPacketWidth;
              float u[kPacketWidth][kMaxTfDims] = {}, ell[kPacketWidth], alpha[kPacketWidth], rgb[3 * kPacketWidth];
              for (int j = 0; j < n; ++j) {
                for (int m = 0; m < dims; ++m) u[j][m] = call % 5 == 0 && m == 0 ? float(j) / 7.0f : uni(rng);
                ell[j] = j == 0 && call % 3 == 0 ? 0.0f : 0.05f + 2.0f * uni(rng);
              }
              classifyTexturePacket(tf, law, texScale, &u[0][0], ell, n, alpha, rgb);
              for (int j = 0; j < n; ++j) {
                const TfSample<float> s = evalTf<float>(tf, u[j]);
                const float ref = law.alpha<float>(s.kappa, ell[j], texScale);
                const auto where = [&] {
                  return target + ", dims " + std::to_string(dims) + ", law " + opacityLawName(lc.kind) + "/" +
                         opacityCorrectionName(lc.correction) + ", call " + std::to_string(call) + ", lane " +
                         std::to_string(j);
                };
                EXPECT_TRUE(sameBits(rgb[3 * j], s.color.x) && sameBits(rgb[3 * j + 1], s.color.y) &&
                            sameBits(rgb[3 * j + 2], s.color.z))
                    << where();
                if (ref == 0.0f || ref == 1.0f) {
                  EXPECT_EQ(alpha[j], ref) << where();
                  zeros += ref == 0.0f;
                  ones += ref == 1.0f;
                } else {
                  const double d = std::fabs(double(alpha[j]) - double(ref));
                  worstAbs = std::max(worstAbs, d);
                  EXPECT_LE(d, std::max(1e-6, 1e-5 * double(ref))) << where() << ": simd " << alpha[j] << " vs libm " << ref;
                }
                ++compared;
              }
            }
          }
        }
  }
  EXPECT_GT(compared, 5000);
  EXPECT_GT(zeros, 100) << "zero-opacity samples (x = 0, ℓ = 0) must be among the cases";
  EXPECT_GT(ones, 10) << "opaque samples (x = 1) must be among the cases";
  RecordProperty("worst_abs_alpha_difference", std::to_string(worstAbs));
}

/// How far film a departs from b over RGBA: pixels with some value beyond 1e-5, the RMSE and
/// the largest difference (the simd lane's tolerance, docs/performance.md).
struct FilmDeparture {
  std::size_t moved = 0;
  double rmse = 0.0, maxAbs = 0.0;
};
FilmDeparture departure(const Film& a, const Film& b) {
  FilmDeparture dep;
  double sq = 0.0;
  for (std::size_t k = 0; k < a.pixelCount(); ++k) {
    double w = 0.0;
    for (int c = 0; c < 4; ++c) {
      const double d = a.rgba[4 * k + c] - b.rgba[4 * k + c];
      w = std::max(w, std::fabs(d));
      sq += d * d;
    }
    dep.maxAbs = std::max(dep.maxAbs, w);
    dep.moved += w > 1e-5;
  }
  dep.rmse = std::sqrt(sq / double(4 * a.pixelCount()));
  return dep;
}

double maxAbsDifference(const Film& a, const Film& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.rgba.size() && i < b.rgba.size(); ++i) d = std::max(d, std::fabs(a.rgba[i] - b.rgba[i]));
  return d;
}

// Whole renders of the postclass texture scenes (shaded 1D, and the vtk law on 8-bit data):
// within 1e-5 of the float lane per channel, the same depth AOV, segment, sample and skip
// counts; bit-identical to itself across packet widths and with skipping on and off (I7),
// per ISA; and no further from the double reference than the float lane is, plus 1e-5.
TEST(PacketMath, PostclassRendersHeldToFloat) {
  TargetGuard guard;
  const std::string dir = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/";
  for (const char* scene : {"postclass_1d_pwl_shaded", "postclass_1d_u8_vtk_law_ortho"}) {
    const std::string file = dir + scene + ".json";
    const Rendered dbl = renderWith(file, Json{{"render", {{"precision", "double"}}}});
    const Rendered flt = renderWith(file, Json{{"render", {{"precision", "float"}}}});
    const double floatError = maxAbsDifference(flt.film, dbl.film);
    for (const std::string& target : simdTargets()) {
      ASSERT_TRUE(setSimdTarget(target)) << target;
      Film first;
      for (bool skip : {false, true}) {
        const Json skipping = {{"empty", skip}, {"monotonic", skip}, {"macrocell", 4}};
        // Skipping changes the sample count (not the image, I7): counts are compared with a
        // float render under the same skipping.
        const Rendered fltSkip =
            renderWith(file, Json{{"render", {{"precision", "float"}, {"skipping", skipping}}}});
        for (int width : {8, 3, 1}) {
          if (test::kUnderAsan && width == 3) continue;  // ASan: the full and the one-lane packet
          const Rendered p = renderWith(
              file, Json{{"render", {{"precision", "packet"}, {"packet_math", "simd"}, {"packet_width", width},
                                     {"skipping", skipping}}}});
          const std::string where = std::string(scene) + ", " + target + ", width " + std::to_string(width) +
                                    ", skipping " + (skip ? "on" : "off");
          ASSERT_EQ(p.film.rgba.size(), flt.film.rgba.size()) << where;
          EXPECT_TRUE(p.stats.simdClassify) << where;
          EXPECT_LE(maxAbsDifference(p.film, flt.film), 1e-5) << where;
          EXPECT_LE(maxAbsDifference(p.film, dbl.film), floatError + 1e-5) << where;
          EXPECT_EQ(p.film.depth, flt.film.depth) << where;
          EXPECT_EQ(p.stats.segments, fltSkip.stats.segments) << where;
          EXPECT_EQ(p.stats.samples, fltSkip.stats.samples) << where;
          if (first.rgba.empty()) {
            first = p.film;
          } else {
            EXPECT_EQ(test::filmBitDifferences(first, p.film), 0) << where << ": width and skipping change nothing";
          }
        }
      }
    }
  }
}

// The fused postclass march (render/march.h marchPostclassPackets, #19) is the generic loop
// made shorter, not a new approximation: on every postclass texture scene of the conformance
// suite, shaded or not, at Δt = dt_ref (the identity correction) and off it, with skipping on
// and off, at packet widths 8 and 3, its pixels, depths and counts are the generic loop's bit
// for bit.
TEST(PacketMath, FusedPostclassIsTheGenericLoopBitForBit) {
  const std::string dir = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/";
  int compared = 0;
  for (const char* scene : {"postclass_1d_pwl_shaded", "postclass_1d_u8_vtk_law_ortho", "postclass_2d_nearest_texture"}) {
    const std::string file = dir + scene + ".json";
    if (!std::filesystem::exists(file)) continue;
    for (const char* dt : {"ref", "0.37"})
      for (bool skip : {false, true})
        for (int width : {8, 3}) {
          Json o{{"render", {{"precision", "packet"}, {"packet_math", "simd"}, {"packet_width", width},
                             {"skipping", {{"empty", skip}, {"monotonic", skip}}}}}};
          if (std::string(dt) != "ref") o["render"]["dt"] = std::stod(dt);
          fusedPostclass() = true;
          const Rendered fused = renderWith(file, o);
          fusedPostclass() = false;
          const Rendered generic = renderWith(file, o);
          fusedPostclass() = true;
          const std::string where = std::string(scene) + ", dt " + dt + ", skipping " + (skip ? "on" : "off") +
                                    ", width " + std::to_string(width);
          ASSERT_FALSE(fused.film.rgba.empty()) << where;
          EXPECT_TRUE(fused.stats.simdClassify) << where;
          EXPECT_EQ(test::filmBitDifferences(fused.film, generic.film), 0) << where;
          EXPECT_EQ(fused.film.depthHit, generic.film.depthHit) << where;
          EXPECT_EQ(fused.stats.segments, generic.stats.segments) << where;
          EXPECT_EQ(fused.stats.samples, generic.stats.samples) << where;
          EXPECT_EQ(fused.stats.segmentsSkippedEmpty, generic.stats.segmentsSkippedEmpty) << where;
          EXPECT_EQ(fused.stats.terminatedEarly, generic.stats.terminatedEarly) << where;
          ++compared;
        }
  }
  EXPECT_GE(compared, 16);
  // The band TF of the VTK perf preset on a 64³ grid: most segments lie in empty runs, which
  // the fused march passes over a run at a time; the same pixels and counts.
  test::TempDir tmp;
  test::writeText(tmp.file("band.json"), R"({"peakcast": 1,
    "volume": {"generator": "marschner-lobb", "dims": [64, 64, 64], "sampled": true},
    "tf_space": [{"channel": "value", "range": [0, 1]}],
    "transfer_function": {"type": "piecewise-linear", "alpha": "opacity", "resolution": 1024, "filter": "linear",
      "points": [[0.0, 0.0, [0.2, 0.3, 0.9]], [0.45, 0.0, [0.2, 0.3, 0.9]], [0.5, 0.7, [1.0, 0.8, 0.3]],
                 [0.55, 0.0, [0.9, 0.2, 0.1]], [1.0, 0.0, [0.9, 0.2, 0.1]]]},
    "camera": {"projection": "perspective", "eye": [153, 121, 137], "target": [31.5, 31.5, 31.5], "up": [0, 0, 1],
               "fov_deg": 30, "size": [40, 36]},
    "render": {"mode": "postclass", "opacity_law": "vtk", "ert": 0.0078, "shading": {"model": "none"}}})");
  for (double dt : {1.0, 0.3, 0.07}) {
    Json o{{"render", {{"precision", "packet"}, {"packet_math", "simd"}, {"dt", dt}}}};
    fusedPostclass() = true;
    const Rendered fused = renderWith(tmp.file("band.json"), o);
    fusedPostclass() = false;
    const Rendered generic = renderWith(tmp.file("band.json"), o);
    fusedPostclass() = true;
    EXPECT_GT(fused.stats.segmentsSkippedEmpty, fused.stats.segments / 4) << dt;
    EXPECT_EQ(test::filmBitDifferences(fused.film, generic.film), 0) << dt;
    EXPECT_EQ(fused.stats.segments, generic.stats.segments) << dt;
    EXPECT_EQ(fused.stats.samples, generic.stats.samples) << dt;
    EXPECT_EQ(fused.stats.segmentsSkippedEmpty, generic.stats.segmentsSkippedEmpty) << dt;
    EXPECT_EQ(fused.stats.terminatedEarly, generic.stats.terminatedEarly) << dt;
  }
}

// The identity correction (α = x where ℓ = dt_ref, native exact/pow; any ℓ for `none`; ℓ = the
// unit distance for vtk), lane by lane: within the lane's tolerance of the libm law, and a
// breakpoint's α the same whatever the other lanes of its packet are (so packets that shift
// with skipping change nothing, I7).
TEST(PacketMath, IdentityCorrectionLanes) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  const TextureTf tf = randomTexture(1, TfFilter::kLinear, AlphaMeaning::kOpacity, rng);
  for (OpacityLawKind kind : {OpacityLawKind::kNative, OpacityLawKind::kVtk})
    for (OpacityCorrection correction : {OpacityCorrection::kExact, OpacityCorrection::kPow, OpacityCorrection::kNone}) {
      if (kind == OpacityLawKind::kVtk && correction != OpacityCorrection::kExact) continue;
      OpacityLaw law;
      law.kind = kind;
      law.correction = correction;
      law.dtRef = 0.7;
      law.unitDistance = 1.3;
      const float unit = kind == OpacityLawKind::kVtk ? 1.3f : 0.7f;
      float u[kPacketWidth][kMaxTfDims] = {}, ell[kPacketWidth], alpha[kPacketWidth], rgb[3 * kPacketWidth];
      for (int j = 0; j < kPacketWidth; ++j) {
        u[j][0] = uni(rng);
        ell[j] = unit;
      }
      classifyTexturePacket(tf, law, 1.0f, &u[0][0], ell, kPacketWidth, alpha, rgb);
      // One lane off the unit length: the others keep their α bit for bit.
      float mixedEll[kPacketWidth], mixed[kPacketWidth];
      std::copy(ell, ell + kPacketWidth, mixedEll);
      mixedEll[3] = 0.25f;
      classifyTexturePacket(tf, law, 1.0f, &u[0][0], mixedEll, kPacketWidth, mixed, rgb);
      for (int j = 0; j < kPacketWidth; ++j) {
        const TfSample<float> smp = evalTf<float>(tf, u[j]);
        const float ref = law.alpha<float>(smp.kappa, ell[j], 1.0f);
        EXPECT_LE(std::fabs(double(alpha[j]) - double(ref)), std::max(1e-6, 1e-5 * double(ref)))
            << opacityLawName(kind) << " " << j;
        if (j != 3) EXPECT_TRUE(sameBits(alpha[j], mixed[j])) << opacityLawName(kind) << " lane " << j;
        const float refOff = law.alpha<float>(smp.kappa, mixedEll[j], 1.0f);
        if (j == 3) EXPECT_LE(std::fabs(double(mixed[j]) - double(refOff)), std::max(1e-6, 1e-5 * double(refOff)));
      }
    }
}

// The packet lane's peak search (integrators/peak_chord.h peakSearchPacket): on a texture TF
// its batched lookups are bit-identical to the float lane under `simd` as well; on Gaussian
// lobes under `simd` it classifies with Highway's Exp, held to the float lane: at most 1 % of
// the pixels beyond 1e-5 (a near-tie may pick a neighbouring sample) and RMSE ≤ 1e-4 (measured
// on this VM's AVX3: max 1.8e-7);
// the sample counts are the float lane's, and widths and threads change nothing.
TEST(PacketMath, PeakSearchHeldToFloat) {
  const std::string dir = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/";
  for (const char* scene : {"peak_chord_1d_pwl", "peak_spline_2d_texture", "peak_chord_2d_lobes_corrected",
                            "peak_chord_3d_lobes_literal", "peak_separable_supgauss"}) {
    const std::string file = dir + scene + ".json";
    // The sup-of-Gaussians scene is a peak-separable scene: rendered here by peak-chord.
    const Json mode = std::string(scene) == "peak_separable_supgauss" ? Json{{"mode", "peak-chord"}} : Json::object();
    auto with = [&](Json render) {
      render.merge_patch(mode);
      return Json{{"render", render}};
    };
    const Rendered flt = renderWith(file, with(Json{{"precision", "float"}}));
    const Rendered p = renderWith(file, with(Json{{"precision", "packet"}, {"packet_math", "simd"}}));
    const Rendered p1 = renderWith(
        file, with(Json{{"precision", "packet"}, {"packet_math", "simd"}, {"packet_width", 1}, {"threads", 1}}));
    ASSERT_EQ(p.film.rgba.size(), flt.film.rgba.size()) << scene;
    EXPECT_EQ(p.stats.samples, flt.stats.samples) << scene;
    EXPECT_EQ(test::filmBitDifferences(p.film, p1.film), 0) << scene;
    if (std::string(scene).find("lobes") == std::string::npos && std::string(scene).find("supgauss") == std::string::npos) {
      EXPECT_EQ(test::filmBitDifferences(p.film, flt.film), 0) << scene;
      continue;
    }
    const FilmDeparture dep = departure(p.film, flt.film);
    EXPECT_LE(double(dep.moved), 0.01 * double(p.film.pixelCount())) << scene;
    EXPECT_LE(dep.rmse, 1e-4) << scene;
  }
}

// The packet lane as users get it (packet_math `simd`, the default) on every conformance
// scene: held to the float lane — at most 1 % of the pixels beyond 1e-5 and RMSE ≤ 1e-4 (a
// peak search's near-tie may pick a neighbouring sample), and within 1e-5 everywhere where the
// mode composites every breakpoint (postclass) — with the float lane's segment and sample
// counts; and within the lane bit for bit across packet width, threads, tiles and skipping
// (I7, I8).
TEST(PacketMath, EveryConformanceSceneHeldToFloat) {
  Expected<eval::ConformanceSuite> suite = eval::loadConformanceSuite(std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance");
  ASSERT_TRUE(suite) << suite.status().message();
  int scenes = 0;
  for (const eval::ConformanceScene& c : suite->scenes) {
    const Rendered flt = renderWith(c.sceneFile, Json{{"render", {{"precision", "float"}}}});
    const Rendered p = renderWith(c.sceneFile, Json{{"render", {{"precision", "packet"}}}});
    ASSERT_EQ(p.film.rgba.size(), flt.film.rgba.size()) << c.name;
    EXPECT_EQ(p.stats.segments, flt.stats.segments) << c.name;
    EXPECT_EQ(p.stats.samples, flt.stats.samples) << c.name;
    const FilmDeparture dep = departure(p.film, flt.film);
    EXPECT_LE(double(dep.moved), 0.01 * double(p.film.pixelCount())) << c.name;
    EXPECT_LE(dep.rmse, 1e-4) << c.name;
    if (p.stats.simdClassify) EXPECT_LE(dep.maxAbs, 1e-5) << c.name;
    // Within the lane: another width, one thread, tiles of 5, skipping off.
    const Rendered q = renderWith(c.sceneFile, Json{{"render", {{"precision", "packet"}, {"packet_width", 3}, {"threads", 1},
                                                                {"tile", 5}, {"skipping", {{"empty", false}, {"monotonic", false}}}}}});
    EXPECT_EQ(test::filmBitDifferences(p.film, q.film), 0) << c.name;
    ++scenes;
  }
  EXPECT_EQ(scenes, int(suite->scenes.size()));
}

// Where SIMD classification does not apply — tag rule mid, a non-texture TF, another mode —
// packet_math simd is the libm lane bit for bit, and the stats say it did not run.
TEST(PacketMath, OnlyPostclassBackOnTexturesClassifiesInSimd) {
  const std::string dir = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/";
  for (const char* scene : {"postclass_2d_texture_nearest_mid", "postclass_2d_lobes", "preint_1d_table"}) {
    const Rendered f = renderWith(dir + scene + ".json", Json{{"render", {{"precision", "float"}}}});
    const Rendered p = renderWith(dir + scene + ".json", Json{{"render", {{"precision", "packet"}}}});
    EXPECT_FALSE(p.stats.simdClassify) << scene;
    EXPECT_FALSE(p.stats.simdTarget.empty()) << scene;
    EXPECT_EQ(test::filmBitDifferences(f.film, p.film), 0) << scene;
  }
}

// The scene field and the CLI flag: `simd` is the packet lane's default and is recorded in
// the resolved scene (so in the scene hash: it changes pixels); `libm` is bit-identical to
// float; a bad value of either is bad input (exit 2) naming it, with nothing written.
TEST(PacketMath, SceneFieldAndCliFlag) {
  const std::string scene = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/postclass_1d_pwl_shaded.json";
  Expected<io::LoadedScene> def = io::loadScene(scene, Json{{"render", {{"precision", "packet"}}}});
  Expected<io::LoadedScene> libm = io::loadScene(scene, Json{{"render", {{"precision", "packet"}, {"packet_math", "libm"}}}});
  ASSERT_TRUE(def && libm);
  EXPECT_EQ(def->scene.render.packetMath, PacketMath::kSimd);
  EXPECT_EQ(def->resolved["render"]["packet_math"], "simd");
  EXPECT_NE(def->hash, libm->hash);
  Expected<io::LoadedScene> dbl = io::loadScene(scene);
  ASSERT_TRUE(dbl);
  EXPECT_FALSE(dbl->resolved["render"].contains("packet_math")) << "recorded for packet scenes only";

  const Rendered f = renderWith(scene, Json{{"render", {{"precision", "float"}}}});
  const Rendered l = renderWith(scene, Json{{"render", {{"precision", "packet"}, {"packet_math", "libm"}}}});
  EXPECT_EQ(test::filmBitDifferences(f.film, l.film), 0);
  EXPECT_FALSE(l.stats.simdClassify);

  test::TempDir out;
  const test::CliResult ok =
      test::runCli("render " + scene + " -o " + out.file("a.exr") + " --precision packet --packet-math simd -q");
  ASSERT_EQ(ok.exitCode, 0) << ok.output;
  const Json j = Json::parse(test::readText(out.file("a.json")));
  const Json& stats = j.contains("stats") ? j["stats"] : j;
  EXPECT_EQ(stats["simd_classify"], true) << j.dump();

  test::TempDir empty;
  const test::CliResult bad =
      test::runCli("render " + scene + " -o " + empty.file("b.exr") + " --precision packet --packet-math fast -q");
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_NE(bad.output.find("--packet-math"), std::string::npos) << bad.output;
  EXPECT_EQ(test::countFiles(empty.path()), 0);
  Expected<io::LoadedScene> badField =
      io::loadScene(scene, Json{{"render", {{"precision", "packet"}, {"packet_math", "fast"}}}});
  ASSERT_FALSE(badField);
  EXPECT_NE(badField.status().message().find("packet_math"), std::string::npos) << badField.status().message();
}

}  // namespace
}  // namespace peakcast
