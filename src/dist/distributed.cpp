#include "dist/distributed.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <glm/geometric.hpp>

#include "peakcast/camera.h"

namespace peakcast::dist {

std::vector<int> slabBounds(int nz, int ranks) {
  std::vector<int> b(std::size_t(ranks) + 1);
  const double cells = double(nz - 1);
  for (int r = 0; r <= ranks; ++r) b[std::size_t(r)] = int(std::floor(double(r) * cells / double(ranks) + 0.5));
  b.back() = nz - 1;
  return b;
}

int ghostLayers(double dt, double dirLength, double hz) {
  const double reach = std::ceil(dt * std::max(1.0, dirLength) / hz);
  // A step longer than the volume needs no more than the whole grid.
  return int(std::min(2.0 * reach + 4.0, double(std::numeric_limits<int>::max() / 4)));
}

NodeSlab slabOf(const std::vector<int>& bounds, int nz, int r, int ghost) {
  const int k0 = bounds[std::size_t(r)], k1 = bounds[std::size_t(r) + 1];
  const bool last = std::size_t(r) + 2 == bounds.size();
  NodeSlab s;
  s.ownBegin = k0;
  s.ownEnd = last ? nz : k1;
  s.storedBegin = int(std::max<long long>(0, (long long)k0 - ghost));
  s.storedEnd = int(std::min<long long>(nz, (long long)k1 + 1 + ghost));
  return s;
}

SegmentOwner ownerOf(const std::vector<int>& bounds, double originZ, double spacingZ, int r) {
  SegmentOwner o;
  const std::size_t last = bounds.size() - 2;
  if (r > 0) o.zLo = originZ + double(bounds[std::size_t(r)]) * spacingZ;
  if (std::size_t(r) < last) o.zHi = originZ + double(bounds[std::size_t(r) + 1]) * spacingZ;
  return o;
}

double maxDirectionLength(const Camera& camera) {
  double best = 1.0;
  const int w = std::max(1, camera.width), h = std::max(1, camera.height);
  for (const auto [p, q] : {std::pair{0, 0}, {w - 1, 0}, {0, h - 1}, {w - 1, h - 1}, {w / 2, h / 2}}) {
    glm::dvec3 o, d;
    camera.ray(p, q, o, d);
    best = std::max(best, glm::length(d));
  }
  return best;
}

Film compositeSlabs(const Scene& scene, const std::vector<const Film*>& slabs, int y0, int y1) {
  Film out;
  const int w = scene.camera.width;
  out.resize(w, scene.camera.height);
  const glm::dvec3 bg = scene.render.background;
  const int k = int(slabs.size());
  for (int q = y0; q < y1; ++q)
    for (int p = 0; p < w; ++p) {
      glm::dvec3 o, d;
      scene.camera.ray(p, q, o, d);
      const std::size_t i = std::size_t(q) * std::size_t(w) + std::size_t(p);
      double c[3] = {0.0, 0.0, 0.0}, t = 1.0, depth = std::numeric_limits<double>::infinity();
      std::uint64_t samples = 0;
      for (int j = 0; j < k; ++j) {
        const Film& f = *slabs[std::size_t(d.z >= 0.0 ? j : k - 1 - j)];
        const double* s = &f.rgba[4 * i];
        for (int m = 0; m < 3; ++m) c[m] = c[m] + s[m] * t;  // marchRay's C + C_seg·T
        t = t * s[3];
        if (depth == std::numeric_limits<double>::infinity()) depth = f.depth[i];
        samples += f.samples[i];
      }
      double* r = &out.rgba[4 * i];
      for (int m = 0; m < 3; ++m) r[m] = c[m] + bg[m] * t;
      r[3] = 1.0 - t;
      out.depth[i] = depth;
      out.samples[i] = std::uint32_t(std::min<std::uint64_t>(samples, 0xffffffffu));
    }
  return out;
}

void rowBand(int height, int ranks, int b, int& y0, int& y1) {
  y0 = int((long long)b * height / ranks);
  y1 = int((long long)(b + 1) * height / ranks);
}

namespace {
constexpr std::size_t kPixelBytes = 5 * sizeof(double) + sizeof(std::uint32_t);
}

std::vector<std::uint8_t> packRows(const Film& film, int y0, int y1) {
  const std::size_t first = std::size_t(y0) * std::size_t(film.width), n = std::size_t(y1 - y0) * std::size_t(film.width);
  std::vector<std::uint8_t> b(n * kPixelBytes);
  std::uint8_t* p = b.data();
  for (std::size_t i = first; i < first + n; ++i) {
    std::memcpy(p, &film.rgba[4 * i], 4 * sizeof(double));
    std::memcpy(p + 4 * sizeof(double), &film.depth[i], sizeof(double));
    std::memcpy(p + 5 * sizeof(double), &film.samples[i], sizeof(std::uint32_t));
    p += kPixelBytes;
  }
  return b;
}

void unpackRows(const std::vector<std::uint8_t>& bytes, Film& film, int y0, int y1) {
  const std::size_t first = std::size_t(y0) * std::size_t(film.width), n = std::size_t(y1 - y0) * std::size_t(film.width);
  const std::uint8_t* p = bytes.data();
  for (std::size_t i = first; i < first + n && p + kPixelBytes <= bytes.data() + bytes.size(); ++i) {
    std::memcpy(&film.rgba[4 * i], p, 4 * sizeof(double));
    std::memcpy(&film.depth[i], p + 4 * sizeof(double), sizeof(double));
    std::memcpy(&film.samples[i], p + 5 * sizeof(double), sizeof(std::uint32_t));
    p += kPixelBytes;
  }
}

}  // namespace peakcast::dist
