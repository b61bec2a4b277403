#include "peakcast/renderer.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <type_traits>
#include <vector>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "core/interrupt.h"
#include "core/memory_budget.h"
#include "integrators/registry.h"
#include "peakcast/probe.h"
#include "render/march.h"
#include "integrators/shading.h"
#include "tf/classify_packet.h"
#include "tf/preint_table.h"
#include "volume/sampler.h"

namespace peakcast {

namespace {

/// docs/algorithms.md §14.1: a ray with more than 2^31 segments is rejected.
constexpr double kMaxSegmentsPerRay = 2147483648.0;

struct TileCounters {
  std::uint64_t rays = 0, raysHit = 0, segments = 0, samples = 0, terminated = 0, capHits = 0,
                raysCapped = 0, solverIterations = 0, skippedEmpty = 0, skippedMonotonic = 0, piecesAtMinimum = 0;
  double maxErrorEstimate = 0.0;  ///< adaptive postclass: a max, independent of order
  std::uint64_t firstCapped = ~std::uint64_t(0);  ///< lowest pixel index with a capped segment
};

struct RenderSetup {
  const Scene& scene;
  const TfSpaceSampler& sampler;
  const Shader& shader;
  glm::dvec3 boxLo, boxHi;
  double dtRef;
  OpacityLaw law;
  glm::dvec3 texExtent;  ///< N ⊙ h: the peers' texture space (opacity laws voreen, inviwo)
  const SkipContext* skip = nullptr;  ///< §14.4; set per mode once its policy is known
  bool packet = false;  ///< precision `packet` and a grid channel to run it on
  /// A distributed rank's share (#22, renderPartial): its segments only, no background, and
  /// the film's A holds the transmittance T.
  const SegmentOwner* owner = nullptr;
};

/// packet_math `simd` applies (integrators/segment.h).
template <class ModeT, class Tf>
bool simdClassifies(const RenderSetup& s, const Tf& tf) {
  return simdClassifies<ModeT>(s.scene.render, s.packet, tf);
}

/// One pixel's ray, the same code for render() and probePixel() (so a probe is the pixel).
template <class ModeT, class L, class Tf>
PixelResult<L> tracePixel(const RenderSetup& s, const Tf& tf, const typename ModeT::Tables& tables, int p, int q,
                          ProbeResult* probe) {
  const Camera& cam = s.scene.camera;
  const RenderOptions& opt = s.scene.render;
  // A partial (#22) composites no background: the ranks' runs are joined, then B·T added once.
  const Vec3<L> background = s.owner != nullptr ? Vec3<L>(L(0)) : Vec3<L>::from(opt.background);
  glm::dvec3 o, d;
  cam.ray(p, q, o, d);
  double tIn, tOut;
  PixelResult<L> px;
  const bool hit = clipRay(o, d, s.boxLo, s.boxHi, tIn, tOut);
  if (probe != nullptr) {
    probe->origin = {o.x, o.y, o.z};
    probe->direction = {d.x, d.y, d.z};
    probe->hit = hit;
    if (hit) {
      probe->tIn = tIn;
      probe->tOut = tOut;
      latticeRange(tIn, tOut, opt.dt, probe->kFirst, probe->kLast);
    }
  }
  if (hit) {
    const double texScale = s.law.needsTexScale() ? glm::length(d / s.texExtent) : 1.0;
    RayContext<L, Tf> ctx{s.sampler, tf, s.shader, Vec3<L>::from(o), Vec3<L>::from(d),
                          L(s.dtRef), opt, s.law, L(texScale)};
    if constexpr (std::is_same_v<L, float>) {  // the packet lane: float with SIMD breakpoints
      ctx.packet = s.packet;
      ctx.packetWidth = opt.packetWidth;
      ctx.simdClassify = simdClassifies<ModeT>(s, tf);
    }
    ctx.owner = s.owner;
    // Skipping (§14.4) never changes a pixel (I7); a probe skips exactly as the render does
    // and marks the segments it skipped, so its counts are the render's.
    const SkipContext* sk = s.skip;
    if (sk != nullptr && sk->monotonicEnabled()) {
      ctx.peakBound = &sk->bound();
      ctx.peakFootprint = sk->policy().footprint;
    }
    if (sk != nullptr && sk->emptyEnabled()) {
      EmptyRuns runs(*sk, o, d, tIn, tOut);
      RaySkip raySkip;
      raySkip.ctx = sk;
      raySkip.runs = &runs;
      px = marchRay<ModeT, L, Tf>(ctx, tables, tIn, tOut, opt.dt, background, probe, &raySkip);
    } else {
      px = marchRay<ModeT, L, Tf>(ctx, tables, tIn, tOut, opt.dt, background, probe);
    }
  } else {
    // A miss is pure background (§1.4), in the lane's precision like every other pixel,
    // so an empty TF gives the same bits on hits and misses (I10).
    px.rgb = background;
  }
  return px;
}

template <class ModeT, class L, class Tf>
void renderTile(const RenderSetup& s, const Tf& tf, const typename ModeT::Tables& tables, int x0, int y0, int x1, int y1, Film& film,
                TileCounters& counters) {
  for (int q = y0; q < y1; ++q) {
    if (interruptRequested()) return;  // the film is discarded: render() fails with kInterrupted
    for (int p = x0; p < x1; ++p) {
      ++counters.rays;
      const std::size_t idx = std::size_t(q) * film.width + p;
      double* out = &film.rgba[4 * idx];
      const PixelResult<L> px = tracePixel<ModeT, L, Tf>(s, tf, tables, p, q, nullptr);
      if (px.hit) {
        ++counters.raysHit;
        counters.segments += px.segments;
        counters.samples += px.samples;
        counters.terminated += px.terminatedEarly ? 1 : 0;
        counters.capHits += px.capHits;
        counters.raysCapped += px.capHits ? 1 : 0;
        counters.solverIterations += px.solverIterations;
        counters.skippedEmpty += px.skippedEmpty;
        counters.skippedMonotonic += px.skippedMonotonic;
        counters.piecesAtMinimum += px.piecesAtMinimum;
        counters.maxErrorEstimate = std::max(counters.maxErrorEstimate, px.errorEstimate);
        if (px.capHits) counters.firstCapped = std::min<std::uint64_t>(counters.firstCapped, idx);
      }
      out[0] = double(px.rgb.x);
      out[1] = double(px.rgb.y);
      out[2] = double(px.rgb.z);
      out[3] = s.owner != nullptr ? double(px.transmittance) : double(px.alpha);
      film.depth[idx] = double(px.depth);
      if (!film.depthHit.empty()) film.depthHit[idx] = double(px.depthHit);
      film.samples[idx] = std::uint32_t(std::min<std::uint64_t>(px.samples, 0xffffffffu));
    }
  }
}

/// Finished tiles, reported by whichever worker finishes a tile after the interval passed
/// (one at a time); counting never touches a pixel.
class TileProgress {
 public:
  TileProgress(const RenderProgress* p, std::uint64_t total) : p_(p && p->report ? p : nullptr), total_(total) {
    if (p_) interval_ = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(p_->intervalSeconds));
    next_ = Clock::now().time_since_epoch().count();
    // Estimated work per tile, in integer units summing to about kUnits (an atomic sum).
    if (p_ && p_->tileWork.size() == total && total > 0) {
      double sum = 0.0;
      for (double w : p_->tileWork) sum += std::max(0.0, w);
      if (sum > 0.0) {
        units_.resize(total);
        for (std::size_t t = 0; t < total; ++t)
          units_[t] = std::max<std::uint64_t>(1, std::uint64_t(std::llround(std::max(0.0, p_->tileWork[t]) / sum * kUnits)));
        for (std::uint64_t u : units_) unitsTotal_ += u;
      }
    }
  }
  void tileDone(std::size_t tile) {
    const std::uint64_t done = done_.fetch_add(1, std::memory_order_relaxed) + 1;
    if (!p_) return;
    const std::uint64_t work = units_.empty() ? done : unitsDone_.fetch_add(units_[tile], std::memory_order_relaxed) + units_[tile];
    const auto now = Clock::now().time_since_epoch().count();
    auto next = next_.load(std::memory_order_relaxed);
    if (now < next || !next_.compare_exchange_strong(next, now + interval_.count())) return;
    std::unique_lock<std::mutex> lock(m_, std::try_to_lock);
    if (lock) p_->report(done, total_, fraction(work));
  }
  void finish() {
    if (!p_) return;
    std::lock_guard<std::mutex> lock(m_);
    p_->report(done_.load(), total_, 1.0);
  }

