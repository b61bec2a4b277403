// Frame benchmarks over the shared march loop (STYLE.md "Benchmarks"): items = TF samples, so
// ratios between rows are samples/s ratios measured in one run.
#include <benchmark/benchmark.h>

#include "io/scene_io.h"
#include "peakcast/renderer.h"

namespace {

peakcast::Scene demoScene(peakcast::Precision precision, int threads, bool shading) {
  using peakcast::io::Json;
  Json patch{{"camera", {{"size", {256, 256}}}},
             {"render", {{"precision", precision == peakcast::Precision::kDouble ? "double" : "float"},
                         {"threads", threads}}}};
  if (!shading) patch["render"]["shading"] = {{"model", "none"}};
  auto s = peakcast::io::loadSceneText(peakcast::io::demoSceneJson(), "demo", "", patch);
  return s.value().scene;
}

void BM_PostclassDemo(benchmark::State& state) {
  const auto precision = state.range(0) ? peakcast::Precision::kFloat : peakcast::Precision::kDouble;
  const peakcast::Scene scene = demoScene(precision, int(state.range(1)), state.range(2) != 0);
  std::uint64_t samples = 0;
  for (auto _ : state) {
    peakcast::RenderStats stats;
    auto film = peakcast::render(scene, &stats);
    benchmark::DoNotOptimize(film.value().rgba.data());
    samples += stats.samples;
  }
  state.SetItemsProcessed(std::int64_t(samples));
}

}  // namespace

// Args: precision (0 double, 1 float), threads, shading (0/1).
BENCHMARK(BM_PostclassDemo)
    ->ArgNames({"float", "threads", "shaded"})
    ->Args({0, 1, 0})->Args({1, 1, 0})->Args({0, 2, 0})->Args({1, 2, 0})
    ->Args({0, 1, 1})->Args({1, 1, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
