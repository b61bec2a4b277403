// peakcast probe: one pixel's ray as JSON, every segment, from the renderer's own code path
// (include/peakcast/probe.h).
#pragma once

#include <optional>
#include <string>

#include "cli/commands.h"

namespace peakcast::cli {

struct ProbeArgs {
  std::string scene;  ///< empty: the embedded demo scene
  std::string pixel;  ///< "X,Y", row 0 at the top
  std::optional<std::string> output;  ///< default: stdout
  bool onlyContributing = false;      ///< omit segments with α_seg = 0
  RenderOverrides overrides;
  /// `cpu` (probePixel) or `gpu` (gpu::GpuRenderer::probe, the GLSL path's debug buffer).
  std::string backend = "cpu";
  std::string glPlatform = "auto";  ///< GL context of `--backend gpu`
  bool gpuExactTrilinear = false;   ///< `--backend gpu`: texelFetch reconstruction
};

/// Runs it; returns the exit code (0, 2 bad input, 1 other failure).
int runProbe(const ProbeArgs& args);

}  // namespace peakcast::cli
