// peakcast CLI subcommands. Each returns the process exit code: 0 success, 2 bad input,
// 1 any other failure (docs/cli.md "Exit codes").
#pragma once

#include <optional>
#include <string>

#include "core/json_reader.h"
#include "io/render_overrides.h"
#include "peakcast/status.h"

namespace peakcast::cli {

/// Overrides that `render`, `probe` and `demo` accept on top of the scene file, their merge
/// patch and the messages that name them (src/io/render_overrides.h, shared with python/).
using io::blameOverrides;
using io::overridesToPatch;
using io::RenderOverrides;

struct RenderArgs {
  std::string scene;  ///< empty: the embedded demo scene
  std::string output;
  std::optional<std::string> png;  ///< default: OUT with .png
  bool noPng = false;
  bool quiet = false;
  bool progress = false;  ///< --progress: a progress line on stderr even when it is not a terminal
  RenderOverrides overrides;
  /// Also render the isosurface-mesh oracle and compare the depth AOVs (cli/oracle_report.h).
  bool compareOracle = false;
  std::optional<double> oracleValue;  ///< render.isosurface.value for the oracle, channel units
  /// `cpu` (the reference renderer) or `gpu` (the GLSL path, gpu/README.md; always float).
  std::string backend = "cpu";
  /// GL context of `--backend gpu`: auto, osmesa, egl-device, egl-surfaceless.
  std::string glPlatform = "auto";
  /// `--backend gpu`: reconstruct with texelFetch and the CPU's lerp order instead of GL_LINEAR.
  bool gpuExactTrilinear = false;
  /// --distributed (#22): under mpirun, each rank renders one z slab of the volume and rank 0
  /// writes the sort-last composite (src/dist/distributed.h).
  bool distributed = false;
  /// --dry-run: print the work estimate (render/work_estimate.h) and exit 0, rendering nothing.
  bool dryRun = false;
  /// --max-work: refuse (exit 2) a render estimated above this many TF samples; 0: no limit.
  double maxWork = kDefaultMaxWork;
  /// 10^12 TF samples: about 7 hours on 2 threads at the estimate's reference rate.
  static constexpr double kDefaultMaxWork = 1e12;
  /// A render estimated above this many seconds is announced with its estimate.
  static constexpr double kWarnSeconds = 60.0;
};

int runRender(const RenderArgs& args);

struct InfoArgs {
  std::string path;
  int bins = 16;
};
int runInfo(const InfoArgs& args);

}  // namespace peakcast::cli
