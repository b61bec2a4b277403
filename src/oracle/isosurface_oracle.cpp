#include "oracle/isosurface_oracle.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "oracle/isosurface_mesh.h"
#include "oracle/mesh_tracer.h"

namespace peakcast::oracle {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// (S12) with the headlight L = V, two-sided (n already faces V), clamped to [0, 1].
glm::dvec3 blinnPhong(const ShadingOptions& o, const glm::dvec3& color, const glm::dvec3& n, const glm::dvec3& V) {
  const glm::dvec3 L = V;
  const glm::dvec3 H = glm::normalize(L + V);
  const double ndl = std::max(0.0, glm::dot(n, L));
  const double spec = std::pow(std::max(0.0, glm::dot(n, H)), o.shininess);
  glm::dvec3 c;
  for (int i = 0; i < 3; ++i) c[i] = std::clamp(o.ka * color[i] + o.kd * color[i] * ndl + o.ks * spec, 0.0, 1.0);
  return c;
}

struct TileCount {
  std::uint64_t rays = 0, hits = 0;
};

}  // namespace

Expected<Film> renderIsosurface(const Scene& scene, OracleStats* stats) {
  const std::string file = scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath;
  if (Status st = validateScene(scene, file); !st) return st;
  Expected<IsoTarget> target = resolveIsosurface(scene, file);
  if (!target) return target.status();
  const RenderOptions& opt = scene.render;
  const IsosurfaceOptions& iso = opt.isosurface;
  const int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));

  Film film;
  film.resize(scene.camera.width, scene.camera.height);
  film.normal.assign(film.pixelCount() * 3, 0.0);
  const int tile = opt.tileSize;
  const int tilesX = (film.width + tile - 1) / tile, tilesY = (film.height + tile - 1) / tile;
  std::vector<TileCount> counts(std::size_t(tilesX) * std::size_t(tilesY));

  Status status;
  OracleStats st;
  st.target = *target;
  st.threads = threads;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    const auto t0 = Clock::now();
    Expected<IsoMesh> mesh = extractIsosurface(*scene.volume, target->channelIndex, target->value, iso.extractor,
                                               iso.normals == IsoNormals::kVertex, file + ": render.isosurface.value");
    st.extractionSeconds = secondsSince(t0);
    if (!mesh) {
      status = mesh.status();
      return;
    }
    st.triangles = mesh->triangleCount();
    st.vertices = mesh->points.size();
    const auto t1 = Clock::now();
    Expected<std::shared_ptr<const MeshTracer>> tracer = MeshTracer::build(*mesh);
    st.bvhSeconds = secondsSince(t1);
    if (!tracer) {
      status = tracer.status();
      return;
    }
    const MeshTracer& tr = **tracer;
    const IsoMesh& m = *mesh;
    const glm::dvec3 base = target->color;
    const auto t2 = Clock::now();
    tbb::parallel_for(tbb::blocked_range<int>(0, tilesX * tilesY, 1), [&](const tbb::blocked_range<int>& r) {
      for (int t = r.begin(); t != r.end(); ++t) {
        const int x0 = (t % tilesX) * tile, y0 = (t / tilesX) * tile;
        const int x1 = std::min(x0 + tile, film.width), y1 = std::min(y0 + tile, film.height);
        TileCount& c = counts[std::size_t(t)];
        for (int q = y0; q < y1; ++q)
          for (int p = x0; p < x1; ++p) {
            glm::dvec3 o, d;
            scene.camera.ray(p, q, o, d);
            ++c.rays;
            const std::size_t idx = std::size_t(q) * std::size_t(film.width) + std::size_t(p);
            double* px = &film.rgba[4 * idx];
            const MeshHit h = tr.trace(o, d);
            if (!h.hit) {
              px[0] = opt.background.x;
              px[1] = opt.background.y;
              px[2] = opt.background.z;
              px[3] = 0.0;
              continue;
            }
            ++c.hits;
            const std::uint32_t* tri = &m.triangles[3 * std::size_t(h.triangle)];
            const glm::dvec3 face = glm::cross(m.points[tri[1]] - m.points[tri[0]], m.points[tri[2]] - m.points[tri[0]]);
            glm::dvec3 n(0.0);
            if (iso.normals == IsoNormals::kVertex) {
              const double b1 = std::clamp(h.b1, 0.0, 1.0), b2 = std::clamp(h.b2, 0.0, 1.0 - b1);
              n = (1.0 - b1 - b2) * m.normals[tri[0]] + b1 * m.normals[tri[1]] + b2 * m.normals[tri[2]];
            }
            if (!(glm::length(n) > 1e-12)) n = face;  // face normals, or vertex normals that cancel
            const double len = glm::length(n);
            n = len > 0.0 ? n / len : glm::dvec3(0.0);
            const glm::dvec3 V = -d;
            if (glm::dot(n, V) < 0.0) n = -n;  // toward the camera (two-sided, §11.1)
            const glm::dvec3 rgb = blinnPhong(opt.shading, base, n, V);
            px[0] = rgb.x;
            px[1] = rgb.y;
            px[2] = rgb.z;
            px[3] = 1.0;
            film.depth[idx] = h.t;
            for (int k = 0; k < 3; ++k) film.normal[3 * idx + std::size_t(k)] = n[k];
          }
      }
    });
    st.traceSeconds = secondsSince(t2);
  });
  if (!status) return status;
  for (const TileCount& c : counts) {
    st.rays += c.rays;
    st.raysHit += c.hits;
  }
  if (stats) *stats = st;
  return film;
}

}  // namespace peakcast::oracle
