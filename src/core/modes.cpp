#include "peakcast/modes.h"

#include <string>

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

bool isDvrMode(Mode mode) {
  for (const auto& m : kModes)
    if (m.mode == mode) return m.dvr;
  return false;
}

std::string modeNameList() {
  std::string s;
  for (const auto& m : kModes) {
    if (!s.empty()) s += ", ";
    s += m.name;
  }
  return s;
}

}  // namespace peakcast
