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
#include "render/march.h"
#include "render/shading.h"
#include "volume/sampler.h"

namespace peakcast {

namespace {

/// ALGORITHMS.md §14.1: a ray with more than 2^31 segments is rejected.
constexpr double kMaxSegmentsPerRay = 2147483648.0;

struct TileCounters {
  std::uint64_t rays = 0, raysHit = 0, segments = 0, samples = 0, terminated = 0, capHits = 0,
                raysCapped = 0;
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

template <class ModeT, class L, class Tf>
void renderTile(const RenderSetup& s, const Tf& tf, const typename ModeT::Tables& tables, int x0, int y0, int x1, int y1, Film& film,
                TileCounters& counters) {
  const Camera& cam = s.scene.camera;
  const RenderOptions& opt = s.scene.render;
  const Vec3<L> background = Vec3<L>::from(opt.background);
  for (int q = y0; q < y1; ++q) {
    for (int p = x0; p < x1; ++p) {
      glm::dvec3 o, d;
      cam.ray(p, q, o, d);
      ++counters.rays;
      const std::size_t idx = std::size_t(q) * film.width + p;
      double* out = &film.rgba[4 * idx];
      double tIn, tOut;
      PixelResult<L> px;
      if (clipRay(o, d, s.boxLo, s.boxHi, tIn, tOut)) {
        const double texScale = s.law.needsTexScale() ? glm::length(d / s.texExtent) : 1.0;
        RayContext<L, Tf> ctx{s.sampler, tf, s.shader, Vec3<L>::from(o), Vec3<L>::from(d),
                              L(s.dtRef), opt, s.law, L(texScale)};
        px = marchRay<ModeT, L, Tf>(ctx, tables, tIn, tOut, opt.dt, background);
        ++counters.raysHit;
        counters.segments += px.segments;
        counters.samples += px.samples;
        counters.terminated += px.terminatedEarly ? 1 : 0;
        counters.capHits += px.capHits;
        counters.raysCapped += px.capHits ? 1 : 0;
      } else {
        // A miss is pure background (§1.4), in the lane's precision like every other pixel,
        // so an empty TF gives the same bits on hits and misses (I10).
        px.rgb = background;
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

}  // namespace

Expected<Film> render(const Scene& scene, RenderStats* stats) {
  const std::string where = scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath;
  if (Status st = validateScene(scene, where); !st) return st;
  const RenderOptions& opt = scene.render;
  if (!isDvrMode(opt.mode))
    return Status::badInput(where + ": render.mode: '" + std::string(modeName(opt.mode)) +
                            "' is not a DVR mode: it is rendered by the isosurface-mesh oracle "
                            "(oracle::renderIsosurface in src/oracle; `peakcast render` routes it there)");

  const Volume& vol = *scene.volume;
  const glm::dvec3 diag = vol.boxHi() - vol.boxLo();
  const double maxPath = std::sqrt(diag.x * diag.x + diag.y * diag.y + diag.z * diag.z);
  if (maxPath / opt.dt + 2.0 > kMaxSegmentsPerRay) {
    std::ostringstream s;
    s << where << ": render.dt = " << opt.dt << ": a ray through the box (length " << maxPath
      << ") would have more than 2^31 segments (ALGORITHMS.md §14.1)";
    return Status::badInput(s.str());
  }

  const TfSpaceSampler sampler(vol, scene.tfSpace);
  const Shader shader(scene);
  OpacityLaw law;
  law.kind = opt.opacityLaw;
  law.correction = opt.correction;
  law.dtRef = scene.dtRef();
  law.unitDistance = opt.vtkUnitDistance;
  law.densityScale = opt.osprayDensityScale;
  const RenderSetup setup{scene, sampler, shader, vol.boxLo(), vol.boxHi(), scene.dtRef(), law,
                          glm::dvec3(vol.dims) * vol.spacing};

  Film film;
  film.resize(scene.camera.width, scene.camera.height);
  const int tile = opt.tileSize;
  const int tilesX = (film.width + tile - 1) / tile, tilesY = (film.height + tile - 1) / tile;
  std::vector<TileCounters> tiles(std::size_t(tilesX) * tilesY);

  const int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  tbb::task_arena arena(threads);
  Status tableStatus;
  double tableSeconds = 0.0, seconds = 0.0;
  arena.execute([&] {
    dispatchMode(opt.mode, [&](auto mode) {
      using ModeT = decltype(mode);
      std::visit(
          [&](const auto& tf) {
            using Tf = std::decay_t<decltype(tf)>;
            // Tables are built eagerly and deterministically before any ray (§14.5).
            const auto t0 = std::chrono::steady_clock::now();
            Expected<typename ModeT::Tables> tables = ModeT::buildTables(scene, tf);
            const auto t1 = std::chrono::steady_clock::now();
            tableSeconds = std::chrono::duration<double>(t1 - t0).count();
            if (!tables) {
              tableStatus = tables.status();
              return;
            }
            if (opt.precision == Precision::kDouble)
              renderAll<ModeT, double, Tf>(setup, tf, *tables, film, tiles, tile, tilesX, tilesY);
            else
              renderAll<ModeT, float, Tf>(setup, tf, *tables, film, tiles, tile, tilesX, tilesY);
            seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
          },
          scene.tf);
    });
  });
  if (!tableStatus) return tableStatus;

  if (stats) {
    RenderStats st;
    for (const TileCounters& t : tiles) {  // integer sums: independent of order
      st.rays += t.rays;
      st.raysHit += t.raysHit;
      st.segments += t.segments;
      st.samples += t.samples;
      st.terminatedEarly += t.terminated;
      st.tfSampleCapHits += t.capHits;
      st.raysCapped += t.raysCapped;
    }
    st.tableSeconds = tableSeconds;
    st.wallSeconds = seconds;
    st.samplesPerSecond = seconds > 0.0 ? double(st.samples) / seconds : 0.0;
    st.threads = threads;
    *stats = st;
  }
  return film;
}

}  // namespace peakcast
