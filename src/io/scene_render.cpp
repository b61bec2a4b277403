// peakcast — the scene parser, its camera and render sections (scene_parser.h).
#include "io/scene_parser.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "scene/isosurface_target.h"
#include "tf/preint_table.h"

namespace peakcast::io::detail {

Camera SceneParser::camera(JsonObject o, const Volume& v) {
  Camera c;
  c.projection = o.enumChoice("projection", Projection::kPerspective);
  const glm::dvec3 centre = 0.5 * (v.boxLo() + v.boxHi());
  if (o.has("basis")) {  // another renderer's basis, used as given (peakcast/camera.h)
    for (const char* key : {"eye", "target", "up"})
      if (o.has(key)) o.fail(key, "is given with camera.basis: give the basis or eye/target/up, not both");
    JsonObject b = o.object("basis");
    Camera::Basis basis;
    c.eye = b.vec3("origin");
    basis.right = b.vec3("right");
    basis.up = b.vec3("up");
    basis.forward = b.vec3("forward");
    b.finish();
    c.givenBasis = basis;
  } else {
    c.eye = o.vec3("eye");
    c.target = o.vec3("target", centre);
    c.up = o.vec3("up", glm::dvec3(0.0, 0.0, 1.0));
  }
  if (c.projection == Projection::kPerspective) {
    c.fovDeg = o.number("fov_deg", 30.0);
  } else {
    const glm::dvec3 d = v.boxHi() - v.boxLo();
    c.orthoHalfHeight = o.number("height", 0.5 * std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z));
  }
  const auto size = o.numbers("size", 2, 2, std::vector<double>{512, 512});
  for (int i = 0; i < 2; ++i)
    if (size[i] != std::floor(size[i]) || size[i] < -1e9 || size[i] > 1e9) o.fail("size", "must be two integers");
  c.width = int(size[0]);
  c.height = int(size[1]);
  o.finish();
  if (Status s = c.validate(file + ": camera"); !s) throwInput(s.message());
  return c;
}

// render.preint (docs/algorithms.md §3): every key defaulted and recorded; resolution and
// substeps default from the TF and are recorded once it is known (loadSceneText).
void SceneParser::preint(JsonObject& render, PreintOptions& po) {
  const Json empty = Json::object();
  Json resolved = Json::object();
  const bool given = render.has("preint");
  JsonObject p = given ? render.object("preint") : JsonObject(empty, file, "render.preint", &resolved);
  po.variant = p.enumChoice("variant", PreintVariant::kTable);
  po.color = p.enumChoice("color", PreintColor::kFull);
  po.lookup = p.enumChoice("lookup", PreintLookup::kBilinear);
  po.builder = p.enumChoice("builder", PreintBuilder::kSliding);
  if (auto w = p.optionalInteger("resolution", LLONG_MIN, 1 << 20)) {
    if (*w < 2)
      throwInput(p.where("resolution") + " = " + std::to_string(*w) + ": a preintegration table needs W_pi ≥ 2 nodes (docs/algorithms.md §14.2)");
    po.resolution = int(*w);
  }
  if (auto q = p.optionalInteger("substeps", 1, 1 << 20)) po.substeps = int(*q);
  p.finish();
  if (!given) render.resolve("preint", resolved);
}

// render.peak1d (docs/algorithms.md §6): every key defaulted and recorded.
void SceneParser::peak1d(JsonObject& render, Peak1dOptions& po) {
  const Json empty = Json::object();
  Json resolved = Json::object();
  const bool given = render.has("peak1d");
  JsonObject p = given ? render.object("peak1d") : JsonObject(empty, file, "render.peak1d", &resolved);
  po.maxPeaks = int(p.integer("max_peaks", 1, 1, 4));
  po.peakReplacesRegular = p.boolean("peak_replaces_regular", false);
  if (p.has("peak_opacity"))  // one rule for every peak mode: render.peak_opacity
    p.fail("peak_opacity", "is render.peak_opacity (one peak opacity rule for every peak mode); move it there");
  po.detection = p.enumChoice("detection", PeakDetection::kExact);
  po.tableResolution = int(p.integer("table_resolution", 256, 1, 4096));
  po.solver = p.enumChoice("solver", PeakSolver::kReference);
  po.iterations = int(p.integer("iterations", 4, 1, 64));
  po.minOpacity = p.number("min_opacity", 0.0);
  if (!(po.minOpacity >= 0.0 && po.minOpacity <= 1.0)) p.fail("min_opacity", "must lie in [0, 1]");
  po.tfPeaks = p.boolean("tf_peaks", true);
  po.diracs.clear();
  if (p.has("diracs")) {
    const Json& ds = p.raw("diracs");
    p.resolve("diracs", ds);
    if (!ds.is_array()) p.fail("diracs", "must be an array of [value, opacity, [r, g, b]]");
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const std::string key = "diracs[" + std::to_string(i) + "]";
      const Json& d = ds[i];
      if (!d.is_array() || d.size() != 3 || !d[0].is_number() || !d[1].is_number())
        p.fail(key, "a Dirac peak is [value, opacity, [r, g, b]]");
      DiracPeak dp;
      dp.value = d[0].get<double>();
      dp.alpha = d[1].get<double>();
      dp.color = color(p, d[2], key);
      if (!(dp.value >= 0.0 && dp.value <= 1.0)) p.fail(key, "the value must lie in [0, 1]");
      if (!(dp.alpha >= 0.0 && dp.alpha <= 1.0)) p.fail(key, "the opacity must lie in [0, 1]");
      po.diracs.push_back(dp);
    }
  } else {
    p.resolve("diracs", Json::array());
  }
  p.finish();
  if (!given) render.resolve("peak1d", resolved);
}

