#include "scene/isosurface_target.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <variant>

#include <glm/common.hpp>

#include "core/format.h"

namespace peakcast {

const char* isoValueSourceName(IsoValueSource s) {
  switch (s) {
    case IsoValueSource::kGiven: return "given";
    case IsoValueSource::kDirac: return "dirac";
    case IsoValueSource::kGaussianLobe: return "gaussian-lobe";
    case IsoValueSource::kSupGaussian: return "sup-gaussian";
  }
  return "?";
}

Expected<IsoTarget> resolveIsosurface(const Scene& scene, const std::string& file) {
  const std::string at = file + ": render.isosurface.";
  const IsosurfaceOptions& o = scene.render.isosurface;
  if (!scene.volume) return Status::badInput(file + ": volume: missing");
  const Volume& vol = *scene.volume;
  const TfSpace& space = scene.tfSpace;
  const int M = space.dims();

  IsoTarget t;
  if (!o.channel.empty()) {
    t.channelIndex = vol.findChannel(o.channel);
    if (t.channelIndex < 0)
      return Status::badInput(at + "channel: '" + o.channel + "' is not a channel of the volume");
  } else {
    const int a = o.axis.value_or(0);
    if (a < 0 || a >= M)
      return Status::badInput(at + "channel: TF-space axis " + std::to_string(a) + " does not exist (tf_space has " +
                              std::to_string(M) + " axes)");
    t.channelIndex = space.axes[std::size_t(a)].channelIndex;
    if (t.channelIndex < 0 || t.channelIndex >= int(vol.channels.size()))
      return Status::badInput(at + "channel: TF-space axis " + std::to_string(a) + " names no loaded channel");
  }
  const Channel& ch = vol.channels[std::size_t(t.channelIndex)];
  t.channel = ch.name;
  for (int m = 0; m < M; ++m)
    if (space.axes[std::size_t(m)].kind == TfAxisKind::kChannel && space.axes[std::size_t(m)].channelIndex == t.channelIndex) {
      t.axis = m;
      break;
    }

  // Maps a TF coordinate u of axis 0 back to channel units (the only axis of a 1-D TF).
  auto fromU = [&](double u, const std::string& what) -> Expected<double> {
    const TfAxis& a0 = space.axes[0];
    if (a0.kind != TfAxisKind::kChannel)
      return Status::badInput(at + "value: not given, and " + what + " lies on a derived (gradient-magnitude) axis; give the value in channel units");
    if (a0.channelIndex != t.channelIndex)
      return Status::badInput(at + "value: not given, and " + what + " is on channel '" + a0.channel +
                              "', not on the isosurface channel '" + t.channel + "'; give the value in channel units");
    return a0.lo + u * (a0.hi - a0.lo);
  };

  const std::vector<DiracPeak>& diracs = scene.render.peak1d.diracs;
  const DiracPeak* dirac = nullptr;
  if (o.value) {
    t.value = *o.value;
    t.source = IsoValueSource::kGiven;
    if (!std::isfinite(t.value)) return Status::badInput(at + "value: must be finite");
  } else {
    const char* notDiracLike =
        "value: not given, and the TF is not Dirac-like (one Dirac in render.peak1d.diracs of a 1-D TF, or a "
        "1-D Gaussian TF with one lobe, or a 1-D sup-gaussian TF); give the iso value in channel units";
    if (M != 1) return Status::badInput(at + notDiracLike + " (tf_space has " + std::to_string(M) + " axes)");
    Expected<double> v = Status::badInput(at + notDiracLike);
    if (diracs.size() > 1) {
      return Status::badInput(at + "value: not given, and render.peak1d.diracs holds " + std::to_string(diracs.size()) +
                              " Diracs; give the iso value in channel units");
    } else if (diracs.size() == 1) {
      dirac = &diracs[0];
      v = fromU(dirac->value, "the Dirac");
      t.source = IsoValueSource::kDirac;
    } else if (const auto* lobes = std::get_if<LobesTf>(&scene.tf); lobes && lobes->lobes.size() == 1) {
      v = fromU(lobes->lobes[0].mean[0], "the Gaussian lobe");
      t.source = IsoValueSource::kGaussianLobe;
    } else if (const auto* sup = std::get_if<SupGaussianTf>(&scene.tf)) {
      v = fromU(sup->centres[0], "the sup-gaussian centre");
      t.source = IsoValueSource::kSupGaussian;
    }
    if (!v) return v.status();
    t.value = *v;
  }
  if (!(t.value >= ch.lo && t.value <= ch.hi))
    return Status::badInput(at + "value: " + exactNumber(t.value) + " (" + isoValueSourceName(t.source) +
                            ") lies outside the range [" + exactNumber(ch.lo) + ", " + exactNumber(ch.hi) + "] of channel '" + ch.name + "'");

  t.u = std::numeric_limits<double>::quiet_NaN();
  if (t.axis >= 0) {
    const TfAxis& a = space.axes[std::size_t(t.axis)];
    if (a.hi > a.lo) t.u = (t.value - a.lo) / (a.hi - a.lo);
  }
  t.color = glm::dvec3(1.0);
  t.colorSource = "white";
  if (dirac) {
    t.color = dirac->color;
    t.colorSource = "dirac";
  } else if (t.axis >= 0 && std::isfinite(t.u)) {
    const double u = std::clamp(t.u, 0.0, 1.0);
    if (const auto* sup = std::get_if<SupGaussianTf>(&scene.tf); sup && t.axis < int(sup->colors.size())) {
      t.color = sup->colors[std::size_t(t.axis)];
      t.colorSource = "tf";
    } else if (M == 1) {
      const TfValue tv = evalTf(scene.tf, &u);
      if (tv.kappa > 0.0) {
        t.color = glm::clamp(tv.color, glm::dvec3(0.0), glm::dvec3(1.0));
        t.colorSource = "tf";
      }
    }
  }
  return t;
}

}  // namespace peakcast
