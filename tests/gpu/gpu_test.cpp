// The GLSL path (gpu/) against the CPU reference: every conformance scene whose mode the GPU
// implements, rendered on the GPU and by the CPU float lane, within per-mode tolerances;
// node-centred sampling on an affine ramp; determinism; a missing or too-old context is a clear
// error; the shared header (src/glsl_shared/pc_shared.h) compiled as C++ agrees with the CPU code.
// Runs on OSMesa (llvmpipe) in CI; skipped only when no GL context can be created at all.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "eval/conformance/conformance.h"
#include "eval/sweep/results_table.h"
#include "io/scene_io.h"
#include "peakcast/camera.h"
#include "peakcast/metrics.h"
#include "peakcast/renderer.h"
#include "render/march.h"
#include "integrators/registry.h"
#include "test_util.h"

#include "core/opacity.h"
#include "glsl_shared/pc_camera.h"
#include "glsl_shared/pc_shared.h"
#ifdef PEAKCAST_HAVE_GPU
#include "gpu/host/gpu_renderer.h"
#include "gpu/host/pc_layout.h"
#include "gpu/host/shader_program.h"
#endif

namespace peakcast {
namespace {

using io::Json;

#ifndef PEAKCAST_HAVE_GPU
TEST(Gpu, NotBuilt) { GTEST_SKIP() << "built without the GLSL path (no GL/EGL headers or libraries)"; }
#else

/// One renderer for the whole binary: context creation and shader compilation are the slow
/// part on llvmpipe. Null when no context can be created (then the GL tests skip).
gpu::GpuRenderer* sharedRenderer(std::string* why = nullptr) {
  static std::string reason;
  static std::unique_ptr<gpu::GpuRenderer> r = [] {
    Expected<std::unique_ptr<gpu::GpuRenderer>> c = gpu::GpuRenderer::create();
    if (!c) {
      reason = c.status().message();
      return std::unique_ptr<gpu::GpuRenderer>();
    }
    return std::move(*c);
  }();
  if (why) *why = reason;
  return r.get();
}

#define REQUIRE_GL(r)                                                              \
  std::string whyNoGl;                                                             \
  gpu::GpuRenderer* r = sharedRenderer(&whyNoGl);                                  \
  if (!r) GTEST_SKIP() << "no OpenGL 4.5 context can be created here: " << whyNoGl

Scene loadFile(const std::string& path, const Json& patch = Json()) {
  Expected<io::LoadedScene> l = io::loadScene(path, patch);
  EXPECT_TRUE(l) << l.status().message();
  return l ? l->scene : Scene{};
}

Scene loadText(const std::string& text) {
  Expected<io::LoadedScene> l = io::loadSceneText(text, "<gpu test>", "", Json::object());
  EXPECT_TRUE(l) << l.status().message();
  return l ? l->scene : Scene{};
}

Film renderCpuFloat(Scene scene) {
  scene.render.precision = Precision::kFloat;
  Expected<Film> f = render(scene);
  EXPECT_TRUE(f) << f.status().message();
  return f ? *f : Film{};
}

// ---- GPU vs CPU float on the conformance scenes ---------------------------------------------

/// Per-mode bound on GPU − CPU float (both float; RGBA, over the 64×64 conformance images).
/// Both sides run the same operations in the same order (gpu/shaders mirror src/integrators,
/// and the ray setup is shared in double, pc_shared.h), so what is left is:
///  * texture filtering: llvmpipe's GL_LINEAR computes u·N − ½ from the node-centred
///    coordinate (x + ½)/N and lerps in float, which moves a reconstructed value by a few ulp
///    of the index (≈ 1e-7 relative) against TrilinearCell's direct x;
///  * exp/log/pow of llvmpipe (not libm's; ≤ a few ulp) and expm1/log1p built from them
///    (Kahan/Goldberg forms, pc_shared.h, checked below against libm);
///  * fused multiply-adds where GLSL's `precise` is not applied (TF evaluation inside Mesa's
///    texture unit, the shading pow).
/// Measured on llvmpipe (Mesa 22.3, LLVM 15): max |GPU − CPU float| ≤ 6.5e-6, RMSE ≤ 6e-7
/// on every scene below (gpu/README.md lists each). The continuous modes are bounded at 15×
/// the largest measured error, which stays two orders below the conformance threshold
/// (4e-3). Peak modes and nearest-texel lookups are discontinuous in the sample values: a
/// value within rounding distance of a texel edge or of an equal maximum flips and moves its
/// pixel by up to the full contrast, so they also allow a few pixels (0.5 %, 20 of 4096) above
/// the conformance threshold — none flipped in the measurement — and an RMSE at the
/// conformance suite's 6e-3 for discontinuous scenes.
struct Tolerance {
  double maxAbs;          ///< bound on every pixel when no flip is allowed, else on the RMSE budget only
  double rmse;
  double fractionAbove;   ///< pixels allowed above kFlipThreshold
  const char* why;
};
constexpr double kFlipThreshold = 4e-3;  // the conformance suite's threshold (one 8-bit step)

Tolerance toleranceFor(Mode mode, bool nearestTf) {
  const Tolerance continuous{1e-4, 1e-5, 0.0, "continuous in the samples: rounding only (texture lerp, exp/log)"};
  const Tolerance discontinuous{1.0, 6e-3, 0.005,
                                "discontinuous in the samples (peak choice, nearest texel): rare flips allowed"};
  switch (mode) {
    case Mode::kPostclass:
    case Mode::kPreclass:
    case Mode::kPreint:
    case Mode::kChordIntegrate: return nearestTf ? discontinuous : continuous;
    default: return discontinuous;
  }
}

bool hasNearestTexture(const TransferFunction& tf) {
  if (const TextureTf* t = std::get_if<TextureTf>(&tf)) return t->filter == TfFilter::kNearest;
  if (const ProductTf* p = std::get_if<ProductTf>(&tf))
    for (const ProductFactor& f : p->factors)
      if (const TextureTf* t = std::get_if<TextureTf>(&f.tf); t && t->filter == TfFilter::kNearest) return true;
  return false;
}

/// One scene on the GPU and on the CPU float path, compared (RGBA, threshold kFlipThreshold)
/// with the mode's tolerance.
struct GpuCpuPair {
  Film gpu, cpu;
  RenderStats gpuStats, cpuStats;
  ImageMetrics metrics;
  Tolerance tol{};
};

void renderBoth(gpu::GpuRenderer& renderer, const Scene& scene, GpuCpuPair& out) {
  Expected<Film> g = renderer.render(scene, &out.gpuStats);
  ASSERT_TRUE(g) << g.status().message();
  out.gpu = *g;
  Scene cpuScene = scene;
  cpuScene.render.precision = Precision::kFloat;
  // The GLSL path does not skip; the CPU path skips without changing a pixel (I7) but with
  // fewer TF samples, so the work counters compare with skipping off.
  cpuScene.render.skipping.empty = cpuScene.render.skipping.monotonic = false;
  Expected<Film> cpu = render(cpuScene, &out.cpuStats);
  ASSERT_TRUE(cpu) << cpu.status().message();
  out.cpu = *cpu;
  MetricOptions mo;
  mo.threshold = kFlipThreshold;
  Expected<ImageMetrics> m = computeMetrics(out.gpu, out.cpu, mo);
  ASSERT_TRUE(m) << m.status().message();
  out.metrics = *m;
  out.tol = toleranceFor(scene.render.mode, hasNearestTexture(scene.tf));
}

void expectWithinTolerance(const GpuCpuPair& p) {
  if (p.tol.fractionAbove == 0.0) {
    EXPECT_LE(p.metrics.maxAbs, p.tol.maxAbs) << p.tol.why;
  }
  EXPECT_LE(p.metrics.rmse, p.tol.rmse) << p.tol.why;
  EXPECT_LE(p.metrics.fracAbove, p.tol.fractionAbove) << p.tol.why;
}

TEST(GpuConformance, EveryGpuModeMatchesTheCpuFloatPath) {
  REQUIRE_GL(gpu);
  Expected<eval::ConformanceSuite> suite = eval::loadConformanceSuite(std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance");
  ASSERT_TRUE(suite) << suite.status().message();
  std::map<Mode, int> covered;
  for (const eval::ConformanceScene& c : suite->scenes) {
    const Scene scene = loadFile(c.sceneFile);
    if (!gpu::gpuSupportsMode(scene.render.mode)) continue;
    SCOPED_TRACE(c.name);
    GpuCpuPair p;
    renderBoth(*gpu, scene, p);
    if (HasFatalFailure()) return;
    const ImageMetrics* m = &p.metrics;
    const Tolerance& tol = p.tol;
    const RenderStats &gpuStats = p.gpuStats, &cpuStats = p.cpuStats;
    std::printf("[gpu-vs-cpu-float] %-34s max %.2e  rmse %.2e  above %.4f  (%s)\n", c.name.c_str(), m->maxAbs,
                m->rmse, m->fracAbove, tol.why);
    expectWithinTolerance(p);
    // The same rays, lattice and segments (the ray setup is shared, in double): the counts
    // agree exactly. TF samples per segment come from ⌈chord length/Δs⌉ in float, which a
    // last-ulp difference can move by one (equal on llvmpipe at 64²; 7 of 7.7e7 at 512²).
    EXPECT_EQ(gpuStats.rays, cpuStats.rays);
    EXPECT_EQ(gpuStats.raysHit, cpuStats.raysHit);
    EXPECT_EQ(gpuStats.segments, cpuStats.segments);
    EXPECT_NEAR(double(gpuStats.samples), double(cpuStats.samples), 1e-4 * double(cpuStats.samples));
    ++covered[scene.render.mode];
  }
  for (Mode mode : gpu::gpuModes()) EXPECT_GT(covered[mode], 0) << "no conformance scene for GPU mode " << modeName(mode);
}

// What the conformance scenes leave out: the other shading normal rules, derived TF axes,
// analytic fields, the peer opacity laws and corrections, early termination over a background,
// a 4-D product of two 2-D textures, boxes, sup-of-Gaussians in postclass, the spline and
// chord-stepping options, preint's nearest lookup and approximate colours, and peak1d's and
// peak-separable's options. Each variant is a conformance scene with a JSON merge patch; the
// tolerance is the mode's, as above.
TEST(GpuConformance, OptionVariantsMatchTheCpuFloatPath) {
  REQUIRE_GL(gpu);
  const std::string dir = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/";
  struct Variant {
    const char* name;
    const char* scene;
    const char* patch;
  };
  const Variant variants[] = {
      {"shading, TF-sensitivity normal (M = 2)", "postclass_2d_lobes", R"({"render": {"shading": {"model": "blinn-phong"}}})"},
      {"shading, tf-gradient normal", "postclass_2d_lobes", R"({"render": {"shading": {"model": "blinn-phong", "normal": "tf-gradient"}}})"},
      {"shading, average normal", "postclass_2d_lobes", R"({"render": {"shading": {"model": "blinn-phong", "normal": "average", "ks": 0.5, "shininess": 8}}})"},
      {"gradient-magnitude axis", "postclass_2d_lobes", R"({"tf_space": [{"channel": "ml", "range": [0, 1]}, {"gradient_magnitude_of": "ml"}]})"},
      {"inverse gradient-magnitude axis, shaded", "chord_integrate_3d_lobes",
       R"({"tf_space": [{"channel": "mixture_fraction", "range": [0, 1]}, {"gradient_magnitude_of": "entropy"}, {"inverse_gradient_magnitude_of": "entropy"}], "render": {"shading": {"model": "blinn-phong", "gradient": "vorticity"}}})"},
      {"analytic Marschner-Lobb fields", "postclass_1d_pwl_shaded", R"({"volume": {"sampled": false}})"},
      {"analytic sphere, peak1d Diracs", "peak1d_dirac_sphere_ortho", R"({"volume": {"sampled": false}})"},
      {"ospray law", "postclass_1d_pwl_shaded", R"({"render": {"opacity_law": "ospray", "ospray_density_scale": 0.7}})"},
      {"voreen law", "postclass_2d_lobes", R"({"render": {"opacity_law": "voreen"}})"},
      {"inviwo law", "postclass_2d_lobes", R"({"render": {"opacity_law": "inviwo"}})"},
      {"pow correction", "chord_integrate_3d_lobes", R"({"render": {"opacity_correction": "pow"}})"},
      {"no correction", "preclass_2d_lobes", R"({"render": {"opacity_correction": "none"}})"},
      {"ERT 0.05 over a background", "postclass_1d_pwl_shaded", R"({"render": {"ert": 0.05, "background": [0.2, 0.3, 0.4]}})"},
      {"preint nearest lookup", "preint_1d_table", R"({"render": {"preint": {"lookup": "nearest"}}})"},
      {"preint engel colour", "preint_1d_table", R"({"render": {"preint": {"color": "engel"}, "shading": {"model": "blinn-phong"}}})"},
      {"spline paper-literal, polygon length, literal stepping", "peak_spline_2d_texture",
       R"({"render": {"spline_tangents": "paper-literal", "spline_length": "polygon-length", "chord_stepping": "literal"}})"},
      {"peak-chord shaded, TF-sensitivity normal", "peak_chord_2d_lobes_corrected", R"({"render": {"shading": {"model": "blinn-phong"}}})"},
      {"peak1d replaces regular, corrected opacity", "peak1d_pwl", R"({"render": {"peak_opacity": "corrected", "peak1d": {"peak_replaces_regular": true, "max_peaks": 3}}})"},
      {"peak-separable reference bisection, shaded", "peak_separable_supgauss", R"({"render": {"bisection_solver": "reference", "shading": {"model": "blinn-phong"}}})"},
      {"peak-slab shaded over a background", "peak_slab_2d_texture", R"({"render": {"background": [0.1, 0.1, 0.1]}})"},
      {"postclass sup-of-Gaussians", "peak_separable_supgauss", R"({"render": {"mode": "postclass", "dt": 0.5}})"},
      {"postclass boxes", "postclass_2d_lobes",
       R"({"transfer_function": {"type": "box", "alpha": "extinction", "lobes": null, "boxes": [{"lo": [0.6, 0.3], "hi": [0.7, 0.7], "height": 0.8, "color": [1, 0.5, 0.2]}, {"lo": [0.3, 0.2], "hi": [0.4, 0.4], "height": 0.3, "color": [0.2, 0.5, 1]}]}})"},
      {"4-D product of two 2-D textures", "postclass_3d_lobes",
       R"({"tf_space": [{"channel": "mixture_fraction", "range": [0, 1]}, {"channel": "entropy", "range": [0, 1]}, {"channel": "vorticity", "range": [0, 1]}, {"channel": "mixture_fraction_2", "range": [0, 1]}],
           "transfer_function": {"type": "product", "alpha": null, "effective_resolution": null, "lobes": null, "factors": [
             {"axes": [0, 1], "type": "gaussian", "alpha": "extinction", "rasterize": 64, "filter": "linear", "lobes": [{"mean": [0.5, 0.5], "sigma": [0.05, 0.3], "height": 1.2, "color": [1, 0.7, 0.2]}]},
             {"axes": [2, 3], "type": "gaussian", "alpha": "extinction", "rasterize": 32, "filter": "linear", "lobes": [{"mean": [0.6, 0.5], "sigma": [0.4, 0.4], "height": 3, "color": [0.2, 0.5, 1]}]}]}})"},
  };
  for (const Variant& v : variants) {
    SCOPED_TRACE(v.name);
    const Scene scene = loadFile(dir + v.scene + ".json", Json::parse(v.patch));
    GpuCpuPair p;
    renderBoth(*gpu, scene, p);
    if (HasFatalFailure()) return;
    const ImageMetrics* m = &p.metrics;
    double maxAlpha = 0.0;
    for (std::size_t i = 3; i < p.cpu.rgba.size(); i += 4) maxAlpha = std::max(maxAlpha, p.cpu.rgba[i]);
    EXPECT_GT(maxAlpha, 0.05) << "the variant renders (almost) nothing: it would pass vacuously";
    std::printf("[gpu-variant] %-56s max %.2e  rmse %.2e  above %.4f  (max alpha %.2f)\n", v.name, m->maxAbs, m->rmse,
                m->fracAbove, maxAlpha);
    expectWithinTolerance(p);
    EXPECT_EQ(p.gpuStats.segments, p.cpuStats.segments);
    EXPECT_EQ(p.gpuStats.terminatedEarly, p.cpuStats.terminatedEarly);
  }
}

// texelFetch with the CPU's lerp order (GpuOptions::exactTrilinear) removes the texture unit's
// rounding: continuous scenes then agree to a few ulp of their values.
TEST(GpuConformance, ExactTrilinearAgreesAtRoundingLevel) {
  REQUIRE_GL(shared);
  gpu::GpuOptions o;
  o.exactTrilinear = true;
  Expected<std::unique_ptr<gpu::GpuRenderer>> r = gpu::GpuRenderer::create(o);
  ASSERT_TRUE(r) << r.status().message();
  for (const char* name : {"postclass_1d_pwl_shaded", "preclass_2d_lobes", "chord_integrate_3d_lobes"}) {
    SCOPED_TRACE(name);
    const Scene scene = loadFile(std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/" + name + ".json");
    Expected<Film> g = (*r)->render(scene);
    ASSERT_TRUE(g) << g.status().message();
    const ImageDiff d = compareRgba(*g, renderCpuFloat(scene));
    std::printf("[gpu-exact-trilinear] %-26s max %.2e  rmse %.2e\n", name, d.maxAbs, d.rmse);
    EXPECT_LE(d.maxAbs, 2e-5);  // measured ≤ 2.7e-6 (exp/log and FMA differences only)
  }
}

// ---- node-centred sampling ----------------------------------------------------------------

// Trilinear reconstruction of an affine field is exact, so a grid-sampled ramp rendered on the
// GPU (GL_LINEAR with the node-centred mapping of §1.2) must match the CPU's analytic ramp up to
// float rounding. OpenGL's default mapping (texcoord x/N: the box [−½, N − ½] voxels) would
// shift every value by half a voxel; the same shift applied on the CPU (origin moved by h/2)
// changes the image by orders of magnitude more than the bound, so the test would see it.
TEST(GpuSampling, NodeCentredLookupIsExactOnAnAffineRamp) {
  REQUIRE_GL(gpu);
  auto scene = [](bool sampled, double originShift) {
    return std::string(R"({"peakcast": 1,
      "volume": {"generator": "ramp", "gradient": [1, 0.5, 0.25], "dims": [17, 13, 11], "sampled": )") +
           (sampled ? "true" : "false") + R"(, "origin": [)" + test::num(originShift) + R"(, 0, 0]},
      "tf_space": [{"channel": "value", "range": [0, 1]}],
      "transfer_function": {"type": "piecewise-linear", "alpha": "opacity", "resolution": 4096, "filter": "linear",
                            "points": [[0, 0, [1, 0, 0]], [1, 0.08, [0, 0, 1]]]},
      "camera": {"eye": [40, 30, 28], "target": [8, 6, 5], "up": [0, 0, 1], "fov_deg": 30, "size": [48, 40]},
      "render": {"mode": "postclass", "dt": 0.5, "tag_rule": "mid"}})";
  };
  const Scene grid = loadText(scene(true, 0.0));
  Expected<Film> g = gpu->render(grid);
  ASSERT_TRUE(g) << g.status().message();
  const Film analytic = renderCpuFloat(loadText(scene(false, 0.0)));
  const ImageDiff d = compareRgba(*g, analytic);
  // Measured 5.4e-7 on llvmpipe (float rounding of positions and lerps; the shift: 6e-2). On NVIDIA the
  // texture unit's 8-bit weights add up to 1/512 of a voxel's value step (here 1/16 of the
  // range → 1.2e-4 in u); exact_trilinear removes that.
  EXPECT_LE(d.maxAbs, 2e-5);
  // The half-voxel shift, for scale.
  const Film shifted = renderCpuFloat(loadText(scene(true, 0.5)));
  const ImageDiff s = compareRgba(shifted, analytic);
  std::printf("[gpu-ramp] GPU grid vs CPU analytic max %.2e; a half-voxel shift gives %.2e\n", d.maxAbs, s.maxAbs);
  EXPECT_GE(s.maxAbs, 20 * 2e-5) << "the ramp scene is not sensitive to a half-voxel shift";
}

// ---- render.volume_box opengl-half-texel (§1.2) ------------------------------------------

const char* const kHalfTexel = R"({"render": {"volume_box": "opengl-half-texel"}})";

// The compatibility box on the GPU: the texture unit with OpenGL's own cell-centred
// coordinate (p − box_lo)/(N h) and CLAMP_TO_EDGE, the exact path with the CPU's clamped
// index, analytic fields at the clamped point, stencils clamped into the larger box — against
// the CPU float path under the same option, with the mode's tolerance. Each variant must also
// differ from its node-box render, so the option is seen.
TEST(GpuSampling, HalfTexelBoxMatchesTheCpuFloatPath) {
  REQUIRE_GL(gpu);
  gpu::GpuOptions exactOptions;
  exactOptions.exactTrilinear = true;
  Expected<std::unique_ptr<gpu::GpuRenderer>> exact = gpu::GpuRenderer::create(exactOptions);
  ASSERT_TRUE(exact) << exact.status().message();
  const std::string dir = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/";
  struct Variant {
    const char* scene;
    const char* extra;  // merged after the option
  };
  const Variant variants[] = {
      {"postclass_1d_pwl_shaded", nullptr},
      {"postclass_1d_pwl_shaded", R"({"volume": {"sampled": false}})"},  // analytic, clamped point
      {"preclass_2d_lobes", nullptr},
      {"chord_integrate_3d_lobes", nullptr},
      {"postclass_2d_lobes", R"({"render": {"shading": {"model": "blinn-phong", "normal": "tf-gradient"}}})"},
      {"postclass_2d_lobes", R"({"tf_space": [{"channel": "ml", "range": [0, 1]}, {"gradient_magnitude_of": "ml"}]})"},
      {"peak_chord_2d_lobes_corrected", nullptr},
      {"peak1d_pwl", nullptr},
  };
  for (const Variant& v : variants) {
    const std::string label = std::string(v.scene) + (v.extra ? std::string(" + ") + v.extra : std::string());
    SCOPED_TRACE(label);
    Json patch = Json::parse(kHalfTexel);
    if (v.extra) patch.merge_patch(Json::parse(v.extra));
    const Scene scene = loadFile(dir + v.scene + ".json", patch);
    ASSERT_EQ(scene.render.volumeBox, VolumeBox::kOpenGlHalfTexel);
    GpuCpuPair p;
    renderBoth(*gpu, scene, p);
    if (HasFatalFailure()) return;
    expectWithinTolerance(p);
    EXPECT_EQ(p.gpuStats.segments, p.cpuStats.segments);
    EXPECT_EQ(p.gpuStats.raysHit, p.cpuStats.raysHit);
    Expected<Film> e = (*exact)->render(scene);
    ASSERT_TRUE(e) << e.status().message();
    const ImageDiff de = compareRgba(*e, p.cpu);
    if (p.tol.fractionAbove == 0.0) {
      EXPECT_LE(de.maxAbs, 2e-5);  // as ExactTrilinearAgreesAtRoundingLevel
    }
    Scene nodeScene = scene;
    nodeScene.render.volumeBox = VolumeBox::kNode;
    const ImageDiff dn = compareRgba(renderCpuFloat(nodeScene), p.cpu);
    std::printf("[gpu-half-texel] %-70s max %.2e  rmse %.2e  exact-trilinear max %.2e  (vs node box %.2e)\n",
                label.c_str(), p.metrics.maxAbs, p.metrics.rmse, de.maxAbs, dn.maxAbs);
    EXPECT_GT(dn.maxAbs, 1e-3) << "the option does not change this image: the variant would pass vacuously";
  }
}

// A scene of its own (no conformance reference): the affine ramp of the node-centred test
// under the half-texel box, seen from a camera that also looks through the shell. The
// clamp-to-edge of an affine grid is the affine field at the point clamped onto the node hull,
// which is what the CPU's analytic ramp reads under the option, so the GPU's grid texture
// (GL's own cell-centred coordinate and CLAMP_TO_EDGE) must match it up to float rounding.
TEST(GpuSampling, HalfTexelShellOfAnAffineRampMatchesTheAnalyticRamp) {
  REQUIRE_GL(gpu);
  auto scene = [](bool sampled, const char* box) {
    return std::string(R"({"peakcast": 1,
      "volume": {"generator": "ramp", "gradient": [1, 0.5, 0.25], "dims": [9, 7, 6], "sampled": )") +
           (sampled ? "true" : "false") + R"(},
      "tf_space": [{"channel": "value", "range": [0, 1]}],
      "transfer_function": {"type": "piecewise-linear", "alpha": "opacity", "resolution": 4096, "filter": "linear",
                            "points": [[0, 0.05, [1, 0, 0]], [1, 0.3, [0, 0, 1]]]},
      "camera": {"eye": [22, 17, 14], "target": [4, 3, 2.5], "up": [0, 0, 1], "fov_deg": 34, "size": [48, 40]},
      "render": {"mode": "postclass", "dt": 0.25, "tag_rule": "mid", "volume_box": ")" + box + R"(",
                 "shading": {"model": "blinn-phong"}}})";
  };
  const Scene grid = loadText(scene(true, "opengl-half-texel"));
  Expected<Film> g = gpu->render(grid);
  ASSERT_TRUE(g) << g.status().message();
  const Film analytic = renderCpuFloat(loadText(scene(false, "opengl-half-texel")));
  const Film cpuGrid = renderCpuFloat(grid);
  const ImageDiff d = compareRgba(*g, analytic);
  const ImageDiff dc = compareRgba(cpuGrid, analytic);
  const ImageDiff dn = compareRgba(renderCpuFloat(loadText(scene(true, "node"))), analytic);
  std::printf("[gpu-half-texel-ramp] GPU grid vs CPU analytic max %.2e, CPU grid vs analytic %.2e; node box differs by %.2e\n",
              d.maxAbs, dc.maxAbs, dn.maxAbs);
  EXPECT_LE(dc.maxAbs, 2e-5);
  EXPECT_LE(d.maxAbs, 2e-5);
  EXPECT_GE(dn.maxAbs, 20 * 2e-5) << "the scene does not see the shell";
}

// ---- GPU probe ------------------------------------------------------------------------------

// `probe --backend gpu`: the probed invocation's debug records against the CPU float probe of
// the same pixel — the same ray (t_in, t_out, lattice, shared in double), the same segments
// (t0, t1 bit for bit: the breakpoints are rounded once from the same doubles), f0/f1 and α
// within float rounding (or, for discontinuous modes, at most one flipped segment) — and the
// probe's result is the GPU-rendered pixel bit for bit.
TEST(GpuProbe, SegmentsMatchTheCpuFloatProbeAndTheResultIsTheRenderedPixel) {
  REQUIRE_GL(gpu);
  const std::string dir = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/";
  struct Case {
    const char* scene;
    const char* patch;
  };
  const Case cases[] = {
      {"postclass_1d_pwl_shaded", nullptr},
      {"postclass_2d_lobes", kHalfTexel},
      {"chord_integrate_3d_lobes", nullptr},
      {"preint_1d_table", nullptr},
      {"peak_spline_2d_texture", nullptr},
      {"peak1d_pwl", kHalfTexel},
      {"peak_dda_2d_nearest", nullptr},
  };
  const int pixels[][2] = {{32, 32}, {20, 41}, {45, 17}, {0, 0}};
  std::size_t segmentsCompared = 0;
  double maxAlpha = 0.0, maxF = 0.0, maxRgba = 0.0;
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.scene) + (c.patch ? " + half-texel" : ""));
    const Scene scene = loadFile(dir + c.scene + ".json", c.patch ? Json::parse(c.patch) : Json());
    Scene cpuScene = scene;
    cpuScene.render.precision = Precision::kFloat;
    Expected<Film> film = gpu->render(scene);
    ASSERT_TRUE(film) << film.status().message();
    const bool continuous = toleranceFor(scene.render.mode, hasNearestTexture(scene.tf)).fractionAbove == 0.0;
    for (const auto& px : pixels) {
      SCOPED_TRACE("pixel " + std::to_string(px[0]) + "," + std::to_string(px[1]));
      Expected<ProbeResult> g = gpu->probe(scene, px[0], px[1]);
      ASSERT_TRUE(g) << g.status().message();
      Expected<ProbeResult> cpu = probePixel(cpuScene, px[0], px[1]);
      ASSERT_TRUE(cpu) << cpu.status().message();
      EXPECT_EQ(g->backend, "gpu");
      EXPECT_EQ(g->origin, cpu->origin);
      EXPECT_EQ(g->direction, cpu->direction);
      ASSERT_EQ(g->hit, cpu->hit);
      const std::size_t idx = std::size_t(px[1]) * film->width + px[0];
      for (int k = 0; k < 4; ++k) EXPECT_EQ(g->rgba[std::size_t(k)], film->rgba[4 * idx + std::size_t(k)]) << "channel " << k;
      EXPECT_EQ(g->samples, film->samples[idx]);
      if (!cpu->hit) {
        EXPECT_TRUE(g->segments.empty());
        continue;
      }
      EXPECT_EQ(g->tIn, cpu->tIn);
      EXPECT_EQ(g->tOut, cpu->tOut);
      EXPECT_EQ(g->kFirst, cpu->kFirst);
      EXPECT_EQ(g->kLast, cpu->kLast);
      EXPECT_FALSE(g->segmentsTruncated);
      ASSERT_EQ(g->segments.size(), cpu->segments.size());
      EXPECT_EQ(g->segmentCount, std::int64_t(cpu->segments.size()));
      int flips = 0;
      for (std::size_t i = 0; i < g->segments.size(); ++i) {
        const ProbeSegment &a = g->segments[i], &b = cpu->segments[i];
        ASSERT_EQ(a.index, b.index);
        ASSERT_EQ(a.t0, b.t0) << "segment " << i;
        ASSERT_EQ(a.t1, b.t1) << "segment " << i;
        EXPECT_EQ(a.ell, b.ell);
        EXPECT_EQ(a.last, b.last);
        EXPECT_EQ(a.hasStencil, b.hasStencil);
        ASSERT_EQ(a.f0.size(), b.f0.size());
        for (std::size_t m = 0; m < a.f0.size(); ++m) {
          maxF = std::max({maxF, std::abs(a.f0[m] - b.f0[m]), std::abs(a.f1[m] - b.f1[m])});
          EXPECT_NEAR(a.f0[m], b.f0[m], 1e-5);
          EXPECT_NEAR(a.f1[m], b.f1[m], 1e-5);
        }
        if (a.hasStencil) {
          EXPECT_EQ(a.tm1, b.tm1);
          EXPECT_EQ(a.t2, b.t2);
        }
        const double dAlpha = std::abs(a.alpha - b.alpha);
        maxAlpha = std::max(maxAlpha, dAlpha);
        if (dAlpha > 1e-4) ++flips;
        EXPECT_NEAR(a.transmittance, b.transmittance, continuous ? 1e-4 : 1.0);
        ++segmentsCompared;
      }
      EXPECT_LE(flips, continuous ? 0 : 1);
      for (int k = 0; k < 4; ++k) maxRgba = std::max(maxRgba, std::abs(g->rgba[std::size_t(k)] - cpu->rgba[std::size_t(k)]));
      if (continuous) {
        for (int k = 0; k < 4; ++k) EXPECT_NEAR(g->rgba[std::size_t(k)], cpu->rgba[std::size_t(k)], 1e-4);
      }
    }
  }
  std::printf("[gpu-probe] %zu segments compared: max |Δα| %.2e, max |Δf| %.2e, max |Δrgba| GPU vs CPU float %.2e\n",
              segmentsCompared, maxAlpha, maxF, maxRgba);
  EXPECT_GT(segmentsCompared, 100u);
}

