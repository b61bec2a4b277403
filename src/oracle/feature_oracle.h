// peakcast — the feature oracle (docs/algorithms.md §13.1): per ray, in double, on the exact field,
// every local maximum of the TF's reference opacity A(t) = a(F(t)) with its depth, TF point,
// opacity and colour; from them the feature image, the feature mask and the first-feature depth.
// The ground truth peak modes are judged against, beside the converged postclass image (§13).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "peakcast/image.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast::oracle {

/// The oracle's options (§13.1 [S] defaults). Every value is recorded in the truth's record.
struct FeatureOracleOptions {
  double floor = 0.01;        ///< a_floor: a maximum with A(t*) below this is not a feature
  double prominence = 0.005;  ///< p_min (topographic prominence, see FeatureTruth)
  double tTolerance = 1e-9;   ///< refinement bracket in t (world units)
  /// h0, world units; empty: min(voxel/8, 1/(8ν)) with ν the composite bandwidth
  /// (featureStep), but never below voxel·minStepVoxels.
  std::optional<double> step;
  double minStepVoxels = 1.0 / 64.0;
  /// Rays the self-check (the same rays at h0/2) reruns: an evenly spaced grid of at most
  /// selfCheckRays² pixels (0: no self-check).
  int selfCheckRays = 32;
  int threads = 0;  ///< 0: every core
};

/// One feature of a ray: a local maximum t* of A (or a Dirac's crossing, §13.1).
struct Feature {
  double t = 0.0;        ///< ray parameter, world units from the ray origin
  double opacity = 0.0;  ///< A(t*) (a Dirac: a_iso)
  double prominence = 0.0;
  std::vector<double> u;  ///< the TF point F(t*)
  glm::dvec3 color{0.0};  ///< non-premultiplied, shaded at t* (shading on) or the TF's
  bool dirac = false;
  bool boundary = false;  ///< at t_in or t_out (prominence one-sided)
};

/// The step h0 and what it rests on.
struct FeatureStep {
  double step = 0.0;          ///< h0, world units
  double voxel = 1.0;         ///< min spacing (world units per voxel)
  double bandwidth = 0.0;     ///< ν, cycles per world unit (0: the TF is constant)
  double tfBandwidth = 0.0;   ///< max over axes of the TF's spectral extent, cycles per unit u
  double maxSlope = 0.0;      ///< max over axes of max |∇u_m|, per world unit
  bool clamped = false;       ///< h0 hit voxel·minStepVoxels
};

/// h0 = min(voxel/8, 1/(8ν)), ν = max_m ν_m(ρ)·max|∇u_m| (§13.1, §13): ν_m(ρ) is where the TF's
/// spectrum along axis m falls below 10⁻³ of its peak (Gaussians: 0.5916/σ; textures: a DFT of
/// the alpha lines; boxes and nearest textures: W/2); max|∇u_m| for a grid channel is the
/// largest node difference along an axis over its spacing, combined over the three axes (the
/// trilinear derivative along an axis is a blend of the cell's edge differences, so this bounds
/// it); analytic and derived axes are estimated on the node lattice with a factor 1.5.
FeatureStep featureStep(const Scene& scene, const FeatureOracleOptions& options);

/// The features of one pixel's ray, front to back, with h0 = `step` (world units).
Expected<std::vector<Feature>> rayFeatures(const Scene& scene, int x, int y, double step,
                                           const FeatureOracleOptions& options = {});

/// The feature truth of a scene.
///
/// Features: the samples of A at spacing ≤ h0 on each piece between grid planes (where F is
/// a cubic in t) bracket every local maximum; each is refined by golden section (a plateau:
/// its front edge by bisection, C5) to tTolerance; kept when A(t*) ≥ floor and its prominence
/// ≥ p_min. Prominence is topographic: the smaller of the two drops from A(t*) to the lowest
/// value between t* and the nearest higher point on that side (or that end of the ray); a
/// maximum at t_in or t_out has one side only. Diracs of render.peak1d (1-D TF spaces) add one
/// feature per crossing of their value, found by bisection on sign changes (a tangent touch
/// between samples is not seen).
struct FeatureTruth {
  int width = 0, height = 0;
  std::vector<std::vector<Feature>> rays;  ///< per pixel, row-major
  Film image;  ///< I_feat: α = A(t*) per feature composited front to back; depth = first feature
  FeatureStep step;
  FeatureOracleOptions options;
  std::size_t features = 0, featureRays = 0;
  /// The self-check: the grid of rays rerun at h0/2; a ray changes when its feature count
  /// differs or a depth moves by more than selfCheckTolerance.
  std::size_t selfCheckRays = 0, selfCheckChanged = 0;
  double selfCheckMaxShift = 0.0;  ///< largest |Δt| of a matched feature, world units
  double selfCheckTolerance = 0.0;
  double seconds = 0.0;

  bool hasFeature(std::size_t pixel) const { return !rays[pixel].empty(); }
  /// +∞ where the ray has none.
  double firstDepth(std::size_t pixel) const;
};

/// Runs the oracle over every pixel (deterministic: a ray's features depend on nothing else).
Expected<FeatureTruth> featureTruth(const Scene& scene, const FeatureOracleOptions& options = {});

/// The feature image of per-pixel feature lists (front to back over the scene's background).
Film featureImage(int width, int height, const std::vector<std::vector<Feature>>& rays,
                  const glm::dvec3& background);

/// A render scored against the feature truth, pixel by pixel (docs/algorithms.md §13.1). The render's
/// depth is its Z_hit AOV (Film::depthHit: where 1 − T first reached kHitAlpha); τ_z is the
/// matching tolerance in world units (the sweep uses max(Δt, 1 voxel)).
///  * hit: Z_hit within τ_z of the ray's first feature;
///  * hole: the ray has a feature and the render never reached kHitAlpha;
///  * late: the render reached it near a later feature of the ray (the first one was missed);
///  * false: the render reached it with no feature of the ray within τ_z.
/// recall = hits / featureRays (a late ray is a miss of the first feature, not a false one);
/// precision = hits / (hits + false); F1 their harmonic mean (recall 1 on a ray set without
/// features, precision 1 when the render shows nothing). Depth errors |Z_hit − t_first| over
/// hits, in voxels.
struct FeatureScore {
  std::size_t pixels = 0, featureRays = 0, renderHits = 0;
  std::size_t hits = 0, holes = 0, late = 0, falseHits = 0;
  double recall = 1.0, precision = 1.0, f1 = 1.0;
  double holeRate = 0.0;   ///< holes / featureRays
  double falseRate = 0.0;  ///< false / renderHits
  double lateRate = 0.0;   ///< late / featureRays
  double depthErrorMean = 0.0, depthErrorMax = 0.0;  ///< voxels, over hits
  double tauZ = 0.0;
};

/// Scores `test` (which must carry Z_hit and match the truth's size) with tolerance `tauZ`;
/// `voxel` converts depth errors to voxels.
Expected<FeatureScore> scoreFeatures(const Film& test, const std::vector<std::vector<Feature>>& truth, int width,
                                     int height, double tauZ, double voxel);

/// The cache file of a truth's features: "PCFEAT1\n", then little-endian u32 width, height, and
/// per pixel a u32 count followed by count × (f64 t, f64 opacity). Colours and TF points are
/// not kept (the image is stored beside it). Written atomically; read back exactly.
Status writeFeatureFile(const std::string& path, const FeatureTruth& truth);
Expected<std::vector<std::vector<Feature>>> readFeatureFile(const std::string& path, int& width, int& height);

}  // namespace peakcast::oracle
