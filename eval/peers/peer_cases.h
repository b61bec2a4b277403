// peakcast — the configurations `peakcast_peers` renders: the peer scenes (eval/peers/scenes)
// and the named presets `quick` (tests/CI) and `perf` (issue "postclass vs VTK FixedPoint at
// the same step, image, camera and thread count").
#pragma once

#include <string>
#include <vector>

#include "core/json_reader.h"
#include "peakcast/status.h"

namespace peakcast::peers {

/// T at which vtkFixedPointVolumeRayCastMapper stops a ray: VTKKWRCHelper_CompositeColorAnd-
/// CheckEarlyTermination (vtkFixedPointVolumeRayCastHelper.h) breaks when the 15-bit remaining
/// opacity falls below 0xff, i.e. T < 255/32767. It cannot be turned off, so every peer scene
/// gives peakcast the same render.ert.
inline constexpr double kVtkFixedPointErt = 255.0 / 32767.0;

struct PeerCase {
  std::string label;      ///< row label, e.g. "ml256 band"
  std::string scenePath;  ///< a scene file, or empty when `sceneText` holds the scene
  std::string sceneText;
  io::Json overrides;     ///< merge patch applied on loading (dt, threads, law, ert)
  double dt = 1.0;
  int threads = 1;
  bool gpu = true;        ///< also render vtkGPUVolumeRayCastMapper
};

/// "scenes" (every eval/peers/scenes/*.json at its own Δt), "quick" (64³ Marschner–Lobb at
/// 128², Δt ∈ {1, 0.25}, transparent and band TF, 1 thread) or "perf" (256³ at 512², Δt ∈
/// {1, 0.25}, transparent and band TF, 1 and 2 threads). `threads` > 0 replaces the preset's
/// thread counts; `gpu` −1 keeps the preset's choice (scenes, quick: on; perf: off).
Expected<std::vector<PeerCase>> makePreset(const std::string& name, const std::string& scenesDir, int threads, int gpu);

/// One case per scene file, rendered as the file says but with the peers' matched options
/// (opacity law `vtk`, FixedPoint's ERT, `threads`).
std::vector<PeerCase> casesFromFiles(const std::vector<std::string>& files, int threads, int gpu);

/// The render options every peer case gets on top of its scene: opacity law `vtk` with unit
/// distance 1 world unit, ε_ert = kVtkFixedPointErt, the given Δt (≤ 0: the scene's) and threads.
io::Json matchedOverrides(double dt, int threads);

}  // namespace peakcast::peers
