// peakcast — the facts a mode struct states about itself, beside its integrate() (STYLE.md: a
// mode is one file): which skipping is exact for it (§14.4), how many bytes its tables take
// before they are built (§14.2) and its GLSL file. The renderer, the budget and the GLSL host
// read them through the helpers below, after the one dispatch, instead of switching on the mode.
//
// A mode struct may declare
//   static SkipPolicy skipPolicy(const Scene&);                     // default: never skipped
//   static std::optional<std::uint64_t> tableBytes(const Scene&);   // default: 0 (no tables)
//   static std::string tableField(const Scene&);                    // the field that sizes them
//   static constexpr std::string_view kGlsl;                        // gpu/shaders/modes/<file>
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "peakcast/modes.h"
#include "peakcast/scene.h"
#include "tf/tf_bound.h"

namespace peakcast {

/// What skipping may assume about a mode: which lookups it makes, how far its TF-space
/// footprint reaches beyond the chord's box, and whether its peak search has a first sample.
struct SkipPolicy {
  bool empty = false;      ///< empty-space skipping is exact for this mode and scene
  bool monotonic = false;  ///< the mode runs a peak search that monotonic skipping can replace
  TfFootprint footprint = TfFootprint::kFilter;
  double widen = 0.0;        ///< absolute widening per axis (a table's node spacing)
  double splineKappa = 0.0;  ///< peak-spline: widen each axis by κr/3 (r: the box's width)
  bool stencil = false;      ///< the footprint is the 4-point stencil [t_{i−1}, t_{i+2}]

  /// Empty-space skipping only (a at points of the segment, the mode's own lookup rule).
  static SkipPolicy emptyOnly(TfFootprint footprint = TfFootprint::kFilter) {
    SkipPolicy p;
    p.empty = true;
    p.footprint = footprint;
    return p;
  }
  /// Empty space and monotonic segments: a peak search whose first sample wins on a hull
  /// with max a ≤ a(f0).
  static SkipPolicy peakSearch(TfFootprint footprint = TfFootprint::kFilter) {
    SkipPolicy p = emptyOnly(footprint);
    p.monotonic = true;
    return p;
  }
};

/// ModeT's policy for `scene`; modes without a proof of exactness (none declared) are never skipped.
template <class ModeT>
SkipPolicy skipPolicyOf(const Scene& scene) {
  if constexpr (requires { ModeT::skipPolicy(scene); }) return ModeT::skipPolicy(scene);
  return SkipPolicy{};
}

/// Bytes of ModeT's tables from the resolutions alone, before any is built (std::nullopt: the
/// product overflows).
template <class ModeT>
std::optional<std::uint64_t> tableBytesOf(const Scene& scene) {
  if constexpr (requires { ModeT::tableBytes(scene); }) return ModeT::tableBytes(scene);
  return std::uint64_t(0);
}

/// The field that sizes ModeT's tables, for the budget's message.
template <class ModeT>
std::string tableFieldOf(const Scene& scene) {
  if constexpr (requires { ModeT::tableField(scene); }) return ModeT::tableField(scene);
  return std::string(modeName(scene.render.mode)) + " tables";
}

/// ModeT's GLSL file (gpu/shaders/modes/), or "" when the GLSL path does not have the mode.
template <class ModeT>
constexpr std::string_view glslFileOf() {
  if constexpr (requires { ModeT::kGlsl; }) return ModeT::kGlsl;
  return {};
}

}  // namespace peakcast
