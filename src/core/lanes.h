// peakcast — lane traits (STYLE.md "Scalar-exact and SIMD share one definition").
//
// Kernels are templates over a lane type L: `double` (the exact reference) and `float` (the
// scalar fast path). The packet lane (precision `packet`) is L = float with the breakpoints
// of a ray reconstructed kPacketWidth at a time in SIMD (volume/sampler_packet.h): across a
// ray's regular breakpoint lattice rather than across rays, so nothing diverges (TF-space
// searches, early termination and skipping stay per ray and scalar) and every mode gets it
// bit-identical to `float`. Divergent control flow in the kernels is written with the helpers
// below (masks, select, any/all) so that a ray-packet type would only have to overload them;
// the scalar versions compile to plain branches.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace peakcast {

template <class L>
struct LaneTraits;

template <>
struct LaneTraits<double> {
  using Mask = bool;
  using Int = std::int64_t;
  static constexpr int kWidth = 1;
  static constexpr const char* kName = "double";
};

template <>
struct LaneTraits<float> {
  using Mask = bool;
  using Int = std::int32_t;
  static constexpr int kWidth = 1;
  static constexpr const char* kName = "float";
};

template <class L>
using MaskOf = typename LaneTraits<L>::Mask;

// Scalar lane helpers; a packet type overloads each of these.
template <class L, std::enable_if_t<std::is_floating_point_v<L>, int> = 0>
inline L select(bool m, L a, L b) {
  return m ? a : b;
}
inline bool any(bool m) { return m; }
inline bool all(bool m) { return m; }
inline bool none(bool m) { return !m; }

}  // namespace peakcast
