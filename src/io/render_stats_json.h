// peakcast — a render's statistics (peakcast/renderer.h RenderStats) as JSON: the "stats"
// record of `peakcast render`'s OUT.json and EXR metadata, and of the Python package's
// render() result.
#pragma once

#include "core/json_reader.h"
#include "peakcast/renderer.h"

namespace peakcast::io {

/// Every counter and time of `s` under the documented keys (docs/cli.md "OUT.json"): rays,
/// rays_hit, segments, samples, …, wall_seconds, samples_per_second, threads; the adaptive
/// postclass keys only when that ran.
Json renderStatsJson(const RenderStats& s);

}  // namespace peakcast::io
