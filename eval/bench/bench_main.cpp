// peakcast_bench: registers the suite (segment, march, roofline, frame, layout; README.md) and runs
// Google Benchmark's command line. A warm-up of 0.1 s per benchmark is the default; a later
// --benchmark_min_warmup_time on the command line overrides it.
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_common.h"

int main(int argc, char** argv) {
  peakcast::bench::registerSegmentBenchmarks();
  peakcast::bench::registerMarchBenchmarks();
  peakcast::bench::registerPacketTargetBenchmarks();
  peakcast::bench::registerRooflineBenchmarks();
  peakcast::bench::registerFrameBenchmarks();
  peakcast::bench::registerLayoutBenchmarks();
  peakcast::bench::registerLayoutRenderBenchmarks();

  std::string warmup = "--benchmark_min_warmup_time=0.1";
  std::vector<char*> args;
  args.push_back(argv[0]);
  args.push_back(warmup.data());
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  int n = int(args.size());
  args.push_back(nullptr);
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
