// peakcast — reconstruction of the TF-space point f(x) ∈ [0,1]^M at a world point
// (docs/algorithms.md §1.2), templated over the lane type.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>
#include <vector>

#include "core/vec.h"
#include "peakcast/transfer_function.h"
#include "peakcast/volume.h"
#include "volume/analytic.h"
#include "volume/sampler_packet.h"

namespace peakcast {

/// A view of one channel ready for evaluation.
struct ChannelView {
  const float* data = nullptr;  // grid, or nullptr for analytic
  AnalyticField analytic;
};

/// Grid geometry in lane-independent form. boxLo/boxHi are the box of `render.volume_box`
/// (§1.2: the node hull, or the OpenGL half-texel box); nodeLo/nodeHi always the node hull.
struct GridView {
  glm::dvec3 origin{0.0}, invSpacing{1.0}, spacing{1.0}, boxLo{0.0}, boxHi{0.0};
  glm::dvec3 nodeLo{0.0}, nodeHi{0.0};
  glm::ivec3 dims{2};
  NodeAddressing address;  ///< the channels' layout (Volume::addressing())
  bool clampToNodes = false;  ///< kOpenGlHalfTexel: analytic fields read at the clamped point

  explicit GridView(const Volume& v, VolumeBox box = VolumeBox::kNode)
      : origin(v.origin), invSpacing(1.0 / v.spacing), spacing(v.spacing), boxLo(v.boxLo(box)),
        boxHi(v.boxHi(box)), nodeLo(v.boxLo()), nodeHi(v.boxHi()), dims(v.dims), address(v.addressing()),
        clampToNodes(box != VolumeBox::kNode) {}
  GridView() = default;

  /// Where an analytic field is evaluated (§1.2): p itself for the node box; under the
  /// half-texel option p clamped onto the node hull, the analytic form of clamp-to-edge (the
  /// field keeps its definition and range over the hull; grids get the same from
  /// TrilinearCell's index clamp).
  template <class L>
  Vec3<L> analyticPoint(const Vec3<L>& p) const {
    if (!clampToNodes) return p;
    Vec3<L> q = p;
    for (int m = 0; m < 3; ++m) q[m] = std::clamp(p[m], L(nodeLo[m]), L(nodeHi[m]));
    return q;
  }
};

/// The packet kernel's view of a grid (volume/sampler_packet.h), no axes yet: each double
/// rounded to float as TrilinearCell<float> rounds it (L(origin), L(1/h), L(N − 1)). False
/// when a node offset would not fit 32 bits (the packet lane then runs as float).
inline bool packetGridOf(const GridView& g, PacketGrid& out) {
  // The largest offset, the last node's, bounds every other one (each axis term grows with i).
  const std::int64_t last = g.address(g.dims.x - 1, g.dims.y - 1, g.dims.z - 1);
  if (last >= (std::int64_t(1) << 31) - 1 || g.address.bias >= (std::int64_t(1) << 31)) return false;
  for (int m = 0; m < 3; ++m) {
    out.origin[m] = float(g.origin[m]);
    out.invSpacing[m] = float(g.invSpacing[m]);
    out.maxIndex[m] = float(g.dims[m] - 1);
    out.lastCell[m] = g.dims[m] - 2;
    out.outer[m] = std::int32_t(g.address.outer[m]);
    out.inner[m] = std::int32_t(g.address.inner[m]);
    out.innerShift[m] = 0;
    while ((std::int64_t(1) << out.innerShift[m]) < g.address.inner[m]) ++out.innerShift[m];
    if (g.address.inner[m] != 0 && (std::int64_t(1) << out.innerShift[m]) != g.address.inner[m]) return false;
  }
  out.shift = g.address.shift;
  out.mask = std::int32_t(g.address.mask);
  out.bias = std::int32_t(g.address.bias);
  out.nAxes = 0;
  return true;
}

/// Trilinear weights of a world point (§1.2: i0 = min(⌊x⌋, N−2), w = x − i0; the index x is
/// first clamped to [0, N − 1], so rounding at the faces never extrapolates — and, under
/// `render.volume_box` `opengl-half-texel`, this clamp is the clamp-to-edge of the shell).
/// The corners are base + {0, dx} + {0, dy} + {0, dz} in the channels' layout (1, N_x and
/// N_x·N_y when linear; bricked8 crosses a brick when i0 is the last node of one).
template <class L>
struct TrilinearCell {
  std::int64_t base, dx, dy, dz;
  L wx, wy, wz;

