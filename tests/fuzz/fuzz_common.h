// peakcast — helpers shared by the libFuzzer targets (tests/fuzz/README.md).
//
// Each target hands its input to the real reader + validation path. Three things are
// fuzz-only and exist to keep an input's cost bounded, not to validate anything:
//  * sizeGuard(): a document that asks for more than a small volume / TF / image is skipped
//    before it is parsed by peakcast (the project accepts such files on purpose; a fuzzer
//    that allocates gigabytes per input finds nothing but slowness).
//  * renderTiny(): an accepted scene is rendered at 4×4 pixels, one thread, with Δt
//    coarsened so that a ray takes at most ~64 steps.
//  * file names inside inputs may only name files of the scratch folder (no "/").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/json_reader.h"
#include "io/scene_io.h"

namespace peakcast::fuzz {

/// Fuzz-only bounds (see above): volume nodes (40³), texels of a TF (W^M), and at most 512
/// per TF/table resolution key.
inline constexpr double kMaxVoxels = 65536.0;
inline constexpr double kMaxTexels = 65536.0;
inline constexpr double kMaxRes = 512.0;

/// A per-process scratch folder (under $TMPDIR) holding fixture files every target may
/// point at: vol.json + vol.raw (8³ uint8 raw volume), tf1.png (16×1 RGBA), tf2.png (8×8
/// RGBA), preset.json (a ParaView preset), scene.json (a small valid scene). Created on
/// first use, removed at exit.
const std::string& scratchDir();

/// Writes `data` to scratchDir()/name and returns the full path.
std::string writeScratch(const std::string& name, std::string_view data);

/// True when the JSON document asks for no more than the fuzz-only bounds above (volume
/// dims, TF and table resolutions, registered generators with explicit dims, local paths).
bool sizeGuard(const io::Json& doc);

/// Renders an accepted scene at 4×4, one thread, coarse Δt (see above); the result is
/// discarded — only crashes, leaks and UB matter.
void renderTiny(io::LoadedScene& loaded);

/// Loads scratchDir()/file (a volume file just read without error, whose first channel is
/// `channel`) through a minimal scene and renders it with renderTiny().
void renderVolumeFile(const std::string& file, const std::string& channel);

/// The input as a string.
inline std::string asText(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Parses `text` as JSON; false (and `out` untouched) on a syntax error.
bool tryParse(const std::string& text, io::Json& out);

}  // namespace peakcast::fuzz
