// peakcast conformance: render the conformance suite (the references, or peakcast's own float
// path) and check another implementation's images against it (eval/conformance/README.md).
#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace peakcast::cli {

struct ConformanceArgs {
  std::string suite;     ///< suite directory (suite.json); default: the source tree's eval/conformance
  std::string dir;       ///< check: the implementation's images; render: where to write
  std::vector<std::string> only;
  std::string report;    ///< check: report directory (report.md, report.json, traces/, heat maps)
  bool noProbe = false;
  std::string precision = "double";  ///< render
  int threads = 0;                   ///< render
  std::string backend = "cpu";       ///< render: cpu | gpu (the GLSL path, float)
  std::string glPlatform = "auto";   ///< render --backend gpu
  bool gpuExactTrilinear = false;    ///< render --backend gpu: texelFetch + the CPU's lerp order
  bool quiet = false;
  std::string commandLine;  ///< argv as typed, recorded by render in MANIFEST.json
};

struct ConformanceCommands {
  CLI::App* check = nullptr;
  CLI::App* render = nullptr;
  CLI::App* list = nullptr;
  CLI::App* exportScenes = nullptr;
};

/// Registers `conformance` with its subcommands check, render and list.
ConformanceCommands addConformanceCommand(CLI::App& app, ConformanceArgs& args);

/// check: 0 every selected scene passes, 1 some scene fails, is missing or unreadable (or the
/// report could not be written), 2 bad input (bad suite, no such directory, unknown --only).
int runConformanceCheck(const ConformanceArgs& args);
/// render: 0 all written, 2 bad input, 1 other failure.
int runConformanceRender(const ConformanceArgs& args);
/// export: every scene with its volume as raw+JSON files (eval::exportConformance).
int runConformanceExport(const ConformanceArgs& args);
/// list: the scenes, what each covers and its tolerance.
int runConformanceList(const ConformanceArgs& args);

}  // namespace peakcast::cli