 private:
  using Clock = std::chrono::steady_clock;
  static constexpr double kUnits = 1e12;
  double fraction(std::uint64_t work) const {
    const double all = units_.empty() ? double(total_) : double(unitsTotal_);
    return all > 0.0 ? std::min(1.0, double(work) / all) : 1.0;
  }
  const RenderProgress* p_;
  std::uint64_t total_;
  std::vector<std::uint64_t> units_;
  std::uint64_t unitsTotal_ = 0;
  std::atomic<std::uint64_t> unitsDone_{0};
  Clock::duration interval_{};
  std::atomic<std::uint64_t> done_{0};
  std::atomic<Clock::rep> next_{0};
  std::mutex m_;
};

template <class ModeT, class L, class Tf>
void renderAll(const RenderSetup& s, const Tf& tf, const typename ModeT::Tables& tables, Film& film, std::vector<TileCounters>& tiles,
               int tileSize, int tilesX, int tilesY, TileProgress& progress) {
  tbb::parallel_for(tbb::blocked_range<int>(0, tilesX * tilesY, 1),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int t = r.begin(); t != r.end(); ++t) {
                        if (interruptRequested()) return;
                        const int tx = t % tilesX, ty = t / tilesX;
                        const int x0 = tx * tileSize, y0 = ty * tileSize;
                        renderTile<ModeT, L, Tf>(s, tf, tables, x0, y0, std::min(x0 + tileSize, film.width),
                                                 std::min(y0 + tileSize, film.height), film, tiles[t]);
                        progress.tileDone(std::size_t(t));
                      }
                    });
}

