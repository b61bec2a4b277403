// segment/<mode>/<lane>: segment-integrator throughput. A fixed set of segments — every
// segment of the hit rays of every 8th pixel of the mode's scene, with the breakpoints and
// f(R(b)) at each breakpoint precomputed in the lane's precision, outside the timed loop — is
// integrated the way marchRay calls the integrator (same Segment, same stencil, same
// RayContext per ray), without compositing. A mode that fetches the volume itself (peak1d's
// solver, postclass' `mid` tag, shading) still does so. Items = TF samples (ctx.samples).
#include <cstdint>
#include <string>
#include <vector>

#include "bench_common.h"
#include "render/march.h"

namespace peakcast::bench {

namespace {

constexpr int kSegmentRayStride = 8;  // 16×16 rays of the 128² camera

/// One ray's segments: breakpoints b_0..b_n (rounded once to L, as marchRay does) and the
/// TF-space point at each, M values per breakpoint.
template <class L>
struct SegmentRay {
  Vec3<L> origin, dir;
  L texScale;
  double tIn, tOut;
  std::int64_t kFirst;
  std::vector<L> t;
  std::vector<L> f;
};

template <class L>
struct SegmentSet {
  std::vector<SegmentRay<L>> rays;
  std::uint64_t segments = 0;
};

template <class L>
SegmentSet<L> buildSegments(const Scene& scene, const MarchSetup& setup) {
  SegmentSet<L> set;
  const int M = scene.tfSpace.dims();
  const double dt = scene.render.dt;
  for (const BenchRay& br : benchRays(scene, kSegmentRayStride)) {
    std::int64_t kFirst, kLast;
    latticeRange(br.tIn, br.tOut, dt, kFirst, kLast);
    SegmentRay<L> r{Vec3<L>::from(br.origin), Vec3<L>::from(br.dir), L(br.texScale), br.tIn, br.tOut, kFirst, {}, {}};
    const std::int64_t n = kLast >= kFirst ? kLast - kFirst + 2 : 1;
    for (std::int64_t i = 0; i <= n; ++i)
      r.t.push_back(i == 0 ? L(br.tIn) : (i == n ? L(br.tOut) : L(double(kFirst + i - 1) * dt)));
    r.f.resize(r.t.size() * std::size_t(M));
    for (std::size_t i = 0; i < r.t.size(); ++i) setup.sampler.eval(r.origin + r.dir * r.t[i], &r.f[i * std::size_t(M)]);
    set.segments += std::uint64_t(n);
    set.rays.push_back(std::move(r));
  }
  return set;
}

template <class ModeT, class L>
void segmentBenchmark(benchmark::State& state, std::string_view mode) {
  std::string error;
  const Scene* scene = benchScene(sceneForMode(mode), mode, &error);
  if (!scene) return state.SkipWithError(error.c_str());
  const TextureTf* tf = std::get_if<TextureTf>(&scene->tf);
  if (!tf) return state.SkipWithError("the bench scene's TF is not a texture");
  const auto& tables = cachedTables<ModeT>(*scene, *tf);
  if (!tables) return state.SkipWithError(tables.status().message().c_str());
  static const MarchSetup setup(*scene);  // one scene per ModeT (sceneForMode)
  static SegmentSet<L> set = buildSegments<L>(*scene, setup);

  using Tf = TextureTf;
  const RenderOptions& opt = scene->render;
  const int M = scene->tfSpace.dims();
  std::uint64_t samples = 0, segments = 0;
  L sink = L(0);
  for (auto _ : state) {
    for (SegmentRay<L>& ray : set.rays) {
      RayContext<L, Tf> ctx{setup.sampler, *tf, setup.shader, ray.origin, ray.dir, L(setup.dtRef), opt, setup.law,
                            ray.texScale};
      const std::int64_t n = std::int64_t(ray.t.size()) - 1;
      // Every breakpoint value is precomputed and installed just before the first segment that
      // reads it (b_{i+2} for segment i); only a ghost at the ray's ends is formed on demand.
      BreakpointCache<L, Tf> cache(ctx, ray.tIn, ray.tOut, opt.dt, ray.kFirst, n);
      for (std::int64_t k = 0; k <= std::min<std::int64_t>(n, 1); ++k) cache.hold(k, &ray.f[std::size_t(k) * M]);
      for (std::int64_t i = 0; i < n; ++i) {
        if (i + 2 <= n) cache.hold(i + 2, &ray.f[std::size_t(i + 2) * M]);
        Segment<L, Tf> seg(cache, ctx, i);
        const SegmentResult<L> r = ModeT::template integrate<L, Tf>(seg, *tables);
        sink += r.alpha + r.color.x;
      }
      samples += ctx.samples;
      segments += std::uint64_t(n);
    }
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(std::int64_t(samples));
  state.counters["segments"] = benchmark::Counter(double(segments), benchmark::Counter::kIsRate);
  state.counters["samples_per_segment"] = segments ? double(samples) / double(segments) : 0.0;
  state.counters["segments_per_iter"] = double(set.segments);
}

}  // namespace

void registerSegmentBenchmarks() {
  forEachDvrMode([](auto mode, std::string_view name) {
    using ModeT = decltype(mode);
    forEachLane(Lanes{}, [&]<class Lane>() {
      // Breakpoint values are precomputed here, so the packet lane's rows would repeat the
      // float lane's: it has none.
      if constexpr (BenchLane<Lane>::kPacket) return;
      using L = typename BenchLane<Lane>::L;
      benchmark::RegisterBenchmark(benchName({"segment", name, BenchLane<Lane>::kName}).c_str(),
                                   [name](benchmark::State& st) { segmentBenchmark<ModeT, L>(st, name); })
          ->Unit(benchmark::kMillisecond);
    });
  });
}

}  // namespace peakcast::bench
