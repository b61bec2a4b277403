#include "peakcast/modes.h"

#include <string>

#include "core/check.h"

namespace peakcast {

std::string_view modeName(Mode mode) {
  for (const auto& m : kModes)
    if (m.mode == mode) return m.name;
  return "?";
}

std::optional<Mode> parseMode(std::string_view name) {
  for (const auto& m : kModes)
    if (m.name == name) return m.mode;
  return std::nullopt;
}

const ModeInfo& modeInfo(Mode mode) {
  for (const auto& m : kModes)
    if (m.mode == mode) return m;
  PEAKCAST_UNREACHABLE("modeInfo: mode " << int(mode) << " has no entry in kModes");
}

std::string renderModeNameList() { return modeNameList() + ", and " + std::string(kIsosurfaceMeshName) + ", the oracle"; }

std::string modeNameList() {
  std::string s;
  for (const auto& m : kModes) {
    if (!s.empty()) s += ", ";
    s += m.name;
  }
  return s;
}

}  // namespace peakcast
