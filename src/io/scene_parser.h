// peakcast — the scene parser (docs/scene-format.md): one object per file being read, its
// methods split by scene section — scene_volume.cpp (volume, generators, figure), scene_tf.cpp
// (transfer functions), scene_render.cpp (camera, render options) — and driven by
// loadSceneText (scene_io.cpp). Internal to src/io.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include <glm/vec3.hpp>

#include "core/json_reader.h"
#include "data_gen/generator.h"
#include "peakcast/scene.h"

namespace peakcast::io {
struct SlabRequest;
}  // namespace peakcast::io

namespace peakcast::io::detail {

/// A relative path of the scene resolved against the scene file's folder.
inline std::string resolvePath(const std::string& baseDir, const std::string& p) {
  namespace fs = std::filesystem;
  if (p.empty() || fs::path(p).is_absolute() || baseDir.empty()) return p;
  return (fs::path(baseDir) / p).string();
}

struct SceneParser {
  std::string file, baseDir;
  /// A channel only render.isosurface names (so that a missing one is reported there).
  std::string isoOnlyChannel;
  /// Things accepted but worth a word (LoadedScene::warnings).
  std::vector<std::string> warnings;
  /// A distributed rank's slab (#22); null: the whole volume.
  const io::SlabRequest* slab = nullptr;

  [[noreturn]] void failIsoChannel(const std::string& n) const {
    throwInput(file + ": render.isosurface.channel: '" + n + "' is not a channel of the volume");
  }

  static bool builtinGenerator(const std::string& g) { return g == "marschner-lobb" || g == "ramp" || g == "sphere"; }

  FieldKind generatorKind(JsonObject& o, const std::string& key);

  // Generator parameters that live beside "generator" (volume level or per field).
  AnalyticParams generatorParams(JsonObject& o, FieldKind kind, const Volume& v);

  void geometry(JsonObject& o, Volume& v);

  // A generator's channel, sampled into a float32 grid of the declared dims when `sampled`
  // (within the memory budget).
  Channel generatorChannel(const Volume& v, const std::string& name, FieldKind kind, const AnalyticParams& p,
                           bool sampled);

  // A data_gen generator (data_gen/generator.h, datagen::findSceneGenerator): dims from "dims" or
  // "preset" (default full), "seed", "params"; spacing 1, origin 0.
  std::shared_ptr<Volume> registeredVolume(JsonObject& o, const datagen::SceneGenerator& g, const std::set<std::string>& needed);

  std::shared_ptr<Volume> volume(JsonObject o, const std::set<std::string>& needed);

  // "figure": the paper figure a scene reproduces and the frames it compares, each a mode with
  // optional dt/ds/tf_res and a merge patch over the scene. Validated and recorded; rendering
  // ignores it (eval/ reads it from the resolved scene).
  void figure(JsonObject o);

  TfFilter filter(JsonObject& o);
  AlphaMeaning alpha(JsonObject& o, AlphaMeaning fallback);

  glm::dvec3 color(JsonObject& o, const Json& j, const std::string& key);

  // The path of `key` inside `o` without the "file: " prefix, for nested JsonObjects.
  std::string subPath(const JsonObject& o, const std::string& key) { return o.where(key).substr(file.size() + 2); }

  int effectiveResolution(JsonObject& o, const std::optional<int>& tfRes);

  // §12.1 (S13) over M axes.
  SupGaussianTf supGaussianTf(JsonObject& o, int M, const std::optional<int>& tfRes);

  BoxTf boxTf(JsonObject& o, int M, const std::optional<int>& tfRes);

  // §12.2: every factor is a TF object plus "axes"; the axes partition tf_space.
  ProductTf productTf(JsonObject& o, int M, const std::optional<int>& tfRes);

  // A ParaView colour-map preset as a 1-D opacity texture (vtkPiecewiseFunction /
  // vtkColorTransferFunction interpolation, src/tf/vtk_colormap.h).
  TextureTf paraviewTf(JsonObject& o, int M, const std::optional<int>& tfRes);

  TransferFunction transferFunction(JsonObject o, int M, const std::optional<int>& tfRes);

  Camera camera(JsonObject o, const Volume& v);

  // render.preint (docs/algorithms.md §3): every key defaulted and recorded; resolution and
  // substeps default from the TF and are recorded once it is known (loadSceneText).
  void preint(JsonObject& render, PreintOptions& po);

  // render.peak1d (docs/algorithms.md §6): every key defaulted and recorded.
  void peak1d(JsonObject& render, Peak1dOptions& po);

  // render.isosurface (the isosurface-mesh oracle): `channel` is a channel name or a TF-space
  // axis index; `value` (channel units) is optional here and resolved with the TF later
  // (resolveIsosurface), as are the defaults of `channel`.
  void isosurface(JsonObject& render, IsosurfaceOptions& iso);

  RenderOptions render(JsonObject o);
};

}  // namespace peakcast::io::detail
