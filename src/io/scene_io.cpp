#include "io/scene_io.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "core/memory_budget.h"
#include "data_gen/generator.h"
#include "io/image_io.h"
#include "io/paraview_preset.h"
#include "io/volume_io.h"
#include "scene/isosurface_target.h"
#include "tf/preint_table.h"
#include "volume/gradient_magnitude.h"

namespace peakcast::io {

namespace fs = std::filesystem;

namespace {

std::string resolvePath(const std::string& baseDir, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute() || baseDir.empty()) return p;
  return (fs::path(baseDir) / p).string();
}

struct SceneParser {
  std::string file, baseDir;
  /// A channel only render.isosurface names (so that a missing one is reported there).
  std::string isoOnlyChannel;

  [[noreturn]] void failIsoChannel(const std::string& n) const {
    throwInput(file + ": render.isosurface.channel: '" + n + "' is not a channel of the volume");
  }

  static bool builtinGenerator(const std::string& g) { return g == "marschner-lobb" || g == "ramp" || g == "sphere"; }

  FieldKind generatorKind(JsonObject& o, const std::string& key) {
    std::vector<std::string> names = {"marschner-lobb", "ramp", "sphere"};
    for (const std::string& n : datagen::sceneGeneratorNames())
      if (!builtinGenerator(n)) names.push_back(n);
    const std::string g = o.choice(key, names);
    if (!builtinGenerator(g)) o.fail(key, "'" + g + "' generates a whole volume: name it as volume.generator");
    if (g == "marschner-lobb") return FieldKind::kMarschnerLobb;
    if (g == "ramp") return FieldKind::kRamp;
    return FieldKind::kSphere;
  }

  // Generator parameters that live beside "generator" (volume level or per field).
  AnalyticParams generatorParams(JsonObject& o, FieldKind kind, const Volume& v) {
    AnalyticParams p;
    if (kind == FieldKind::kRamp) p.rampGradient = o.vec3("gradient", glm::dvec3(1.0, 0.0, 0.0));
    if (kind == FieldKind::kSphere) p.sphereCentre = o.vec3("centre", 0.5 * (v.boxLo() + v.boxHi()));
    if (kind == FieldKind::kMarschnerLobb) {
      p.permuteYZX = o.choice("permute", {"none", "yzx"}, std::string("none")) == "yzx";
      p.mlFrequency = o.number("frequency", 6.0);
      p.mlAlpha = o.number("alpha", 0.25);
    }
    return p;
  }

  void geometry(JsonObject& o, Volume& v) {
    const auto d = o.numbers("dims", 3, 3, std::vector<double>{64, 64, 64});
    for (int m = 0; m < 3; ++m) {
      if (d[m] != std::floor(d[m]) || std::abs(d[m]) > 2e9) o.fail("dims", "must be three integers");
      v.dims[m] = int(d[m]);
    }
    v.spacing = o.vec3("spacing", glm::dvec3(1.0));
    v.origin = o.vec3("origin", glm::dvec3(0.0));
    if (Status s = validateGeometry(v.dims, v.spacing, v.origin, o.where("dims")); !s) throwInput(s.message());
  }

  Channel generatorChannel(const Volume& v, const std::string& name, FieldKind kind,
                           const AnalyticParams& p, bool sampled) {
    Channel c = makeAnalyticChannel(name, kind, p);
    if (sampled)  // a float32 grid of the declared dims, within the memory budget
      if (Status s = memory::check(memory::checkedMul(v.nodeCount(), sizeof(float)),
                                   file + ": volume.dims: the sampled channel '" + name + "'");
          !s)
        throwInput(s.message());
    return sampled ? sampleToGrid(v, c) : c;
  }

  // A data_gen generator (data_gen/generator.h, datagen::findSceneGenerator): dims from "dims" or
  // "preset" (default full), "seed", "params"; spacing 1, origin 0.
  std::shared_ptr<Volume> registeredVolume(JsonObject& o, const datagen::SceneGenerator& g, const std::set<std::string>& needed) {
    o.string("generator");
    if (o.has("dims") && o.has("preset")) o.fail("preset", "give \"dims\" or \"preset\", not both");
    glm::ivec3 dims = g.fullDims;
    if (o.has("dims")) {
      const auto d = o.numbers("dims", 3, 3);
      for (int m = 0; m < 3; ++m) {
        if (d[m] != std::floor(d[m]) || std::abs(d[m]) > 2e9) o.fail("dims", "must be three integers");
        dims[m] = int(d[m]);
      }
    } else {
      dims = o.choice("preset", {"full", "small"}, std::string("full")) == "full" ? g.fullDims : g.smallDims;
      o.resolve("dims", {dims.x, dims.y, dims.z});
    }
    const long long seed = o.integer("seed", 1, 0, LLONG_MAX);
    const Json params = o.has("params") ? o.raw("params") : Json();
    o.finish();
    for (const auto& n : needed)
      if (std::find(g.channels.begin(), g.channels.end(), n) == g.channels.end()) {
        if (n == isoOnlyChannel) failIsoChannel(n);
        std::string list;
        for (const auto& c : g.channels) list += (list.empty() ? "" : ", ") + c;
        o.fail("", "has no channel '" + n + "' (tf_space and shading name it); " + g.name + " has: " + list);
      }
    if (dims.x < 1 || dims.y < 1 || dims.z < 1) {
      // the generator's own message
    } else if (Status s = memory::check(memory::checkedProduct({std::uint64_t(dims.x), std::uint64_t(dims.y), std::uint64_t(dims.z),
                                                         std::max<std::uint64_t>(1, needed.size()), sizeof(float)}),
                                 o.where("dims") + ": " + std::to_string(dims.x) + "×" + std::to_string(dims.y) + "×" +
                                     std::to_string(dims.z) + " float32 nodes of " + g.name);
        !s)
      throwInput(s.message());
    Expected<datagen::GeneratedVolume> r =
        g.generate(dims, std::uint64_t(seed), params, std::vector<std::string>(needed.begin(), needed.end()), o.where());
    if (!r) throwInput(r.status().message());
    o.resolve("params", r->params);
    return std::make_shared<Volume>(std::move(r->volume));
  }

