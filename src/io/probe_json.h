// peakcast — one probed ray (include/peakcast/probe.h) as JSON: the document `peakcast probe`
// prints and `peakcast conformance check` attaches to the first failing pixel of a scene.
#pragma once

#include "core/json_reader.h"
#include "io/scene_io.h"
#include "peakcast/probe.h"

namespace peakcast::io {

/// The trace of `p` for the scene `loaded` (version, scene file and hash, mode, precision, the
/// resolved `render` block, the pixel, the ray, every segment — or only those with α ≠ 0 when
/// `onlyContributing` — and the result). Doubles are written in shortest round-trip form by
/// Json::dump, so the parsed `result.rgba` is the rendered pixel bit for bit.
Json probeJson(const ProbeResult& p, const LoadedScene& loaded, bool onlyContributing = false);

}  // namespace peakcast::io
