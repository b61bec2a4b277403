#include "peakcast/renderer.h"

#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>
#include <vector>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "integrators/registry.h"
#include "peakcast/probe.h"
#include "render/march.h"
#include "render/shading.h"
#include "volume/sampler.h"

namespace peakcast {

namespace {

/// ALGORITHMS.md §14.1: a ray with more than 2^31 segments is rejected.
constexpr double kMaxSegmentsPerRay = 2147483648.0;

struct TileCounters {
  std::uint64_t rays = 0, raysHit = 0, segments = 0, samples = 0, terminated = 0, capHits = 0,
                raysCapped = 0, solverIterations = 0;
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
};

/// One pixel's ray, the same code for render() and probePixel() (so a probe is the pixel).
template <class ModeT, class L, class Tf>
PixelResult<L> tracePixel(const RenderSetup& s, const Tf& tf, const typename ModeT::Tables& tables, int p, int q,
                          ProbeResult* probe) {
  const Camera& cam = s.scene.camera;
  const RenderOptions& opt = s.scene.render;
  const Vec3<L> background = Vec3<L>::from(opt.background);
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
    px = marchRay<ModeT, L, Tf>(ctx, tables, tIn, tOut, opt.dt, background, probe);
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
        if (px.capHits) counters.firstCapped = std::min<std::uint64_t>(counters.firstCapped, idx);
      }
      out[0] = double(px.rgb.x);
      out[1] = double(px.rgb.y);
      out[2] = double(px.rgb.z);
      out[3] = double(px.alpha);
      film.depth[idx] = double(px.depth);
      film.samples[idx] = std::uint32_t(std::min<std::uint64_t>(px.samples, 0xffffffffu));
    }
  }
}

template <class ModeT, class L, class Tf>
void renderAll(const RenderSetup& s, const Tf& tf, const typename ModeT::Tables& tables, Film& film, std::vector<TileCounters>& tiles,
               int tileSize, int tilesX, int tilesY) {
  tbb::parallel_for(tbb::blocked_range<int>(0, tilesX * tilesY, 1),
                    [&](const tbb::blocked_range<int>& r) {
                      for (int t = r.begin(); t != r.end(); ++t) {
                        const int tx = t % tilesX, ty = t / tilesX;
                        const int x0 = tx * tileSize, y0 = ty * tileSize;
                        renderTile<ModeT, L, Tf>(s, tf, tables, x0, y0, std::min(x0 + tileSize, film.width),
                                                 std::min(y0 + tileSize, film.height), film, tiles[t]);
                      }
                    });
}

/// Validates the scene, builds the sampler, shader, opacity law and the mode's tables, and
/// calls body.template operator()<ModeT, L, Tf>(setup, tf, tables) once — shared by render()
/// and probePixel(), so both run the same setup. Tables are built eagerly and
/// deterministically before any ray (§14.5).
template <class Body>
Status withRenderSetup(const Scene& scene, double* tableSeconds, Body&& body) {
  const std::string where = scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath;
  if (Status st = validateScene(scene, where); !st) return st;
  const RenderOptions& opt = scene.render;
  if (!isDvrMode(opt.mode))
    return Status::badInput(where + ": render.mode: '" + std::string(modeName(opt.mode)) +
                            "' is not a DVR mode: it is rendered by the isosurface-mesh oracle "
                            "(oracle::renderIsosurface in src/oracle; `peakcast render` routes it there)");

  const Volume& vol = *scene.volume;
  // The box rays are clipped to: the node hull, or §1.2's half-texel box (render.volume_box).
  const glm::dvec3 boxLo = vol.boxLo(opt.volumeBox), boxHi = vol.boxHi(opt.volumeBox);
  const glm::dvec3 diag = boxHi - boxLo;
  const double maxPath = std::sqrt(diag.x * diag.x + diag.y * diag.y + diag.z * diag.z);
  if (maxPath / opt.dt + 2.0 > kMaxSegmentsPerRay) {
    std::ostringstream s;
    s << where << ": render.dt = " << opt.dt << ": a ray through the box (length " << maxPath
      << ") would have more than 2^31 segments (ALGORITHMS.md §14.1)";
    return Status::badInput(s.str());
  }

  const TfSpaceSampler sampler(vol, scene.tfSpace, opt.volumeBox);
  const Shader shader(scene);
  OpacityLaw law;
  law.kind = opt.opacityLaw;
  law.correction = opt.correction;
  law.dtRef = scene.dtRef();
  law.unitDistance = opt.vtkUnitDistance;
  law.densityScale = opt.osprayDensityScale;
  const RenderSetup setup{scene, sampler, shader, boxLo, boxHi, scene.dtRef(), law,
                          glm::dvec3(vol.dims) * vol.spacing};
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
          if (opt.precision == Precision::kDouble)
            body.template operator()<ModeT, double, Tf>(setup, tf, *tables);
          else
            body.template operator()<ModeT, float, Tf>(setup, tf, *tables);
        },
        scene.tf);
  });
  return status;
}

}  // namespace

