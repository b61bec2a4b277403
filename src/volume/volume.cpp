#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <glm/common.hpp>
#include <glm/gtc/type_precision.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "peakcast/volume.h"
#include "volume/analytic.h"
#include "volume/sampler.h"

namespace peakcast {

const char* fieldKindName(FieldKind kind) {
  switch (kind) {
    case FieldKind::kGrid: return "grid";
    case FieldKind::kMarschnerLobb: return "marschner-lobb";
    case FieldKind::kRamp: return "ramp";
    case FieldKind::kSphere: return "sphere";
  }
  return "?";
}

namespace {

constexpr int kBrickShift = 3;  // bricked8: 8 nodes per brick edge
constexpr std::int64_t kBrickEdge = 1 << kBrickShift, kBrickNodes = kBrickEdge * kBrickEdge * kBrickEdge;

std::int64_t bricksAlong(int n) { return (std::int64_t(n) + kBrickEdge - 1) / kBrickEdge; }

/// Storage extent per axis: N, or N padded to whole bricks.
glm::i64vec3 storedExtent(const glm::ivec3& dims, ChannelLayout layout) {
  if (layout == ChannelLayout::kLinear) return glm::i64vec3(dims);
  return glm::i64vec3(bricksAlong(dims.x), bricksAlong(dims.y), bricksAlong(dims.z)) * kBrickEdge;
}

NodeAddressing addressingOf(const glm::ivec3& dims, ChannelLayout layout) {
  NodeAddressing a;
  if (layout == ChannelLayout::kLinear) {
    a.outer[0] = 1;
    a.outer[1] = dims.x;
    a.outer[2] = std::int64_t(dims.x) * dims.y;
    return a;
  }
  a.shift = kBrickShift;
  a.mask = kBrickEdge - 1;
  a.inner[0] = 1;
  a.inner[1] = kBrickEdge;
  a.inner[2] = kBrickEdge * kBrickEdge;
  a.outer[0] = kBrickNodes;
  a.outer[1] = kBrickNodes * bricksAlong(dims.x);
  a.outer[2] = kBrickNodes * bricksAlong(dims.x) * bricksAlong(dims.y);
  return a;
}

/// `data` (nodes in `from`) reordered into `to`; a padding node of `to` takes the value of
/// the last node of its axis.
std::vector<float> reorder(const glm::ivec3& dims, const std::vector<float>& data, ChannelLayout from,
                           ChannelLayout to) {
  const NodeAddressing src = addressingOf(dims, from), dst = addressingOf(dims, to);
  const glm::i64vec3 ext = storedExtent(dims, to);
  std::vector<float> out(std::size_t(ext.x * ext.y * ext.z));
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, ext.z), [&](const tbb::blocked_range<std::int64_t>& r) {
    for (std::int64_t z = r.begin(); z != r.end(); ++z)
      for (std::int64_t y = 0; y < ext.y; ++y) {
        const std::int64_t sy = std::min<std::int64_t>(y, dims.y - 1), sz = std::min<std::int64_t>(z, dims.z - 1);
        const std::int64_t srcYZ = src.axis(1, sy) + src.axis(2, sz), dstYZ = dst.axis(1, y) + dst.axis(2, z);
        for (std::int64_t x = 0; x < ext.x; ++x)
          out[std::size_t(dstYZ + dst.axis(0, x))] =
              data[std::size_t(srcYZ + src.axis(0, std::min<std::int64_t>(x, dims.x - 1)))];
      }
  });
  return out;
}

}  // namespace

std::uint64_t Volume::storageCount() const {
  if (!slab.whole()) return std::uint64_t(dims.x) * std::uint64_t(dims.y) * std::uint64_t(zEnd() - zBegin());
  const glm::i64vec3 e = storedExtent(dims, layout);
  return std::uint64_t(e.x) * std::uint64_t(e.y) * std::uint64_t(e.z);
}

NodeAddressing Volume::addressing() const {
  NodeAddressing a = addressingOf(dims, layout);
  if (!slab.whole()) a.bias = a.axis(2, slab.storedBegin);  // linear: z0·N_x·N_y
  return a;
}

