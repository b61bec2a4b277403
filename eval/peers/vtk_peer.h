// peakcast — VTK 9 peer renderers of a postclass scene (issue "Peers, side by side"):
// vtkFixedPointVolumeRayCastMapper (CPU, 15-bit fixed point) and vtkGPUVolumeRayCastMapper
// (OpenGL; llvmpipe under Xvfb on machines without a GPU), set up to match the scene's camera,
// 1-D transfer function, step and `vtk` opacity law as closely as VTK allows (README.md says
// what cannot be matched and by how much it shows).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "peakcast/image.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast::peers {

enum class PeerKind {
  kFixedPoint,  ///< vtkFixedPointVolumeRayCastMapper, its own 15-bit ray-cast image
  kGpu,         ///< vtkGPUVolumeRayCastMapper, the 8-bit RGBA framebuffer
};
const char* peerKindName(PeerKind k);

/// One peer render: the image as a peakcast film (row 0 at the top, RGB composited over the
/// scene background, A = accumulated opacity) and the wall time of each timed render.
struct PeerImage {
  Film film;
  /// The FixedPoint mapper's image as it reaches the 8-bit framebuffer (empty for kGpu, whose
  /// `film` is already the framebuffer).
  Film framebuffer;
  bool alphaFromFramebuffer = false;  ///< false: the framebuffer had no alpha; A copied from peakcast
  std::vector<double> seconds;        ///< Render() + glFinish, per timed repeat
  double mapperSeconds = 0.0;         ///< FixedPoint only: vtkVolumeMapper::GetTimeToDraw() of the last repeat
  int threads = 0;
};

/// A node of the TF as the peers get it: channel value, reference opacity a, colour.
struct TfNode {
  double value = 0.0, a = 0.0, r = 0.0, g = 0.0, b = 0.0;
};

/// What the peers were given, for the report and for the model of vtk_model.h.
struct PeerSetup {
  std::vector<TfNode> nodes;               ///< in increasing value
  double nearPlane = 0.0, farPlane = 0.0;  ///< camera clipping range, world units
  int tfNodes = 0;                         ///< nodes of the vtkPiecewiseFunction / vtkColorTransferFunction
  double unitDistance = 1.0;               ///< ScalarOpacityUnitDistance
  double dataLo = 0.0, dataHi = 0.0;       ///< scalar range VTK builds its tables over
};

/// Builds the VTK scene once (vtkImageData from the TF axis-0 channel, TF functions, volume
/// property, camera, off-screen render window of the scene's size) and renders it with either
/// mapper. Requirements: postclass, a 1-D texture TF over a grid channel, no shading (checked by
/// create()); an X display (run under xvfb-run).
class VtkPeer {
 public:
  static Expected<std::unique_ptr<VtkPeer>> create(const Scene& scene);
  ~VtkPeer();
  VtkPeer(const VtkPeer&) = delete;
  VtkPeer& operator=(const VtkPeer&) = delete;

  /// One untimed warm-up render, then `repeats` timed ones with `threads` threads (FixedPoint:
  /// SetNumberOfThreads; GPU: LP_NUM_THREADS for llvmpipe, read when the window opens).
  /// `alphaFallback` supplies A where the framebuffer has none (same size as the scene).
  Expected<PeerImage> render(PeerKind kind, int threads, int repeats, const Film& alphaFallback);

  const PeerSetup& setup() const { return setup_; }

 private:
  VtkPeer();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  PeerSetup setup_;
};

}  // namespace peakcast::peers
