// peakcast — a scene: everything one render needs and nothing more (DESIGN.md).
#pragma once

#include <memory>
#include <string>

#include "peakcast/camera.h"
#include "peakcast/render_options.h"
#include "peakcast/status.h"
#include "peakcast/transfer_function.h"
#include "peakcast/volume.h"

namespace peakcast {

struct Scene {
  std::string sourcePath;  ///< the scene file, or "<embedded demo>"
  std::shared_ptr<const Volume> volume;
  TfSpace tfSpace;
  TransferFunction tf;
  Camera camera;
  RenderOptions render;
  /// dt_ref resolved by C9 (render.dtRef if given, else 1 voxel = min spacing for grids, 1
  /// world unit for analytic fields).
  double dtRef() const;
};

/// Cross-checks a scene: TF dims = TF-space dims, axes resolved, ranges lo < hi or derived,
/// options valid, shading channel present. `where` prefixes messages.
Status validateScene(const Scene& scene, const std::string& where);

}  // namespace peakcast
