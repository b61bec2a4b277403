// peakcast CLI — the isosurface-mesh oracle in `peakcast render`: rendering a scene whose mode
// is isosurface-mesh, and --compare-oracle (the scene's DVR mode against the oracle, depth AOV).
#pragma once

#include <ostream>
#include <string>

#include "cli/commands.h"
#include "core/json_reader.h"
#include "oracle/isosurface_oracle.h"
#include "peakcast/metrics.h"
#include "peakcast/status.h"

namespace peakcast::cli {

/// Adds what --compare-oracle and --oracle-value ask for to the scene patch: a
/// render.isosurface block (so the loader resolves and records the oracle's target) and its
/// value. --oracle-value must be finite; it needs --compare-oracle or an isosurface-mesh scene
/// (checked after loading by checkOracleArgs).
Status addOracleOverrides(const RenderArgs& args, io::Json& patch);

/// Checks the flags against the loaded scene: --compare-oracle needs a DVR mode, and
/// --oracle-value needs --compare-oracle or mode isosurface-mesh.
Status checkOracleArgs(const RenderArgs& args, const Scene& scene);

/// Where --compare-oracle writes the oracle's image: OUT with "_oracle.exr" for ".exr".
std::string oracleImagePath(const std::string& out);

/// The oracle's target, mesh and timings, for OUT.json and the EXR metadata.
io::Json oracleJson(const Scene& scene, const oracle::OracleStats& s);

/// The depth comparison of a DVR film against the oracle's (--compare-oracle): pixel counts,
/// and mean signed / mean abs / RMS / max abs of mode − oracle over pixels both hit, in world
/// units and in voxels (world / min spacing).
io::Json depthComparisonJson(const Scene& scene, const DepthDiff& d, int width);

/// Prints depthComparisonJson's content as a few lines.
void printDepthComparison(std::ostream& os, const Scene& scene, const DepthDiff& d, int width);

}  // namespace peakcast::cli
