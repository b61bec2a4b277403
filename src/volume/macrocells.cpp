#include "volume/macrocells.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <map>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace peakcast {

namespace {

/// Min/max of one grid channel per macrocell, over the nodes [c·B − a, (c+1)·B + a] of each
/// axis (clamped to the grid): three separable window passes, x then y then z.
struct ChannelRanges {
  std::vector<float> mn, mx;
};

ChannelRanges channelRanges(const float* data, const NodeAddressing& at, const glm::ivec3& n, int z0, int z1,
                            const glm::ivec3& c, int B, int apron) {
  auto window = [&](int cell, int axisN, int& first, int& last) {
    first = std::max(0, cell * B - apron);
    last = std::min(axisN - 1, (cell + 1) * B + apron);
  };
  const std::int64_t ny = n.y, nz = n.z;
  // Pass x: per node row (y, z) and macrocell column cx.
  // Only the stored nodes z ∈ [z0, z1) are read (a slab, #22; the whole grid otherwise).
  std::vector<float> xmn(std::size_t(ny * nz * c.x)), xmx(xmn.size());
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(z0, z1), [&](const tbb::blocked_range<std::int64_t>& r) {
    for (std::int64_t z = r.begin(); z != r.end(); ++z)
      for (std::int64_t y = 0; y < ny; ++y) {
        const float* row = data + (at.axis(1, y) + at.axis(2, z) - at.bias);  // the channel's layout (a slab: biased)
        for (int cx = 0; cx < c.x; ++cx) {
          int a, b;
          window(cx, n.x, a, b);
          float lo = row[at.axis(0, a)], hi = lo;
          for (int i = a + 1; i <= b; ++i) {
            const float v = row[at.axis(0, i)];
            lo = std::min(lo, v);
            hi = std::max(hi, v);
          }
          const std::size_t o = std::size_t((z * ny + y) * c.x + cx);
          xmn[o] = lo;
          xmx[o] = hi;
        }
      }
  });
  // Pass y: per node slab z, macrocell (cx, cy).
  std::vector<float> ymn(std::size_t(nz * c.y * c.x)), ymx(ymn.size());
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(z0, z1), [&](const tbb::blocked_range<std::int64_t>& r) {
    for (std::int64_t z = r.begin(); z != r.end(); ++z)
      for (int cy = 0; cy < c.y; ++cy) {
        int a, b;
        window(cy, n.y, a, b);
        for (int cx = 0; cx < c.x; ++cx) {
          float lo = FLT_MAX, hi = -FLT_MAX;
          for (int j = a; j <= b; ++j) {
            const std::size_t o = std::size_t((z * ny + j) * c.x + cx);
            lo = std::min(lo, xmn[o]);
            hi = std::max(hi, xmx[o]);
          }
          const std::size_t o = std::size_t((z * c.y + cy) * c.x + cx);
          ymn[o] = lo;
          ymx[o] = hi;
        }
      }
  });
  // Pass z: per macrocell.
  ChannelRanges out;
  out.mn.resize(std::size_t(c.x) * c.y * c.z);
  out.mx.resize(out.mn.size());
  tbb::parallel_for(tbb::blocked_range<int>(0, c.z), [&](const tbb::blocked_range<int>& r) {
    for (int cz = r.begin(); cz != r.end(); ++cz) {
      int a, b;
      window(cz, n.z, a, b);
      // A macrocell reaching past the stored slab is unknown: the whole real line, never empty.
      const bool unknown = a < z0 || b >= z1;
      for (int cy = 0; cy < c.y; ++cy)
        for (int cx = 0; cx < c.x; ++cx) {
          float lo = FLT_MAX, hi = -FLT_MAX;
          if (unknown) {
            const std::size_t o = std::size_t((std::int64_t(cz) * c.y + cy) * c.x + cx);
            out.mn[o] = -FLT_MAX;
            out.mx[o] = FLT_MAX;
            continue;
          }
          for (int k = a; k <= b; ++k) {
            const std::size_t o = std::size_t((std::int64_t(k) * c.y + cy) * c.x + cx);
            lo = std::min(lo, ymn[o]);
            hi = std::max(hi, ymx[o]);
          }
          const std::size_t o = std::size_t((std::int64_t(cz) * c.y + cy) * c.x + cx);
          out.mn[o] = lo;
          out.mx[o] = hi;
        }
    }
  });
  return out;
}

