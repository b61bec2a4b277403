#include "io/volume_generators.h"

#include <map>
#include <mutex>

namespace peakcast::io {

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, VolumeGenerator> entries;
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void registerVolumeGenerator(VolumeGenerator g) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  const std::string name = g.name;
  r.entries[name] = std::move(g);
}

std::optional<VolumeGenerator> findVolumeGenerator(const std::string& name) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.entries.find(name);
  if (it == r.entries.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> volumeGeneratorNames() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [name, g] : r.entries) names.push_back(name);
  return names;
}

}  // namespace peakcast::io