TEST(GpuProbe, RecordsAreBoundedAndTruncationIsReported) {
  REQUIRE_GL(gpu);
  const Scene scene = loadFile(std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/postclass_1d_pwl_shaded.json");
  Expected<ProbeResult> full = gpu->probe(scene, 32, 32);
  Expected<ProbeResult> cut = gpu->probe(scene, 32, 32, 3);
  ASSERT_TRUE(full && cut);
  ASSERT_GT(full->segments.size(), 3u);
  EXPECT_FALSE(full->segmentsTruncated);
  EXPECT_TRUE(cut->segmentsTruncated);
  EXPECT_EQ(cut->segments.size(), 3u);
  EXPECT_EQ(cut->segmentCount, std::int64_t(full->segments.size()));
  EXPECT_EQ(cut->rgba, full->rgba);  // truncation bounds the records, never the march
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(cut->segments[i].alpha, full->segments[i].alpha);
  Expected<ProbeResult> outside = gpu->probe(scene, 64, 0);
  ASSERT_FALSE(outside);
  EXPECT_EQ(outside.status().code(), ErrorCode::kBadInput);
}

TEST(GpuCli, ProbeBackendGpuWritesTheGlslTraceWithTheVolumeBox) {
  REQUIRE_GL(gpu);
  test::TempDir dir;
  const std::string scene = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/peak_chord_1d_pwl.json";
  const test::CliResult r = test::runCli("probe " + scene + " --pixel 30,33 --backend gpu --volume-box opengl-half-texel -o " +
                                         dir.file("gpu.json"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Json j = Json::parse(test::readText(dir.file("gpu.json")));
  EXPECT_EQ(j.at("backend"), "gpu");
  EXPECT_EQ(j.at("precision"), "float");
  EXPECT_EQ(j.at("render").at("volume_box"), "opengl-half-texel");
  EXPECT_EQ(j.at("segments_null_fields"), Json::array({"peaks"}));
  ASSERT_FALSE(j.at("segments").empty());
  EXPECT_TRUE(j.at("segments")[0].at("peaks").is_null());
  const test::CliResult cpu = test::runCli("probe " + scene + " --pixel 30,33 --precision float --volume-box opengl-half-texel -o " +
                                           dir.file("cpu.json"));
  ASSERT_EQ(cpu.exitCode, 0) << cpu.output;
  const Json c = Json::parse(test::readText(dir.file("cpu.json")));
  EXPECT_EQ(c.at("backend"), "cpu");
  EXPECT_EQ(c.at("ray").at("segment_count"), j.at("ray").at("segment_count"));
  EXPECT_EQ(c.at("ray").at("t_in"), j.at("ray").at("t_in"));
  const test::CliResult bad = test::runCli("probe " + scene + " --pixel 30,33 --volume-box cell");
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_NE(bad.output.find("--volume-box"), std::string::npos) << bad.output;
}

// ---- determinism, errors, CLI ---------------------------------------------------------------

TEST(GpuRenderer, RendersAreDeterministic) {
  REQUIRE_GL(gpu);
  const Scene scene = loadFile(std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/peak_spline_2d_texture.json");
  Expected<Film> a = gpu->render(scene);
  Expected<Film> b = gpu->render(scene);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->rgba, b->rgba);
  EXPECT_EQ(a->samples, b->samples);
  for (std::size_t i = 0; i < a->depth.size(); ++i)
    ASSERT_TRUE(a->depth[i] == b->depth[i] || (std::isinf(a->depth[i]) && std::isinf(b->depth[i]))) << i;
  // A smaller dispatch tile covers the image with other workgroups: same pixels.
  gpu::GpuOptions o;
  o.tileSize = 24;
  Expected<Film> c = gpu::renderGpu(scene, o);
  ASSERT_TRUE(c) << c.status().message();
  EXPECT_EQ(a->rgba, c->rgba);
}

TEST(GpuContext, AnImpossibleVersionIsAClearFailure) {
  gpu::GpuOptions o;
  o.context.major = 9;
  o.context.minor = 9;
  Expected<std::unique_ptr<gpu::GpuRenderer>> r = gpu::GpuRenderer::create(o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::kFailure);  // exit code 1
  EXPECT_NE(r.status().message().find("no OpenGL 9.9 core-profile context"), std::string::npos) << r.status().message();
  // Every platform tried gives its reason.
  EXPECT_NE(r.status().message().find("OSMesa"), std::string::npos) << r.status().message();
  // Too old for compute shaders: refused before any library is opened.
  o.context.major = 4;
  o.context.minor = 1;
  Expected<std::unique_ptr<gpu::GpuRenderer>> old = gpu::GpuRenderer::create(o);
  ASSERT_FALSE(old);
  EXPECT_NE(old.status().message().find("4.3"), std::string::npos);
}

TEST(GpuContext, EglSurfacelessRendersTheSameAsOsmesa) {
  REQUIRE_GL(gpu);
  gpu::GpuOptions o;
  o.context.platform = gpu::GlPlatform::kEglSurfaceless;
  Expected<std::unique_ptr<gpu::GpuRenderer>> egl = gpu::GpuRenderer::create(o);
  if (!egl) GTEST_SKIP() << "no EGL surfaceless context here: " << egl.status().message();
  const Scene scene = loadFile(std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/postclass_1d_pwl_shaded.json");
  gpu::GpuInfo info;
  Expected<Film> a = (*egl)->render(scene, nullptr, &info);
  ASSERT_TRUE(a) << a.status().message();
  EXPECT_EQ(info.platform, "egl-surfaceless");
  Expected<Film> b = gpu->render(scene);
  ASSERT_TRUE(b);
  const ImageDiff d = compareRgba(*a, *b);
  EXPECT_LE(d.maxAbs, 1e-5) << "EGL gave " << info.renderer;  // the same llvmpipe: identical in practice
}

// Every DVR mode has a GLSL integrator; what is not a DVR mode (the isosurface-mesh oracle) is
// bad input naming the GPU's modes.
TEST(GpuRenderer, EveryDvrModeIsOnTheGpuAndTheOracleIsRefused) {
  for (const ModeInfo& m : kModes) EXPECT_TRUE(gpu::gpuSupportsMode(m.mode)) << m.name;
  REQUIRE_GL(gpu);
  Scene scene = loadFile(std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/peak_dda_2d_nearest.json");
  scene.render.isosurfaceMesh = true;
  Expected<Film> f = gpu->render(scene);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.status().code(), ErrorCode::kBadInput);
  EXPECT_NE(f.status().message().find(gpu::gpuModeList()), std::string::npos) << f.status().message();
}

// The whole conformance suite on the GLSL path through the command line passes `check`.
TEST(GpuCli, ConformanceRenderBackendGpuPassesTheSuite) {
  REQUIRE_GL(gpu);
  test::TempDir dir;
  test::CliResult r = test::runCli("conformance render " + dir.file("impl") + " --backend gpu -q");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(Json::parse(test::readText(dir.file("impl/MANIFEST.json"))).at("backend"), "gpu");
  r = test::runCli("conformance check " + dir.file("impl") + " -o " + dir.file("report"));
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("24 of 24 scenes pass"), std::string::npos) << r.output;
  r = test::runCli("conformance render " + dir.file("x") + " --backend gpu --gl-platform nonsense -q");
  EXPECT_EQ(r.exitCode, 2) << r.output;
}

// A sweep with backend ["cpu", "gpu"]: GPU rows beside the CPU float rows, with the same
// errors against the truth up to float rounding, and H1 judged on the GLSL path.
TEST(GpuCli, SweepGpuRowsBesideCpuRows) {
  REQUIRE_GL(gpu);
  test::TempDir dir;
  const std::string scenes = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/";
  const Json spec{{"peakcast_sweep", 1}, {"name", "gpu"}, {"scenes", {scenes + "peak_chord_1d_pwl.json"}},
                  {"size", {24, 24}}, {"modes", {"postclass", "peak-chord"}}, {"dt", {1.0, 2.0}}, {"ds", {2.0}},
                  {"precision", {"float"}}, {"backend", {"cpu", "gpu"}}, {"repeats", 1}, {"warmup", 0},
                  {"ground_truth", {{"method", "halving"}, {"tolerance", 0.01}, {"max_levels", 4}}}};
  test::writeText(dir.file("spec.json"), spec.dump());
  const test::CliResult r = test::runCli("sweep " + dir.file("spec.json") + " -o " + dir.file("out") + " -q");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  Expected<std::vector<eval::ResultRow>> rows = eval::readResults(dir.file("out/results.csv"));
  ASSERT_TRUE(rows) << rows.status().message();
  ASSERT_EQ(rows->size(), 8u);
  int pairs = 0;
  for (const eval::ResultRow& g : *rows) {
    if (g.backend != "gpu") continue;
    EXPECT_EQ(g.precision, "float");
    for (const eval::ResultRow& c : *rows)
      if (c.backend == "cpu" && c.mode == g.mode && c.dt == g.dt) {
        ++pairs;
        EXPECT_NEAR(g.rmse, c.rmse, 1e-4) << g.key;
        EXPECT_EQ(g.segments, c.segments) << g.key;
      }
  }
  EXPECT_EQ(pairs, 4);
  const std::string claims = test::readText(dir.file("out/claims.md"));
  EXPECT_NE(claims.find("gpu time ratio at equal Δt"), std::string::npos) << claims;
  EXPECT_NE(claims.find("cpu time ratio"), std::string::npos) << claims;
}

TEST(GpuCli, RenderBackendGpuWritesTheSameOutputsWithTheGlStrings) {
  REQUIRE_GL(gpu);
  test::TempDir dir;
  const std::string scene = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/preint_1d_table.json";
  const test::CliResult r = test::runCli("render " + scene + " -o " + dir.file("out.exr") + " --backend gpu -q");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Json j = Json::parse(test::readText(dir.file("out.json")));
  EXPECT_EQ(j.at("backend"), "gpu");
  EXPECT_FALSE(j.at("gpu").at("renderer").get<std::string>().empty());
  EXPECT_FALSE(j.at("gpu").at("version").get<std::string>().empty());
  EXPECT_EQ(j.at("gpu").at("precision"), "float");
  EXPECT_EQ(j.at("gpu").at("exact_trilinear"), false);
  EXPECT_TRUE(std::filesystem::exists(dir.file("out.png")));
  const test::CliResult exact =
      test::runCli("render " + scene + " -o " + dir.file("exact.exr") + " --backend gpu --gpu-exact-trilinear -q");
  ASSERT_EQ(exact.exitCode, 0) << exact.output;
  EXPECT_EQ(Json::parse(test::readText(dir.file("exact.json"))).at("gpu").at("exact_trilinear"), true);
  // The oracle is not a GPU mode: exit 2 (bad input) before anything is rendered.
  const std::string sphere = std::string(PEAKCAST_SOURCE_DIR) + "/eval/conformance/scenes/peak1d_dirac_sphere_ortho.json";
  const test::CliResult bad =
      test::runCli("render " + sphere + " -o " + dir.file("iso.exr") + " --backend gpu --mode isosurface-mesh -q");
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("iso.exr")));
}

// The host's #include expansion and the log mapping: a compiler message names the shader file
// and line it came from, and the C++-only prelude of pc_shared.h never reaches GLSL.
TEST(GpuShaders, IncludesExpandAndLogsNameFileAndLine) {
  const std::map<std::string, std::string> files{
      {"main.glsl", "#include \"a.glsl\"\nvoid main() {\n  broken;\n}\n"},
      {"a.glsl", "#ifdef __cplusplus\n#include \"cpp_only.h\"\n#else\n#define A 1\n#endif\nfloat a() { return 1.0; }\n"}};
  Expected<gpu::ExpandedSource> src = gpu::expandShader("main.glsl", files, "#define X 1");
  ASSERT_TRUE(src) << src.status().message();
  EXPECT_EQ(src->text.find("cpp_only.h"), std::string::npos);
  EXPECT_NE(src->text.find("#define A 1"), std::string::npos);
  ASSERT_EQ(src->files.size(), 2u);
  EXPECT_EQ(src->files[1], "a.glsl");
  const std::string mesa = gpu::mapShaderLog("0:3(3): error: `broken' undeclared\n", *src, files);
  EXPECT_NE(mesa.find("main.glsl:3:3: error: `broken' undeclared"), std::string::npos) << mesa;
  EXPECT_NE(mesa.find("  broken;"), std::string::npos) << mesa;  // the offending line
  const std::string nv = gpu::mapShaderLog("1(6) : error C1008: undefined variable\n", *src, files);
  EXPECT_NE(nv.find("a.glsl:6: error C1008"), std::string::npos) << nv;
  Expected<gpu::ExpandedSource> bad = gpu::expandShader("x.glsl", {{"x.glsl", "#include \"missing.glsl\"\n"}}, "");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.status().message().find("x.glsl:1: #include \"missing.glsl\""), std::string::npos);
  // The caster expands with every DVR mode's own file as mode.glsl (pc_shared.h's prelude
  // dropped, its GLSL branch kept); each mode names an embedded file that defines pcIntegrate.
  std::map<std::string, std::string> all = gpu::embeddedShaderFiles();
  all["generated_scene.glsl"] = "";
  int modes = 0;
  for (const ModeInfo& m : kModes) {
    const std::string file(dispatchMode(m.mode, [](auto tag) { return glslFileOf<decltype(tag)>(); }));
    ASSERT_TRUE(all.count(file)) << m.name << ": " << file << " is not embedded";
    all["mode.glsl"] = "#include \"" + file + "\"\n";
    Expected<gpu::ExpandedSource> caster = gpu::expandShader("raycast.comp.glsl", all, "");
    ASSERT_TRUE(caster) << m.name << ": " << caster.status().message();
    EXPECT_EQ(caster->text.find("#include \"pc_prelude.h\""), std::string::npos);
    EXPECT_NE(caster->text.find("SegmentResult pcIntegrate(Segment s)"), std::string::npos) << m.name;
    ++modes;
  }
  EXPECT_EQ(modes, int(std::size(kModes)));
}