  TrilinearCell(const GridView& g, const Vec3<L>& p) {
    using std::floor;
    auto axis = [](L pos, double o, double inv, int n, L& w) -> std::int64_t {
      L x = (pos - L(o)) * L(inv);
      x = std::clamp(x, L(0), L(n - 1));
      std::int64_t i0 = std::min<std::int64_t>(std::int64_t(floor(x)), n - 2);
      w = x - L(i0);
      return i0;
    };
    const std::int64_t ix = axis(p.x, g.origin.x, g.invSpacing.x, g.dims.x, wx);
    const std::int64_t iy = axis(p.y, g.origin.y, g.invSpacing.y, g.dims.y, wy);
    const std::int64_t iz = axis(p.z, g.origin.z, g.invSpacing.z, g.dims.z, wz);
    const NodeAddressing& a = g.address;
    const std::int64_t ox = a.axis(0, ix), oy = a.axis(1, iy), oz = a.axis(2, iz);
    base = ox + oy + oz - a.bias;
    dx = a.axis(0, ix + 1) - ox;
    dy = a.axis(1, iy + 1) - oy;
    dz = a.axis(2, iz + 1) - oz;
  }

  L eval(const GridView&, const float* d) const {
    const float* c = d + base;
    const std::int64_t sx = dx, sy = dy, sz = dz;
    const L c00 = L(c[0]) + wx * (L(c[sx]) - L(c[0]));
    const L c10 = L(c[sy]) + wx * (L(c[sy + sx]) - L(c[sy]));
    const L c01 = L(c[sz]) + wx * (L(c[sz + sx]) - L(c[sz]));
    const L c11 = L(c[sy + sz]) + wx * (L(c[sy + sz + sx]) - L(c[sy + sz]));
    const L c0 = c00 + wy * (c10 - c00);
    const L c1 = c01 + wy * (c11 - c01);
    return c0 + wz * (c1 - c0);
  }
};

/// Single-channel evaluator for gradients (§11.2), in normalised value units.
class ChannelSampler {
 public:
  ChannelSampler() = default;
  /// `packet`: gradient<float> gathers its six points in one SIMD call (the packet lane's
  /// shading; bit-identical to the scalar differences).
  ChannelSampler(const Volume& volume, int channelIndex, double lo, double hi, VolumeBox box = VolumeBox::kNode,
                 bool packet = false)
      : grid_(volume, box) {
    const Channel& ch = volume.channels[channelIndex];
    data_ = ch.kind == FieldKind::kGrid ? ch.data.data() : nullptr;
    if (!data_) analytic_ = AnalyticField(volume, ch);
    invRange_ = hi > lo ? 1.0 / (hi - lo) : 0.0;
    if (packet && data_ && packetGridOf(grid_, packet_)) {
      packet_.nAxes = 1;
      packet_.axes[0].data = data_;
      packet_.axes[0].raw = true;
      packetGradient_ = true;
    }
  }

  template <class L>
  L value(const Vec3<L>& p) const {
    if (data_) return TrilinearCell<L>(grid_, p).eval(grid_, data_);
    return analytic_.template eval<L>(grid_.analyticPoint(p));
  }

  /// Central differences with step h_m (one voxel) per world axis, both points clamped into
  /// the box, divided by the span actually covered (one-sided at faces) [S, §11.2]. Scaled to
  /// normalised value per world unit. Under `opengl-half-texel` the box is the larger one and
  /// each point is read clamp-to-edge, as a GL shader differencing a CLAMP_TO_EDGE texture.
  template <class L>
  Vec3<L> gradient(const Vec3<L>& p) const {
    if constexpr (std::is_same_v<L, float>) {
      if (packetGradient_) return gradientPacket(p);
    }
    Vec3<L> g(L(0));
    for (int m = 0; m < 3; ++m) {
      const L h = L(grid_.spacing[m]);
      Vec3<L> a = p, b = p;
      a[m] = std::min(p[m] + h, L(grid_.boxHi[m]));
      b[m] = std::max(p[m] - h, L(grid_.boxLo[m]));
      const L span = a[m] - b[m];
      g[m] = span > L(0) ? (value(a) - value(b)) / span * L(invRange_) : L(0);
    }
    return g;
  }

