// march/<mode>/<lane>: the march loop (marchRay, compositing included) over a fixed set of
// precomputed primary rays, one thread. roofline/trilinear-gather/<lane> and
// roofline/postclass/<lane>: the same rays, volume and Δt — the first does only the anchored
// sample positions b_1..b_n of each ray (the breakpoints postclass' `back` tag samples) and a
// trilinear gather at each, the second runs postclass' march on them. Items = TF samples;
// for the roofline one gather is one sample, so the two item counts are equal and the ratio
// of their items/s is postclass' fraction of the roofline.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "bench_common.h"
#include "render/march.h"

namespace peakcast::bench {

namespace {

constexpr int kMarchRayStride = 4;     // 32×32 rays of the 128² camera
constexpr int kRooflineRayStride = 2;  // 64×64 rays of the 128² camera

/// Runs ModeT's march over `rays` once per iteration in lane `Lane`; items = samples.
template <class ModeT, class Lane>
void marchRays(benchmark::State& state, const Scene& scene, const std::vector<BenchRay>& rays) {
  const TextureTf* tf = std::get_if<TextureTf>(&scene.tf);
  if (!tf) return state.SkipWithError("the bench scene's TF is not a texture");
  const auto& tables = cachedTables<ModeT>(scene, *tf);
  if (!tables) return state.SkipWithError(tables.status().message().c_str());
  const MarchSetup setup(scene);

  using Tf = TextureTf;
  using L = typename BenchLane<Lane>::L;
  const RenderOptions& opt = scene.render;
  const Vec3<L> background = Vec3<L>::from(opt.background);
  std::uint64_t samples = 0, segments = 0;
  L sink = L(0);
  for (auto _ : state) {
    for (const BenchRay& ray : rays) {
      RayContext<L, Tf> ctx{setup.sampler, *tf, setup.shader, Vec3<L>::from(ray.origin), Vec3<L>::from(ray.dir),
                            L(setup.dtRef), opt, setup.law, L(ray.texScale)};
      ctx.packet = BenchLane<Lane>::kPacket && setup.sampler.packetCapable();
      ctx.simdClassify = BenchLane<Lane>::kSimdMath && simdClassifies<ModeT>(opt, ctx.packet, *tf);
      const PixelResult<L> px = marchRay<ModeT, L, Tf>(ctx, *tables, ray.tIn, ray.tOut, opt.dt, background);
      samples += px.samples;
      segments += px.segments;
      sink += px.alpha + px.rgb.x;
    }
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(std::int64_t(samples));
  state.counters["segments"] = benchmark::Counter(double(segments), benchmark::Counter::kIsRate);
  state.counters["rays"] = double(rays.size());
  state.counters["samples_per_ray"] =
      state.iterations() ? double(samples) / double(state.iterations()) / double(rays.size()) : 0.0;
}

template <class ModeT, class Lane>
void marchBenchmark(benchmark::State& state, std::string_view mode, ChannelLayout layout = ChannelLayout::kLinear) {
  std::string error;
  const Scene* scene = benchScene(sceneForMode(mode), mode, &error, layout);
  if (!scene) return state.SkipWithError(error.c_str());
  static const std::vector<BenchRay> rays = benchRays(*scene, kMarchRayStride);  // one scene per ModeT
  marchRays<ModeT, Lane>(state, *scene, rays);
}

const std::vector<BenchRay>* rooflineRays(std::string* error) {
  const Scene* scene = benchScene(SceneId::kRoofline, "postclass", error);
  if (!scene) return nullptr;
  static const std::vector<BenchRay> rays = benchRays(*scene, kRooflineRayStride);
  return &rays;
}

template <class Lane>
void rooflinePostclass(benchmark::State& state, ChannelLayout layout = ChannelLayout::kLinear) {
  std::string error;
  const Scene* scene = benchScene(SceneId::kRoofline, "postclass", &error, layout);
  const std::vector<BenchRay>* rays = scene ? rooflineRays(&error) : nullptr;
  if (!rays) return state.SkipWithError(error.c_str());
  marchRays<Postclass, Lane>(state, *scene, *rays);
}

/// The roofline: per ray the breakpoints b_1..b_n exactly as marchRay forms them (t_k = k·Δt
/// rounded once to L, then t_out), p = o + t·d in L, and one trilinear gather of the raw
/// channel (TrilinearCell, the renderer's own) at each; the values are summed so nothing is
/// optimised away. No TF, no opacity, no compositing, no early termination. The packet lane
/// gathers 8 breakpoints at a time through the packet kernel (evalGridPacket on the raw
/// channel, not normalised: the same work as TrilinearCell::eval).
template <class Lane>
void rooflineGather(benchmark::State& state, ChannelLayout layout = ChannelLayout::kLinear) {
  using L = typename BenchLane<Lane>::L;
  std::string error;
  const Scene* scene = benchScene(SceneId::kRoofline, "postclass", &error, layout);
  const std::vector<BenchRay>* rays = scene ? rooflineRays(&error) : nullptr;
  if (!rays) return state.SkipWithError(error.c_str());
  const Volume& vol = *scene->volume;
  const GridView grid(vol);
  const float* data = vol.channels.at(0).data.data();
  const double dt = scene->render.dt;
  PacketGrid packet;  // the raw channel for the packet kernel, as TrilinearCell::eval
  if (!packetGridOf(grid, packet)) return state.SkipWithError("the roofline volume needs 64-bit offsets");
  packet.nAxes = 1;
  packet.axes[0].data = data;
  packet.axes[0].raw = true;
  std::uint64_t samples = 0;
  L sink = L(0);
  for (auto _ : state) {
    for (const BenchRay& ray : *rays) {
      const Vec3<L> o = Vec3<L>::from(ray.origin), d = Vec3<L>::from(ray.dir);
      std::int64_t kFirst, kLast;
      latticeRange(ray.tIn, ray.tOut, dt, kFirst, kLast);
      const std::int64_t n = kLast >= kFirst ? kLast - kFirst + 2 : 1;
      L acc = L(0);
      if constexpr (BenchLane<Lane>::kPacket) {
        const float of[3] = {o.x, o.y, o.z}, df[3] = {d.x, d.y, d.z};
        float ts[kPacketWidth], u[kPacketWidth][kMaxTfDims];
        for (std::int64_t i0 = 1; i0 <= n; i0 += kPacketWidth) {
          const int count = int(std::min<std::int64_t>(kPacketWidth, n - i0 + 1));
          for (int j = 0; j < count; ++j) {
            const std::int64_t i = i0 + j;
            ts[j] = i == n ? L(ray.tOut) : L(double(kFirst + i - 1) * dt);
          }
          evalGridPacket(packet, of, df, ts, count, &u[0][0]);
          for (int j = 0; j < count; ++j) acc += u[j][0];
        }
      } else {
        for (std::int64_t i = 1; i <= n; ++i) {
          const L t = i == n ? L(ray.tOut) : L(double(kFirst + i - 1) * dt);
          acc += TrilinearCell<L>(grid, o + d * t).eval(grid, data);
        }
      }
      sink += acc;
      samples += std::uint64_t(n);
    }
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(std::int64_t(samples));
  state.counters["rays"] = double(rays->size());
  state.counters["samples_per_ray"] =
      state.iterations() ? double(samples) / double(state.iterations()) / double(rays->size()) : 0.0;
}

}  // namespace

void registerMarchBenchmarks() {
  forEachDvrMode([](auto mode, std::string_view name) {
    using ModeT = decltype(mode);
    forEachLane(Lanes{}, [&]<class Lane>() {
      benchmark::RegisterBenchmark(benchName({"march", name, BenchLane<Lane>::kName}).c_str(),
                                   [name](benchmark::State& st) { marchBenchmark<ModeT, Lane>(st, name); })
          ->Unit(benchmark::kMillisecond);
    });
    if constexpr (requires { ModeT::kClassifiesBreakpoints; })  // packet_math libm beside simd
      benchmark::RegisterBenchmark(benchName({"march", name, BenchLane<PacketLibmLane>::kName}).c_str(),
                                   [name](benchmark::State& st) { marchBenchmark<ModeT, PacketLibmLane>(st, name); })
          ->Unit(benchmark::kMillisecond);
  });
}

void registerPacketTargetBenchmarks() {
  // packet-isa/<mode>/<target>: the packet lane's march rows pinned to each ISA compiled in
  // that this CPU runs (setSimdTarget), so one binary times every dispatch path.
  for (const std::string& target : simdTargets()) {
    forEachDvrMode([&](auto mode, std::string_view name) {
      using ModeT = decltype(mode);
      if (name != "postclass" && name != "peak-chord") return;
      benchmark::RegisterBenchmark(benchName({"packet-isa", name, target}).c_str(),
                                   [name, target](benchmark::State& st) {
                                     (void)setSimdTarget(target);
                                     marchBenchmark<ModeT, PacketLane>(st, name);
                                     (void)setSimdTarget("auto");
                                   })
          ->Unit(benchmark::kMillisecond);
    });
  }
}

void registerRooflineBenchmarks() {
  forEachLane(Lanes{}, []<class Lane>() {
    benchmark::RegisterBenchmark(benchName({"roofline", "trilinear-gather", BenchLane<Lane>::kName}).c_str(),
                                 [](benchmark::State& st) { rooflineGather<Lane>(st); })
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(benchName({"roofline", "postclass", BenchLane<Lane>::kName}).c_str(),
                                 [](benchmark::State& st) { rooflinePostclass<Lane>(st); })
        ->Unit(benchmark::kMillisecond);
  });
  benchmark::RegisterBenchmark(benchName({"roofline", "postclass", BenchLane<PacketLibmLane>::kName}).c_str(),
                               [](benchmark::State& st) { rooflinePostclass<PacketLibmLane>(st); })
      ->Unit(benchmark::kMillisecond);
}

void registerLayoutRenderBenchmarks() {
  // layout-render/<row>/<lane>/<layout>: the renderer's own march and roofline rows with the
  // volume stored linear and bricked8 (render.channel_layout); the same rays and pixels.
  for (ChannelLayout layout : {ChannelLayout::kLinear, ChannelLayout::kBricked8}) {
    const std::string ln = channelLayoutName(layout);
    forEachLane(TypeList<float, PacketLane>{}, [&]<class Lane>() {
      const std::string lane = BenchLane<Lane>::kName;
      benchmark::RegisterBenchmark(benchName({"layout-render", "roofline-gather", lane, ln}).c_str(),
                                   [layout](benchmark::State& st) { rooflineGather<Lane>(st, layout); })
          ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(benchName({"layout-render", "roofline-postclass", lane, ln}).c_str(),
                                   [layout](benchmark::State& st) { rooflinePostclass<Lane>(st, layout); })
          ->Unit(benchmark::kMillisecond);
      forEachDvrMode([&](auto mode, std::string_view name) {
        using ModeT = decltype(mode);
        if (name != "postclass" && name != "peak-chord" && name != "preint" && name != "peak1d") return;
        benchmark::RegisterBenchmark(benchName({"layout-render", "march-" + std::string(name), lane, ln}).c_str(),
                                     [name, layout](benchmark::State& st) { marchBenchmark<ModeT, Lane>(st, name, layout); })
            ->Unit(benchmark::kMillisecond);
      });
    });
  }
}

}  // namespace peakcast::bench
