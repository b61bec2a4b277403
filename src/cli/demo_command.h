// peakcast CLI — `peakcast demo`: the trade peakcast measures, in one picture (#23 item 3).
#pragma once

#include "cli/commands.h"

namespace peakcast::cli {

/// The panels' size unless --size is given.
inline constexpr int kDemoSize = 256;

struct DemoArgs {
  RenderArgs render;          ///< -o, --png, overrides (the embedded scene's)
  bool single = false;        ///< --single: one image of the scene as it is (the earlier demo)
  /// --reference-bound: the reference's per-pixel error bound (adaptive postclass reaches
  /// well below it on this scene: ≈ 2.5e-4 measured).
  double bound = 1e-2;
};

/// Renders the embedded demo scene three ways — a converged reference (adaptive postclass to
/// `bound`), postclass and peak-chord (or the --mode given) at the scene's Δt — and writes
/// OUT.exr (the three side by side), OUT.png (labelled with mode, Δt, time and error) and
/// OUT.json (the numbers, the resolved scenes); prints the table. `--single`: runRender.
int runDemo(const DemoArgs& args);

}  // namespace peakcast::cli