  /// g = ‖∇f̂‖ of §11.3: the same differences as gradient(), each component multiplied by
  /// h_m, so in normalised value per voxel.
  template <class L>
  L gradientMagnitudePerVoxel(const Vec3<L>& p) const {
    Vec3<L> a[3], b[3];
    L va[3], vb[3];
    differencePoints(p, a, b);
    for (int m = 0; m < 3; ++m) {
      va[m] = value(a[m]);
      vb[m] = value(b[m]);
    }
    return magnitudeFromValues(p, a, b, va, vb);
  }

  /// gradientMagnitudePerVoxel's six points: a_m = p + h_m e_m, b_m = p − h_m e_m, each
  /// clamped into the box.
  template <class L>
  void differencePoints(const Vec3<L>& p, Vec3<L> a[3], Vec3<L> b[3]) const {
    for (int m = 0; m < 3; ++m) {
      const L h = L(grid_.spacing[m]);
      a[m] = p;
      b[m] = p;
      a[m][m] = std::min(p[m] + h, L(grid_.boxHi[m]));
      b[m][m] = std::max(p[m] - h, L(grid_.boxLo[m]));
    }
  }
  /// gradientMagnitudePerVoxel from the values at its six points (the packet lane gathers
  /// them in SIMD, TfSpaceSampler::evalPacket).
  template <class L>
  L magnitudeFromValues(const Vec3<L>& p, const Vec3<L> a[3], const Vec3<L> b[3], const L va[3], const L vb[3]) const {
    using std::sqrt;
    (void)p;
    L g2 = L(0);
    for (int m = 0; m < 3; ++m) {
      const L h = L(grid_.spacing[m]);
      const L span = a[m][m] - b[m][m];
      const L d = span > L(0) ? (va[m] - vb[m]) * (h / span) * L(invRange_) : L(0);
      g2 += d * d;
    }
    return sqrt(g2);
  }

  const GridView& grid() const { return grid_; }
  const float* gridData() const { return data_; }

 private:
  /// gradient<float> with the six values from one SIMD call: the same points, the same
  /// finish ((v_a − v_b)/span · 1/range), so the same bits.
  Vec3<float> gradientPacket(const Vec3<float>& p) const {
    Vec3<float> a[3], b[3];
    differencePoints(p, a, b);
    float xyz[18], v[6];
    for (int m = 0; m < 3; ++m)
      for (int c = 0; c < 3; ++c) {
        xyz[m * 3 + c] = a[m][c];
        xyz[(3 + m) * 3 + c] = b[m][c];
      }
    evalGridPoints(packet_, xyz, 6, 1, v);
    Vec3<float> g(0.0f);
    for (int m = 0; m < 3; ++m) {
      const float span = a[m][m] - b[m][m];
      g[m] = span > 0.0f ? (v[m] - v[3 + m]) / span * float(invRange_) : 0.0f;
    }
    return g;
  }

