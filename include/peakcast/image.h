// peakcast — the film a render produces: RGBA plus AOVs.
#pragma once

#include <cstdint>
#include <vector>

namespace peakcast {

/// Values are held in double whatever the lane precision (a float render's values are
/// exactly representable), so tests can hold the double reference to 1e-12.
/// Row-major, row 0 at the top. RGB is already composited over the background (S3: C + T·B);
/// A is the accumulated opacity 1 − T. `depth` is the ray parameter t (world units from the
/// ray origin) of the first segment that contributed (α > 0), +∞ where none did. `samples`
/// counts the TF classifications made for the pixel. `normal` is an optional AOV: empty unless
/// a renderer fills it (the isosurface-mesh oracle does), else 3 values per pixel, a unit
/// world-space normal facing the camera, (0, 0, 0) where the ray hit nothing.
struct Film {
  int width = 0, height = 0;
  std::vector<double> rgba;   ///< double so the exact reference keeps its precision; EXR stores float
  std::vector<double> depth;
  std::vector<std::uint32_t> samples;
  std::vector<double> normal;  ///< empty, or 3·pixelCount() values (x, y, z per pixel)

  /// Sets the size; RGBA 0, depth +∞, samples 0, and no normal AOV.
  void resize(int w, int h);
  std::size_t pixelCount() const { return std::size_t(width) * std::size_t(height); }
};

}  // namespace peakcast
