// peakcast — render options given on top of a scene file: the CLI's --dt, --mode, --size, …
// and the Python package's keyword arguments (python/peakcast). Both become the same scene
// merge patch (RFC 7386, io::loadScene's `overrides`), and a bad-input message about a field
// an override set names the option the user typed.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "core/json_reader.h"
#include "peakcast/status.h"

namespace peakcast::io {

/// Overrides that `render`, `probe` and `demo` accept on top of the scene file (the Python
/// package's render() and probe() take the same names as keywords).
struct RenderOverrides {
  std::optional<std::string> mode, precision;
  std::optional<std::string> size;       ///< "WxH", W, H ≥ 1
  std::optional<std::string> volumeBox;  ///< render.volume_box: node or opengl-half-texel (§1.2)
  /// --simd: the packet lane's ISA (process-wide, work only; stats record the one used).
  std::optional<std::string> simd;
  /// --packet-math: render.packet_math (simd or libm).
  std::optional<std::string> packetMath;
  std::optional<std::string> channelLayout;
  std::optional<double> dt, ds;
  std::optional<int> tfRes, threads, tile;
};

/// How messages spell an override: kFlag as the CLI's option ("--tf-res"), kKeyword as the
/// Python keyword argument ("tf_res").
enum class OverrideSpelling { kFlag, kKeyword };

/// The name of override `key` (the keyword spelling, e.g. "tf_res") in `spelling`.
std::string overrideName(std::string_view key, OverrideSpelling spelling);

/// The scene merge patch that the overrides stand for ({"render": {...}, "camera": {"size":
/// [W, H]}}; an empty object when none is set). A bad value is bad input naming the option
/// ("--dt: must be finite and > 0"). `simd`, not a scene field, is applied here
/// (setSimdTarget, process-wide).
Expected<Json> overridesToPatch(const RenderOverrides& o, OverrideSpelling spelling = OverrideSpelling::kFlag);

/// A bad-input message about a field an override set names the option the user typed (#24):
/// "scene.json: render.threads = 100000: ..." → "scene.json: --threads (render.threads) =
/// 100000: ..." (kKeyword: "threads (render.threads)"). Other statuses are returned unchanged.
Status blameOverrides(const Status& s, const RenderOverrides& o, OverrideSpelling spelling = OverrideSpelling::kFlag);

}  // namespace peakcast::io
