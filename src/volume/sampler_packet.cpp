// peakcast — the packet lane's breakpoint evaluator (volume/sampler_packet.h). Compiled once
// per ISA by Highway's foreach_target; HWY_DYNAMIC_DISPATCH picks the best one the CPU has,
// or the one setSimdTarget() named.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "volume/sampler_packet.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>

#include "volume/sampler_packet.h"

HWY_BEFORE_NAMESPACE();
namespace peakcast {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// std::clamp(x, lo, hi) exactly (x < lo ? lo : hi < x ? hi : x): NaN and −0 come out as
/// the scalar lane's do, which Min/Max would not guarantee.
template <class V>
HWY_INLINE V clampLikeStd(V x, V lo, V hi) {
  return hn::IfThenElse(x < lo, lo, hn::IfThenElse(hi < x, hi, x));
}

/// One vector of points (px, py, pz), `active` ≤ Lanes of them real: TrilinearCell<float>
/// (sampler.h) — x = clamp((p − o)·(1/h), 0, N − 1), i0 = min(⌊x⌋, N − 2), w = x − i0 — and
/// each axis' trilinear value, normalised unless the axis is raw; lane j goes to
/// out[(j0 + j)·stride + axis.out].
template <class DF, class VF = hn::Vec<DF>>
HWY_INLINE void evalChunk(DF df, const PacketGrid& g, const VF p[3], int active, int j0, int stride,
                          float* HWY_RESTRICT out, float* HWY_RESTRICT buf) {
  const hn::RebindToSigned<DF> di;
  using VI = hn::Vec<decltype(di)>;
  VF w[3];
  VI base = hn::Set(di, -g.bias), step[3];
  // off_m(i) = (i >> shift)·outer + (i & mask)·inner (NodeAddressing; inner = 2^innerShift
  // or 0). The corners of a cell are base + {0, step_x} + {0, step_y} + {0, step_z}, with
  // step = off_m(i0 + 1) − off_m(i0): inner inside a brick, outer − mask·inner when i0 is the
  // last node of one (linear: mask 0, so always outer).
  const VI mask = hn::Set(di, g.mask);
  for (int m = 0; m < 3; ++m) {
    const VF x = clampLikeStd(hn::Mul(hn::Sub(p[m], hn::Set(df, g.origin[m])), hn::Set(df, g.invSpacing[m])),
                              hn::Zero(df), hn::Set(df, g.maxIndex[m]));
    const VI i0 = hn::Min(hn::ConvertTo(di, hn::Floor(x)), hn::Set(di, g.lastCell[m]));
    w[m] = hn::Sub(x, hn::ConvertTo(df, i0));
    const VI within = hn::And(i0, mask);
    base = hn::Add(base, hn::Add(hn::Mul(hn::ShiftRightSame(i0, g.shift), hn::Set(di, g.outer[m])),
                                 hn::ShiftLeftSame(within, g.innerShift[m])));
    step[m] = hn::IfThenElse(hn::Eq(within, mask), hn::Set(di, g.outer[m] - g.mask * g.inner[m]),
                             hn::Set(di, g.inner[m]));
  }
  const VI i000 = base, i100 = hn::Add(base, step[0]);
  const VI i010 = hn::Add(base, step[1]), i110 = hn::Add(i010, step[0]);
  const VI i001 = hn::Add(base, step[2]), i101 = hn::Add(i001, step[0]);
  const VI i011 = hn::Add(i010, step[2]), i111 = hn::Add(i011, step[0]);
  for (int a = 0; a < g.nAxes; ++a) {
    const PacketAxis& ax = g.axes[a];
    VF u;
    if (ax.zeroRange) {
      u = hn::Zero(df);
    } else {
      auto at = [&](VI idx) { return hn::GatherIndex(df, ax.data, idx); };
      auto lerp = [](VF a0, VF a1, VF wt) { return hn::Add(a0, hn::Mul(wt, hn::Sub(a1, a0))); };
      // TrilinearCell::eval's order: x within each of the four edges, then y, then z.
      const VF c00 = lerp(at(i000), at(i100), w[0]);
      const VF c10 = lerp(at(i010), at(i110), w[0]);
      const VF c01 = lerp(at(i001), at(i101), w[0]);
      const VF c11 = lerp(at(i011), at(i111), w[0]);
      u = lerp(lerp(c00, c10, w[1]), lerp(c01, c11, w[1]), w[2]);
      if (!ax.raw)
        u = clampLikeStd(hn::Mul(hn::Sub(u, hn::Set(df, ax.lo)), hn::Set(df, ax.invRange)), hn::Zero(df),
                         hn::Set(df, 1.0f));
    }
    hn::Store(u, df, buf);
    for (int j = 0; j < active; ++j) out[(j0 + j) * stride + ax.out] = buf[j];
  }
}

void EvalGridPacket(const PacketGrid& g, const float* HWY_RESTRICT origin, const float* HWY_RESTRICT dir,
                    const float* HWY_RESTRICT t, int n, float* HWY_RESTRICT out) {
  const hn::CappedTag<float, kPacketWidth> df;
  using VF = hn::Vec<decltype(df)>;
  const int lanes = int(hn::Lanes(df));
  HWY_ALIGN float buf[kPacketWidth];
  for (int j0 = 0; j0 < n; j0 += lanes) {
    const int active = std::min(lanes, n - j0);
    // Lanes past n repeat the last point: they read a valid cell and are stored nowhere.
    for (int j = 0; j < lanes; ++j) buf[j] = t[j0 + std::min(j, active - 1)];
    const VF tv = hn::Load(df, buf);
    VF p[3];  // p = origin + dir·t, as RayContext::position
    for (int m = 0; m < 3; ++m) p[m] = hn::Add(hn::Set(df, origin[m]), hn::Mul(hn::Set(df, dir[m]), tv));
    evalChunk(df, g, p, active, j0, kMaxTfDims, out, buf);
  }
}

void EvalGridPoints(const PacketGrid& g, const float* HWY_RESTRICT xyz, int n, int stride, float* HWY_RESTRICT out) {
  const hn::CappedTag<float, kPacketWidth> df;
  using VF = hn::Vec<decltype(df)>;
  const int lanes = int(hn::Lanes(df));
  HWY_ALIGN float buf[kPacketWidth];
  for (int j0 = 0; j0 < n; j0 += lanes) {
    const int active = std::min(lanes, n - j0);
    VF p[3];
    for (int m = 0; m < 3; ++m) {
      for (int j = 0; j < lanes; ++j) buf[j] = xyz[3 * (j0 + std::min(j, active - 1)) + m];
      p[m] = hn::Load(df, buf);
    }
    evalChunk(df, g, p, active, j0, stride, out, buf);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace peakcast
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <cctype>
#include <mutex>

namespace peakcast {

HWY_EXPORT(EvalGridPacket);
HWY_EXPORT(EvalGridPoints);

void evalGridPacket(const PacketGrid& grid, const float origin[3], const float dir[3], const float* t, int n,
                    float* out) {
  HWY_DYNAMIC_DISPATCH(EvalGridPacket)(grid, origin, dir, t, n, out);
}

void evalGridPoints(const PacketGrid& grid, const float* xyz, int n, int stride, float* out) {
  HWY_DYNAMIC_DISPATCH(EvalGridPoints)(grid, xyz, n, stride, out);
}

namespace {

std::mutex& targetMutex() {
  static std::mutex m;
  return m;
}

/// The ISAs compiled in and run by this CPU, best (lowest bit) first, ignoring any override.
std::vector<std::int64_t> availableTargets() {
  std::vector<std::int64_t> r;
  for (std::int64_t bits = hwy::SupportedTargets() & HWY_TARGETS; bits != 0; bits &= bits - 1)
    r.push_back(bits & -bits);
  return r;
}

std::int64_t forcedTarget = 0;  ///< 0: none (guarded by targetMutex)

/// Installs a mask of allowed targets (0: all) and re-points the dispatch table at the best
/// of them.
void allowTargets(std::int64_t bits) {
  hwy::SetSupportedTargetsForTest(bits);
  hwy::GetChosenTarget().Update(hwy::SupportedTargets());
}

std::string upper(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = char(std::toupper(static_cast<unsigned char>(c)));
  return r;
}

}  // namespace

std::string simdTarget() {
  std::lock_guard<std::mutex> lock(targetMutex());
  const std::int64_t bits = hwy::SupportedTargets() & HWY_TARGETS;
  return hwy::TargetName(bits & -bits);
}

std::vector<std::string> simdTargets() {
  std::lock_guard<std::mutex> lock(targetMutex());
  allowTargets(0);
  std::vector<std::string> names;
  for (std::int64_t t : availableTargets()) names.push_back(hwy::TargetName(t));
  allowTargets(forcedTarget);
  return names;
}

Status setSimdTarget(std::string_view name) {
  std::lock_guard<std::mutex> lock(targetMutex());
  allowTargets(0);
  const std::vector<std::int64_t> targets = availableTargets();
  if (upper(name) == "AUTO") {
    forcedTarget = 0;
    return {};
  }
  for (std::int64_t t : targets) {
    if (upper(hwy::TargetName(t)) == upper(name)) {
      forcedTarget = t;
      allowTargets(t);
      return {};
    }
  }
  std::string list = "auto";
  for (std::int64_t t : targets) list += std::string(", ") + hwy::TargetName(t);
  allowTargets(forcedTarget);
  return Status::badInput("simd target '" + std::string(name) + "': not compiled in or not supported by this CPU (" +
                          list + ")");
}

}  // namespace peakcast
#endif  // HWY_ONCE
