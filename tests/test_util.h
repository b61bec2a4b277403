// Shared helpers for the peakcast test suite.
#pragma once

#include <algorithm>
#include <filesystem>
#include <limits>
#include <string>

#include <glm/vec3.hpp>

#include "peakcast/image.h"

namespace peakcast::test {

/// Built with AddressSanitizer (the asan preset, ≈ 10× slower): the longest parameter sweeps
/// (packet widths, lanes) check a subset there; the release job runs them all.
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PEAKCAST_TEST_UNDER_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define PEAKCAST_TEST_UNDER_ASAN 1
#endif
#ifdef PEAKCAST_TEST_UNDER_ASAN
inline constexpr bool kUnderAsan = true;
#else
inline constexpr bool kUnderAsan = false;
#endif

/// A fresh, empty directory under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// `x` in shortest-safe decimal (%.17g, round-trips), for numbers spliced into scene JSON.
std::string num(double x);

/// Writes `text` to `path` (overwriting).
void writeText(const std::string& path, const std::string& text);
std::string readText(const std::string& path);

/// Result of running the peakcast binary.
struct CliResult {
  int exitCode = -1;
  std::string output;  ///< stdout and stderr together
};
/// Runs `peakcast <args>` through the shell (args are passed verbatim) and captures output.
CliResult runCli(const std::string& args);

/// The slab test of docs/algorithms.md §1.4, the tests' own (double, independent of the renderer's
/// clipRay): false when the ray o + t·d, t ≥ 0, misses the box [lo, hi]; else its extent.
inline bool referenceSlab(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo, const glm::dvec3& hi,
                          double& tIn, double& tOut) {
  tIn = 0.0;
  tOut = std::numeric_limits<double>::infinity();
  for (int m = 0; m < 3; ++m) {
    if (d[m] == 0.0) {
      if (o[m] < lo[m] || o[m] > hi[m]) return false;
      continue;
    }
    double a = (lo[m] - o[m]) / d[m], b = (hi[m] - o[m]) / d[m];
    if (a > b) std::swap(a, b);
    tIn = std::max(tIn, a);
    tOut = std::min(tOut, b);
  }
  return tOut > tIn;
}

/// Number of pixels whose RGBA or depth bits differ (== would merge ±0; this separates them),
/// or −1 when the films differ in size.
int filmBitDifferences(const Film& a, const Film& b);

/// Number of regular files in `dir` (to check that a failed command left nothing behind).
int countFiles(const std::filesystem::path& dir);

}  // namespace peakcast::test
