// layout/trilinear-gather/<layout>/<N>: does a bricked channel layout pay here? The roofline's
// rays and breakpoints (march_bench.cpp: the 64×64 rays of the 256³ roofline scene, Δt = 1,
// t_k = k·Δt) over an N³ float channel spanning the same box [0, 255]³, one trilinear gather
// per breakpoint, summed. The two layouts run the same gather code and differ only in the
// address of a node:
//
//   linear   x + N·(y + N·z), the layout peakcast stores (Volume::Channel);
//   bricked8 8³ bricks of 512 nodes (2 KiB), bricks and the nodes inside them x-fastest.
//
// N = 256 (64 MiB, about twice this machine's L3) and N = 512 (512 MiB: the rays sample
// every other node, so a gather touches fresh lines as often as the layout makes it). Items
// = gathers; eval/results/perf/layout.md reads the ratio of items/s within one run.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "bench_common.h"
#include "render/march.h"

namespace peakcast::bench {

namespace {

constexpr int kLayoutRayStride = 2;  // the roofline's rays

struct LinearLayout {
  std::int64_t n;
  std::int64_t operator()(std::int64_t x, std::int64_t y, std::int64_t z) const { return x + n * (y + n * z); }
};

struct Bricked8Layout {
  std::int64_t bricks;  // per axis
  std::int64_t operator()(std::int64_t x, std::int64_t y, std::int64_t z) const {
    const std::int64_t b = (x >> 3) + bricks * ((y >> 3) + bricks * (z >> 3));
    return (b << 9) + (x & 7) + ((y & 7) << 3) + ((z & 7) << 6);
  }
};

/// An N³ channel in both layouts, values from a cheap smooth function (the values do not
/// change the work; the gathers' addresses do).
struct LayoutVolume {
  int n = 0;
  float scale = 1.0f;  // nodes per world unit: (N − 1) / 255
  std::vector<float> linear, bricked;
};

const LayoutVolume& layoutVolume(int n) {
  static std::map<int, std::unique_ptr<LayoutVolume>> cache;
  auto& slot = cache[n];
  if (slot) return *slot;
  slot = std::make_unique<LayoutVolume>();
  LayoutVolume& v = *slot;
  v.n = n;
  v.scale = float(n - 1) / 255.0f;
  const std::int64_t nn = n;
  const std::int64_t bricks = (nn + 7) / 8;
  v.linear.resize(std::size_t(nn * nn * nn));
  v.bricked.assign(std::size_t(bricks * bricks * bricks * 512), 0.0f);
  const LinearLayout lin{nn};
  const Bricked8Layout bri{bricks};
  for (std::int64_t z = 0; z < nn; ++z)
    for (std::int64_t y = 0; y < nn; ++y)
      for (std::int64_t x = 0; x < nn; ++x) {
        const float value = 0.5f + 0.25f * std::sin(0.05f * float(x)) * std::cos(0.07f * float(y)) +
                            0.2f * std::sin(0.03f * float(x + z));
        v.linear[std::size_t(lin(x, y, z))] = value;
        v.bricked[std::size_t(bri(x, y, z))] = value;
      }
  return v;
}

/// One trilinear gather at world point (px, py, pz): TrilinearCell's clamp and weights, the
/// eight corners through `at`.
template <class Layout>
float gather(const float* data, const Layout& at, int n, float scale, float px, float py, float pz) {
  auto axis = [&](float p, float& w) {
    const float x = std::clamp(p * scale, 0.0f, float(n - 1));
    const std::int64_t i = std::min<std::int64_t>(std::int64_t(x), n - 2);
    w = x - float(i);
    return i;
  };
  float wx, wy, wz;
  const std::int64_t x = axis(px, wx), y = axis(py, wy), z = axis(pz, wz);
  auto v = [&](int dx, int dy, int dz) { return data[at(x + dx, y + dy, z + dz)]; };
  const float c00 = v(0, 0, 0) + wx * (v(1, 0, 0) - v(0, 0, 0));
  const float c10 = v(0, 1, 0) + wx * (v(1, 1, 0) - v(0, 1, 0));
  const float c01 = v(0, 0, 1) + wx * (v(1, 0, 1) - v(0, 0, 1));
  const float c11 = v(0, 1, 1) + wx * (v(1, 1, 1) - v(0, 1, 1));
  const float c0 = c00 + wy * (c10 - c00), c1 = c01 + wy * (c11 - c01);
  return c0 + wz * (c1 - c0);
}

template <class Layout>
void layoutGather(benchmark::State& state, int n) {
  std::string error;
  const Scene* scene = benchScene(SceneId::kRoofline, "postclass", &error);
  if (!scene) return state.SkipWithError(error.c_str());
  static const std::vector<BenchRay> rays = benchRays(*scene, kLayoutRayStride);
  const LayoutVolume& vol = layoutVolume(n);
  const std::int64_t nn = n;
  Layout at;
  const float* data;
  if constexpr (std::is_same_v<Layout, LinearLayout>) {
    at = LinearLayout{nn};
    data = vol.linear.data();
  } else {
    at = Bricked8Layout{(nn + 7) / 8};
    data = vol.bricked.data();
  }
  const double dt = scene->render.dt;
  std::uint64_t samples = 0;
  float sink = 0.0f;
  for (auto _ : state) {
    for (const BenchRay& ray : rays) {
      std::int64_t kFirst, kLast;
      latticeRange(ray.tIn, ray.tOut, dt, kFirst, kLast);
      const std::int64_t count = kLast >= kFirst ? kLast - kFirst + 2 : 1;
      const float ox = float(ray.origin.x), oy = float(ray.origin.y), oz = float(ray.origin.z);
      const float dx = float(ray.dir.x), dy = float(ray.dir.y), dz = float(ray.dir.z);
      float acc = 0.0f;
      for (std::int64_t i = 1; i <= count; ++i) {
        const float t = i == count ? float(ray.tOut) : float(double(kFirst + i - 1) * dt);
        acc += gather(data, at, n, vol.scale, ox + dx * t, oy + dy * t, oz + dz * t);
      }
      sink += acc;
      samples += std::uint64_t(count);
    }
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(std::int64_t(samples));
  state.counters["rays"] = double(rays.size());
  state.counters["MiB"] = double(vol.linear.size()) * 4.0 / 1048576.0;
}

}  // namespace

void registerLayoutBenchmarks() {
  for (int n : {256, 512}) {
    const std::string size = std::to_string(n);
    benchmark::RegisterBenchmark(benchName({"layout", "trilinear-gather", "linear", size}).c_str(),
                                 [n](benchmark::State& st) { layoutGather<LinearLayout>(st, n); })
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(benchName({"layout", "trilinear-gather", "bricked8", size}).c_str(),
                                 [n](benchmark::State& st) { layoutGather<Bricked8Layout>(st, n); })
        ->Unit(benchmark::kMillisecond);
  }
}

}  // namespace peakcast::bench