 private:
  GridView grid_;
  const float* data_ = nullptr;
  AnalyticField analytic_;
  double invRange_ = 0.0;
  PacketGrid packet_;
  bool packetGradient_ = false;
};

/// Maps world points to normalised TF-space points: only the channels the axes name are
/// touched, and the trilinear cell is located once for all grid channels. Derived axes
/// (§11.3) are kept in a separate list, so a TF space without them pays one empty check.
class TfSpaceSampler {
 public:
  /// `box`: render.volume_box (§1.2); the default is the node hull.
  TfSpaceSampler(const Volume& volume, const TfSpace& space, VolumeBox box = VolumeBox::kNode)
      : grid_(volume, box) {
    const TfAxis* previousDerived = nullptr;
    for (int m = 0; m < space.dims(); ++m) {
      const TfAxis& axis = space.axes[m];
      const double invRange = axis.hi > axis.lo ? 1.0 / (axis.hi - axis.lo) : 0.0;
      if (axis.derived()) {
        DerivedView d;
        d.out = m;
        d.lo = axis.lo;
        d.invRange = invRange;
        d.inverse = axis.kind == TfAxisKind::kInverseGradientMagnitude;
        d.gradient = ChannelSampler(volume, axis.channelIndex, axis.baseLo, axis.baseHi, box);
        // ĝ and 1 − ĝ of the same base channel share one gradient evaluation.
        d.reusePrevious = previousDerived && previousDerived->channelIndex == axis.channelIndex &&
                          previousDerived->baseLo == axis.baseLo && previousDerived->baseHi == axis.baseHi;
        derived_.push_back(d);
        previousDerived = &axis;
        continue;
      }
      const Channel& ch = volume.channels[axis.channelIndex];
      AxisView a;
      a.out = m;
      a.channel.data = ch.kind == FieldKind::kGrid ? ch.data.data() : nullptr;
      if (ch.kind != FieldKind::kGrid) a.channel.analytic = AnalyticField(volume, ch);
      a.lo = axis.lo;
      a.invRange = invRange;
      anyGrid_ = anyGrid_ || a.channel.data != nullptr;
      axes_.push_back(a);
    }
    dims_ = space.dims();
    initPacket();
  }

  int dims() const { return dims_; }
  const GridView& grid() const { return grid_; }
  /// Whether evalPacket() runs the SIMD kernel: some axis reads a grid channel, and every
  /// node offset fits 32 bits.
  bool packetCapable() const { return packetCapable_; }

  /// The packet lane (volume/sampler_packet.h): u_j = f(origin + dir·t_j) for j < n ≤
  /// kPacketWidth, each bit-identical to eval<float>(origin + dir·t_j): grid axes in the SIMD
  /// kernel, analytic and derived axes (rare in a packet scene) lane by lane in scalar float.
  void evalPacket(const Vec3<float>& origin, const Vec3<float>& dir, const float* t, int n,
                  float (*u)[kMaxTfDims]) const {
    const float o[3] = {origin.x, origin.y, origin.z}, d[3] = {dir.x, dir.y, dir.z};
    evalGridPacket(packet_, o, d, t, n, &u[0][0]);
    if (!packetScalarAxes_) return;
    Vec3<float> p[kPacketWidth];
    for (int j = 0; j < n; ++j) {
      p[j] = origin + dir * t[j];
      for (const AxisView& a : axes_)
        if (!a.channel.data)
          u[j][a.out] = normalise(a.lo, a.invRange, a.channel.analytic.template eval<float>(grid_.analyticPoint(p[j])));
    }
    if (!derived_.empty()) evalDerivedPacket(p, n, u);
  }
  bool hasDerivedAxes() const { return !derived_.empty(); }

  /// u = clamp((q − lo)/(hi − lo), 0, 1) per axis, after interpolation (§1.2); hi = lo → 0.
  /// q is the channel value, or g of §11.3 for a derived axis (u = 1 − ĝ for an inverse one).
  template <class L>
  void eval(const Vec3<L>& p, L* u) const {
    if (anyGrid_) {
      const TrilinearCell<L> cell(grid_, p);
      for (const AxisView& a : axes_) u[a.out] = normalise(a.lo, a.invRange, valueAt(a, cell, p));
    } else {
      const Vec3<L> q = grid_.analyticPoint(p);
      for (const AxisView& a : axes_)
        u[a.out] = normalise(a.lo, a.invRange, a.channel.analytic.template eval<L>(q));
    }
    if (!derived_.empty()) evalDerived(p, u);
  }

 private:
  struct AxisView {
    ChannelView channel;
    int out = 0;  // index of the axis in u
    double lo = 0.0, invRange = 0.0;
  };
  struct DerivedView {
    ChannelSampler gradient;  // the base channel, normalised by its base range
    int out = 0;
    double lo = 0.0, invRange = 0.0;
    bool inverse = false;
    bool reusePrevious = false;  // same base channel and range as the previous derived axis
    PacketGrid packet;           // the base channel, raw, for the packet lane (grid bases only)
    bool packetGrid = false;
  };