Expected<Film> render(const Scene& scene, RenderStats* stats) {
  const RenderOptions& opt = scene.render;
  Film film;
  std::vector<TileCounters> tiles;

  const int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  tbb::task_arena arena(threads);
  Status status;
  double tableSeconds = 0.0, seconds = 0.0;
  arena.execute([&] {
    status = withRenderSetup(scene, &tableSeconds,
                             [&]<class ModeT, class L, class Tf>(const RenderSetup& setup, const Tf& tf,
                                                                 const typename ModeT::Tables& tables) {
                               // Allocated only once the scene validated (camera size included).
                               film.resize(scene.camera.width, scene.camera.height);
                               const int tile = opt.tileSize;
                               const int tilesX = (film.width + tile - 1) / tile, tilesY = (film.height + tile - 1) / tile;
                               tiles.assign(std::size_t(tilesX) * tilesY, TileCounters{});
                               const auto t1 = std::chrono::steady_clock::now();
                               renderAll<ModeT, L, Tf>(setup, tf, tables, film, tiles, tile, tilesX, tilesY);
                               seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
                             });
  });
  if (!status) return status;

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
      firstCapped = std::min(firstCapped, t.firstCapped);
    }
    if (st.raysCapped > 0) {
      st.firstCappedX = int(firstCapped % std::uint64_t(film.width));
      st.firstCappedY = int(firstCapped / std::uint64_t(film.width));
    }
    st.tableSeconds = tableSeconds;
    st.wallSeconds = seconds;
    st.samplesPerSecond = seconds > 0.0 ? double(st.samples) / seconds : 0.0;
    st.threads = threads;
    *stats = st;
  }
  return film;
}

Expected<std::vector<ProbeResult>> probePixels(const Scene& scene, const std::vector<std::array<int, 2>>& pixels) {
  const std::string where = scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath;
  std::vector<ProbeResult> results(pixels.size());
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    const int x = pixels[k][0], y = pixels[k][1];
    if (x < 0 || y < 0 || x >= scene.camera.width || y >= scene.camera.height) {
      std::ostringstream s;
      s << where << ": pixel " << x << "," << y << " lies outside the " << scene.camera.width << "x"
        << scene.camera.height << " image (x in [0, " << scene.camera.width - 1 << "], y in [0, "
        << scene.camera.height - 1 << "], row 0 at the top)";
      return Status::badInput(s.str());
    }
    results[k].x = x;
    results[k].y = y;
  }
  tbb::task_arena arena(1);  // rays one by one; tables are built the same for any thread count
  Status status;
  arena.execute([&] {
    status = withRenderSetup(scene, nullptr,
                             [&]<class ModeT, class L, class Tf>(const RenderSetup& setup, const Tf& tf,
                                                                 const typename ModeT::Tables& tables) {
                               for (ProbeResult& result : results) {
                                 const PixelResult<L> px =
                                     tracePixel<ModeT, L, Tf>(setup, tf, tables, result.x, result.y, &result);
                                 result.rgba = {double(px.rgb.x), double(px.rgb.y), double(px.rgb.z), double(px.alpha)};
                                 result.depth = double(px.depth);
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
