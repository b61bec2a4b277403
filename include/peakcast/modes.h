// peakcast — the mode vocabulary shared by the CLI, scene files, outputs and tables
// (DESIGN.md "Modes").
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace peakcast {

enum class Mode {
  kPostclass,
};

struct ModeInfo {
  Mode mode;
  std::string_view name;
  std::string_view summary;
};

/// Every implemented mode, in the order of DESIGN.md's table.
inline constexpr std::array<ModeInfo, 1> kModes = {{
    {Mode::kPostclass, "postclass",
     "Riemann sum of postclassified samples with opacity correction (ALGORITHMS.md §2)"},
}};

/// Name of a mode as used in files and on the command line.
std::string_view modeName(Mode mode);
/// Parses a mode name; std::nullopt if it names no implemented mode.
std::optional<Mode> parseMode(std::string_view name);
/// Comma-separated list of the implemented mode names, for error messages and --help.
std::string modeNameList();

}  // namespace peakcast