  template <class L>
  void evalDerived(const Vec3<L>& p, L* u) const {
    L g = L(0);
    for (const DerivedView& d : derived_) {
      if (!d.reusePrevious) g = d.gradient.gradientMagnitudePerVoxel(p);
      const L gHat = normalise(d.lo, d.invRange, g);
      u[d.out] = d.inverse ? L(1) - gHat : gHat;
    }
  }

  /// evalDerived for the packet lane: the six difference points of every lane go through
  /// the SIMD kernel together (6n points), then each lane finishes as evalDerived<float>.
  void evalDerivedPacket(const Vec3<float>* p, int n, float (*u)[kMaxTfDims]) const {
    float g[kPacketWidth] = {};
    for (const DerivedView& d : derived_) {
      if (!d.reusePrevious) {
        if (d.packetGrid) {
          Vec3<float> a[kPacketWidth][3], b[kPacketWidth][3];
          float xyz[kPacketWidth * 6 * 3], v[kPacketWidth * 6];
          for (int j = 0; j < n; ++j) {
            d.gradient.differencePoints(p[j], a[j], b[j]);
            for (int m = 0; m < 3; ++m)
              for (int c = 0; c < 3; ++c) {
                xyz[(j * 6 + m) * 3 + c] = a[j][m][c];
                xyz[(j * 6 + 3 + m) * 3 + c] = b[j][m][c];
              }
          }
          evalGridPoints(d.packet, xyz, 6 * n, 1, v);
          for (int j = 0; j < n; ++j) g[j] = d.gradient.magnitudeFromValues(p[j], a[j], b[j], &v[j * 6], &v[j * 6 + 3]);
        } else {
          for (int j = 0; j < n; ++j) g[j] = d.gradient.gradientMagnitudePerVoxel(p[j]);
        }
      }
      for (int j = 0; j < n; ++j) {
        const float gHat = normalise(d.lo, d.invRange, g[j]);
        u[j][d.out] = d.inverse ? 1.0f - gHat : gHat;
      }
    }
  }

  template <class L>
  L valueAt(const AxisView& a, const TrilinearCell<L>& cell, const Vec3<L>& p) const {
    return a.channel.data ? cell.eval(grid_, a.channel.data)
                          : a.channel.analytic.template eval<L>(grid_.analyticPoint(p));
  }
  template <class L>
  static L normalise(double lo, double invRange, L f) {
    if (invRange == 0.0) return L(0);
    return std::clamp((f - L(lo)) * L(invRange), L(0), L(1));
  }

  /// The packet kernel's view of the grid axes: the same float roundings as TrilinearCell
  /// and normalise() (L(origin), L(1/h), L(N − 1), L(lo), L(1/(hi − lo))).
  void initPacket() {
    packetCapable_ = anyGrid_ && packetGridOf(grid_, packet_);
    if (!packetCapable_) return;
    for (DerivedView& d : derived_) {
      if (!d.gradient.gridData() || !packetGridOf(d.gradient.grid(), d.packet)) continue;
      d.packet.nAxes = 1;
      d.packet.axes[0].data = d.gradient.gridData();
      d.packet.axes[0].raw = true;
      d.packetGrid = true;
    }
    for (const AxisView& a : axes_) {
      if (!a.channel.data) {
        packetScalarAxes_ = true;
        continue;
      }
      PacketAxis& p = packet_.axes[packet_.nAxes++];
      p.data = a.channel.data;
      p.out = a.out;
      p.lo = float(a.lo);
      p.invRange = float(a.invRange);
      p.zeroRange = a.invRange == 0.0;
    }
    packetScalarAxes_ = packetScalarAxes_ || !derived_.empty();
  }

  GridView grid_;
  std::vector<AxisView> axes_;
  std::vector<DerivedView> derived_;
  bool anyGrid_ = false;
  int dims_ = 0;
  PacketGrid packet_;
  bool packetCapable_ = false;
  bool packetScalarAxes_ = false;  ///< analytic or derived axes, evaluated lane by lane
};

}  // namespace peakcast
