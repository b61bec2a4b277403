#include "data_gen/generator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>

#include "core/format.h"
#include "core/interrupt.h"
#include "data_gen/combustion4.h"
#include "data_gen/cosmo_pair.h"
#include "data_gen/ct_phantom.h"
#include "data_gen/ftle_pair.h"
#include "data_gen/grid_sampling.h"
#include "data_gen/marschner_lobb.h"
#include "data_gen/vortex_jet.h"

namespace peakcast::datagen {

int Generator::channelIndex(const std::string& name) const {
  const auto list = channels();
  for (std::size_t c = 0; c < list.size(); ++c)
    if (list[c].name == name) return int(c);
  return -1;
}

Volume Generator::sample(const Request& request) const {
  const std::unique_ptr<Field> f = field(request.seed, request.params);
  std::vector<int> wanted;
  for (const std::string& n : request.channels) wanted.push_back(channelIndex(n));
  const int total = int(channels().size());
  return sampleField(request.dims, channels(), wanted,
                     [&](const glm::dvec3& q, double* out) { f->values(q, out); }, total);
}

const std::vector<const Generator*>& generators() {
  static const std::vector<const Generator*> kAll = {
      &marschnerLobbGenerator(), &vortexJetGenerator(), &ftlePairGenerator(),
      &cosmoPairGenerator(),     &ctPhantomGenerator(), &combustion4Generator()};
  return kAll;
}

const Generator* findGenerator(std::string_view name) {
  for (const Generator* g : generators())
    if (g->name() == name) return g;
  return nullptr;
}

std::string generatorNames() {
  std::string s;
  for (const Generator* g : generators()) s += (s.empty() ? "" : ", ") + g->name();
  return s;
}

namespace {

std::string paramList(const Generator& g) {
  std::string s;
  for (const ParamSpec& p : g.params()) s += (s.empty() ? "" : ", ") + p.name;
  return s.empty() ? std::string("none") : s;
}

}  // namespace

Expected<Params> resolveParams(const Generator& g, const Params& given, const std::string& where) {
  const std::vector<ParamSpec> specs = g.params();
  for (const auto& [name, value] : given) {
    auto it = std::find_if(specs.begin(), specs.end(), [&name = name](const ParamSpec& p) { return p.name == name; });
    if (it == specs.end())
      return Status::badInput(where + ": '" + name + "' is not a parameter of " + g.name() +
                              " (its parameters: " + paramList(g) + ")");
    if (!std::isfinite(value)) return Status::badInput(where + ": " + name + " must be finite");
    if (it->integer && value != std::floor(value))
      return Status::badInput(where + ": " + name + " = " + exactNumber(value) + " must be an integer");
    if (!(value >= it->lo && value <= it->hi))
      return Status::badInput(where + ": " + name + " = " + exactNumber(value) + " must lie in [" +
                              exactNumber(it->lo) + ", " + exactNumber(it->hi) + "]");
  }
  Params out;
  for (const ParamSpec& p : specs) {
    auto it = given.find(p.name);
    out[p.name] = it == given.end() ? p.value : it->second;
  }
  return out;
}

Expected<Params> parseParamAssignments(const std::vector<std::string>& assignments, const std::string& where) {
  Params out;
  for (const std::string& a : assignments) {
    const std::size_t eq = a.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == a.size())
      return Status::badInput(where + " '" + a + "': expected NAME=VALUE");
    const std::string name = a.substr(0, eq), text = a.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !std::isfinite(v))
      return Status::badInput(where + " '" + a + "': '" + text + "' is not a finite number");
    if (!out.emplace(name, v).second) return Status::badInput(where + " '" + a + "': " + name + " is given twice");
  }
  return out;
}

Expected<Params> paramsFromJson(const io::Json& object, const std::string& where) {
  Params out;
  if (object.is_null()) return out;
  if (!object.is_object()) return Status::badInput(where + ": must be an object of numbers {\"name\": value}");
  for (auto it = object.begin(); it != object.end(); ++it) {
    if (!it.value().is_number())
      return Status::badInput(where + "." + it.key() + ": must be a number, got " + it.value().dump());
    out[it.key()] = it.value().get<double>();
  }
  return out;
}

