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

#include "core/interrupt.h"
#include "core/memory_budget.h"
#include "data_gen/generator.h"
#include "io/image_io.h"
#include "io/paraview_preset.h"
#include "io/scene_parser.h"
#include "io/volume_io.h"
#include "scene/isosurface_target.h"
#include "tf/preint_table.h"
#include "volume/gradient_magnitude.h"

namespace peakcast::io {

namespace fs = std::filesystem;

using detail::resolvePath;
using detail::SceneParser;

namespace {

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

// A supplied volume (SuppliedVolume): built with the channels the scene needs, then checked
// as a reader's volume would be (geometry, one value per node, non-finite values sanitised).
std::shared_ptr<Volume> suppliedVolume(const SuppliedVolume& supplied, const std::set<std::string>& needed,
                                       const std::string& name) {
  if (!supplied.build) throwInput(name + ": volume: no volume was supplied");
  Expected<Volume> built = supplied.build(needed);
  if (!built) throwInput(built.status().message());
  auto v = std::make_shared<Volume>(std::move(built.value()));
  const std::string where = name + ": volume";
  if (Status s = validateGeometry(v->dims, v->spacing, v->origin, where); !s) throwInput(s.message());
  if (v->layout != ChannelLayout::kLinear || !v->slab.whole())
    throwInput(where + ": a supplied volume must be whole and linear (x fastest)");
  for (Channel& c : v->channels) {
    if (c.kind != FieldKind::kGrid) continue;
    if (std::uint64_t(c.data.size()) != v->nodeCount())
      throwInput(where + ": channel '" + c.name + "' holds " + std::to_string(c.data.size()) + " values, not " +
                 std::to_string(v->nodeCount()) + " (" + std::to_string(v->dims.x) + "×" + std::to_string(v->dims.y) +
                 "×" + std::to_string(v->dims.z) + " nodes)");
    sanitizeChannel(c);
  }
  return v;
}

Expected<LoadedScene> loadSceneImpl(const std::string& text, const std::string& name, const std::string& baseDir,
                                    const Json& overrides, VolumeCache* cache, const SlabRequest* slab,
                                    const SuppliedVolume* supplied) {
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
    if (!doc.contains("peakcast") && !doc.contains("volume") && supplied == nullptr) {  // another peakcast file, or none (#24)
      const std::string what = doc.contains("peakcast_sweep") ? "a sweep spec (run it with peakcast sweep)"
                               : doc.contains("scenes")       ? "a suite or list of scenes, not a scene"
                                                              : "not a peakcast scene";
      throwInput(name + ": not a scene file (no 'peakcast' or 'volume' key): " + what);
    }
    top.integer("peakcast", std::nullopt, 1, 1);
    SceneParser p{name, baseDir, {}, {}};
    if (top.has("figure")) p.figure(top.object("figure"));

    // Render options first: they decide which channels and tables are needed.
    Json renderDoc = doc.contains("render") ? doc["render"] : Json::object();
    if (!doc.contains("render")) top.resolve("render", Json::object());
    RenderOptions ropt = doc.contains("render") ? p.render(top.object("render"))
                                                : p.render(JsonObject(renderDoc, name, "render", &res["render"]));
    SlabRequest slabAtDt;  // a distributed rank's slab (#22), its ghosts sized by render.dt
    if (slab != nullptr) {
      slabAtDt = *slab;
      slabAtDt.dt = ropt.dt;
      p.slab = &slabAtDt;
    }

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
    // Each channel the scene needs, with the first field that names it: a channel the volume
    // lacks is the typo of that field, not of volume.file (#24).
    std::set<std::string> needed;
    std::map<std::string, std::string> neededBy;
    for (std::size_t m = 0; m < space.axes.size(); ++m) {
      const TfAxis& a = space.axes[m];
      needed.insert(a.channel);
      neededBy.emplace(a.channel, "tf_space[" + std::to_string(m) + "]." +
                                      (a.kind == TfAxisKind::kGradientMagnitude          ? "gradient_magnitude_of"
                                       : a.kind == TfAxisKind::kInverseGradientMagnitude ? "inverse_gradient_magnitude_of"
                                                                                         : "channel"));
    }
    if (ropt.shading.enabled && !ropt.shading.gradientChannel.empty()) {
      needed.insert(ropt.shading.gradientChannel);
      neededBy.emplace(ropt.shading.gradientChannel, "render.shading.gradient");
    }
    if (ropt.isosurface.requested && !ropt.isosurface.channel.empty() && !needed.count(ropt.isosurface.channel)) {
      needed.insert(ropt.isosurface.channel);
      neededBy.emplace(ropt.isosurface.channel, "render.isosurface.channel");
      p.isoOnlyChannel = ropt.isosurface.channel;
    }

    std::shared_ptr<Volume> volume;
    std::string cacheKey;
    if (cache != nullptr && doc.contains("volume") && slab == nullptr && supplied == nullptr) {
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
      try {
        if (supplied != nullptr) {  // replaces the scene's block, which is not read
          if (top.has("volume")) top.raw("volume");
          top.resolve("volume", supplied->resolved);
          volume = suppliedVolume(*supplied, needed, name);
        } else {
          volume = p.volume(top.object("volume"), needed);
        }
      } catch (const InputError& e) {
        // Every reader and generator says "... has no channel 'X'; it has: ...".
        for (const auto& [channel, field] : neededBy) {
          if (e.message.find("has no channel '" + channel + "'") == std::string::npos) continue;
          const std::size_t list = e.message.find("; it has: ");
          throwInput(name + ": " + field + ": the volume has no channel '" + channel + "'" +
                     (list == std::string::npos ? std::string() : e.message.substr(list)));
        }
        throw;
      }
      // A distributed rank (#22): a source read whole is cut to the rank's slab (its ranges
      // are the whole volume's already); a raw sidecar read only the slab.
      if (slab != nullptr && volume->slab.whole())
        cropToSlab(*volume, slabAtDt.slabOf(volume->dims, volume->spacing, slabAtDt.dt));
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
      // A channel with no finite value renders nothing and has no range (#24): refused.
      if (const Channel& c = volume->channels[a.channelIndex];
          c.kind == FieldKind::kGrid && !c.data.empty() && c.sanitized.total() >= std::uint64_t(c.data.size()))
        throwInput(name + ": tf_space[" + std::to_string(m) + "].channel: '" + c.name + "' of " + volume->source +
                   " has no finite values (all " + std::to_string(c.data.size()) + " nodes NaN or ±Inf)");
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
        it = gNorms.emplace(key, slab != nullptr ? slab->max("g_norm of " + a.channel,
                                                             maxNodeGradientMagnitude(*volume, a.channelIndex, a.baseLo, a.baseHi))
                                                 : maxNodeGradientMagnitude(*volume, a.channelIndex, a.baseLo, a.baseHi))
                 .first;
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
    out.warnings = p.warnings;
    return out;
  } catch (const InputError& e) {
    // A generator stopped by SIGINT fails as interrupted, not as bad input (exit 130).
    if (interruptRequested()) return interruptedStatus();
    return Status::badInput(e.message);
  }
}

}  // namespace

Expected<LoadedScene> loadSceneText(const std::string& text, const std::string& name, const std::string& baseDir,
                                    const Json& overrides, VolumeCache* cache, const SlabRequest* slab) {
  return loadSceneImpl(text, name, baseDir, overrides, cache, slab, nullptr);
}

Expected<LoadedScene> loadSceneTextWithVolume(const std::string& text, const std::string& name,
                                              const std::string& baseDir, const SuppliedVolume& volume,
                                              const Json& overrides) {
  return loadSceneImpl(text, name, baseDir, overrides, nullptr, nullptr, &volume);
}

namespace {

Expected<std::string> readSceneFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::badInput(path + ": cannot open the scene file (no such file or not readable)");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

Expected<LoadedScene> loadScene(const std::string& path, const Json& overrides, VolumeCache* cache,
                                const SlabRequest* slab) {
  Expected<std::string> text = readSceneFile(path);
  if (!text) return text.status();
  return loadSceneText(*text, path, fs::path(path).parent_path().string(), overrides, cache, slab);
}

Expected<LoadedScene> loadSceneWithVolume(const std::string& path, const SuppliedVolume& volume,
                                          const Json& overrides) {
  Expected<std::string> text = readSceneFile(path);
  if (!text) return text.status();
  return loadSceneTextWithVolume(*text, path, fs::path(path).parent_path().string(), volume, overrides);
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