  std::shared_ptr<Volume> volume(JsonObject o, const std::set<std::string>& needed) {
    auto v = std::make_shared<Volume>();
    const int forms = int(o.has("generator")) + int(o.has("file")) + int(o.has("fields"));
    if (forms != 1) o.fail("", "needs exactly one of \"generator\", \"fields\" or \"file\"");
    if (o.has("generator") && o.raw("generator").is_string() && !builtinGenerator(o.raw("generator").get<std::string>()))
      if (auto g = datagen::findSceneGenerator(o.raw("generator").get<std::string>())) return registeredVolume(o, *g, needed);
    if (o.has("file")) {
      const std::string path = resolvePath(baseDir, o.string("file"));
      const auto declared = o.strings("channels", std::vector<std::string>{});
      for (const auto& n : needed)
        if (!declared.empty() && std::find(declared.begin(), declared.end(), n) == declared.end()) {
          if (n == isoOnlyChannel) failIsoChannel(n);
          o.fail("channels", "does not list '" + n + "', which tf_space or shading uses");
        }
      o.finish();
      Expected<Volume> r = readVolume(path, std::vector<std::string>(needed.begin(), needed.end()),
                                      o.where("file"));
      if (!r) throwInput(r.status().message());
      *v = std::move(r.value());
      return v;
    }
    geometry(o, *v);
    const bool sampled = o.boolean("sampled", false);
    if (o.has("generator")) {
      const FieldKind kind = generatorKind(o, "generator");
      const AnalyticParams p = generatorParams(o, kind, *v);
      const std::string name = o.string("channel", std::string("value"));
      if (needed.count(name)) v->channels.push_back(generatorChannel(*v, name, kind, p, sampled));
      v->source = std::string("generator:") + fieldKindName(kind);
    } else {
      const Json& fields = o.raw("fields");
      if (!fields.is_array() || fields.empty()) o.fail("fields", "must be a non-empty array of fields");
      Json resolvedFields = Json::array();
      std::set<std::string> names;
      for (std::size_t i = 0; i < fields.size(); ++i) {
        Json r;
        JsonObject f(fields[i], file, o.where("fields").substr(file.size() + 2) + "[" + std::to_string(i) + "]", &r);
        const std::string name = f.string("name");
        const FieldKind kind = generatorKind(f, "generator");
        const AnalyticParams p = generatorParams(f, kind, *v);
        f.finish();
        if (!names.insert(name).second) f.fail("name", "channel '" + name + "' is defined twice");
        if (needed.count(name)) v->channels.push_back(generatorChannel(*v, name, kind, p, sampled));
        resolvedFields.push_back(r);
      }
      o.resolve("fields", resolvedFields);
      v->source = "generator:fields";
    }
    o.finish();
    for (const auto& n : needed)
      if (v->findChannel(n) < 0) {
        if (n == isoOnlyChannel) failIsoChannel(n);
        o.fail("", "has no channel '" + n + "' (tf_space and shading name it)");
      }
    return v;
  }

  // "figure": the paper figure a scene reproduces and the frames it compares, each a mode with
  // optional dt/ds/tf_res and a merge patch over the scene. Validated and recorded; rendering
  // ignores it (eval/ reads it from the resolved scene).
  void figure(JsonObject o) {
    o.string("paper");
    if (o.has("hypotheses")) o.strings("hypotheses");
    if (o.has("notes")) o.string("notes");
    const Json& frames = o.raw("frames");
    if (!frames.is_array() || frames.empty()) o.fail("frames", "must be a non-empty array of {\"label\", \"mode\", ...}");
    Json resolvedFrames = Json::array();
    std::set<std::string> labels;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      Json r;
      JsonObject f(frames[i], file, "figure.frames[" + std::to_string(i) + "]", &r);
      const std::string label = f.string("label");
      if (!labels.insert(label).second) f.fail("label", "'" + label + "' is used twice");
      const std::string mode = f.string("mode");
      if (!parseMode(mode)) f.fail("mode", "'" + mode + "' is not an implemented mode (implemented: " + modeNameList() + ")");
      for (const char* key : {"dt", "ds", "paper_fps"})
        if (auto x = f.optionalNumber(key); x && !(*x > 0.0)) f.fail(key, "must be > 0");
      f.optionalInteger("tf_res", 1, 1 << 26);
      if (f.has("note")) f.string("note");
      if (f.has("patch")) {
        const Json& patch = f.raw("patch");
        if (!patch.is_object()) f.fail("patch", "must be a JSON object (a merge patch over this scene)");
        f.resolve("patch", patch);
      }
      f.finish();
      resolvedFrames.push_back(r);
    }
    o.resolve("frames", resolvedFrames);
    o.finish();
  }