// A GLSL error surfaces as kFailure with the mapped log (compiled on the real context).
TEST(GpuShaders, ACompileErrorReportsTheShaderLog) {
  REQUIRE_GL(gpu);
  const std::map<std::string, std::string> files{
      {"bad.comp", "layout(local_size_x = 1) in;\nvoid main() {\n  float x = undefinedThing;\n}\n"}};
  Expected<gpu::ExpandedSource> src = gpu::expandShader("bad.comp", files, "");
  ASSERT_TRUE(src);
  ASSERT_TRUE(gpu->context().makeCurrent());
  Expected<GLuint> p = gpu::buildComputeProgram(gpu->context().gl(), *src, files);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.status().code(), ErrorCode::kFailure);
  EXPECT_NE(p.status().message().find("bad.comp:3"), std::string::npos) << p.status().message();
  EXPECT_NE(p.status().message().find("undefinedThing"), std::string::npos) << p.status().message();
}

#endif  // PEAKCAST_HAVE_GPU

// ---- the shared header, compiled as C++ (needs GLM only: runs without the GLSL path too) ----

// The shared ray functions are the CPU's §1.4 arithmetic bit for bit: pcPixelRay (which
// Camera::ray now calls) against the pixel-centre formula as Camera::ray computed it before, the
// slab test against std::max/std::min, and pcLatticeRange (k in a double) against the CPU's
// int64 latticeRange.
TEST(GpuShared, RayClipAndLatticeMatchTheCpuExactly) {
  auto referenceRay = [](const Camera& cam, int p, int q, glm::dvec3& origin, glm::dvec3& direction) {
    const Camera::Basis b = cam.basis();
    const double aspect = double(cam.width) / double(cam.height);
    const double s = cam.projection == Projection::kPerspective ? std::tan(cam.fovDeg * M_PI / 360.0) : cam.orthoHalfHeight;
    const double x = (2.0 * (p + 0.5) / cam.width - 1.0) * s * aspect;
    const double y = (1.0 - 2.0 * (q + 0.5) / cam.height) * s;
    if (cam.projection == Projection::kPerspective) {
      origin = cam.eye;
      direction = glm::normalize(b.forward + x * b.right + y * b.up);
    } else {
      origin = cam.eye + x * b.right + y * b.up;
      direction = b.forward;
    }
  };
  const auto referenceClip = test::referenceSlab;
  std::mt19937_64 rng(20120301);
  std::uniform_real_distribution<double> U(-50.0, 90.0);
  int rays = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Camera cam;
    cam.eye = {U(rng), U(rng), U(rng)};
    cam.target = {U(rng) * 0.1 + 16, U(rng) * 0.1 + 16, U(rng) * 0.1 + 16};
    cam.up = trial % 5 == 0 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
    cam.projection = trial % 3 == 0 ? Projection::kOrthographic : Projection::kPerspective;
    cam.fovDeg = 20.0 + trial % 50;
    cam.orthoHalfHeight = 5.0 + trial % 7;
    cam.width = 17 + trial % 5;
    cam.height = 13 + trial % 3;
    if (!cam.validate("camera")) continue;
    const gpu::PcCamera pc = gpu::pcCameraOf(cam);
    const glm::dvec3 lo(0.0), hi(31.0, 23.0, 15.0);
    for (int q = 0; q < cam.height; q += 3)
      for (int p = 0; p < cam.width; p += 2) {
        glm::dvec3 o, d, go, gd;
        referenceRay(cam, p, q, o, d);
        gpu::pcPixelRay(pc, p, q, go, gd);
        ASSERT_EQ(o, go);
        ASSERT_EQ(d, gd);
        cam.ray(p, q, go, gd);
        ASSERT_EQ(d, gd);
        double tIn, tOut, gIn, gOut;
        const bool hit = referenceClip(o, d, lo, hi, tIn, tOut);
        ASSERT_EQ(hit, gpu::pcClipRay(o, d, lo, hi, gIn, gOut));
        ASSERT_EQ(hit, clipRay(o, d, lo, hi, gIn, gOut));
        ++rays;
        if (!hit) continue;
        ASSERT_EQ(tIn, gIn);
        ASSERT_EQ(tOut, gOut);
        for (double dt : {0.1, 0.5, 1.0, 3.0, 1e3}) {
          std::int64_t kf, kl;
          double gkf, gkl;
          latticeRange(tIn, tOut, dt, kf, kl);
          gpu::pcLatticeRange(tIn, tOut, dt, gkf, gkl);
          ASSERT_EQ(double(kf), gkf);
          ASSERT_EQ(double(kl), gkl);
        }
      }
  }
  EXPECT_GT(rays, 5000);
  // Axis-parallel rays (d_m = 0) take the unconstrained / miss branch on both sides.
  for (const glm::dvec3& o : {glm::dvec3(-5, 5, 5), glm::dvec3(-5, 25, 5), glm::dvec3(5, 5, 5)}) {
    double a, b, c, e;
    const glm::dvec3 d(1, 0, 0);
    ASSERT_EQ(referenceClip(o, d, glm::dvec3(0), glm::dvec3(20), a, b), gpu::pcClipRay(o, d, glm::dvec3(0), glm::dvec3(20), c, e));
  }
}

