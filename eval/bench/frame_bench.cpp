// frame/<mode>/<lane>/threads:<n>: whole 128² frames through peakcast::render (validation,
// the mode's tables, TBB tiles, the march of every pixel) on the mode's scene. Timed in real
// time (Google Benchmark appends "/real_time"), since the frame runs on n threads. Items =
// RenderStats.samples (render.skipping at its default, both kinds on; skip/… rows compare).
#include <optional>
#include <string>
#include <type_traits>

#include "bench_common.h"
#include "peakcast/renderer.h"

namespace peakcast::bench {

namespace {

constexpr int kFrameThreads[] = {1, 2};

/// The render.precision that runs lane L, or nullopt for a lane render() cannot run yet (its
/// frame rows then report an error instead of timing the wrong lane).
template <class Lane>
std::optional<Precision> precisionOf() {
  if constexpr (std::is_same_v<Lane, double>) return Precision::kDouble;
  if constexpr (std::is_same_v<Lane, float>) return Precision::kFloat;
  if constexpr (std::is_same_v<Lane, PacketLane>) return Precision::kPacket;
  return std::nullopt;
}

/// The mode's scene in lane L's precision on `threads` threads, or nullopt after reporting
/// why to the benchmark (no such scene, or a lane render() cannot run).
template <class L>
std::optional<Scene> frameScene(benchmark::State& state, std::string_view mode, int threads) {
  std::string error;
  const Scene* base = benchScene(sceneForMode(mode), mode, &error);
  if (!base) {
    state.SkipWithError(error.c_str());
    return std::nullopt;
  }
  const std::optional<Precision> precision = precisionOf<L>();
  if (!precision) {
    state.SkipWithError("peakcast::render has no precision for this lane");
    return std::nullopt;
  }
  Scene scene = *base;
  scene.render.precision = *precision;
  scene.render.threads = threads;
  return scene;
}

template <class L>
void frameBenchmark(benchmark::State& state, std::string_view mode, int threads) {
  const std::optional<Scene> maybe = frameScene<L>(state, mode, threads);
  if (!maybe) return;
  const Scene& scene = *maybe;

  std::uint64_t samples = 0;
  double raySeconds = 0.0, tableSeconds = 0.0;
  for (auto _ : state) {
    RenderStats stats;
    Expected<Film> film = render(scene, &stats);
    if (!film) return state.SkipWithError(film.status().message().c_str());
    benchmark::DoNotOptimize(film->rgba.data());
    samples += stats.samples;
    raySeconds += stats.wallSeconds;
    tableSeconds += stats.tableSeconds;
  }
  state.SetItemsProcessed(std::int64_t(samples));
  const double iters = double(std::max<benchmark::IterationCount>(1, state.iterations()));
  state.counters["samples_per_frame"] = double(samples) / iters;
  state.counters["table_ms"] = 1e3 * tableSeconds / iters;
  // samples/s of the rays alone (RenderStats.wallSeconds: no validation, no tables).
  state.counters["ray_samples_per_s"] = raySeconds > 0.0 ? double(samples) / raySeconds : 0.0;
}

/// skip/<mode>/<lane>/skipping:<off|empty|monotonic|both>: one-thread frames with each kind
/// of skipping (docs/algorithms.md §14.4) on or off; the images are bit-identical (I7), so the
/// time ratios are the gain. Items = the samples the frame would take with skipping off, so
/// items/s compare across the four rows; counters give the skipped shares.
template <class L>
void skipBenchmark(benchmark::State& state, std::string_view mode, bool empty, bool monotonic) {
  std::optional<Scene> maybe = frameScene<L>(state, mode, 1);
  if (!maybe) return;
  Scene& scene = *maybe;
  Scene off = scene;
  off.render.skipping.empty = off.render.skipping.monotonic = false;
  RenderStats full;
  if (Expected<Film> f = render(off, &full); !f) return state.SkipWithError(f.status().message().c_str());
  scene.render.skipping.empty = empty;
  scene.render.skipping.monotonic = monotonic;
  RenderStats stats;
  for (auto _ : state) {
    Expected<Film> film = render(scene, &stats);
    if (!film) return state.SkipWithError(film.status().message().c_str());
    benchmark::DoNotOptimize(film->rgba.data());
  }
  state.SetItemsProcessed(std::int64_t(full.samples) * std::int64_t(state.iterations()));
  const double segments = double(std::max<std::uint64_t>(1, stats.segments));
  state.counters["empty_share"] = double(stats.segmentsSkippedEmpty) / segments;
  state.counters["monotonic_share"] = double(stats.segmentsSkippedMonotonic) / segments;
  state.counters["samples_skipped_share"] = 1.0 - double(stats.samples) / double(std::max<std::uint64_t>(1, full.samples));
}

}  // namespace

void registerFrameBenchmarks() {
  forEachDvrMode([](auto, std::string_view name) {
    forEachLane(Lanes{}, [&]<class L>() {  // L: a lane entry (double, float, PacketLane)
      const struct {
        const char* label;
        bool empty, monotonic;
      } kinds[] = {{"off", false, false}, {"empty", true, false}, {"monotonic", false, true}, {"both", true, true}};
      for (const auto& k : kinds)
        benchmark::RegisterBenchmark(
            benchName({"skip", name, BenchLane<L>::kName, std::string("skipping:") + k.label}).c_str(),
            [name, k](benchmark::State& st) { skipBenchmark<L>(st, name, k.empty, k.monotonic); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
    });
  });
  forEachDvrMode([](auto, std::string_view name) {
    forEachLane(Lanes{}, [&]<class L>() {
      for (int threads : kFrameThreads)
        benchmark::RegisterBenchmark(
            benchName({"frame", name, BenchLane<L>::kName, "threads:" + std::to_string(threads)}).c_str(),
            [name, threads](benchmark::State& st) { frameBenchmark<L>(st, name, threads); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
    });
  });
}

}  // namespace peakcast::bench