  TfFilter filter(JsonObject& o) {
    return o.choice("filter", {"nearest", "linear"}, std::string("linear")) == "nearest" ? TfFilter::kNearest
                                                                                        : TfFilter::kLinear;
  }
  AlphaMeaning alpha(JsonObject& o, AlphaMeaning fallback) {
    return o.choice("alpha", {"opacity", "extinction"}, std::string(alphaMeaningName(fallback))) == "opacity"
               ? AlphaMeaning::kOpacity
               : AlphaMeaning::kExtinction;
  }

  glm::dvec3 color(JsonObject& o, const Json& j, const std::string& key) {
    if (!j.is_array() || j.size() != 3) o.fail(key, "a colour is [r, g, b]");
    glm::dvec3 c;
    for (int i = 0; i < 3; ++i) {
      if (!j[i].is_number()) o.fail(key, "a colour is [r, g, b] of numbers");
      c[i] = j[i].get<double>();
      if (!(c[i] >= 0.0 && c[i] <= 1.0)) o.fail(key, "colour components must lie in [0, 1]");
    }
    return c;
  }

  // The path of `key` inside `o` without the "file: " prefix, for nested JsonObjects.
  std::string subPath(const JsonObject& o, const std::string& key) { return o.where(key).substr(file.size() + 2); }

  int effectiveResolution(JsonObject& o, const std::optional<int>& tfRes) {
    int w = int(o.integer("effective_resolution", 1024, 1, 1 << 26));
    if (tfRes) {
      w = *tfRes;
      o.resolve("effective_resolution", *tfRes);
    }
    return w;
  }

  // §12.1 (S13) over M axes.
  SupGaussianTf supGaussianTf(JsonObject& o, int M, const std::optional<int>& tfRes) {
    SupGaussianTf g;
    g.dims = M;
    g.alpha = alpha(o, AlphaMeaning::kExtinction);
    g.k = o.number("k", 16384.0);
    if (!(g.k > 0.0)) o.fail("k", "must be > 0");
    g.centres = o.numbers("centres", std::size_t(M), std::size_t(M), std::vector<double>(std::size_t(M), 0.5));
    g.height = o.number("height", 1.0);
    if (g.height < 0.0 || (g.alpha == AlphaMeaning::kOpacity && g.height > 1.0))
      o.fail("height", "must lie in [0, 1] for opacity, ≥ 0 for extinction");
    Json defaults = Json::array();
    for (int m = 0; m < M; ++m) {
      const glm::dvec3 c = supGaussianDefaultColor(m);
      defaults.push_back({c.x, c.y, c.z});
    }
    const Json& colors = o.has("colors") ? o.raw("colors") : defaults;
    if (!colors.is_array() || colors.size() != std::size_t(M))
      o.fail("colors", "must be " + std::to_string(M) + " colours [r, g, b], one per tf_space axis");
    for (int m = 0; m < M; ++m) g.colors.push_back(color(o, colors[m], "colors[" + std::to_string(m) + "]"));
    o.resolve("colors", colors);
    g.effectiveRes = effectiveResolution(o, tfRes);
    o.finish();
    return g;
  }