/// A film pixel: RGBA, depth and Z_hit in double, samples in uint32.
constexpr std::uint64_t kFilmBytesPerPixel = 4 * sizeof(double) + 2 * sizeof(double) + sizeof(std::uint32_t);

/// Validates the scene, builds the sampler, shader, opacity law and the mode's tables, and
/// calls body.template operator()<ModeT, L, Tf>(setup, tf, tables) once — shared by render()
/// and probePixel(), so both run the same setup. Tables are built eagerly and
/// deterministically before any ray (§14.5).
template <class Body>
Status withRenderSetup(const Scene& scene, double* tableSeconds, std::uint64_t filmPixels, Body&& body) {
  const std::string where = scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath;
  if (Status st = validateScene(scene, where); !st) return st;
  const RenderOptions& opt = scene.render;
  if (opt.isosurfaceMesh)
    return Status::badInput(where + ": render.mode: 'isosurface-mesh' is not a DVR mode: it is rendered by the "
                            "isosurface-mesh oracle (oracle::renderIsosurface in src/oracle; `peakcast render` routes "
                            "it there)");

  const Volume& vol = *scene.volume;
  // The box rays are clipped to: the node hull, or §1.2's half-texel box (render.volume_box).
  const glm::dvec3 boxLo = vol.boxLo(opt.volumeBox), boxHi = vol.boxHi(opt.volumeBox);
  const glm::dvec3 diag = boxHi - boxLo;
  const double maxPath = std::sqrt(diag.x * diag.x + diag.y * diag.y + diag.z * diag.z);
  if (maxPath / opt.dt + 2.0 > kMaxSegmentsPerRay) {
    std::ostringstream s;
    s << where << ": render.dt = " << opt.dt << ": a ray through the box (length " << maxPath
      << ") would have more than 2^31 segments (docs/algorithms.md §14.1)";
    return Status::badInput(s.str());
  }

  // The memory budget: what is loaded, what the tables and the film will take (§14.2).
  {
    memory::Tally tally;
    std::uint64_t volumeBytes = 0;
    for (const Channel& c : vol.channels) volumeBytes += c.data.size() * sizeof(float);
    tally.add("volume", volumeBytes);
    const auto [tables, field] = dispatchMode(opt.mode, [&](auto tag) {
      using ModeT = decltype(tag);
      return std::pair(tableBytesOf<ModeT>(scene), tableFieldOf<ModeT>(scene));
    });
    tally.add(tables == std::uint64_t(0) ? std::string("tables") : field, tables);
    if (filmPixels) tally.add("film", memory::checkedMul(filmPixels, kFilmBytesPerPixel));
    if (Status st = tally.check(where + ": render"); !st) return st;
  }
  if (interruptRequested()) return interruptedStatus();

  const TfSpaceSampler sampler(vol, scene.tfSpace, opt.volumeBox);
  const Shader shader(scene);
  OpacityLaw law;
  law.kind = opt.opacityLaw;
  law.correction = opt.correction;
  law.dtRef = scene.dtRef();
  law.unitDistance = opt.vtkUnitDistance;
  law.densityScale = opt.osprayDensityScale;
  RenderSetup setup{scene, sampler, shader, boxLo, boxHi, scene.dtRef(), law,
                    glm::dvec3(vol.dims) * vol.spacing};
  setup.packet = opt.precision == Precision::kPacket && sampler.packetCapable();
  Status status;
  dispatchMode(opt.mode, [&](auto mode) {
    using ModeT = decltype(mode);
    std::visit(
        [&](const auto& tf) {
          using Tf = std::decay_t<decltype(tf)>;
          const auto t0 = std::chrono::steady_clock::now();
          Expected<typename ModeT::Tables> tables = ModeT::buildTables(scene, tf);
          if (tableSeconds) *tableSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          if (!tables) {
            status = tables.status();
            return;
          }
          if (interruptRequested()) {
            status = interruptedStatus();
            return;
          }
          // Skipping structures (§14.4): macrocells and the TF's bound, built before any ray
          // and only when the mode can use them; their time counts with the tables'.
          const auto t1 = std::chrono::steady_clock::now();
          const SkipPolicy policy = skipPolicyOf<ModeT>(scene);
          std::optional<SkipContext> skip;
          if ((opt.skipping.empty && policy.empty) || (opt.skipping.monotonic && policy.monotonic))
            skip.emplace(scene, policy, opt.skipping.empty, opt.skipping.monotonic, opt.skipping.macrocell);
          if (tableSeconds) *tableSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
          RenderSetup withSkip = setup;
          withSkip.skip = skip ? &*skip : nullptr;
          if (opt.precision == Precision::kDouble)
            body.template operator()<ModeT, double, Tf>(withSkip, tf, *tables);
          else
            body.template operator()<ModeT, float, Tf>(withSkip, tf, *tables);
        },
        scene.tf);
  });
  return status;
}

}  // namespace

