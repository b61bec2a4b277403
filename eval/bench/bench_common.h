// peakcast benchmarks — what every <Mode, Lane> benchmark shares (STYLE.md "Benchmarks"):
// the lane list, the loop over the DVR modes, the scenes, the fixed ray sets and the per-mode
// tables, all built once, outside any timed loop. Items processed are TF samples everywhere,
// so ratios of items/s between rows of one run are samples/s ratios (README.md).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <benchmark/benchmark.h>
#include <glm/vec3.hpp>

#include "core/lanes.h"
#include "core/opacity.h"
#include "integrators/registry.h"
#include "io/scene_io.h"
#include "peakcast/modes.h"
#include "peakcast/scene.h"
#include "integrators/shading.h"
#include "volume/sampler.h"

namespace peakcast::bench {

template <class... Ts>
struct TypeList {};

/// The packet lane's entry in the lane list: float arithmetic (L = float) with breakpoints
/// reconstructed kPacketWidth at a time in SIMD (RayContext::packet, precision `packet`).
struct PacketLane {};
/// The packet lane under render.packet_math `libm` (bit-identical to float): postclass rows
/// only, beside the default `simd` ones, to time what SIMD classification adds.
struct PacketLibmLane {};

/// What a lane entry runs: its arithmetic type L, whether breakpoints go in packets, and the
/// name its benchmark rows carry (LaneTraits<L>::kName, or "packet").
template <class T>
struct BenchLane {
  using L = T;
  static constexpr bool kPacket = false;
  static constexpr bool kSimdMath = false;
  static constexpr const char* kName = LaneTraits<T>::kName;
};
template <>
struct BenchLane<PacketLane> {
  using L = float;
  static constexpr bool kPacket = true;
  static constexpr bool kSimdMath = true;  ///< packet_math `simd`, the default
  static constexpr const char* kName = "packet";
};
template <>
struct BenchLane<PacketLibmLane> {
  using L = float;
  static constexpr bool kPacket = true;
  static constexpr bool kSimdMath = false;
  static constexpr const char* kName = "packet-libm";
};

/// The lanes every <Mode, Lane> benchmark runs over; benchmark names use BenchLane<>::kName.
/// Adding a lane is one entry here.
using Lanes = TypeList<double, float, PacketLane>;

/// Calls f.template operator()<L>() for every lane L of `Lanes`.
template <class F, class... Ls>
void forEachLane(TypeList<Ls...>, F&& f) {
  (f.template operator()<Ls>(), ...);
}

/// Calls f(ModeT{}, name) for every DVR mode of modes.h, in its order, through the registry,
/// so a new mode gets its benchmarks without an edit here.
template <class F>
void forEachDvrMode(F&& f) {
  for (const ModeInfo& info : kModes) {
    dispatchMode(info.mode, [&](auto mode) { f(mode, info.name); });
  }
}

/// The scenes of the suite (bench_scenes.cpp). Every TF is a texture (TextureTf), so the
/// templated benchmarks instantiate the integrators for that alternative only.
enum class SceneId {
  kMl1d,         ///< 128³ sampled Marschner–Lobb, sharp 1-D piecewise-linear TF (W = 1024), Δt = 1
  kMl2dNearest,  ///< 128³ two-channel sampled Marschner–Lobb, 2-D nearest texture (preint-box)
  kRoofline,     ///< 256³ sampled Marschner–Lobb, nearly transparent 1-D TF, Δt = 1
};
const char* sceneName(SceneId id);

/// The scene a mode's benchmarks run on: kMl1d, or kMl2dNearest for the modes that need a
/// 2-D nearest texture.
SceneId sceneForMode(std::string_view mode);

/// The scene `id` with render.mode = `mode` (built once per (id, mode, layout), cached; the
/// volume is shared per layout), its channels stored in `layout` (render.channel_layout).
/// nullptr and `error` set when it does not load.
const Scene* benchScene(SceneId id, std::string_view mode, std::string* error,
                        ChannelLayout layout = ChannelLayout::kLinear);

/// One precomputed primary ray (double, as tracePixel computes it) that hits the box.
struct BenchRay {
  glm::dvec3 origin, dir;
  double tIn = 0.0, tOut = 0.0;
  double texScale = 1.0;
};

/// The hit rays of every `stride`-th pixel (both axes, from stride/2) of the scene's camera:
/// the fixed, deterministic ray set of the segment, march and roofline benchmarks.
std::vector<BenchRay> benchRays(const Scene& scene, int stride);

/// What withRenderSetup builds for a render, lane-independent (src/render/renderer.cpp).
struct MarchSetup {
  const Scene& scene;
  TfSpaceSampler sampler;
  Shader shader;
  OpacityLaw law;
  double dtRef;
  explicit MarchSetup(const Scene& s);
};

/// The mode's tables for `scene`, built once per (ModeT, scene) and kept for the run.
template <class ModeT>
const Expected<typename ModeT::Tables>& cachedTables(const Scene& scene, const TextureTf& tf) {
  static std::map<const Scene*, std::unique_ptr<Expected<typename ModeT::Tables>>> cache;
  auto& slot = cache[&scene];
  if (!slot) slot = std::make_unique<Expected<typename ModeT::Tables>>(ModeT::buildTables(scene, tf));
  return *slot;
}

/// A benchmark's name: parts joined by '/', e.g. "segment/peak-chord/float".
std::string benchName(std::initializer_list<std::string_view> parts);

// Registration, one function per kind (called by bench_main.cpp in this order).
void registerSegmentBenchmarks();
void registerMarchBenchmarks();
void registerPacketTargetBenchmarks();
void registerRooflineBenchmarks();
void registerLayoutBenchmarks();  ///< layout/…: linear vs bricked gathers (layout_bench.cpp)
void registerLayoutRenderBenchmarks();  ///< layout-render/…: march rows per channel layout
void registerFrameBenchmarks();

}  // namespace peakcast::bench