  BoxTf boxTf(JsonObject& o, int M, const std::optional<int>& tfRes) {
    BoxTf b;
    b.dims = M;
    b.alpha = alpha(o, AlphaMeaning::kExtinction);
    b.effectiveRes = effectiveResolution(o, tfRes);
    const Json& boxes = o.raw("boxes");
    if (!boxes.is_array() || boxes.empty()) o.fail("boxes", "must be a non-empty array of boxes {\"lo\", \"hi\"}");
    Json resolvedBoxes = Json::array();
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      Json r;
      JsonObject bo(boxes[i], file, subPath(o, "boxes") + "[" + std::to_string(i) + "]", &r);
      TfBox box;
      box.lo = bo.numbers("lo", std::size_t(M), std::size_t(M));
      box.hi = bo.numbers("hi", std::size_t(M), std::size_t(M));
      for (int m = 0; m < M; ++m) {
        if (!(box.lo[m] >= 0.0 && box.lo[m] <= 1.0)) bo.fail("lo", "entries must lie in [0, 1]");
        if (!(box.hi[m] >= 0.0 && box.hi[m] <= 1.0)) bo.fail("hi", "entries must lie in [0, 1]");
        if (box.lo[m] > box.hi[m]) bo.fail("hi", "must be ≥ lo on every axis (axis " + std::to_string(m) + ")");
      }
      box.height = bo.number("height", 1.0);
      if (box.height < 0.0 || (b.alpha == AlphaMeaning::kOpacity && box.height > 1.0))
        bo.fail("height", "must lie in [0, 1] for opacity, ≥ 0 for extinction");
      box.color = bo.vec3("color", glm::dvec3(1.0));
      for (int c = 0; c < 3; ++c)
        if (!(box.color[c] >= 0.0 && box.color[c] <= 1.0)) bo.fail("color", "components must lie in [0, 1]");
      bo.finish();
      b.boxes.push_back(box);
      resolvedBoxes.push_back(r);
    }
    o.resolve("boxes", resolvedBoxes);
    o.finish();
    return b;
  }

  // §12.2: every factor is a TF object plus "axes"; the axes partition tf_space.
  ProductTf productTf(JsonObject& o, int M, const std::optional<int>& tfRes) {
    const Json& factors = o.raw("factors");
    if (!factors.is_array() || factors.empty())
      o.fail("factors", "must be a non-empty array of TFs, each with \"axes\": [tf_space axis, ...]");
    o.finish();
    std::vector<ProductFactor> out;
    Json resolvedFactors = Json::array();
    for (std::size_t i = 0; i < factors.size(); ++i) {
      Json r;
      JsonObject fo(factors[i], file, subPath(o, "factors") + "[" + std::to_string(i) + "]", &r);
      ProductFactor f;
      const Json& axes = fo.raw("axes");
      if (!axes.is_array() || axes.empty() || axes.size() > std::size_t(kMaxTfDims))
        fo.fail("axes", "must be an array of 1 to " + std::to_string(kMaxTfDims) + " tf_space axis indices");
      for (std::size_t k = 0; k < axes.size(); ++k) {
        if (!axes[k].is_number_integer() || axes[k].get<long long>() < 0 || axes[k].get<long long>() >= M)
          fo.fail("axes", "entry " + axes[k].dump() + " is not a tf_space axis index (0 to " + std::to_string(M - 1) + ")");
        const int m = int(axes[k].get<long long>());
        for (std::size_t j = 0; j < out.size(); ++j)
          for (int a : out[j].axes)
            if (a == m)
              fo.fail("axes", "axis " + std::to_string(m) + " already belongs to factors[" + std::to_string(j) +
                                  "] (every tf_space axis belongs to exactly one factor)");
        if (std::find(f.axes.begin(), f.axes.end(), m) != f.axes.end())
          fo.fail("axes", "lists axis " + std::to_string(m) + " twice");
        f.axes.push_back(m);
      }
      fo.resolve("axes", axes);
      if (fo.has("type") && fo.raw("type") == Json("product")) fo.fail("type", "a product factor cannot itself be a product");
      TransferFunction t = transferFunction(fo, int(f.axes.size()), tfRes);
      f.tf = std::visit(
          [](auto&& x) -> FactorTf {
            using T = std::decay_t<decltype(x)>;
            if constexpr (std::is_same_v<T, ProductTf>) throwInput("nested product TF");  // refused above
            else return FactorTf(std::move(x));
          },
          std::move(t));
      out.push_back(std::move(f));
      resolvedFactors.push_back(r);
    }
    o.resolve("factors", resolvedFactors);
    Expected<ProductTf> p = makeProductTf(M, std::move(out), o.where());
    if (!p) throwInput(p.status().message());
    return std::move(p.value());
  }

  // A ParaView colour-map preset as a 1-D opacity texture (vtkPiecewiseFunction /
  // vtkColorTransferFunction interpolation, src/tf/vtk_colormap.h).
  TextureTf paraviewTf(JsonObject& o, int M, const std::optional<int>& tfRes) {
    const std::string path = resolvePath(baseDir, o.string("file"));
    std::optional<std::string> name;
    if (o.has("name")) name = o.string("name");
    const int W = int(o.integer("resolution", 1024, 1, 1 << 26));
    const int res = tfRes ? *tfRes : W;
    o.resolve("resolution", res);
    const TfFilter f = filter(o);
    const bool rescale = o.boolean("rescale", true);
    std::vector<PiecewiseNode> sceneOpacity;
    if (o.has("opacity")) {
      const Json& pts = o.raw("opacity");
      o.resolve("opacity", pts);
      if (!pts.is_array() || pts.empty()) o.fail("opacity", "must be a non-empty array of [u, x]");
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const std::string key = "opacity[" + std::to_string(i) + "]";
        const Json& p = pts[i];
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
          o.fail(key, "an opacity control point is [u, x] (numbers)");
        const double u = p[0].get<double>(), x = p[1].get<double>();
        if (!std::isfinite(u) || !std::isfinite(x)) o.fail(key, "values must be finite");
        if (u < 0.0 || u > 1.0) o.fail(key, "u must lie in [0, 1]");
        sceneOpacity.push_back({u, x, 0.5, 0.0});
      }
    }
    o.finish();
    if (M != 1) o.fail("type", "a ParaView colour map is 1-D, but tf_space has " + std::to_string(M) + " axes");
    io::ParaViewPreset preset = readParaViewPreset(path, name, o.where("file"));
    if (!preset.name.empty()) o.resolve("name", preset.name);
    const std::string presetWhere = o.where("file") + ": " + path + ": preset" +
                                    (preset.name.empty() ? std::string() : " '" + preset.name + "'");
    if (preset.opacity.empty() && sceneOpacity.empty())
      throwInput(presetWhere + ".Points: missing (the preset has no opacity); give transfer_function.opacity: [[u, x], ...]");
    if (rescale) {  // the RGBPoints x range maps onto u ∈ [0, 1], opacity points alike
      double x0 = preset.color.front().x, x1 = x0;
      for (const ColorNode& n : preset.color) x0 = std::min(x0, n.x), x1 = std::max(x1, n.x);
      if (!(x1 > x0)) throwInput(presetWhere + ".RGBPoints: spans no x range, so it cannot be rescaled; set \"rescale\": false");
      for (ColorNode& n : preset.color) n.x = (n.x - x0) / (x1 - x0);
      for (PiecewiseNode& n : preset.opacity) n.x = (n.x - x0) / (x1 - x0);
    }
    const bool fromScene = !sceneOpacity.empty();
    Expected<TextureTf> t =
        makeVtkColormapTexture(preset.color, fromScene ? sceneOpacity : preset.opacity, res, f,
                               presetWhere + ".RGBPoints", fromScene ? o.where("opacity") : presetWhere + ".Points",
                               o.where());
    if (!t) throwInput(t.status().message());
    return std::move(t.value());
  }

  TransferFunction transferFunction(JsonObject o, int M, const std::optional<int>& tfRes) {
    const std::string type = o.choice("type", {"piecewise-linear", "gaussian", "image", "texture", "sup-gaussian",
                                               "box", "product", "paraview"});
    auto check = [&](Expected<TextureTf> r) {
      if (!r) throwInput(r.status().message());
      return TransferFunction(std::move(r.value()));
    };
    if (type == "sup-gaussian") return supGaussianTf(o, M, tfRes);
    if (type == "box") return boxTf(o, M, tfRes);
    if (type == "product") return productTf(o, M, tfRes);
    if (type == "paraview") return paraviewTf(o, M, tfRes);
    if (type == "piecewise-linear") {
      const int W = int(o.integer("resolution", 1024, 1, 1 << 26));
      const int res = tfRes ? *tfRes : W;
      o.resolve("resolution", res);
      const TfFilter f = filter(o);
      const AlphaMeaning a = alpha(o, AlphaMeaning::kOpacity);
      const Json& pts = o.raw("points");
      o.resolve("points", pts);
      if (!pts.is_array() || pts.empty()) o.fail("points", "must be a non-empty array of [u, x, [r, g, b]]");
      std::vector<ControlPoint> points;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const std::string key = "points[" + std::to_string(i) + "]";
        const Json& p = pts[i];
        if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number())
          o.fail(key, "a control point is [u, x, [r, g, b]]");
        points.push_back({p[0].get<double>(), p[1].get<double>(), color(o, p[2], key)});
      }
      o.finish();
      if (M != 1) o.fail("type", "a piecewise-linear TF is 1-D, but tf_space has " + std::to_string(M) + " axes");
      return check(makePiecewiseLinearTexture(points, res, f, a, o.where()));
    }
    if (type == "gaussian") {
      LobesTf l;
      l.dims = M;
      l.alpha = alpha(o, AlphaMeaning::kExtinction);
      l.combine = o.choice("combine", {"max", "sum"}, std::string("max")) == "max" ? LobeCombine::kMax : LobeCombine::kSum;
      l.effectiveRes = int(o.integer("effective_resolution", 1024, 1, 1 << 26));
      if (tfRes) {
        l.effectiveRes = *tfRes;
        o.resolve("effective_resolution", *tfRes);
      }
      const Json& lobes = o.raw("lobes");
      if (!lobes.is_array() || lobes.empty()) o.fail("lobes", "must be a non-empty array of lobes");
      Json resolvedLobes = Json::array();
      for (std::size_t i = 0; i < lobes.size(); ++i) {
        Json r;
        JsonObject lo(lobes[i], file, subPath(o, "lobes") + "[" + std::to_string(i) + "]", &r);
        GaussianLobe g;
        g.mean = lo.numbers("mean", M, M);
        g.sigma = lo.numbers("sigma", M, M);
        for (double s : g.sigma)
          if (!(s > 0.0)) lo.fail("sigma", "every σ must be > 0");
        g.height = lo.number("height", 1.0);
        if (g.height < 0.0 || (l.alpha == AlphaMeaning::kOpacity && g.height > 1.0))
          lo.fail("height", "must lie in [0, 1] for opacity, ≥ 0 for extinction");
        g.color = lo.vec3("color", glm::dvec3(1.0));
        for (int c = 0; c < 3; ++c)
          if (!(g.color[c] >= 0.0 && g.color[c] <= 1.0)) lo.fail("color", "components must lie in [0, 1]");
        lo.finish();
        l.lobes.push_back(g);
        resolvedLobes.push_back(r);
      }
      o.resolve("lobes", resolvedLobes);
      std::optional<long long> raster = o.optionalInteger("rasterize", 1, 1 << 26);
      if (raster) {
        if (tfRes) {  // render.tf_res (--tf-res) is the texture's resolution: it rasterises at W
          raster = *tfRes;
          o.resolve("rasterize", *tfRes);
        }
        const TfFilter f = filter(o);
        o.finish();
        return check(rasterizeLobes(l, int(*raster), f, kDefaultTfMemoryBudget, o.where("rasterize")));
      }
      o.finish();
      return l;
    }
    if (type == "image") {
      const std::string path = resolvePath(baseDir, o.string("file"));
      const TfFilter f = filter(o);
      const AlphaMeaning a = alpha(o, AlphaMeaning::kOpacity);
      o.finish();
      Expected<TfImage> img = readTfImage(path, o.where("file"));
      if (!img) throwInput(img.status().message());
      if (img->dims != M)
        o.fail("file", path + " is a " + std::to_string(img->dims) + "-D TF image, but tf_space has " +
                           std::to_string(M) + " axes");
      if (tfRes && (img->res[0] != *tfRes || (M > 1 && img->res[1] != *tfRes)))
        o.fail("file", "tf_res cannot resample an image TF (the image is " + std::to_string(img->res[0]) + " wide)");
      return check(makeTextureFromRgba(img->dims, img->res, img->rgba, f, a, kDefaultTfMemoryBudget, o.where("file")));
    }
    // "texture": explicit texels.
    const auto res = o.numbers("resolution", 1, 3);
    const TfFilter f = filter(o);
    const AlphaMeaning a = alpha(o, AlphaMeaning::kOpacity);
    const auto rgba = o.numbers("rgba", 4, std::size_t(1) << 28);
    o.finish();
    if (int(res.size()) != M) o.fail("resolution", "has " + std::to_string(res.size()) + " entries, tf_space has " + std::to_string(M) + " axes");
    std::array<int, 3> r{1, 1, 1};
    for (std::size_t m = 0; m < res.size(); ++m) {
      if (res[m] != std::floor(res[m]) || res[m] < 1 || res[m] > (1 << 26)) o.fail("resolution", "entries must be integers ≥ 1");
      r[m] = int(res[m]);
    }
    std::vector<float> values(rgba.begin(), rgba.end());
    return check(makeTextureFromRgba(M, r, values, f, a, kDefaultTfMemoryBudget, o.where("rgba")));
  }

  Camera camera(JsonObject o, const Volume& v) {
    Camera c;
    c.projection = o.choice("projection", {"perspective", "orthographic"}, std::string("perspective")) == "perspective"
                       ? Projection::kPerspective
                       : Projection::kOrthographic;
    const glm::dvec3 centre = 0.5 * (v.boxLo() + v.boxHi());
    c.eye = o.vec3("eye");
    c.target = o.vec3("target", centre);
    c.up = o.vec3("up", glm::dvec3(0.0, 0.0, 1.0));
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
  void preint(JsonObject& render, PreintOptions& po) {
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
        p.fail("resolution", "= " + std::to_string(*w) + ": a preintegration table needs W_pi ≥ 2 nodes (docs/algorithms.md §14.2)");
      po.resolution = int(*w);
    }
    if (auto q = p.optionalInteger("substeps", 1, 1 << 20)) po.substeps = int(*q);
    p.finish();
    if (!given) render.resolve("preint", resolved);
  }

  // render.peak1d (docs/algorithms.md §6): every key defaulted and recorded.
  void peak1d(JsonObject& render, Peak1dOptions& po) {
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
  void isosurface(JsonObject& render, IsosurfaceOptions& iso) {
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

  RenderOptions render(JsonObject o) {
    RenderOptions r;
    const std::string mode = o.string("mode", std::string("postclass"));
    const auto m = parseMode(mode);
    if (!m) o.fail("mode", "'" + mode + "' is not an implemented mode (implemented: " + modeNameList() + ")");
    r.mode = *m;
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
    if (o.has("isosurface") || r.mode == Mode::kIsosurfaceMesh) isosurface(o, r.isosurface);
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
};

// A merge patch silently replaces non-objects by objects; check the shapes it would touch
// first, so "render": 5 is an error whether or not the command line overrides something.
void checkPatchTargets(const Json& doc, const Json& patch, const std::string& file, const std::string& path) {
  if (!doc.is_object())
    throwInput(file + ": " + (path.empty() ? std::string("top level") : path) + ": must be a JSON object");
  for (auto it = patch.begin(); it != patch.end(); ++it) {
    if (!it.value().is_object() || !doc.contains(it.key())) continue;
    checkPatchTargets(doc[it.key()], it.value(), file, path.empty() ? it.key() : path + "." + it.key());
  }
}

std::string fnvHex(const std::string& text, const Volume& v) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const unsigned char* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  };
  mix(reinterpret_cast<const unsigned char*>(text.data()), text.size());
  // The node values in linear order, whatever the layout (work only, so not in the hash).
  const NodeAddressing at = v.addressing();
  for (const Channel& c : v.channels) {
    if (v.layout == ChannelLayout::kLinear || c.kind != FieldKind::kGrid) {
      mix(reinterpret_cast<const unsigned char*>(c.data.data()), c.data.size() * sizeof(float));
      continue;
    }
    for (int z = 0; z < v.dims.z; ++z)
      for (int y = 0; y < v.dims.y; ++y)
        for (int x = 0; x < v.dims.x; ++x)
          mix(reinterpret_cast<const unsigned char*>(&c.data[std::size_t(at(x, y, z))]), sizeof(float));
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

Expected<LoadedScene> loadSceneText(const std::string& text, const std::string& name, const std::string& baseDir,
                                    const Json& overrides, VolumeCache* cache) {
  const auto start = std::chrono::steady_clock::now();
  try {
    Json doc = parseJsonText(text, name);
    if (!doc.is_object()) throwInput(name + ": top level: must be a JSON object");
    if (!overrides.is_null()) {
      checkPatchTargets(doc, overrides, name, "");
      doc.merge_patch(overrides);
    }
    LoadedScene out;
    Json& res = out.resolved;
    JsonObject top(doc, name, "", &res);
    top.integer("peakcast", std::nullopt, 1, 1);
    SceneParser p{name, baseDir, {}};
    if (top.has("figure")) p.figure(top.object("figure"));

    // Render options first: they decide which channels and tables are needed.
    Json renderDoc = doc.contains("render") ? doc["render"] : Json::object();
    if (!doc.contains("render")) top.resolve("render", Json::object());
    RenderOptions ropt = doc.contains("render") ? p.render(top.object("render"))
                                                : p.render(JsonObject(renderDoc, name, "render", &res["render"]));

    // TF space: which channels are loaded.
    const Json& axes = top.raw("tf_space");
    if (!axes.is_array() || axes.empty() || axes.size() > std::size_t(kMaxTfDims))
      top.fail("tf_space", "must be an array of 1 to " + std::to_string(kMaxTfDims) + " axes {\"channel\", \"range\"}");
    TfSpace space;
    std::vector<std::optional<std::vector<double>>> ranges;
    std::vector<Json> resolvedAxes;
    for (std::size_t m = 0; m < axes.size(); ++m) {
      Json r;
      JsonObject a(axes[m], name, "tf_space[" + std::to_string(m) + "]", &r);
      TfAxis axis;
      // A channel, or an axis derived from one on the fly (§11.3).
      const int forms = int(a.has("channel")) + int(a.has("gradient_magnitude_of")) +
                        int(a.has("inverse_gradient_magnitude_of"));
      if (forms != 1)
        a.fail("", "needs exactly one of \"channel\", \"gradient_magnitude_of\" or \"inverse_gradient_magnitude_of\"");
      if (a.has("gradient_magnitude_of")) {
        axis.kind = TfAxisKind::kGradientMagnitude;
        axis.channel = a.string("gradient_magnitude_of");
      } else if (a.has("inverse_gradient_magnitude_of")) {
        axis.kind = TfAxisKind::kInverseGradientMagnitude;
        axis.channel = a.string("inverse_gradient_magnitude_of");
      } else {
        axis.channel = a.string("channel");
      }
      std::optional<std::vector<double>> range;
      if (a.has("range")) {
        range = a.numbers("range", 2, 2);
        if (!((*range)[0] < (*range)[1])) a.fail("range", "lo must be < hi (lo = hi maps every value to 0)");
      }
      a.finish();
      space.axes.push_back(axis);
      ranges.push_back(range);
      resolvedAxes.push_back(r);
    }
    std::set<std::string> needed;
    for (const TfAxis& a : space.axes) needed.insert(a.channel);
    if (ropt.shading.enabled && !ropt.shading.gradientChannel.empty()) needed.insert(ropt.shading.gradientChannel);
    if (ropt.isosurface.requested && !ropt.isosurface.channel.empty() && !needed.count(ropt.isosurface.channel)) {
      needed.insert(ropt.isosurface.channel);
      p.isoOnlyChannel = ropt.isosurface.channel;
    }

    std::shared_ptr<Volume> volume;
    std::string cacheKey;
    if (cache != nullptr && doc.contains("volume")) {
      cacheKey = doc["volume"].dump() + "\n" + baseDir + "\n";
      for (const std::string& n : needed) cacheKey += n + "\n";
      cacheKey += std::string("layout ") + (ropt.channelLayout ? channelLayoutName(*ropt.channelLayout) : "auto") + "\n";
      if (auto it = cache->entries.find(cacheKey); it != cache->entries.end()) {
        top.raw("volume");  // parsed when it was cached
        top.resolve("volume", it->second.resolved);
        volume = it->second.volume;
      }
    }
    if (!volume) {
      volume = p.volume(top.object("volume"), needed);
      // Readers fill linear channels; reordering holds one channel twice while it runs. Under
      // `auto` a volume whose copy would not fit the budget stays linear.
      ChannelLayout layout = ropt.channelLayout.value_or(autoChannelLayout(*volume));
      if (layout != volume->layout) {
        Volume probe;
        probe.dims = volume->dims;
        probe.layout = layout;
        memory::Tally t;
        std::uint64_t bytes = 0;
        for (const Channel& c : volume->channels) bytes += c.data.size() * sizeof(float);
        t.add("the volume", bytes);
        t.add(std::string("one channel reordered to ") + channelLayoutName(layout),
              memory::checkedMul(probe.storageCount(), sizeof(float)));
        if (Status s = t.check(name + ": render.channel_layout"); !s) {
          if (ropt.channelLayout) throwInput(s.message());
          layout = volume->layout;
        }
      }
      setChannelLayout(*volume, layout);
      if (cache != nullptr) cache->entries[cacheKey] = {volume, res["volume"]};
    }
    for (std::size_t m = 0; m < space.axes.size(); ++m) {
      TfAxis& a = space.axes[m];
      a.channelIndex = volume->findChannel(a.channel);
      resolvedAxes[m]["kind"] = tfAxisKindName(a.kind);
      if (a.derived()) continue;
      const Channel& ch = volume->channels[a.channelIndex];
      a.rangeFromData = !ranges[m];
      a.lo = ranges[m] ? (*ranges[m])[0] : ch.lo;
      a.hi = ranges[m] ? (*ranges[m])[1] : ch.hi;
      resolvedAxes[m]["range"] = {a.lo, a.hi};
      resolvedAxes[m]["range_from_data"] = a.rangeFromData;
    }
    // Derived axes (§11.3): f̂ is normalised like the first channel axis of the base channel
    // (else by the channel's range); g_norm is computed once per base channel and range, and
    // only when a derived axis exists.
    std::map<std::tuple<int, double, double>, double> gNorms;
    for (std::size_t m = 0; m < space.axes.size(); ++m) {
      TfAxis& a = space.axes[m];
      if (!a.derived()) continue;
      const Channel& ch = volume->channels[a.channelIndex];
      a.baseLo = ch.lo;
      a.baseHi = ch.hi;
      for (const TfAxis& b : space.axes)
        if (!b.derived() && b.channelIndex == a.channelIndex) {
          a.baseLo = b.lo;
          a.baseHi = b.hi;
          break;
        }
      const auto key = std::make_tuple(a.channelIndex, a.baseLo, a.baseHi);
      auto it = gNorms.find(key);
      if (it == gNorms.end())
        it = gNorms.emplace(key, maxNodeGradientMagnitude(*volume, a.channelIndex, a.baseLo, a.baseHi)).first;
      a.gNorm = it->second;
      a.rangeFromData = !ranges[m];
      a.lo = ranges[m] ? (*ranges[m])[0] : 0.0;
      a.hi = ranges[m] ? (*ranges[m])[1] : a.gNorm;
      resolvedAxes[m]["base_channel"] = a.channel;
      resolvedAxes[m]["base_range"] = {a.baseLo, a.baseHi};
      resolvedAxes[m]["g_norm"] = a.gNorm;
      resolvedAxes[m]["range"] = {a.lo, a.hi};
      resolvedAxes[m]["range_from_data"] = a.rangeFromData;
    }
    res["tf_space"] = resolvedAxes;

    out.scene.sourcePath = name;
    out.scene.volume = volume;
    out.scene.tfSpace = space;
    out.scene.tf = p.transferFunction(top.object("transfer_function"), space.dims(), ropt.tfRes);
    out.scene.camera = p.camera(top.object("camera"), *volume);
    out.scene.render = ropt;
    top.finish();
    res["render"]["dt_ref"] = out.scene.dtRef();
    if (ropt.mode == Mode::kPreint && tfDims(out.scene.tf) == 1) {  // §3.3 defaults, now that W is known
      res["render"]["preint"]["resolution"] = preintResolution(out.scene);
      res["render"]["preint"]["substeps"] = preintSubsteps(out.scene);
    }

    if (Status s = validateScene(out.scene, name); !s) return s;
    if (ropt.isosurface.requested) {  // the oracle's target, recorded as used
      Expected<IsoTarget> t = resolveIsosurface(out.scene, name);
      if (!t) return t.status();
      Json& iso = res["render"]["isosurface"];
      iso["channel"] = t->channel;
      iso["axis"] = t->axis >= 0 ? Json(t->axis) : Json();
      iso["value"] = t->value;
      iso["value_source"] = isoValueSourceName(t->source);
      iso["u"] = finiteOrNull(t->u);
      iso["color"] = {t->color.x, t->color.y, t->color.z};
      iso["color_source"] = t->colorSource;
    }
    out.hash = fnvHex(res.dump(), *volume);
    out.loadSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  } catch (const InputError& e) {
    return Status::badInput(e.message);
  }
}

Expected<LoadedScene> loadScene(const std::string& path, const Json& overrides, VolumeCache* cache) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::badInput(path + ": cannot open the scene file (no such file or not readable)");
  std::stringstream ss;
  ss << in.rdbuf();
  return loadSceneText(ss.str(), path, fs::path(path).parent_path().string(), overrides, cache);
}

const std::string& demoSceneJson() {
  static const std::string kDemo = R"({
  "peakcast": 1,
  "volume": {"generator": "marschner-lobb", "dims": [128, 128, 128]},
  "tf_space": [{"channel": "value", "range": [0.0, 1.0]}],
  "transfer_function": {
    "type": "piecewise-linear", "alpha": "opacity", "resolution": 1024, "filter": "linear",
    "points": [[0.00, 0.0, [0.0, 0.0, 0.0]], [0.48, 0.0, [0.2, 0.3, 0.9]],
               [0.50, 0.9, [1.0, 0.8, 0.3]], [0.52, 0.0, [0.9, 0.2, 0.1]]]
  },
  "camera": {"projection": "perspective", "eye": [300, 220, 260], "target": [63.5, 63.5, 63.5],
             "up": [0, 0, 1], "fov_deg": 30, "size": [512, 512]},
  "render": {"mode": "postclass", "dt": 1.0, "tag_rule": "back",
             "shading": {"model": "blinn-phong", "gradient": "value"},
             "ert": 0.0, "precision": "double", "background": [0, 0, 0]}
}
)";
  return kDemo;
}

}  // namespace peakcast::io