void cropToSlab(Volume& volume, const NodeSlab& slab) {
  if (slab.whole()) return;
  setChannelLayout(volume, ChannelLayout::kLinear);
  const std::size_t plane = std::size_t(volume.dims.x) * std::size_t(volume.dims.y);
  for (Channel& c : volume.channels)
    if (c.kind == FieldKind::kGrid) {
      std::vector<float> kept(c.data.begin() + std::ptrdiff_t(plane * std::size_t(slab.storedBegin)),
                              c.data.begin() + std::ptrdiff_t(plane * std::size_t(slab.storedEnd)));
      c.data.swap(kept);
    }
  volume.slab = slab;
}

void setChannelLayout(Volume& volume, ChannelLayout layout) {
  if (volume.layout == layout || !volume.slab.whole()) return;
  for (Channel& c : volume.channels)
    if (c.kind == FieldKind::kGrid) c.data = reorder(volume.dims, c.data, volume.layout, layout);
  volume.layout = layout;
}

ChannelLayout autoChannelLayout(const Volume& volume) {
  if (!volume.slab.whole()) return ChannelLayout::kLinear;
  if (volume.allAnalytic() || volume.nodeCount() < (std::uint64_t(1) << 21)) return ChannelLayout::kLinear;
  const glm::i64vec3 e = storedExtent(volume.dims, ChannelLayout::kBricked8);
  const std::uint64_t stored = std::uint64_t(e.x) * std::uint64_t(e.y) * std::uint64_t(e.z);
  if (double(stored) > 1.05 * double(volume.nodeCount()) || stored >= (std::uint64_t(1) << 31))
    return ChannelLayout::kLinear;
  return ChannelLayout::kBricked8;
}

std::vector<float> linearValues(const Volume& volume, const Channel& channel) {
  if (volume.layout == ChannelLayout::kLinear) return channel.data;
  return reorder(volume.dims, channel.data, volume.layout, ChannelLayout::kLinear);
}

int Volume::findChannel(const std::string& name) const {
  for (std::size_t i = 0; i < channels.size(); ++i)
    if (channels[i].name == name) return int(i);
  return -1;
}

bool Volume::allAnalytic() const {
  return std::all_of(channels.begin(), channels.end(),
                     [](const Channel& c) { return c.kind != FieldKind::kGrid; });
}

Status validateGeometry(const glm::ivec3& dims, const glm::dvec3& spacing,
                        const glm::dvec3& origin, const std::string& where) {
  std::uint64_t product = 1;
  for (int m = 0; m < 3; ++m) {
    if (dims[m] < 2) {
      std::ostringstream s;
      s << where << ": dims[" << m << "] = " << dims[m]
        << ": every dimension needs at least 2 nodes (docs/algorithms.md §1.2)";
      return Status::badInput(s.str());
    }
    // 2^40 nodes = 4 TiB of float32: far beyond any machine, and safe from 64-bit overflow.
    if (product > (std::uint64_t(1) << 40) / std::uint64_t(dims[m])) {
      return Status::badInput(where + ": dims: the node count overflows (more than 2^40 nodes)");
    }
    product *= std::uint64_t(dims[m]);
    if (!(std::isfinite(spacing[m]) && spacing[m] > 0.0)) {
      std::ostringstream s;
      s << where << ": spacing[" << m << "] = " << spacing[m] << ": must be finite and > 0";
      return Status::badInput(s.str());
    }
    if (!std::isfinite(origin[m])) {
      std::ostringstream s;
      s << where << ": origin[" << m << "] is not finite";
      return Status::badInput(s.str());
    }
  }
  return Status::ok();
}

void finiteRange(const std::vector<float>& data, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (float v : data)
    if (std::isfinite(v)) {
      lo = std::min(lo, double(v));
      hi = std::max(hi, double(v));
    }
}