namespace {

Expected<Film> renderImpl(const Scene& scene, const SegmentOwner* owner, RenderStats* stats,
                          const RenderProgress* progress) {
  const RenderOptions& opt = scene.render;
  Film film;
  std::vector<TileCounters> tiles;

  const int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  tbb::task_arena arena(threads);
  Status status;
  double tableSeconds = 0.0, seconds = 0.0;
  bool skipEmpty = false, skipMonotonic = false, packet = false, simdClassify = false;
  arena.execute([&] {
    const std::uint64_t pixels = std::uint64_t(std::max(0, scene.camera.width)) * std::uint64_t(std::max(0, scene.camera.height));
    status = withRenderSetup(scene, &tableSeconds, pixels,
                             [&]<class ModeT, class L, class Tf>(const RenderSetup& rendered, const Tf& tf,
                                                                 const typename ModeT::Tables& tables) {
                               RenderSetup setup = rendered;
                               setup.owner = owner;
                               // Allocated only once the scene validated (camera size included).
                               // A partial has no Z_hit: it reads the transmittance of the
                               // ranks in front (src/dist/distributed.h).
                               film.resize(scene.camera.width, scene.camera.height);
                               if (owner == nullptr)
                                 film.depthHit.assign(film.pixelCount(), std::numeric_limits<double>::infinity());
                               const int tile = opt.tileSize;
                               const int tilesX = (film.width + tile - 1) / tile, tilesY = (film.height + tile - 1) / tile;
                               tiles.assign(std::size_t(tilesX) * tilesY, TileCounters{});
                               const auto t1 = std::chrono::steady_clock::now();
                               skipEmpty = setup.skip != nullptr && setup.skip->emptyEnabled();
                               skipMonotonic = setup.skip != nullptr && setup.skip->monotonicEnabled();
                               packet = setup.packet;
                               simdClassify = simdClassifies<ModeT>(setup, tf);
                               TileProgress tileProgress(progress, tiles.size());
                               renderAll<ModeT, L, Tf>(setup, tf, tables, film, tiles, tile, tilesX, tilesY, tileProgress);
                               if (!interruptRequested()) tileProgress.finish();
                               seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
                             });
  });
  if (!status) return status;
  if (interruptRequested()) return interruptedStatus();

  if (stats) {
    RenderStats st;
    std::uint64_t firstCapped = ~std::uint64_t(0);
    for (const TileCounters& t : tiles) {  // integer sums and a min: independent of order
      st.rays += t.rays;
      st.raysHit += t.raysHit;
      st.segments += t.segments;
      st.samples += t.samples;
      st.terminatedEarly += t.terminated;
      st.tfSampleCapHits += t.capHits;
      st.raysCapped += t.raysCapped;
      st.solverIterations += t.solverIterations;
      st.segmentsSkippedEmpty += t.skippedEmpty;
      st.segmentsSkippedMonotonic += t.skippedMonotonic;
      st.piecesAtMinimum += t.piecesAtMinimum;
      st.maxErrorEstimate = std::max(st.maxErrorEstimate, t.maxErrorEstimate);
      firstCapped = std::min(firstCapped, t.firstCapped);
    }
    if (st.raysCapped > 0) {
      st.firstCappedX = int(firstCapped % std::uint64_t(film.width));
      st.firstCappedY = int(firstCapped / std::uint64_t(film.width));
    }
    st.skipEmptyActive = skipEmpty;
    st.skipMonotonicActive = skipMonotonic;
    st.macrocellSize = opt.skipping.macrocell;
    if (packet) st.simdTarget = simdTarget();
    st.simdClassify = simdClassify;
    st.channelLayout = scene.volume->layout;
    st.tableSeconds = tableSeconds;
    st.wallSeconds = seconds;
    st.samplesPerSecond = seconds > 0.0 ? double(st.samples) / seconds : 0.0;
    st.threads = threads;
    *stats = st;
  }
  return film;
}

}  // namespace

