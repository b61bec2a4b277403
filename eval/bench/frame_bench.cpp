// frame/<mode>/<lane>/threads:<n>: whole 128² frames through peakcast::render (validation,
// the mode's tables, TBB tiles, the march of every pixel) on the mode's scene. Timed in real
// time (Google Benchmark appends "/real_time"), since the frame runs on n threads. Items =
// RenderStats.samples.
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
template <class L>
std::optional<Precision> precisionOf() {
  if constexpr (std::is_same_v<L, double>) return Precision::kDouble;
  if constexpr (std::is_same_v<L, float>) return Precision::kFloat;
  return std::nullopt;
}

template <class L>
void frameBenchmark(benchmark::State& state, std::string_view mode, int threads) {
  std::string error;
  const Scene* base = benchScene(sceneForMode(mode), mode, &error);
  if (!base) return state.SkipWithError(error.c_str());
  const std::optional<Precision> precision = precisionOf<L>();
  if (!precision) return state.SkipWithError("peakcast::render has no precision for this lane");
  Scene scene = *base;
  scene.render.precision = *precision;
  scene.render.threads = threads;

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

}  // namespace

void registerFrameBenchmarks() {
  forEachDvrMode([](auto, std::string_view name) {
    forEachLane(Lanes{}, [&]<class L>() {
      for (int threads : kFrameThreads)
        benchmark::RegisterBenchmark(
            benchName({"frame", name, LaneTraits<L>::kName, "threads:" + std::to_string(threads)}).c_str(),
            [name, threads](benchmark::State& st) { frameBenchmark<L>(st, name, threads); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
    });
  });
}

}  // namespace peakcast::bench