// The GLSL-side expm1/log1p (Kahan's and Goldberg's forms over exp and log) against libm, in
// float, over the range opacity correction uses; and corr/alphaFromKappa against the CPU's.
TEST(GpuShared, StableExpm1Log1pAndOpacityCorrection) {
  float worstE = 0.0f, worstL = 0.0f;
  for (int k = -600; k <= 100; ++k) {
    const float x = std::ldexp(1.0f, k / 20) * (k % 2 ? -1.0f : 1.0f) * (1.0f + float(k % 7) / 8.0f);
    if (x > 80.0f) continue;
    const float e = gpu::pcExpm1(x), eRef = std::expm1(x);
    worstE = std::max(worstE, std::abs(e - eRef) / std::max(std::abs(eRef), 1e-38f));
    if (x > -1.0f) {
      const float l = gpu::pcLog1p(x), lRef = std::log1p(x);
      worstL = std::max(worstL, std::abs(l - lRef) / std::max(std::abs(lRef), 1e-38f));
    }
  }
  EXPECT_LE(worstE, 8 * std::numeric_limits<float>::epsilon());
  EXPECT_LE(worstL, 8 * std::numeric_limits<float>::epsilon());
  EXPECT_EQ(gpu::pcExpm1(1e-30f), 1e-30f);  // no cancellation for tiny arguments
  EXPECT_EQ(gpu::pcLog1p(-1e-30f), -1e-30f);
  for (float a : {0.0f, 1e-30f, 1e-7f, 0.01f, 0.5f, 0.999f, 1.0f})
    for (float ell : {0.0f, 1e-6f, 0.25f, 1.0f, 3.5f}) {
      const float ref = corrOpacity(a, ell, 1.0f), got = gpu::pcCorrOpacity(a, ell, 1.0f);
      EXPECT_NEAR(got, ref, 8 * std::numeric_limits<float>::epsilon() * std::max(ref, 1e-30f)) << a << " " << ell;
      const float kappa = -std::log1p(-a);
      for (auto rule : {OpacityCorrection::kExact, OpacityCorrection::kPow, OpacityCorrection::kNone}) {
        const int pcRule = rule == OpacityCorrection::kExact ? PC_CORR_EXACT : rule == OpacityCorrection::kPow ? PC_CORR_POW : PC_CORR_NONE;
        const float r2 = alphaFromKappa(kappa, ell, 1.0f, rule);
        // `pow` forms 1 − a and so amplifies a's last-ulp difference by 1/(1 − a) (a ≤ 0.999 here).
        const float tol = rule == OpacityCorrection::kPow ? 4e-6f : 16 * std::numeric_limits<float>::epsilon() * std::max(r2, 1e-30f);
        EXPECT_NEAR(gpu::pcAlphaFromKappa(kappa, ell, 1.0f, pcRule), r2, tol) << a << " " << ell;
      }
    }
}


}  // namespace
}  // namespace peakcast
