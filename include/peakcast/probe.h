// peakcast — per-ray probe traces: every segment of one pixel's ray, recorded by the same
// march loop and integrators that render the image, so a trace's final accumulation is the
// rendered pixel bit for bit (DESIGN.md "probe").
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast {

/// One composited peak of a segment: s ∈ [0,1] along the segment (t = t0 + s·ℓ), the ray
/// parameter t, its TF point u and ρ (the reference opacity a(u) = 1 − e^{−κ}, or the Dirac's
/// stored opacity).
struct ProbePeak {
  double s = 0.0, t = 0.0, rho = 0.0;
  std::vector<double> u;
  bool dirac = false;
};

/// One segment [t0, t1] of the probed ray. Values are the lane's (float or double), widened
/// to double exactly.
struct ProbeSegment {
  std::int64_t index = 0;
  double t0 = 0.0, t1 = 0.0, ell = 0.0;
  bool last = false;
  std::vector<double> f0, f1;  ///< u = f(R(t0)), f(R(t1)) ∈ [0,1]^M
  bool hasStencil = false;     ///< peak-spline: the 4-point stencil (§9)
  double tm1 = 0.0, t2 = 0.0;  ///< b_{i−1}, b_{i+2} (or the linear ghosts' t)
  std::vector<double> fm1, f2;
  std::uint64_t tfSamples = 0;       ///< TF classifications (or texels visited) on this segment
  std::uint64_t solverIterations = 0;  ///< root-solver iterations (peak1d, peak-separable)
  bool capped = false;               ///< TF-space samples hit max_tf_samples
  /// Skipping (§14.4) that decided this segment: "" (none), "empty" (empty space: nothing was
  /// classified, α = 0) or "monotonic" (the peak search was replaced by its first sample).
  std::string skipped;
  std::vector<ProbePeak> peaks;      ///< peak modes: the composited peak samples, in ray order
  double alpha = 0.0;                ///< α_seg
  std::array<double, 3> color{};     ///< premultiplied C_seg
  double tShade = 0.0;               ///< where the segment classified / shaded (α > 0 only)
  std::array<double, 3> accColor{};  ///< Σ T·C_seg after this segment (background not yet added)
  double transmittance = 1.0;        ///< T after this segment
};

struct ProbeResult {
  int x = 0, y = 0;
  std::array<double, 3> origin{}, direction{};
  bool hit = false;
  double tIn = 0.0, tOut = 0.0;
  std::int64_t kFirst = 0, kLast = -1;  ///< lattice points k·Δt strictly inside (t_in, t_out)
  std::vector<ProbeSegment> segments;
  bool terminatedEarly = false;
  /// The pixel exactly as render() writes it: rgb composited over the background, alpha,
  /// depth (+∞ where nothing contributed) and TF samples.
  std::array<double, 4> rgba{};
  double depth = 0.0;
  double depthHit = 0.0;  ///< Z_hit (docs/algorithms.md §13.1; +∞ where 1 − T never reached kHitAlpha)
  std::uint64_t samples = 0;
  std::uint64_t solverIterations = 0;
  /// Who traced it: "cpu" (probePixel, every field) or "gpu" (the GLSL path,
  /// gpu::GpuRenderer::probe: always float).
  std::string backend = "cpu";
  /// Segments marched; −1 means segments.size() (the CPU records every segment). The GPU's
  /// debug buffer is bounded: when it holds fewer, segmentsTruncated is set.
  std::int64_t segmentCount = -1;
  bool segmentsTruncated = false;
  /// Per-segment JSON keys this backend does not record, written as null (GPU: "peaks").
  std::vector<std::string> nullFields;
};

/// Traces the ray of pixel (x, y) (row 0 at the top, as in the film) through the scene with
/// the renderer's own code path. Fails with kBadInput when the scene does not validate or the
/// pixel lies outside the image (the message names `pixel`).
Expected<ProbeResult> probePixel(const Scene& scene, int x, int y);
/// kBadInput naming the scene when pixel (x, y) lies outside its image (row 0 at the top);
/// the check every probe (CPU and GLSL) makes first.
Status checkProbePixel(const Scene& scene, int x, int y);

/// Several pixels with one setup (the mode's tables are built once).
Expected<std::vector<ProbeResult>> probePixels(const Scene& scene, const std::vector<std::array<int, 2>>& pixels);

}  // namespace peakcast
