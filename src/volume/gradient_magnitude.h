// peakcast — g_norm of a gradient-magnitude TF-space axis (docs/algorithms.md §11.3).
#pragma once

#include "peakcast/volume.h"

namespace peakcast {

/// g_norm of §11.3: the maximum over all nodes of the node-centred central-difference gradient
/// magnitude of f̂ = (f − lo)/(hi − lo) (channel `channelIndex` of `volume`), one-sided at the
/// faces, in normalised value per voxel (index differences, so the spacing drops out). Analytic
/// channels are evaluated exactly, in double, at the positions of the volume's nodes. hi ≤ lo
/// gives 0. Computed once at scene load, in parallel; the result does not depend on the
/// thread count (a max is exact).
double maxNodeGradientMagnitude(const Volume& volume, int channelIndex, double lo, double hi);

}  // namespace peakcast
