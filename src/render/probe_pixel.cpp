// peakcast — the pixel check every probe makes first (CPU, GLSL, oracle; peakcast/probe.h).
// Apart from renderer.cpp so that a build without the CPU renderer (the GPU bundle,
// gpu/device/) links it.
#include <sstream>
#include <string>

#include "peakcast/probe.h"

namespace peakcast {

Status checkProbePixel(const Scene& scene, int x, int y) {
  if (x >= 0 && y >= 0 && x < scene.camera.width && y < scene.camera.height) return Status{};
  const std::string where = scene.sourcePath.empty() ? std::string("scene") : scene.sourcePath;
  std::ostringstream s;
  s << where << ": pixel " << x << "," << y << " lies outside the " << scene.camera.width << "x"
    << scene.camera.height << " image (x in [0, " << scene.camera.width - 1 << "], y in [0, "
    << scene.camera.height - 1 << "], row 0 at the top)";
  return Status::badInput(s.str());
}

}  // namespace peakcast
