#include "render/work_estimate.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <thread>

#include "peakcast/modes.h"
#include "render/march.h"
#include "volume/sampler.h"

namespace peakcast {

namespace {

constexpr int kMaxSamplesPerAxis = 128;  ///< the subsample grid: at most 128 × 128 rays
constexpr int kStretches = 64;           ///< field reads per sampled ray, minus one

/// Whether the mode's per-segment work grows with the TF-space distance the segment covers.
bool stepsInTfSpace(Mode mode) {
  const ModeInfo& info = modeInfo(mode);
  return info.has(kUsesDs) || info.has(kChordStepping) || info.has(kScanline);
}

}  // namespace

WorkEstimate estimateWork(const Scene& scene) {
  WorkEstimate e;
  const Camera& cam = scene.camera;
  const RenderOptions& opt = scene.render;
  const int width = std::max(0, cam.width), height = std::max(0, cam.height);
  e.rays = std::uint64_t(width) * std::uint64_t(height);
  e.threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  e.tileSize = std::max(1, opt.tileSize);
  if (e.rays == 0 || !scene.volume || !(opt.dt > 0.0)) return e;

  const Volume& vol = *scene.volume;
  const glm::dvec3 lo = vol.boxLo(opt.volumeBox), hi = vol.boxHi(opt.volumeBox);
  const int sx = std::min(width, kMaxSamplesPerAxis), sy = std::min(height, kMaxSamplesPerAxis);
  e.exact = sx == width && sy == height;
  const bool tfSteps = stepsInTfSpace(opt.mode);
  std::optional<TfSpaceSampler> sampler;
  if (tfSteps) sampler.emplace(vol, scene.tfSpace, opt.volumeBox);
  const int dims = scene.tfSpace.dims();
  std::vector<double> res(std::size_t(std::max(dims, 1)), 1.0);
  for (int m = 0; m < dims; ++m) res[std::size_t(m)] = double(std::max(1, tfAxisResolution(scene.tf, m)));

  const int tilesX = (width + e.tileSize - 1) / e.tileSize, tilesY = (height + e.tileSize - 1) / e.tileSize;
  std::vector<double> sampleWork(std::size_t(sx) * std::size_t(sy), 0.0);
  // Each tile's work: the sampled rays in it (the rest below).
  e.tileWork.assign(std::size_t(tilesX) * std::size_t(tilesY), 0.0);
  std::vector<int> count(e.tileWork.size(), 0);
  double hit = 0.0, segments = 0.0, samples = 0.0;
  double u0[kMaxTfDims], u1[kMaxTfDims];
  for (int j = 0; j < sy; ++j)
    for (int i = 0; i < sx; ++i) {
      const int p = int((std::int64_t(2 * i + 1) * width) / (2 * sx));
      const int q = int((std::int64_t(2 * j + 1) * height) / (2 * sy));
      glm::dvec3 o, d;
      cam.ray(p, q, o, d);
      double tIn, tOut;
      double work = 1.0;  // a miss still costs its ray
      if (clipRay(o, d, lo, hi, tIn, tOut)) {
        std::int64_t kFirst, kLast;
        latticeRange(tIn, tOut, opt.dt, kFirst, kLast);
        const double n = kLast >= kFirst ? double(kLast - kFirst) + 2.0 : 1.0;
        double tf = n + 1.0;  // one TF evaluation per breakpoint
        if (tfSteps) {
          // n = max(1, ⌈‖W ⊙ Δu‖/Δs⌉) per segment ≈ 1 + (the TF-space length it covers)/Δs.
          double length = 0.0;
          sampler->eval(Vec3<double>::from(o + d * tIn), u0);
          for (int k = 1; k <= kStretches; ++k) {
            const double t = tIn + (tOut - tIn) * double(k) / double(kStretches);
            sampler->eval(Vec3<double>::from(o + d * t), u1);
            double sq = 0.0;
            for (int m = 0; m < dims; ++m) {
              const double du = res[std::size_t(m)] * (u1[m] - u0[m]);
              sq += du * du;
            }
            length += std::sqrt(sq);
            std::copy(u1, u1 + dims, u0);
          }
          tf = std::min(n + length / opt.ds, n * double(opt.maxTfSamples));
        }
        hit += 1.0;
        segments += n;
        samples += tf;
        work = std::max(n, tf);
      }
      sampleWork[std::size_t(j) * std::size_t(sx) + std::size_t(i)] = work;
      const std::size_t t = std::size_t(q / e.tileSize) * std::size_t(tilesX) + std::size_t(p / e.tileSize);
      e.tileWork[t] += work;
      ++count[t];
    }
  const double scale = double(e.rays) / (double(sx) * double(sy));
  e.sampledRays = std::uint64_t(sx) * std::uint64_t(sy);
  e.raysHit = hit * scale;
  e.segments = segments * scale;
  e.tfSamples = samples * scale;

  // A tile that holds no sampled ray takes the one nearest its centre.
  for (int ty = 0; ty < tilesY; ++ty)
    for (int tx = 0; tx < tilesX; ++tx) {
      const std::size_t t = std::size_t(ty) * std::size_t(tilesX) + std::size_t(tx);
      if (count[t] > 0) continue;
      const int cx = std::min(width - 1, tx * e.tileSize + e.tileSize / 2);
      const int cy = std::min(height - 1, ty * e.tileSize + e.tileSize / 2);
      const int i = std::min(sx - 1, int(std::int64_t(cx) * sx / width));
      const int j = std::min(sy - 1, int(std::int64_t(cy) * sy / height));
      e.tileWork[t] = sampleWork[std::size_t(j) * std::size_t(sx) + std::size_t(i)];
    }
  return e;
}

}  // namespace peakcast
