// peakcast — a double-precision model of vtkFixedPointVolumeRayCastMapper's sampling, to split
// the peakcast–VTK difference into its two causes (eval/peers/README.md):
//  * where VTK samples (its lattice and ray ends), measured as model vs peakcast, and
//  * how VTK computes (15-bit fixed point throughout), measured as VTK vs model.
// The model samples the same trilinear field (peakcast's evalChannel, double) and the same TF
// nodes the peers get, at VTK's positions, each sample weighted by a full Δt:
//  * ComputeRayInfo() (vtkFixedPointVolumeRayCastMapper.cxx): samples lie at whole steps from
//    the ray's point on the near plane, t = t_near + kΔt with t_near = near/(d·e_f)
//    (perspective) or near (orthographic);
//  * ClipRayAgainstVolume(): the ray is clipped to the voxel box shrunk by 0.01 voxel on every
//    face, then both ends move inwards by 0.1% of the clipped chord; the first sample is the
//    first lattice point after the start, the last the last one before the end (no sample at
//    the exit, no shortened first segment);
//  * the opacity table: 1 − (1 − a)^{Δt/u} for a > 10⁻⁴ (UpdateColorTable()), front-to-back
//    compositing with the break at T < 255/32767 (VTKKWRCHelper_CompositeColorAndCheck-
//    EarlyTermination, vtkFixedPointVolumeRayCastHelper.h).
#pragma once

#include "eval/peers/vtk_peer.h"
#include "peakcast/image.h"
#include "peakcast/scene.h"

namespace peakcast::peers {

/// Renders the model of VTK FixedPoint's sampling for `scene` (the checks of VtkPeer::create
/// apply) with the TF nodes and near plane of `setup`, over `threads` threads.
Film renderVtkModel(const Scene& scene, const PeerSetup& setup, int threads);

}  // namespace peakcast::peers
