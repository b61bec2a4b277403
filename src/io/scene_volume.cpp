// peakcast — the scene parser, its volume section: grids, generators, geometry, and the figure block (scene_parser.h).
#include "io/scene_parser.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "core/memory_budget.h"
#include "io/volume_io.h"
#include "volume/gradient_magnitude.h"

namespace peakcast::io::detail {

Channel SceneParser::generatorChannel(const Volume& v, const std::string& name, FieldKind kind,
                                      const AnalyticParams& p, bool sampled) {
  Channel c = makeAnalyticChannel(name, kind, p);
  if (sampled)  // a float32 grid of the declared dims, within the memory budget
    if (Status s = memory::check(memory::checkedMul(v.nodeCount(), sizeof(float)),
                                 file + ": volume.dims: the sampled channel '" + name + "'");
        !s)
      throwInput(s.message());
  return sampled ? sampleToGrid(v, c) : c;
}

FieldKind SceneParser::generatorKind(JsonObject& o, const std::string& key) {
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
AnalyticParams SceneParser::generatorParams(JsonObject& o, FieldKind kind, const Volume& v) {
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

void SceneParser::geometry(JsonObject& o, Volume& v) {
  const auto d = o.numbers("dims", 3, 3, std::vector<double>{64, 64, 64});
  for (int m = 0; m < 3; ++m) {
    if (d[m] != std::floor(d[m]) || std::abs(d[m]) > 2e9) o.fail("dims", "must be three integers");
    v.dims[m] = int(d[m]);
  }
  v.spacing = o.vec3("spacing", glm::dvec3(1.0));
  v.origin = o.vec3("origin", glm::dvec3(0.0));
  if (Status s = validateGeometry(v.dims, v.spacing, v.origin, o.where("dims")); !s) throwInput(s.message());
}

// A data_gen generator (data_gen/generator.h, datagen::findSceneGenerator): dims from "dims" or
// "preset" (default full), "seed", "params"; spacing 1, origin 0.
std::shared_ptr<Volume> SceneParser::registeredVolume(JsonObject& o, const datagen::SceneGenerator& g, const std::set<std::string>& needed) {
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
      o.fail("", g.name + " has no channel '" + n + "'; it has: " + list);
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

std::shared_ptr<Volume> SceneParser::volume(JsonObject o, const std::set<std::string>& needed) {
  auto v = std::make_shared<Volume>();
  std::vector<std::string> available;  // every channel the volume defines (for a typo's message)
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
                                    o.where("file"), slab);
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
    available.push_back(name);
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
      available.push_back(name);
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
      std::string list;
      for (const std::string& c : available) list += (list.empty() ? "" : ", ") + c;
      o.fail("", "has no channel '" + n + "'; it has: " + list);
    }
  return v;
}

// "figure": the paper figure a scene reproduces and the frames it compares, each a mode with
// optional dt/ds/tf_res and a merge patch over the scene. Validated and recorded; rendering
// ignores it (eval/ reads it from the resolved scene).
void SceneParser::figure(JsonObject o) {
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
    if (!parseMode(mode) && mode != kIsosurfaceMeshName)
      f.fail("mode", "'" + mode + "' is not an implemented mode (implemented: " + renderModeNameList() + ")");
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

}  // namespace peakcast::io::detail