void sanitizeChannel(Channel& channel) {
  if (channel.kind != FieldKind::kGrid) return;
  double lo = 0.0, hi = 0.0;
  finiteRange(channel.data, lo, hi);
  sanitizeChannel(channel, lo, hi);
}

void sanitizeChannel(Channel& channel, double lo, double hi) {
  if (channel.kind != FieldKind::kGrid) return;
  SanitizeReport report;
  for (float v : channel.data) {
    if (std::isfinite(v)) {
      continue;
    } else if (std::isnan(v)) {
      ++report.nan;
    } else if (v < 0) {
      ++report.negInf;
    } else {
      ++report.posInf;
    }
  }
  if (!(lo <= hi)) lo = hi = 0.0;  // no finite value: the channel becomes constant 0 (§1.2)
  if (report.total() > 0) {
    const float flo = float(lo), fhi = float(hi);
    for (float& v : channel.data) {
      if (std::isnan(v)) v = flo;
      else if (v == -std::numeric_limits<float>::infinity()) v = flo;
      else if (v == std::numeric_limits<float>::infinity()) v = fhi;
    }
  }
  channel.lo = lo;
  channel.hi = hi;
  channel.sanitized = report;
}

Channel makeAnalyticChannel(const std::string& name, FieldKind kind, const AnalyticParams& params) {
  Channel c;
  c.name = name;
  c.kind = kind;
  c.analytic = params;
  c.lo = 0.0;  // every analytic field is normalised to [0, 1] (C6)
  c.hi = 1.0;
  return c;
}

AnalyticField::AnalyticField(const Volume& volume, const Channel& channel) {
  kind = channel.kind;
  lo = volume.boxLo();
  const glm::dvec3 hi = volume.boxHi();
  extent = hi - lo;
  const AnalyticParams& p = channel.analytic;
  permute = p.permuteYZX;
  fM = p.mlFrequency;
  alpha = p.mlAlpha;
  rampGradient = p.rampGradient;
  centre = p.sphereCentre;
  double vmin = std::numeric_limits<double>::infinity(), vmax = -vmin, rmax = 0.0;
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 corner((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
    const double v = rampGradient.x * corner.x + rampGradient.y * corner.y + rampGradient.z * corner.z;
    vmin = std::min(vmin, v);
    vmax = std::max(vmax, v);
    const glm::dvec3 d = corner - centre;
    rmax = std::max(rmax, std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z));
  }
  rampMin = vmin;
  rampRange = vmax > vmin ? vmax - vmin : 0.0;
  this->rmax = rmax;
}

Channel sampleToGrid(const Volume& volume, const Channel& analytic) {
  Channel out;
  out.name = analytic.name;
  out.kind = FieldKind::kGrid;
  const AnalyticField f(volume, analytic);
  out.data.resize(volume.nodeCount());
  std::size_t i = 0;
  for (int z = 0; z < volume.dims.z; ++z)
    for (int y = 0; y < volume.dims.y; ++y)
      for (int x = 0; x < volume.dims.x; ++x) {
        const glm::dvec3 w = volume.origin + glm::dvec3(x, y, z) * volume.spacing;
        out.data[i++] = float(f.eval(Vec3<double>::from(w)));
      }
  sanitizeChannel(out);
  return out;
}

double evalChannel(const Volume& volume, const Channel& channel, const glm::dvec3& world, VolumeBox box) {
  // Clamp-to-edge (§1.2): a point of the half-texel shell takes the value at its projection
  // onto the node hull, for grids (index clamped to [0, N − 1]) and analytic fields alike.
  const glm::dvec3 inBox = glm::clamp(world, volume.boxLo(box), volume.boxHi(box));
  const glm::dvec3 p = glm::clamp(inBox, volume.boxLo(), volume.boxHi());
  if (channel.kind == FieldKind::kGrid) {
    const GridView g(volume);
    return TrilinearCell<double>(g, Vec3<double>::from(p)).eval(g, channel.data.data());
  }
  return AnalyticField(volume, channel).eval(Vec3<double>::from(p));
}

}  // namespace peakcast
