// peakcast — the film a render produces: RGBA plus AOVs.
#pragma once

#include <cstdint>
#include <vector>

namespace peakcast {

/// a_hit of docs/algorithms.md §13.1: a ray "hits" at the first segment after which its accumulated
/// alpha is at least this (the depth a feature is matched at; `depth` instead marks the first
/// segment that contributed anything, so a faint segment would decide).
inline constexpr double kHitAlpha = 0.05;

/// Values are held in double whatever the lane precision (a float render's values are
/// exactly representable), so tests can hold the double reference to 1e-12.
/// Row-major, row 0 at the top. RGB is already composited over the background (S3: C + T·B);
/// A is the accumulated opacity 1 − T. `depth` is the ray parameter t (world units from the
/// ray origin) of the first segment that contributed (α > 0), +∞ where none did. `samples`
/// counts the TF classifications made for the pixel. `normal` is an optional AOV: empty unless
/// a renderer fills it (the isosurface-mesh oracle does), else 3 values per pixel, a unit
/// world-space normal facing the camera, (0, 0, 0) where the ray hit nothing. `depthHit` is the
/// feature-matching depth Z_hit of docs/algorithms.md §13.1: the t of the segment at which the
/// accumulated alpha 1 − T first reaches kHitAlpha (+∞ where it never does); the CPU renderer
/// fills it, other producers may leave it empty.
struct Film {
  int width = 0, height = 0;
  std::vector<double> rgba;   ///< double so the exact reference keeps its precision; EXR stores float
  std::vector<double> depth;
  std::vector<std::uint32_t> samples;
  std::vector<double> normal;  ///< empty, or 3·pixelCount() values (x, y, z per pixel)
  std::vector<double> depthHit;  ///< empty, or pixelCount() values (Z_hit, §13.1)

  /// Sets the size; RGBA 0, depth +∞, samples 0, and no normal or Z_hit AOV.
  void resize(int w, int h);
  std::size_t pixelCount() const { return std::size_t(width) * std::size_t(height); }
};

}  // namespace peakcast