Expected<Film> render(const Scene& scene, RenderStats* stats, const RenderProgress* progress) {
  return renderImpl(scene, nullptr, stats, progress);
}

Expected<Film> renderPartial(const Scene& scene, const SegmentOwner& owner, RenderStats* stats,
                             const RenderProgress* progress) {
  return renderImpl(scene, &owner, stats, progress);
}

Expected<std::vector<ProbeResult>> probePixels(const Scene& scene, const std::vector<std::array<int, 2>>& pixels) {
  std::vector<ProbeResult> results(pixels.size());
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    const int x = pixels[k][0], y = pixels[k][1];
    if (Status st = checkProbePixel(scene, x, y); !st) return st;
    results[k].x = x;
    results[k].y = y;
  }
  tbb::task_arena arena(1);  // rays one by one; tables are built the same for any thread count
  Status status;
  arena.execute([&] {
    status = withRenderSetup(scene, nullptr, 0,
                             [&]<class ModeT, class L, class Tf>(const RenderSetup& setup, const Tf& tf,
                                                                 const typename ModeT::Tables& tables) {
                               for (ProbeResult& result : results) {
                                 const PixelResult<L> px =
                                     tracePixel<ModeT, L, Tf>(setup, tf, tables, result.x, result.y, &result);
                                 result.rgba = {double(px.rgb.x), double(px.rgb.y), double(px.rgb.z), double(px.alpha)};
                                 result.depth = double(px.depth);
                                 result.depthHit = double(px.depthHit);
                                 result.samples = px.samples;
                                 result.solverIterations = px.solverIterations;
                                 result.terminatedEarly = px.terminatedEarly;
                               }
                             });
  });
  if (!status) return status;
  return results;
}

Expected<ProbeResult> probePixel(const Scene& scene, int x, int y) {
  Expected<std::vector<ProbeResult>> r = probePixels(scene, {{x, y}});
  if (!r) return r.status();
  return std::move(r->front());
}

}  // namespace peakcast