// render.isosurface (the isosurface-mesh oracle): `channel` is a channel name or a TF-space
// axis index; `value` (channel units) is optional here and resolved with the TF later
// (resolveIsosurface), as are the defaults of `channel`.
void SceneParser::isosurface(JsonObject& render, IsosurfaceOptions& iso) {
  const bool given = render.has("isosurface");
  const Json empty = Json::object();
  Json resolved;
  JsonObject s = given ? render.object("isosurface") : JsonObject(empty, file, "render.isosurface", &resolved);
  iso.requested = true;
  if (s.has("channel")) {
    const Json& c = s.raw("channel");
    s.resolve("channel", c);
    if (c.is_string()) {
      iso.channel = c.get<std::string>();
      if (iso.channel.empty()) s.fail("channel", "must be a channel name or a TF-space axis index");
    } else if (c.is_number_integer() || (c.is_number() && c.get<double>() == std::floor(c.get<double>()))) {
      const double a = c.get<double>();
      if (!(a >= 0.0 && a < double(kMaxTfDims))) s.fail("channel", "a TF-space axis index must lie in [0, " + std::to_string(kMaxTfDims - 1) + "]");
      iso.axis = int(a);
    } else {
      s.fail("channel", "must be a channel name or a TF-space axis index");
    }
  }
  iso.value = s.optionalNumber("value");
  iso.extractor = s.enumChoice("extractor", IsoExtractor::kFlyingEdges);
  iso.normals = s.enumChoice("normals", IsoNormals::kVertex);
  s.finish();
  if (!given) render.resolve("isosurface", resolved);
}

