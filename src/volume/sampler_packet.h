// peakcast — the packet lane's breakpoint evaluator (docs/algorithms.md §1.2, §1.6; DESIGN.md
// "Lanes"; STYLE.md "Scalar-exact and SIMD share one definition").
//
// The packet lane is the `float` lane with one change: the TF-space points f(R(b_k)) of up to
// kPacketWidth consecutive breakpoints of a ray are reconstructed together, one SIMD lane
// per breakpoint, with Highway (runtime dispatch over the ISAs compiled in). Every lane does
// the scalar float lane's operations in the same order (no contraction: -ffp-contract=off),
// so a packet render is bit-identical to a `float` render; tests hold it to that.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "peakcast/status.h"
#include "peakcast/transfer_function.h"

namespace peakcast {

/// Breakpoints per packet: the float width of AVX2 (SSE4 and the emulated targets run it as
/// several narrower vectors).
inline constexpr int kPacketWidth = 8;

/// A grid channel as the packet kernel reads it: u[out] = clamp((f − lo)·invRange, 0, 1),
/// or 0 when the axis range is empty (§1.2), exactly as TfSpaceSampler::normalise in float;
/// `raw`: the trilinear value f itself (ChannelSampler::value, for gradients).
struct PacketAxis {
  const float* data = nullptr;
  int out = 0;
  float lo = 0.0f, invRange = 0.0f;
  bool zeroRange = false;
  bool raw = false;
};

/// The grid geometry of TrilinearCell<float>, each double already rounded to float the way
/// the scalar lane rounds it (L(origin), L(invSpacing), L(N − 1)); 32-bit node offsets (a
/// volume whose last node lies at 2^31 − 1 or beyond does not use the packet kernel). The
/// offsets are the channels' NodeAddressing (peakcast/volume.h):
/// off_m(i) = (i >> shift)·outer[m] + (i & mask)·inner[m].
struct PacketGrid {
  float origin[3] = {0, 0, 0}, invSpacing[3] = {1, 1, 1}, maxIndex[3] = {1, 1, 1};
  std::int32_t lastCell[3] = {0, 0, 0};  ///< N − 2 per axis
  std::int32_t outer[3] = {1, 0, 0}, inner[3] = {0, 0, 0};
  int innerShift[3] = {0, 0, 0};  ///< log2 inner[m] (inner is a power of two or 0)
  int shift = 0;
  std::int32_t mask = 0;
  std::int32_t bias = 0;  ///< NodeAddressing::bias (a slab's first stored node)
  int nAxes = 0;
  PacketAxis axes[kMaxTfDims];
};

/// u of the grid axes at the points origin + dir·t[j], j < n ≤ kPacketWidth, written to
/// out[j·kMaxTfDims + axis.out]; other entries of out are left as they are.
void evalGridPacket(const PacketGrid& grid, const float origin[3], const float dir[3], const float* t, int n,
                    float* out);

/// The same at explicit points xyz[3j … 3j+2], j < n (any n), each the float lane's
/// TrilinearCell<float>(p); lane j goes to out[j·stride + axis.out].
void evalGridPoints(const PacketGrid& grid, const float* xyz, int n, int stride, float* out);

/// The ISA the packet kernel runs on now (Highway's name: "AVX2", "SSE4", "EMU128", …).
std::string simdTarget();
/// Every ISA compiled in that this CPU runs, best first.
std::vector<std::string> simdTargets();
/// Restricts the packet kernel to one ISA by name (case-insensitive, one of simdTargets()),
/// or "auto" for the best; for tests, benchmarks and `--simd`. Process-wide.
Status setSimdTarget(std::string_view name);

}  // namespace peakcast
