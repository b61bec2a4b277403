// peakcast data_gen — synthetic datasets for the paper's scenarios (`peakcast gen NAME`).
//
// A generator is deterministic for a given (seed, params, dims): every random choice is a
// counter-based draw (rng.h) and every node is computed independently, so results do not
// depend on thread count. Where the data are an analytic function, the generator exposes it
// as a Field — exact value and gradient in double over box coordinates q ∈ [0,1]^3 — so tests
// and ground truth can use it without reconstruction error (STYLE.md "data_gen/").
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "core/json_reader.h"
#include "peakcast/status.h"
#include "peakcast/volume.h"

namespace peakcast::datagen {

/// A channel a generator writes, with the range its values are documented to lie in.
struct ChannelInfo {
  std::string name;
  double lo = 0.0, hi = 1.0;
  std::string meaning;
};

/// A numeric parameter with its default and admissible closed range.
struct ParamSpec {
  std::string name;
  double value = 0.0;  ///< default
  double lo = 0.0, hi = 0.0;
  bool integer = false;
  std::string meaning;
};

/// Parameter values by name; resolveParams() fills every default.
using Params = std::map<std::string, double>;

/// The continuous field behind a generator for one (seed, params). Box coordinates: q = 0 at
/// the first node, q = 1 at the last, per axis; the volume's world point x maps to
/// q = (x − boxLo) / (boxHi − boxLo). Channels are indexed as Generator::channels().
class Field {
 public:
  virtual ~Field() = default;
  /// Every channel's value at q, written to out[0 .. channelCount−1].
  virtual void values(const glm::dvec3& q, double* out) const = 0;
  /// Channel `channel`'s value at q (the same number values() writes).
  virtual double value(int channel, const glm::dvec3& q) const = 0;
  /// ∂value/∂q at q (exact: analytic or forward-mode differentiation of the same formula).
  virtual glm::dvec3 gradient(int channel, const glm::dvec3& q) const = 0;
};

/// What to generate. `params` may omit keys (defaults apply); `channels` empty = all.
struct Request {
  glm::ivec3 dims{2, 2, 2};
  std::uint64_t seed = 1;
  Params params;
  std::vector<std::string> channels;
};

class Generator {
 public:
  virtual ~Generator() = default;
  virtual std::string name() const = 0;
  /// One line: what it is and which figure it stands in for.
  virtual std::string summary() const = 0;
  virtual std::vector<ChannelInfo> channels() const = 0;
  /// The full resolution (the paper-scale dataset) and the small preset (CI, quick looks).
  virtual glm::ivec3 fullDims() const = 0;
  virtual glm::ivec3 smallDims() const = 0;
  virtual std::vector<ParamSpec> params() const { return {}; }
  /// Checks of resolved parameters beyond their ranges (kBadInput naming `where`).
  virtual Status check(const Params& params, const std::string& where) const { return Status::ok(); }
  /// How files store the channels: "float32", or "uint8"/"uint16" for quantised data.
  virtual std::string storedType(const Params& params) const { return "float32"; }
  /// The analytic field, or null where the data exist only on the grid (ftle-pair).
  /// `params` must be resolved (resolveParams).
  virtual std::unique_ptr<Field> field(std::uint64_t seed, const Params& params) const { return nullptr; }
  /// The node values of the requested channels, float32, spacing 1, origin 0. The default
  /// samples field() at the nodes; generators whose grid differs (noise, quantisation, flow
  /// maps) override it. `request` is validated and resolved (generate() below).
  virtual Volume sample(const Request& request) const;

  /// Index of a channel by name, or −1.
  int channelIndex(const std::string& name) const;
};

/// Every generator, in the order `peakcast gen --list` shows them.
const std::vector<const Generator*>& generators();
/// The generator called `name`, or null.
const Generator* findGenerator(std::string_view name);
/// "a, b, c" of every generator name, for messages.
std::string generatorNames();

/// Upper bound on the nodes of one generated volume (each channel is 4 bytes per node).
inline constexpr std::uint64_t kMaxGeneratedNodes = std::uint64_t(1) << 30;

/// Fills every default into `given`; an unknown name, a value outside its range or a
/// non-integer for an integer parameter is kBadInput naming `where` and the parameter.
Expected<Params> resolveParams(const Generator& g, const Params& given, const std::string& where);

/// Parses "name=value" assignments (`--param`); kBadInput naming `where` when malformed.
Expected<Params> parseParamAssignments(const std::vector<std::string>& assignments, const std::string& where);

/// Parses a JSON object of numbers {"name": value, ...} (a scene's volume.params).
Expected<Params> paramsFromJson(const io::Json& object, const std::string& where);

/// Checks dims for generation: each ≥ 2 and at most kMaxGeneratedNodes nodes in all.
Status validateGenerateDims(const glm::ivec3& dims, const std::string& where);

/// Validates `request` (dims, params, channel names) and generates; errors are kBadInput
/// naming `where`. The volume's source is "generator:NAME".
Expected<Volume> generate(const Generator& g, Request request, const std::string& where);

/// How a file was made: {"generator", "seed", "dims", "params" (resolved), "channels"
/// [{"name", "range", "meaning"}], "peakcast_version"}; `request` must be resolved.
io::Json provenance(const Generator& g, const Request& request);

/// FNV-1a 64 over dims and every channel's name and float32 bytes, in channel order.
std::uint64_t volumeChecksum(const Volume& v);
/// The checksum as 16 hex digits.
std::string checksumHex(std::uint64_t h);

/// A generated volume as the scene loader takes it: the volume and every parameter as used,
/// defaults filled in (recorded in the resolved scene).
struct GeneratedVolume {
  Volume volume;
  io::Json params;
};

/// A generator as a scene names it ("volume": {"generator": NAME, "preset": "small"|"full" |
/// "dims": [X,Y,Z], "seed": S, "params": {...}}; src/io/scene_io.cpp): found in this one table,
/// with no registration, so any caller of io::loadScene can load a generator scene.
struct SceneGenerator {
  std::string name;
  std::vector<std::string> channels;  ///< every channel it can generate
  glm::ivec3 fullDims{2, 2, 2}, smallDims{2, 2, 2};
  /// Generates the named channels (all when empty) at `dims` (spacing 1, origin 0). `params`
  /// is the scene's params object (null when absent). Errors are kBadInput naming `where`.
  std::function<Expected<GeneratedVolume>(const glm::ivec3& dims, std::uint64_t seed, const io::Json& params,
                                          const std::vector<std::string>& channels, const std::string& where)>
      generate;
};

/// The scene generator called `name` (any of generators()), or nullopt.
std::optional<SceneGenerator> findSceneGenerator(const std::string& name);
/// Every generator's name, in generators() order.
std::vector<std::string> sceneGeneratorNames();

}  // namespace peakcast::datagen