Status validateGenerateDims(const glm::ivec3& dims, const std::string& where) {
  for (int m = 0; m < 3; ++m)
    if (dims[m] < 2)
      return Status::badInput(where + ": every dimension must be ≥ 2 (docs/algorithms.md §1.2), got " +
                              std::to_string(dims.x) + "," + std::to_string(dims.y) + "," + std::to_string(dims.z));
  const double nodes = double(dims.x) * double(dims.y) * double(dims.z);
  if (nodes > double(kMaxGeneratedNodes))
    return Status::badInput(where + ": " + std::to_string(dims.x) + "," + std::to_string(dims.y) + "," +
                            std::to_string(dims.z) + " is more than " + std::to_string(kMaxGeneratedNodes) +
                            " nodes");
  return Status::ok();
}

Expected<Volume> generate(const Generator& g, Request request, const std::string& where) {
  if (Status s = validateGenerateDims(request.dims, where + ": dims"); !s) return s;
  Expected<Params> p = resolveParams(g, request.params, where + ": params");
  if (!p) return p.status();
  request.params = std::move(p.value());
  if (Status s = g.check(request.params, where + ": params"); !s) return s;
  std::vector<std::string> names;
  for (const ChannelInfo& c : g.channels()) names.push_back(c.name);
  if (request.channels.empty()) request.channels = names;
  std::set<std::string> seen;
  std::vector<std::string> unique;
  for (const std::string& c : request.channels) {
    if (g.channelIndex(c) < 0) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      return Status::badInput(where + ": " + g.name() + " has no channel '" + c + "'; it has: " + list);
    }
    if (seen.insert(c).second) unique.push_back(c);
  }
  request.channels = unique;
  Volume v = g.sample(request);
  // The slices poll the interrupt flag (grid_sampling.h): a stopped volume is incomplete.
  if (interruptRequested()) return interruptedStatus();
  v.source = "generator:" + g.name();
  return v;
}

io::Json provenance(const Generator& g, const Request& request) {
  io::Json p;
  p["generator"] = g.name();
  p["seed"] = request.seed;
  p["dims"] = {request.dims.x, request.dims.y, request.dims.z};
  io::Json params = io::Json::object();
  for (const auto& [k, v] : request.params) params[k] = v;
  p["params"] = params;
  io::Json channels = io::Json::array();
  for (const ChannelInfo& c : g.channels()) {
    if (!request.channels.empty() &&
        std::find(request.channels.begin(), request.channels.end(), c.name) == request.channels.end())
      continue;
    channels.push_back({{"name", c.name}, {"range", {c.lo, c.hi}}, {"meaning", c.meaning}});
  }
  p["channels"] = channels;
  p["peakcast_version"] = PEAKCAST_VERSION;
  return p;
}

std::uint64_t volumeChecksum(const Volume& v) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  };
  const std::int32_t dims[3] = {v.dims.x, v.dims.y, v.dims.z};
  mix(dims, sizeof dims);
  for (const Channel& c : v.channels) {
    mix(c.name.data(), c.name.size() + 1);
    mix(c.data.data(), c.data.size() * sizeof(float));
  }
  return h;
}

std::string checksumHex(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::optional<SceneGenerator> findSceneGenerator(const std::string& name) {
  const Generator* g = findGenerator(name);
  if (!g) return std::nullopt;
  SceneGenerator entry;
  entry.name = g->name();
  for (const ChannelInfo& c : g->channels()) entry.channels.push_back(c.name);
  entry.fullDims = g->fullDims();
  entry.smallDims = g->smallDims();
  entry.generate = [g](const glm::ivec3& dims, std::uint64_t seed, const io::Json& params,
                       const std::vector<std::string>& channels, const std::string& where) -> Expected<GeneratedVolume> {
    Expected<Params> given = paramsFromJson(params, where + ".params");
    if (!given) return given.status();
    Request r;
    r.dims = dims;
    r.seed = seed;
    r.params = given.value();
    r.channels = channels;
    Expected<Params> resolved = resolveParams(*g, r.params, where + ".params");
    if (!resolved) return resolved.status();
    Expected<Volume> v = generate(*g, r, where);
    if (!v) return v.status();
    GeneratedVolume out;
    out.volume = std::move(v.value());
    out.params = io::Json::object();
    for (const auto& [k, x] : resolved.value()) out.params[k] = x;
    return out;
  };
  return entry;
}

std::vector<std::string> sceneGeneratorNames() {
  std::vector<std::string> names;
  for (const Generator* g : generators()) names.push_back(g->name());
  return names;
}

}  // namespace peakcast::datagen