RenderOptions SceneParser::render(JsonObject o) {
  RenderOptions r;
  const std::string mode = o.string("mode", std::string("postclass"));
  r.isosurfaceMesh = mode == kIsosurfaceMeshName;
  const auto m = parseMode(mode);
  if (!m && !r.isosurfaceMesh)
    o.fail("mode", "'" + mode + "' is not an implemented mode (implemented: " + renderModeNameList() + ")");
  if (m) r.mode = *m;
  r.dt = o.number("dt", 1.0);
  r.dtRef = o.optionalNumber("dt_ref");
  r.ds = o.number("ds", 2.0);
  if (auto t = o.optionalInteger("tf_res", LLONG_MIN, 1 << 26)) r.tfRes = int(*t);
  r.tagRule = o.enumChoice("tag_rule", TagRule::kBack);
  r.correction = o.enumChoice("opacity_correction", OpacityCorrection::kExact);
  r.opacityLaw = o.enumChoice("opacity_law", OpacityLawKind::kNative);
  r.vtkUnitDistance = o.number("vtk_unit_distance", 1.0);
  r.osprayDensityScale = o.number("ospray_density_scale", 1.0);
  // §1.2's labelled compatibility box; recorded wherever given, so an absent key is the node
  // box and the scenes written before the option keep their hashes.
  if (o.has("volume_box")) r.volumeBox = o.enumChoice("volume_box", VolumeBox::kNode);
  if (o.has("shading")) {
    JsonObject s = o.object("shading");
    r.shading.enabled = s.choice("model", {"none", "blinn-phong"}, std::string("blinn-phong")) == "blinn-phong";
    r.shading.gradientChannel = s.string("gradient", std::string());
    r.shading.normal = s.enumChoice("normal", ShadingNormal::kChannel);
    r.shading.ka = s.number("ka", 0.2);
    r.shading.kd = s.number("kd", 0.8);
    r.shading.ks = s.number("ks", 0.2);
    r.shading.shininess = s.number("shininess", 32.0);
    s.finish();
  } else {
    o.resolve("shading", Json{{"model", "none"}});
  }
  if (o.has("preint") || r.mode == Mode::kPreint) preint(o, r.preint);
  if (o.has("peak1d") || r.mode == Mode::kPeak1d) peak1d(o, r.peak1d);
  if (o.has("isosurface") || r.isosurfaceMesh) isosurface(o, r.isosurface);
  // Peak-mode options (docs/algorithms.md §8): recorded for the peak modes, or wherever given.
  const ModeInfo& info = modeInfo(r.mode);
  const bool peakMode = info.has(kChordStepping);
  if (o.has("peak_opacity") || info.has(kPeaks))
    r.peakOpacity = o.enumChoice("peak_opacity", PeakOpacity::kConstant);
  if (o.has("chord_stepping") || peakMode)
    r.chordStepping = o.enumChoice("chord_stepping", ChordStepping::kCorrected);
  if (o.has("spline_tangents") || r.mode == Mode::kPeakSpline)
    r.splineTangents = o.enumChoice("spline_tangents", SplineTangents::kCatmullRom);
  if (o.has("spline_length") || r.mode == Mode::kPeakSpline)
    r.splineLength = o.enumChoice("spline_length", SplineLength::kChord);
  if (o.has("bisection_solver") || o.has("bisection_steps") || r.mode == Mode::kPeakSeparable) {  // §7
    r.bisectionSolver = o.enumChoice("bisection_solver", PeakSolver::kGpu);
    r.bisectionSteps = int(o.integer("bisection_steps", 8, 1, 60));
  }
  r.ert = o.number("ert", 0.0);
  r.precision = o.enumChoice("precision", Precision::kDouble);
  if (o.has("postclass")) {  // adaptive postclass, the converged truth's integrator (§13 gt)
    JsonObject p = o.object("postclass");
    r.postclass.adaptiveTolerance = p.number("adaptive_tolerance", 0.0);
    if (!(std::isfinite(r.postclass.adaptiveTolerance) && r.postclass.adaptiveTolerance >= 0.0))
      p.fail("adaptive_tolerance", "must be finite and ≥ 0 (0: off), a per-pixel error bound such as 1e-6");
    if (auto m = p.optionalNumber("min_piece")) {
      if (!(std::isfinite(*m) && *m > 0.0)) p.fail("min_piece", "must be finite and > 0 (world units)");
      r.postclass.minPiece = *m;
    }
    p.finish();
    if (r.postclass.adaptive() && r.mode != Mode::kPostclass)
      p.fail("adaptive_tolerance", "adapts postclass only, but render.mode is " + std::string(modeName(r.mode)));
    if (r.postclass.adaptive() && (r.opacityLaw != OpacityLawKind::kNative || r.correction != OpacityCorrection::kExact))
      p.fail("adaptive_tolerance", "integrates the native emission–absorption law (opacity_law \"native\", "
                                   "opacity_correction \"exact\")");
    if (r.postclass.adaptive() && r.precision != Precision::kDouble)
      p.fail("adaptive_tolerance", "runs in the double lane only (render.precision \"double\")");
  }
  // Work only (the packet lane's SIMD width; never a pixel): read when given.
  if (o.has("packet_width")) r.packetWidth = int(o.integer("packet_width", 8, 1, 8));
  // Pixels (within a tolerance of float under `simd`), so recorded for every packet scene.
  if (o.has("packet_math") || r.precision == Precision::kPacket)
    r.packetMath = o.enumChoice("packet_math", PacketMath::kSimd);
  r.background = o.vec3("background", glm::dvec3(0.0));
  r.maxTfSamples = o.integer("max_tf_samples", r.maxTfSamples, 1, std::int64_t(1) << 40);
  r.threads = int(o.integer("threads", 0, 0, 4096));
  r.tileSize = int(o.integer("tile", 16, 1, 1 << 16));
  if (o.has("channel_layout")) {  // work only (peakcast/volume.h): read when given
    std::vector<std::string> names = enumNameList<ChannelLayout>();
    names.insert(names.begin(), "auto");
    const std::string l = o.choice("channel_layout", names, std::string("auto"));
    if (l != "auto") r.channelLayout = parseEnumName<ChannelLayout>(l);
  }
  if (o.has("skipping")) {  // work only (§14.4, I7): read when given, never defaulted into the hash
    JsonObject k = o.object("skipping");
    r.skipping.empty = k.boolean("empty", true);
    r.skipping.monotonic = k.boolean("monotonic", true);
    r.skipping.macrocell = int(k.integer("macrocell", 8, 1, 256));
    k.finish();
  }
  o.finish();
  if (Status s = validateOptions(r, file + ": render"); !s) throwInput(s.message());
  return r;
}

}  // namespace peakcast::io::detail
