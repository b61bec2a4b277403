// peakcast — opacity correction (docs/algorithms.md §1.5, S2) and its variants.
#pragma once

#include <cmath>
#include <limits>

#include "peakcast/render_options.h"

namespace peakcast {

/// corr(a, ℓ) = 1 − (1 − a)^{ℓ/dt_ref} (S2) with the numerics of §1.5 [S]: ℓ = 0 → 0,
/// a ≥ 1 → 1, else −expm1((ℓ/dt_ref)·log1p(−a)), accurate for tiny a and ℓ.
template <class L>
inline L corrOpacity(L a, L ell, L dtRef) {
  using std::expm1;
  using std::log1p;
  if (ell == L(0)) return L(0);
  if (a >= L(1)) return L(1);
  return -expm1((ell / dtRef) * log1p(-a));
}

/// Segment opacity from the optical depth per dt_ref κ = τ·dt_ref (so a = 1 − e^{−κ}):
/// α = 1 − e^{−κℓ/dt_ref}, which is (S2) with log1p(−a) = −κ, computed without forming a.
/// κ = +∞ (a = 1) gives α = 1 for ℓ > 0; ℓ = 0 gives 0 (never 0·∞).
template <class L>
inline L alphaFromKappa(L kappa, L ell, L dtRef, OpacityCorrection rule) {
  using std::expm1;
  using std::pow;
  if (ell == L(0) || kappa == L(0)) return L(0);
  if (kappa == std::numeric_limits<L>::infinity()) return L(1);
  switch (rule) {
    case OpacityCorrection::kExact:
      return -expm1(-(kappa * (ell / dtRef)));
    case OpacityCorrection::kPow: {
      const L a = -expm1(-kappa);
      return L(1) - pow(L(1) - a, ell / dtRef);
    }
    case OpacityCorrection::kNone:
      return -expm1(-kappa);
  }
  return L(0);
}

}  // namespace peakcast

namespace peakcast {

/// The per-sample opacity a renderer applies, under `render.opacity_law` (issue "validating
/// other renderers"). `native` is §1.5 with the chosen OpacityCorrection; the others reproduce
/// how a peer turns a TF opacity a = 1 − e^{−κ} into a step opacity, so a peer's image can be
/// checked against this reference:
///  * `vtk`: a ≤ 1e-4 is left unchanged, else 1 − (1 − a)^{ℓ/u}, u = ScalarOpacityUnitDistance
///    (Kitware/VTK Rendering/VolumeOpenGL2/vtkOpenGLVolumeOpacityTable.h, Update():
///    factor = sampleDistance/unitDistance, applied only to table entries > 0.0001);
///  * `ospray`: α = 1 − exp(−a·ℓ·densityScale) (RenderKit/ospray
///    modules/cpu/render/scivis/volumes.ispc, sampleVolume(): "Weight the opacity with deltaT
///    using Beer law", sample.w = exp(−sample.w · dt · densityScale));
///  * `voreen`: 1 − (1 − a)^{200·ℓ_tex} (Voreen src/modules/base/processors/render/
///    cpuraycaster.cpp, SAMPLING_BASE_INTERVAL_RCP = 200, samplingStepSize in texture space);
///  * `inviwo`: 1 − (1 − a)^{150·ℓ_tex} (inviwo/inviwo modules/opengl/glsl/utils/
///    compositing.glsl, REF_SAMPLING_INTERVAL = 150, tIncr in texture space).
/// ℓ_tex is the step length in the peers' texture space, where each axis spans N_m voxels:
/// ℓ_tex = ℓ·‖d ⊘ (N ⊙ h)‖ for ray direction d.
struct OpacityLaw {
  OpacityLawKind kind = OpacityLawKind::kNative;
  OpacityCorrection correction = OpacityCorrection::kExact;
  double dtRef = 1.0;
  double unitDistance = 1.0;   ///< vtk
  double densityScale = 1.0;   ///< ospray

  /// Step opacity for optical depth per dt_ref κ over a segment of length ℓ; texScale is
  /// ℓ_tex/ℓ for this ray (only the voreen and inviwo laws read it).
  template <class L>
  L alpha(L kappa, L ell, L texScale) const {
    using std::expm1;
    using std::pow;
    if (kind == OpacityLawKind::kNative) return alphaFromKappa(kappa, ell, L(dtRef), correction);
    if (ell == L(0) || kappa == L(0)) return L(0);
    const L a = -expm1(-kappa);
    switch (kind) {
      case OpacityLawKind::kVtk:
        return a > L(1e-4) ? L(1) - pow(L(1) - a, ell / L(unitDistance)) : a;
      case OpacityLawKind::kOspray:
        return -expm1(-(a * ell * L(densityScale)));
      case OpacityLawKind::kVoreen:
        return L(1) - pow(L(1) - a, L(200) * ell * texScale);
      case OpacityLawKind::kInviwo:
        return L(1) - pow(L(1) - a, L(150) * ell * texScale);
      case OpacityLawKind::kNative:
        break;
    }
    return L(0);
  }
  bool needsTexScale() const { return kind == OpacityLawKind::kVoreen || kind == OpacityLawKind::kInviwo; }
};

}  // namespace peakcast
