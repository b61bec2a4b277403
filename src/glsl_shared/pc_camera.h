// peakcast — a Camera as the shared PcCamera (C++ only): the one place that turns the public
// camera into what pcPixelRay reads, used by Camera::ray (src/scene/camera.cpp) and the GLSL
// host (gpu/host/gpu_renderer.cpp), so both trace the same rays.
#pragma once

#include <cmath>

#include "pc_shared.h"
#include "peakcast/camera.h"

namespace peakcast::gpu {

/// The basis of Camera::basis() (C1) and the frame of §1.4: tan(φ/2) (pinhole) or h_y
/// (orthographic), the aspect P_x/P_y, and the projection flag.
inline PcCamera pcCameraOf(const Camera& cam) {
  const Camera::Basis b = cam.basis();
  const bool ortho = cam.projection == Projection::kOrthographic;
  PcCamera pc{};
  pc.eye = dvec4(cam.eye, 0.0);
  pc.right = dvec4(b.right, 0.0);
  pc.up = dvec4(b.up, 0.0);
  pc.forward = dvec4(b.forward, 0.0);
  pc.frame = dvec4(ortho ? cam.orthoHalfHeight : std::tan(cam.fovDeg * M_PI / 360.0),
                   double(cam.width) / double(cam.height), ortho ? 1.0 : 0.0, 0.0);
  pc.size = ivec4(cam.width, cam.height, 0, 0);
  return pc;
}

}  // namespace peakcast::gpu
