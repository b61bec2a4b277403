// peakcast — scene files (JSON, "peakcast": 1): parsing with unknown-key rejection, the
// resolved scene recorded in every output, the scene hash, and the embedded demo scene.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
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

/// A distributed rank's part of the scene's volume (#22, src/dist/distributed.h): which z slab
/// it keeps, and how its own values become the whole volume's (MPI reductions over the ranks,
/// or a test's known answers). Every rank loads the same scene, so the calls come in the same
/// order on every rank.
struct SlabRequest {
  /// The slab to keep of a volume with these dims and spacing, for the scene's render.dt
  /// (the ghost layers' width): once, after the volume's header is read.
  std::function<NodeSlab(const glm::ivec3& dims, const glm::dvec3& spacing, double dt)> slabOf;
  /// [lo, hi] over every rank's finite values of channel `what`; each passes its own.
  std::function<void(const std::string& what, double& lo, double& hi)> minMax;
  /// The largest of every rank's `v` (g_norm over each rank's own nodes).
  std::function<double(const std::string& what, double v)> max;
  /// render.dt as parsed (the loader fills it before the volume is read).
  double dt = 0.0;
};

/// Loads a scene file. `overrides` (a JSON object, may be null) is merged into the document
/// (RFC 7386 merge patch) before parsing; the CLI uses it for --dt, --mode, etc. Relative
/// volume and TF paths are relative to the scene file's directory.
/// With `slab`, only its z slab of the volume is kept (raw sidecars read only those bytes;
/// other sources are read whole and cut); channel ranges and g_norm are the whole volume's.
Expected<LoadedScene> loadScene(const std::string& path, const Json& overrides = Json(), VolumeCache* cache = nullptr,
                                const SlabRequest* slab = nullptr);

/// Same, from text; `name` is used in messages, `baseDir` resolves relative paths.
Expected<LoadedScene> loadSceneText(const std::string& text, const std::string& name,
                                    const std::string& baseDir, const Json& overrides = Json(),
                                    VolumeCache* cache = nullptr, const SlabRequest* slab = nullptr);

/// A volume the caller holds in memory, used in place of the scene's "volume" block (the
/// Python package's numpy arrays, python/). `build` receives the channels the scene uses
/// (tf_space, render.shading.gradient, render.isosurface.channel) and returns a linear volume
/// with at least those, each grid channel holding dims.x·dims.y·dims.z values; a missing one
/// is bad input "<what> has no channel 'X'; it has: a, b" (as every reader says it, so the
/// loader can name the scene field). The loader then validates the geometry and the channel
/// sizes, sanitises non-finite values (§1.2: counted in Channel::sanitized) and applies
/// render.channel_layout, as for a volume it read. `resolved` is what the resolved scene
/// records as "volume" (the scene hash also covers the node values).
struct SuppliedVolume {
  std::function<Expected<Volume>(const std::set<std::string>& needed)> build;
  Json resolved;
};

/// loadSceneText with `volume` in place of the scene's "volume" block: the block may be
/// absent, and one that is given is replaced, not read (its keys are not checked). Errors as
/// loadSceneText's; a geometry or channel size that does not hold is bad input naming
/// `name: volume`.
Expected<LoadedScene> loadSceneTextWithVolume(const std::string& text, const std::string& name,
                                              const std::string& baseDir, const SuppliedVolume& volume,
                                              const Json& overrides = Json());

/// The same for a scene file (relative TF paths resolve against its directory).
Expected<LoadedScene> loadSceneWithVolume(const std::string& path, const SuppliedVolume& volume,
                                          const Json& overrides = Json());

/// The embedded default scene of `peakcast demo`: an analytic Marschner–Lobb volume with a
/// sharp 1-D TF, shaded.
const std::string& demoSceneJson();

}  // namespace peakcast::io
