// peakcast data_gen — counter-based random numbers: every draw is a pure function of (seed,
// stream, index), so a generator's output never depends on thread count or visit order
// (STYLE.md "Tests": seed everything).
#pragma once

#include <cmath>
#include <cstdint>

namespace peakcast::datagen {

/// SplitMix64's finaliser: a bijective 64-bit mix with full avalanche.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/// The random 64-bit word number `index` of stream `stream` under `seed`.
constexpr std::uint64_t hash3(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  return mix64(mix64(mix64(seed) ^ stream) ^ index);
}

/// Uniform in [0, 1) with 53 random bits.
inline double uniform01(std::uint64_t bits) { return double(bits >> 11) * 0x1.0p-53; }

/// A standard normal from two words (Box–Muller; the first word is kept away from 0).
inline double normalFrom(std::uint64_t a, std::uint64_t b) {
  constexpr double kTwoPi = 6.28318530717958647692;
  const double u1 = (double(a >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = uniform01(b);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

/// Sequential draws from one (seed, stream): used only while a generator sets up its
/// parameters (single-threaded), never per node.
class Draws {
 public:
  Draws(std::uint64_t seed, std::uint64_t stream) : seed_(seed), stream_(stream) {}
  std::uint64_t bits() { return hash3(seed_, stream_, counter_++); }
  double uniform() { return uniform01(bits()); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {
    const std::uint64_t a = bits();
    return normalFrom(a, bits());
  }
  /// +1 or −1 with equal probability.
  double sign() { return (bits() >> 63) ? 1.0 : -1.0; }

 private:
  std::uint64_t seed_, stream_, counter_ = 0;
};

}  // namespace peakcast::datagen
