// peakcast — render options: everything a render needs besides data, TF and camera.
// Every field is written into the output metadata (STYLE.md "Modes are pluggable").
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include "peakcast/modes.h"
#include "peakcast/status.h"

namespace peakcast {

/// Postclass tag point (§2): `back` t* = t1 (first order), `mid` t* = (t0+t1)/2 (second order).
enum class TagRule { kBack, kMid };
/// Opacity correction for a sample of length ℓ (§1.5). `exact` is (S2) with expm1/log1p
/// [S, default]; `pow` evaluates 1 − (1 − a)^{ℓ/dt_ref} literally; `none` uses a unchanged
/// (an uncorrected Riemann sum, for comparison with renderers that do not correct).
enum class OpacityCorrection { kExact, kPow, kNone };
enum class Precision { kDouble, kFloat };

const char* tagRuleName(TagRule r);
const char* opacityCorrectionName(OpacityCorrection c);
const char* precisionName(Precision p);

/// Blinn–Phong (§11.1) with defaults k_a = 0.2, k_d = 0.8, k_s = 0.2, p = 32, headlight.
struct ShadingOptions {
  bool enabled = false;
  /// Channel whose central-difference gradient gives the normal (§11.2 `channel`). Empty:
  /// the only channel if M = 1, else the TF-sensitivity rule of §11.2.
  std::string gradientChannel;
  double ka = 0.2, kd = 0.8, ks = 0.2, shininess = 32.0;
};

struct RenderOptions {
  Mode mode = Mode::kPostclass;
  double dt = 1.0;                  ///< world-space step Δt, > 0
  std::optional<double> dtRef;      ///< reference step; default per C9
  double ds = 2.0;                  ///< TF-space step in texels (peak/chord modes), > 0
  std::optional<int> tfRes;         ///< overrides the TF resolution W where the TF has one
  TagRule tagRule = TagRule::kBack;
  OpacityCorrection correction = OpacityCorrection::kExact;
  ShadingOptions shading;
  double ert = 0.0;                 ///< early-termination threshold on T, in [0, 1); 0 = off
  Precision precision = Precision::kDouble;
  glm::dvec3 background{0.0};       ///< composited behind the volume, each in [0, 1]
  /// n_max of §14.2: the most TF-space samples one segment may take (chord and quadrature
  /// modes). Hits are counted in the stats and warned about.
  std::int64_t maxTfSamples = std::int64_t(1) << 16;
  int threads = 0;                  ///< 0: all hardware threads
  int tileSize = 16;                ///< tile edge in pixels, ≥ 1
};

/// Checks every numeric option (dt > 0 finite, ds > 0 finite, tf_res ≥ 1, ert ∈ [0,1),
/// background ∈ [0,1]^3, threads ≥ 0, tile ≥ 1); `where` prefixes the message.
Status validateOptions(const RenderOptions& options, const std::string& where);

}  // namespace peakcast
