// The suite's scenes and fixed ray sets (bench_common.h). Scenes are JSON, loaded by the same
// loader users use; every volume is a sampled grid, so f(R(t)) is a trilinear gather.
#include <cmath>
#include <tuple>
#include <utility>

#include <glm/geometric.hpp>

#include "bench_common.h"
#include "render/march.h"

namespace peakcast::bench {

namespace {

using io::Json;

// 128³ (box [0, 127]³) seen from the demo's camera, 128² pixels, no shading, no ERT.
Json camera128() {
  return {{"projection", "perspective"}, {"eye", {300, 220, 260}}, {"target", {63.5, 63.5, 63.5}},
          {"up", {0, 0, 1}}, {"fov_deg", 30}, {"size", {128, 128}}};
}
Json plainRender(double dt) {
  return {{"mode", "postclass"}, {"dt", dt}, {"shading", {{"model", "none"}}}, {"ert", 0.0},
          {"precision", "double"}, {"background", {0, 0, 0}}};
}

// The demo's sharp TF (a = 0.9 at ρ = 0.5, zero outside [0.48, 0.52]), a 1024-texel texture.
Json sharpTf1d() {
  return {{"type", "piecewise-linear"}, {"alpha", "opacity"}, {"resolution", 1024}, {"filter", "linear"},
          {"points", Json::array({Json::array({0.00, 0.0, {0.0, 0.0, 0.0}}), Json::array({0.48, 0.0, {0.2, 0.3, 0.9}}),
                                  Json::array({0.50, 0.9, {1.0, 0.8, 0.3}}), Json::array({0.52, 0.0, {0.9, 0.2, 0.1}})})}};
}

Json ml1d() {
  return {{"peakcast", 1},
          {"volume", {{"generator", "marschner-lobb"}, {"dims", {128, 128, 128}}, {"sampled", true}}},
          {"tf_space", Json::array({Json{{"channel", "value"}, {"range", {0.0, 1.0}}}})},
          {"transfer_function", sharpTf1d()},
          {"camera", camera128()},
          {"render", plainRender(1.0)}};
}

// ml_two_channel.json's lobes rasterised into a 256² nearest texture (preint-box integrates
// texels of a 2-D nearest texture).
Json ml2dNearest() {
  Json lobes = Json::array(
      {Json{{"mean", {0.5, 0.5}}, {"sigma", {0.03, 0.2}}, {"height", 2.0}, {"color", {1.0, 0.7, 0.2}}},
       Json{{"mean", {0.8, 0.3}}, {"sigma", {0.05, 0.05}}, {"height", 1.0}, {"color", {0.2, 0.6, 1.0}}}});
  return {{"peakcast", 1},
          {"volume",
           {{"dims", {128, 128, 128}},
            {"sampled", true},
            {"fields", Json::array({Json{{"name", "ml"}, {"generator", "marschner-lobb"}},
                                    Json{{"name", "ml_yzx"}, {"generator", "marschner-lobb"}, {"permute", "yzx"}}})}}},
          {"tf_space", Json::array({Json{{"channel", "ml"}, {"range", {0, 1}}}, Json{{"channel", "ml_yzx"}, {"range", {0, 1}}}})},
          {"transfer_function",
           {{"type", "gaussian"}, {"alpha", "extinction"}, {"rasterize", 256}, {"filter", "nearest"}, {"lobes", lobes}}},
          {"camera", camera128()},
          {"render", plainRender(1.0)}};
}

// 256³ (box [0, 255]³), the same view scaled ×2. The TF is nearly transparent everywhere
// (a ∈ [0.0005, 0.002]): every sample composites, T stays ≈ 0.5, nothing terminates early.
Json roofline() {
  return {{"peakcast", 1},
          {"volume", {{"generator", "marschner-lobb"}, {"dims", {256, 256, 256}}, {"sampled", true}}},
          {"tf_space", Json::array({Json{{"channel", "value"}, {"range", {0.0, 1.0}}}})},
          {"transfer_function",
           {{"type", "piecewise-linear"}, {"alpha", "opacity"}, {"resolution", 1024}, {"filter", "linear"},
            {"points", Json::array({Json::array({0.0, 0.0005, {0.2, 0.3, 0.9}}), Json::array({1.0, 0.002, {1.0, 0.8, 0.3}})})}}},
          {"camera",
           {{"projection", "perspective"}, {"eye", {600, 440, 520}}, {"target", {127.5, 127.5, 127.5}},
            {"up", {0, 0, 1}}, {"fov_deg", 30}, {"size", {128, 128}}}},
          {"render", plainRender(1.0)}};
}

Json sceneJson(SceneId id) {
  switch (id) {
    case SceneId::kMl1d: return ml1d();
    case SceneId::kMl2dNearest: return ml2dNearest();
    case SceneId::kRoofline: return roofline();
  }
  return ml1d();
}

}  // namespace

const char* sceneName(SceneId id) {
  switch (id) {
    case SceneId::kMl1d: return "ml128-1d";
    case SceneId::kMl2dNearest: return "ml128-2d-nearest";
    case SceneId::kRoofline: return "ml256-transparent";
  }
  return "?";
}

SceneId sceneForMode(std::string_view mode) {
  return mode == "preint-box" ? SceneId::kMl2dNearest : SceneId::kMl1d;
}

const Scene* benchScene(SceneId id, std::string_view mode, std::string* error, ChannelLayout layout) {
  // The loaded base scene per (id, layout) (the volume is generated once per layout), then one
  // copy per mode.
  static std::map<std::pair<SceneId, ChannelLayout>, std::unique_ptr<Expected<io::LoadedScene>>> bases;
  static std::map<std::tuple<SceneId, std::string, ChannelLayout>, std::unique_ptr<Scene>> scenes;
  auto& base = bases[{id, layout}];
  if (!base) {
    Json doc = sceneJson(id);
    doc["render"]["channel_layout"] = channelLayoutName(layout);
    base = std::make_unique<Expected<io::LoadedScene>>(io::loadSceneText(doc.dump(), sceneName(id), ""));
  }
  if (!*base) {
    *error = base->status().message();
    return nullptr;
  }
  auto& scene = scenes[{id, std::string(mode), layout}];
  if (!scene) {
    scene = std::make_unique<Scene>((*base)->scene);
    const std::optional<Mode> m = parseMode(mode);
    if (!m) {
      *error = "unknown mode " + std::string(mode);
      scene.reset();
      return nullptr;
    }
    scene->render.mode = *m;
  }
  return scene.get();
}

std::vector<BenchRay> benchRays(const Scene& scene, int stride) {
  const Volume& vol = *scene.volume;
  const glm::dvec3 lo = vol.boxLo(), hi = vol.boxHi();
  const glm::dvec3 texExtent = glm::dvec3(vol.dims) * vol.spacing;
  OpacityLaw law;
  law.kind = scene.render.opacityLaw;
  std::vector<BenchRay> rays;
  for (int q = stride / 2; q < scene.camera.height; q += stride)
    for (int p = stride / 2; p < scene.camera.width; p += stride) {
      BenchRay r;
      scene.camera.ray(p, q, r.origin, r.dir);
      if (!clipRay(r.origin, r.dir, lo, hi, r.tIn, r.tOut)) continue;
      r.texScale = law.needsTexScale() ? glm::length(r.dir / texExtent) : 1.0;
      rays.push_back(r);
    }
  return rays;
}

MarchSetup::MarchSetup(const Scene& s)
    : scene(s), sampler(*s.volume, s.tfSpace), shader(s), dtRef(s.dtRef()) {
  law.kind = s.render.opacityLaw;
  law.correction = s.render.correction;
  law.dtRef = s.dtRef();
  law.unitDistance = s.render.vtkUnitDistance;
  law.densityScale = s.render.osprayDensityScale;
}

std::string benchName(std::initializer_list<std::string_view> parts) {
  std::string s;
  for (std::string_view p : parts) {
    if (!s.empty()) s += '/';
    s += p;
  }
  return s;
}

}  // namespace peakcast::bench
