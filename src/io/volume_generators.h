// peakcast — the scene loader's registry of named volume generators beyond the built-in
// analytic fields (marschner-lobb, ramp, sphere). peakcast_io holds only this table; the
// generators themselves live in data_gen/ (peakcast_datagen, which depends on peakcast_io)
// and register here at start-up (datagen::registerSceneGenerators()), so the libraries do
// not depend on each other in a cycle. A scene names one as
//   "volume": {"generator": NAME, "preset": "small"|"full" | "dims": [X,Y,Z],
//              "seed": S, "params": {...}}.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "io/json_reader.h"
#include "peakcast/status.h"
#include "peakcast/volume.h"

namespace peakcast::io {

struct GeneratedVolume {
  Volume volume;
  Json params;  ///< every parameter as used, defaults filled in (recorded in the resolved scene)
};

struct VolumeGenerator {
  std::string name;
  std::vector<std::string> channels;  ///< every channel it can generate
  glm::ivec3 fullDims{2, 2, 2}, smallDims{2, 2, 2};
  /// Generates the named channels (all when empty) at `dims` (spacing 1, origin 0). `params`
  /// is the scene's params object (null when absent). Errors are kBadInput naming `where`.
  std::function<Expected<GeneratedVolume>(const glm::ivec3& dims, std::uint64_t seed, const Json& params,
                                          const std::vector<std::string>& channels, const std::string& where)>
      generate;
};

/// Adds `g`, replacing an entry of the same name. Thread-safe.
void registerVolumeGenerator(VolumeGenerator g);
/// A copy of the entry called `name`, or nullopt.
std::optional<VolumeGenerator> findVolumeGenerator(const std::string& name);
/// Registered names, sorted.
std::vector<std::string> volumeGeneratorNames();

}  // namespace peakcast::io
