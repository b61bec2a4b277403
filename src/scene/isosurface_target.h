// peakcast — what the isosurface-mesh oracle extracts: a channel, a value in that channel's
// units and a base colour, resolved from `render.isosurface` and the scene's TF (docs/algorithms.md
// §15 I4). Pure scene logic, no VTK: the scene loader records the result and the oracle
// (src/oracle) uses it.
#pragma once

#include <string>

#include <glm/vec3.hpp>

#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast {

/// Where the iso value came from: `given` (render.isosurface.value), `dirac` (the one Dirac of
/// a 1-D render.peak1d.diracs list), `gaussian-lobe` (the mean of a 1-D Gaussian TF's single
/// lobe), `sup-gaussian` (the centre of a 1-D sup-of-Gaussians TF).
enum class IsoValueSource { kGiven, kDirac, kGaussianLobe, kSupGaussian };
const char* isoValueSourceName(IsoValueSource s);

struct IsoTarget {
  int channelIndex = -1;  ///< into Volume::channels
  std::string channel;
  /// The first TF-space axis that reads this channel's value (kind `channel`), or -1.
  int axis = -1;
  double value = 0.0;     ///< iso value, channel units
  /// value normalised by the axis range, (value − lo)/(hi − lo); NaN when axis = -1 or lo = hi.
  double u = 0.0;
  IsoValueSource source = IsoValueSource::kGiven;
  /// Base (unshaded) surface colour: the Dirac's colour; else the TF's colour at u for a 1-D
  /// TF with κ(u) > 0, or axis `axis`'s colour of a sup-of-Gaussians TF; else white.
  glm::dvec3 color{1.0};
  std::string colorSource;  ///< "dirac", "tf" or "white"
};

/// Resolves scene.render.isosurface against the scene's volume, TF space and TF. Fails with
/// kBadInput, the message naming `file: render.isosurface.<field>`, when the channel is not
/// in the volume, the axis does not exist, the value is not finite or lies outside the
/// channel's range [lo, hi], or no value is given and the TF is not Dirac-like.
Expected<IsoTarget> resolveIsosurface(const Scene& scene, const std::string& file);

}  // namespace peakcast