/// Margin in u units covering the float lane's rounding of a trilinear value of magnitude up
/// to `mag` and its normalisation: 8 float ulps of the magnitude, plus 1e-6 absolute.
double floatMargin(double mag, double invRange) { return 1e-6 + 8.0 * double(FLT_EPSILON) * mag * invRange; }

double clamp01(double x) { return std::clamp(x, 0.0, 1.0); }

}  // namespace

MacrocellGrid::MacrocellGrid(const Volume& volume, const TfSpace& space, int size)
    : size_(std::max(1, size)), dims_(space.dims()) {
  const glm::ivec3 n = volume.dims;
  for (int a = 0; a < 3; ++a) count_[a] = std::max(1, (n[a] - 1 + size_ - 1) / size_);
  const std::size_t cells = std::size_t(cellCount());
  lo_.assign(cells * dims_, 0.0);
  hi_.assign(cells * dims_, 1.0);

  // One pass per (channel, apron) pair, shared by the axes that read it.
  std::map<std::pair<int, int>, ChannelRanges> cache;
  auto rangesOf = [&](int channel, int apron) -> const ChannelRanges& {
    auto key = std::make_pair(channel, apron);
    auto it = cache.find(key);
    if (it == cache.end())
      it = cache.emplace(key, channelRanges(volume.channels[channel].data.data(), volume.addressing(), n, volume.zBegin(), volume.zEnd(), count_, size_, apron)).first;
    return it->second;
  };

  for (int m = 0; m < dims_; ++m) {
    const TfAxis& axis = space.axes[m];
    const Channel& ch = volume.channels[axis.channelIndex];
    if (ch.kind != FieldKind::kGrid) continue;  // analytic: [0, 1]
    informative_ = true;
    if (!axis.derived()) {
      // u = clamp((f − lo)/(hi − lo), 0, 1), hi = lo → 0 (§1.2): monotone in f.
      const ChannelRanges& r = rangesOf(axis.channelIndex, 2);
      const double inv = axis.hi > axis.lo ? 1.0 / (axis.hi - axis.lo) : 0.0;
      for (std::size_t c = 0; c < cells; ++c) {
        double& ulo = lo_[c * dims_ + m];
        double& uhi = hi_[c * dims_ + m];
        if (inv == 0.0) {
          ulo = uhi = 0.0;
          continue;
        }
        const double fmn = r.mn[c], fmx = r.mx[c];
        const double mag = std::max({std::fabs(fmn), std::fabs(fmx), std::fabs(axis.lo)});
        const double d = floatMargin(mag, inv);
        ulo = clamp01((fmn - axis.lo) * inv - d);
        uhi = clamp01((fmx - axis.lo) * inv + d);
      }
    } else {
      // g = ‖∇f̂‖ per voxel (§11.3): each central difference of f̂ spans at most the node
      // range and is scaled by h/span ≤ 1, so 0 ≤ g ≤ √3·(max − min)/(baseHi − baseLo).
      const ChannelRanges& r = rangesOf(axis.channelIndex, 3);
      const double invBase = axis.baseHi > axis.baseLo ? 1.0 / (axis.baseHi - axis.baseLo) : 0.0;
      const double inv = axis.hi > axis.lo ? 1.0 / (axis.hi - axis.lo) : 0.0;
      const bool inverse = axis.kind == TfAxisKind::kInverseGradientMagnitude;
      for (std::size_t c = 0; c < cells; ++c) {
        double glo = 0.0, ghi = 0.0;
        if (inv != 0.0) {
          const double gmax = std::sqrt(3.0) * (double(r.mx[c]) - double(r.mn[c])) * invBase;
          const double d = floatMargin(std::max(gmax, std::fabs(axis.lo)), inv);
          glo = clamp01((0.0 - axis.lo) * inv - d);
          ghi = clamp01((gmax * (1.0 + 1e-5) - axis.lo) * inv + d);
        }
        lo_[c * dims_ + m] = inverse ? 1.0 - ghi : glo;
        hi_[c * dims_ + m] = inverse ? 1.0 - glo : ghi;
      }
    }
  }
}

}  // namespace peakcast
