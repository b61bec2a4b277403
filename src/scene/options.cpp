#include <algorithm>
#include <cmath>
#include <sstream>

#include "peakcast/render_options.h"
#include "peakcast/scene.h"

namespace peakcast {

Status validateOptions(const RenderOptions& o, const std::string& where) {
  std::ostringstream s;
  if (!(std::isfinite(o.dt) && o.dt > 0.0)) {
    s << where << ".dt = " << o.dt << ": must be finite and > 0 (world units)";
    return Status::badInput(s.str());
  }
  if (o.dtRef && !(std::isfinite(*o.dtRef) && *o.dtRef > 0.0)) {
    s << where << ".dt_ref = " << *o.dtRef << ": must be finite and > 0";
    return Status::badInput(s.str());
  }
  if (!(std::isfinite(o.ds) && o.ds > 0.0)) {
    s << where << ".ds = " << o.ds << ": must be finite and > 0 (texels per TF sample)";
    return Status::badInput(s.str());
  }
  if (o.tfRes && *o.tfRes < 1) {
    s << where << ".tf_res = " << *o.tfRes << ": must be ≥ 1";
    return Status::badInput(s.str());
  }
  if (!(o.ert >= 0.0 && o.ert < 1.0)) {
    s << where << ".ert = " << o.ert << ": must lie in [0, 1)";
    return Status::badInput(s.str());
  }
  for (int c = 0; c < 3; ++c) {
    if (!(o.background[c] >= 0.0 && o.background[c] <= 1.0)) {
      s << where << ".background[" << c << "] = " << o.background[c] << ": must lie in [0, 1]";
      return Status::badInput(s.str());
    }
  }
  if (!(std::isfinite(o.vtkUnitDistance) && o.vtkUnitDistance > 0.0))
    return Status::badInput(where + ".vtk_unit_distance: must be finite and > 0");
  if (!(std::isfinite(o.osprayDensityScale) && o.osprayDensityScale > 0.0))
    return Status::badInput(where + ".ospray_density_scale: must be finite and > 0");
  if (o.threads < 0) return Status::badInput(where + ".threads: must be ≥ 0 (0 = all)");
  if (o.tileSize < 1) return Status::badInput(where + ".tile: must be ≥ 1");
  const ShadingOptions& sh = o.shading;
  for (double v : {sh.ka, sh.kd, sh.ks, sh.shininess}) {
    if (!(std::isfinite(v) && v >= 0.0))
      return Status::badInput(where + ".shading: ka, kd, ks and shininess must be finite and ≥ 0");
  }
  return Status::ok();
}

double Scene::dtRef() const {
  if (render.dtRef) return *render.dtRef;
  // C9: 1 voxel (the minimum spacing) for grids, 1 world unit for analytic fields.
  if (!volume || volume->allAnalytic()) return 1.0;
  return std::min({volume->spacing.x, volume->spacing.y, volume->spacing.z});
}

Status validateScene(const Scene& scene, const std::string& where) {
  if (!scene.volume) return Status::badInput(where + ".volume: missing");
  if (Status s = validateGeometry(scene.volume->dims, scene.volume->spacing, scene.volume->origin,
                                  where + ".volume");
      !s)
    return s;
  const int M = scene.tfSpace.dims();
  if (M < 1 || M > kMaxTfDims) {
    std::ostringstream s;
    s << where << ".tf_space: needs 1 to " << kMaxTfDims << " axes, has " << M;
    return Status::badInput(s.str());
  }
  for (int m = 0; m < M; ++m) {
    const TfAxis& a = scene.tfSpace.axes[m];
    std::ostringstream s;
    s << where << ".tf_space[" << m << "]";
    if (a.channelIndex < 0 || a.channelIndex >= int(scene.volume->channels.size()))
      return Status::badInput(s.str() + ".channel: '" + a.channel + "' is not a channel of the volume");
    if (!(std::isfinite(a.lo) && std::isfinite(a.hi)))
      return Status::badInput(s.str() + ".range: must be finite");
    if (!a.rangeFromData && !(a.lo < a.hi))
      return Status::badInput(s.str() + ".range: lo must be < hi");
  }
  if (tfDims(scene.tf) != M) {
    std::ostringstream s;
    s << where << ".transfer_function: is " << tfDims(scene.tf) << "-D but tf_space has " << M
      << " axes";
    return Status::badInput(s.str());
  }
  if (Status s = scene.camera.validate(where + ".camera"); !s) return s;
  if (Status s = validateOptions(scene.render, where + ".render"); !s) return s;
  const std::string& g = scene.render.shading.gradientChannel;
  if (scene.render.shading.enabled && !g.empty() && scene.volume->findChannel(g) < 0)
    return Status::badInput(where + ".render.shading.gradient: '" + g +
                            "' is not a loaded channel (gradients use a TF-space channel)");
  return Status::ok();
}

}  // namespace peakcast
