// peakcast — scene files (JSON, "peakcast": 1): parsing with unknown-key rejection, the
// resolved scene recorded in every output, the scene hash, and the embedded demo scene.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "core/json_reader.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast::io {

struct LoadedScene {
  Scene scene;
  Json resolved;          ///< every option as used, defaults filled in
  std::string hash;       ///< FNV-1a 64 of the resolved scene and the loaded channel data, hex
  double loadSeconds = 0.0;
  /// Accepted but worth a word (e.g. piecewise-linear points out of order); the CLI prints
  /// each as "peakcast: warning: ..." unless -q.
  std::vector<std::string> warnings;
};

/// Volumes already loaded, keyed by their scene JSON, base directory and the channels used:
/// a sweep that renders one scene under many options loads (or generates) its volume once.
/// The volume and its resolved JSON are shared; a cached volume is never modified.
struct VolumeCache {
  struct Entry {
    std::shared_ptr<Volume> volume;
    Json resolved;
  };
  std::map<std::string, Entry> entries;
};

/// Loads a scene file. `overrides` (a JSON object, may be null) is merged into the document
/// (RFC 7386 merge patch) before parsing; the CLI uses it for --dt, --mode, etc. Relative
/// volume and TF paths are relative to the scene file's directory.
Expected<LoadedScene> loadScene(const std::string& path, const Json& overrides = Json(), VolumeCache* cache = nullptr);

/// Same, from text; `name` is used in messages, `baseDir` resolves relative paths.
Expected<LoadedScene> loadSceneText(const std::string& text, const std::string& name,
                                    const std::string& baseDir, const Json& overrides = Json(),
                                    VolumeCache* cache = nullptr);

/// The embedded default scene of `peakcast demo`: an analytic Marschner–Lobb volume with a
/// sharp 1-D TF, shaded.
const std::string& demoSceneJson();

}  // namespace peakcast::io
