// peakcast — render options: everything a render needs besides data, TF and camera.
// Every field is written into the output metadata (STYLE.md "Modes are pluggable").
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "peakcast/enum_names.h"
#include "peakcast/modes.h"
#include "peakcast/status.h"
#include "peakcast/volume.h"

namespace peakcast {

/// Postclass tag point (§2): `back` t* = t1 (first order), `mid` t* = (t0+t1)/2 (second order).
enum class TagRule { kBack, kMid };
inline constexpr EnumName<TagRule> kTagRuleNames[] = {{TagRule::kBack, "back"}, {TagRule::kMid, "mid"}};
constexpr std::span<const EnumName<TagRule>> enumNames(TagRule) { return kTagRuleNames; }
/// Opacity correction for a sample of length ℓ (§1.5). `exact` is (S2) with expm1/log1p
/// [S, default]; `pow` evaluates 1 − (1 − a)^{ℓ/dt_ref} literally; `none` uses a unchanged
/// (an uncorrected Riemann sum, for comparison with renderers that do not correct).
enum class OpacityCorrection { kExact, kPow, kNone };
inline constexpr EnumName<OpacityCorrection> kOpacityCorrectionNames[] = {{OpacityCorrection::kExact, "exact"}, {OpacityCorrection::kPow, "pow"}, {OpacityCorrection::kNone, "none"}};
constexpr std::span<const EnumName<OpacityCorrection>> enumNames(OpacityCorrection) { return kOpacityCorrectionNames; }
/// The lane (DESIGN.md "Lanes"): `double`, the exact reference; `float`, the scalar fast path;
/// `packet`, the float lane with breakpoints reconstructed kPacketWidth at a time in SIMD
/// (volume/sampler_packet.h), bit-identical to `float` under packet_math `libm`.
enum class Precision { kDouble, kFloat, kPacket };
inline constexpr EnumName<Precision> kPrecisionNames[] = {{Precision::kDouble, "double"}, {Precision::kFloat, "float"}, {Precision::kPacket, "packet"}};
constexpr std::span<const EnumName<Precision>> enumNames(Precision) { return kPrecisionNames; }
/// How the packet lane classifies (`render.packet_math`, read for precision `packet`):
/// `simd` (default) classifies postclass's breakpoints a packet at a time with vector
/// log1p/expm1 (tf/classify_packet.h), within a stated tolerance of `float`; `libm` classifies
/// one by one with libm, so the packet lane is bit-identical to `float`.
enum class PacketMath { kSimd, kLibm };
inline constexpr EnumName<PacketMath> kPacketMathNames[] = {{PacketMath::kSimd, "simd"}, {PacketMath::kLibm, "libm"}};
constexpr std::span<const EnumName<PacketMath>> enumNames(PacketMath) { return kPacketMathNames; }
/// Whose per-step opacity rule to apply (`render.opacity_law`): peakcast's own (§1.5) or a
/// peer renderer's, for validating that renderer's images (src/core/opacity.h cites each).
enum class OpacityLawKind { kNative, kVtk, kOspray, kVoreen, kInviwo };
inline constexpr EnumName<OpacityLawKind> kOpacityLawKindNames[] = {{OpacityLawKind::kNative, "native"}, {OpacityLawKind::kVtk, "vtk"}, {OpacityLawKind::kOspray, "ospray"}, {OpacityLawKind::kVoreen, "voreen"}, {OpacityLawKind::kInviwo, "inviwo"}};
constexpr std::span<const EnumName<OpacityLawKind>> enumNames(OpacityLawKind) { return kOpacityLawKindNames; }

inline const char* opacityLawName(OpacityLawKind k) { return enumName(k).data(); }
inline const char* tagRuleName(TagRule r) { return enumName(r).data(); }
inline const char* opacityCorrectionName(OpacityCorrection c) { return enumName(c).data(); }
inline const char* precisionName(Precision p) { return enumName(p).data(); }
inline const char* packetMathName(PacketMath m) { return enumName(m).data(); }

/// Where the shading normal comes from (§11.2): `channel` — the central-difference gradient
/// of one channel (the paper's choice; which channel: ShadingOptions::gradientChannel);
/// `tf-gradient` — ∇(a∘f), the gradient of the classified opacity; `average` — shade with each
/// TF channel's normal and average the shaded colours.
enum class ShadingNormal { kChannel, kTfGradient, kAverage };
inline constexpr EnumName<ShadingNormal> kShadingNormalNames[] = {{ShadingNormal::kChannel, "channel"}, {ShadingNormal::kTfGradient, "tf-gradient"}, {ShadingNormal::kAverage, "average"}};
constexpr std::span<const EnumName<ShadingNormal>> enumNames(ShadingNormal) { return kShadingNormalNames; }
inline const char* shadingNormalName(ShadingNormal n) { return enumName(n).data(); }

/// Blinn–Phong (§11.1) with defaults k_a = 0.2, k_d = 0.8, k_s = 0.2, p = 32, headlight.
struct ShadingOptions {
  bool enabled = false;
  /// Channel whose central-difference gradient gives the normal (§11.2 `channel`). Empty:
  /// the only channel if M = 1, else the TF-sensitivity rule of §11.2.
  std::string gradientChannel;
  ShadingNormal normal = ShadingNormal::kChannel;
  double ka = 0.2, kd = 0.8, ks = 0.2, shininess = 32.0;
};

/// `preint` options (`render.preint`, docs/algorithms.md §3). `table` (default, C9) looks the
/// segment up in a (C, α) table over (s_f, s_b) built once for ℓ = Δt; `exact` evaluates §3.2's
/// quadrature per segment with K = max(1, ⌈|s_b − s_f|·W/Δs⌉) ≤ max_tf_samples.
enum class PreintVariant { kTable, kExact };
/// Colour rule of the table (§3.1): `full` (S6, self-attenuation included, default); `engel`
/// and `engel-clamped` (S7 C_E, unclamped / clamped per channel to α); `normalised` (S7 C_N).
/// The approximations are built from integral functions and clamp a ≤ 1 − 10⁻⁶.
enum class PreintColor { kFull, kEngel, kEngelClamped, kNormalised };
/// Table lookup at x = s_f(W_pi − 1), y = s_b(W_pi − 1): bilinear (default) or nearest node.
enum class PreintLookup { kBilinear, kNearest };
/// Construction of a `full` table (§3.3): `sliding` (exact incremental van Herk/Gil–Werman
/// windows, O(W_pi² q), default) or `brute-force` (one quadrature per entry, O(W_pi³ q)).
enum class PreintBuilder { kSliding, kBruteForce };

inline constexpr EnumName<PreintVariant> kPreintVariantNames[] = {{PreintVariant::kTable, "table"}, {PreintVariant::kExact, "exact"}};
constexpr std::span<const EnumName<PreintVariant>> enumNames(PreintVariant) { return kPreintVariantNames; }
inline constexpr EnumName<PreintColor> kPreintColorNames[] = {{PreintColor::kFull, "full"}, {PreintColor::kEngel, "engel"}, {PreintColor::kEngelClamped, "engel-clamped"}, {PreintColor::kNormalised, "normalised"}};
constexpr std::span<const EnumName<PreintColor>> enumNames(PreintColor) { return kPreintColorNames; }
inline constexpr EnumName<PreintLookup> kPreintLookupNames[] = {{PreintLookup::kBilinear, "bilinear"}, {PreintLookup::kNearest, "nearest"}};
constexpr std::span<const EnumName<PreintLookup>> enumNames(PreintLookup) { return kPreintLookupNames; }
inline constexpr EnumName<PreintBuilder> kPreintBuilderNames[] = {{PreintBuilder::kSliding, "sliding"}, {PreintBuilder::kBruteForce, "brute-force"}};
constexpr std::span<const EnumName<PreintBuilder>> enumNames(PreintBuilder) { return kPreintBuilderNames; }
inline const char* preintVariantName(PreintVariant v) { return enumName(v).data(); }
inline const char* preintColorName(PreintColor c) { return enumName(c).data(); }
inline const char* preintLookupName(PreintLookup l) { return enumName(l).data(); }
inline const char* preintBuilderName(PreintBuilder b) { return enumName(b).data(); }

struct PreintOptions {
  PreintVariant variant = PreintVariant::kTable;
  PreintColor color = PreintColor::kFull;
  PreintLookup lookup = PreintLookup::kBilinear;
  PreintBuilder builder = PreintBuilder::kSliding;
  /// W_pi ≥ 2; default: the 1-D TF's W (W_eff for analytic TFs), at least 2.
  std::optional<int> resolution;
  /// q ≥ 1 sub-steps per table cell; default max(1, ⌈4W/(W_pi − 1)⌉).
  std::optional<int> substeps;
};

/// `render.postclass` (§13 `gt`, [S]): adaptive postclass, the converged truth's integrator.
/// With a tolerance ε > 0 every lattice segment is split at the grid planes it crosses (on
/// each piece the trilinear field is a cubic in t) and each piece is refined by halving: the
/// piece's one-sample composite (rule `mid`) against the composite of its halves, until
/// |Δ| ≤ ε·ℓ/D (D the box diagonal, so a ray's pieces sum to at most ε); the halves are kept
/// and |Δ| is their error estimate (exact for first-order convergence and above). Pieces at
/// `min_piece` stop unrefined and count in the estimate too. Double lane only.
struct PostclassOptions {
  double adaptiveTolerance = 0.0;  ///< ε per pixel (max over RGBA); 0 = off (plain postclass)
  std::optional<double> minPiece;  ///< shortest piece, world units; default dt_ref / 2^30
  bool adaptive() const { return adaptiveTolerance > 0.0; }
};

/// TF-space stepping of `peak-chord` / `peak-spline` (`render.chord_stepping`, §8 S10, §17
/// item 6): `corrected` (default) s_j = j/n, j = 0..n−1 (and n on the ray's last segment);
/// `literal` the paper's printed stepping with the corrected increment d_s = Δs/‖W ⊙ (f1 − f0)‖,
/// s = 0, d_s, 2d_s, … while s < 1 (only s = 0 when f0 = f1; s = 1 added on the last segment).
enum class ChordStepping { kCorrected, kLiteral };
inline constexpr EnumName<ChordStepping> kChordSteppingNames[] = {{ChordStepping::kCorrected, "corrected"}, {ChordStepping::kLiteral, "literal"}};
constexpr std::span<const EnumName<ChordStepping>> enumNames(ChordStepping) { return kChordSteppingNames; }
inline const char* chordSteppingName(ChordStepping c) { return enumName(c).data(); }
/// `peak-spline` tangents (`render.spline_tangents`, §9 S11, §17 item 8): `catmull-rom`
/// (default, κ = 1) or `paper-literal` (κ = 2, the printed f1 − f−1 and f2 − f0).
enum class SplineTangents { kCatmullRom, kPaperLiteral };
inline constexpr EnumName<SplineTangents> kSplineTangentsNames[] = {{SplineTangents::kCatmullRom, "catmull-rom"}, {SplineTangents::kPaperLiteral, "paper-literal"}};
constexpr std::span<const EnumName<SplineTangents>> enumNames(SplineTangents) { return kSplineTangentsNames; }
inline const char* splineTangentsName(SplineTangents t) { return enumName(t).data(); }
/// `peak-spline` sample count (`render.spline_length`, §9): n from the chord length (S10,
/// default `chord`) or from the length of the Bézier control polygon (`polygon-length`).
enum class SplineLength { kChord, kPolygon };
inline constexpr EnumName<SplineLength> kSplineLengthNames[] = {{SplineLength::kChord, "chord"}, {SplineLength::kPolygon, "polygon-length"}};
constexpr std::span<const EnumName<SplineLength>> enumNames(SplineLength) { return kSplineLengthNames; }
inline const char* splineLengthName(SplineLength l) { return enumName(l).data(); }

/// `peak1d` options (`render.peak1d`, docs/algorithms.md §6). Detection `exact` (binary search in
/// the sorted peak list, default) or `table` (Knoll-faithful W_p × W_p table, candidates
/// verified by the exact half-open rule, §6.2). Solver `reference` iterates Illinois regula
/// falsi until |Δc| ≤ 10⁻⁹ℓ or 64 iterations; `gpu` runs plain regula falsi for `iterations`
/// steps (§6.3). The peak opacity rule is render.peak_opacity, shared by every peak mode.
enum class PeakDetection { kExact, kTable };
enum class PeakSolver { kReference, kGpu };
enum class PeakOpacity { kConstant, kCorrected };
inline constexpr EnumName<PeakDetection> kPeakDetectionNames[] = {{PeakDetection::kExact, "exact"}, {PeakDetection::kTable, "table"}};
constexpr std::span<const EnumName<PeakDetection>> enumNames(PeakDetection) { return kPeakDetectionNames; }
inline constexpr EnumName<PeakSolver> kPeakSolverNames[] = {{PeakSolver::kReference, "reference"}, {PeakSolver::kGpu, "gpu"}};
constexpr std::span<const EnumName<PeakSolver>> enumNames(PeakSolver) { return kPeakSolverNames; }
inline constexpr EnumName<PeakOpacity> kPeakOpacityNames[] = {{PeakOpacity::kConstant, "constant"}, {PeakOpacity::kCorrected, "corrected"}};
constexpr std::span<const EnumName<PeakOpacity>> enumNames(PeakOpacity) { return kPeakOpacityNames; }
inline const char* peakDetectionName(PeakDetection d) { return enumName(d).data(); }
inline const char* peakSolverName(PeakSolver s) { return enumName(s).data(); }
inline const char* peakOpacityName(PeakOpacity o) { return enumName(o).data(); }

/// A user-supplied isovalue surface (§6.1): contributes only as a peak, with reference
/// opacity `alpha` ∈ [0, 1] and non-premultiplied colour `color`.
struct DiracPeak {
  double value = 0.5;
  double alpha = 1.0;
  glm::dvec3 color{1.0};
};

struct Peak1dOptions {
  int maxPeaks = 1;                  ///< P_max ∈ [1, 4] peaks per segment (§6.2 default 1)
  bool peakReplacesRegular = false;  ///< drop the regular sample in segments with a peak
  PeakDetection detection = PeakDetection::kExact;
  int tableResolution = 256;         ///< W_p (table detection), [1, 4096]
  PeakSolver solver = PeakSolver::kReference;
  int iterations = 4;                ///< K of solver `gpu`, [1, 64]
  double minOpacity = 0.0;           ///< a_min: TF peaks with a(v) < a_min are ignored
  bool tfPeaks = true;               ///< take peaks from the TF (else Diracs only)
  std::vector<DiracPeak> diracs;
};

/// How the `isosurface-mesh` oracle extracts its mesh (`render.isosurface.extractor`):
/// `flying-edges` (vtkFlyingEdges3D, default) or `marching-cubes` (vtkMarchingCubes). Both
/// place vertices on grid edges by linear interpolation of the node values, so on every edge
/// the mesh meets the trilinear field exactly.
enum class IsoExtractor { kFlyingEdges, kMarchingCubes };
inline constexpr EnumName<IsoExtractor> kIsoExtractorNames[] = {{IsoExtractor::kFlyingEdges, "flying-edges"}, {IsoExtractor::kMarchingCubes, "marching-cubes"}};
constexpr std::span<const EnumName<IsoExtractor>> enumNames(IsoExtractor) { return kIsoExtractorNames; }
inline const char* isoExtractorName(IsoExtractor e) { return enumName(e).data(); }
/// The oracle's normal AOV and shading normal (`render.isosurface.normals`): `vertex` (default)
/// interpolates the extractor's per-vertex normals (central-difference gradients of the node
/// values) with the hit's barycentrics; `face` is the triangle's geometric normal. Either is
/// turned toward the camera.
enum class IsoNormals { kVertex, kFace };
inline constexpr EnumName<IsoNormals> kIsoNormalsNames[] = {{IsoNormals::kVertex, "vertex"}, {IsoNormals::kFace, "face"}};
constexpr std::span<const EnumName<IsoNormals>> enumNames(IsoNormals) { return kIsoNormalsNames; }
inline const char* isoNormalsName(IsoNormals n) { return enumName(n).data(); }

/// `render.isosurface`: what the oracle extracts (src/scene/isosurface_target.h resolves it).
/// `channel` names a volume channel, or `axis` a TF-space axis whose channel is used; neither:
/// the channel of TF-space axis 0. `value` is in channel units; without it the value comes
/// from a Dirac-like TF (one Dirac of a 1-D peak1d TF, or the single 1-D Gaussian lobe or
/// sup-of-Gaussians centre, mapped back through the axis range).
struct IsosurfaceOptions {
  bool requested = false;           ///< the block was given, or the mode is isosurface-mesh
  std::string channel;              ///< empty: from `axis`, else TF-space axis 0
  std::optional<int> axis;          ///< TF-space axis whose channel to use
  std::optional<double> value;      ///< channel units; empty: derived from the TF
  IsoExtractor extractor = IsoExtractor::kFlyingEdges;
  IsoNormals normals = IsoNormals::kVertex;
};

/// `render.skipping` (docs/algorithms.md §14.4): exact empty-space skipping over macrocells of
/// `macrocell` cells, and monotonic-segment skipping of peak searches. Neither changes a
/// pixel (I7); both only save work. A scene that does not name the block is not changed by
/// it (its hash stays), and the values used are recorded in the render's stats.
struct SkipOptions {
  bool empty = true;
  bool monotonic = true;
  int macrocell = 8;  ///< cells per macrocell edge, [1, 256]
};

struct RenderOptions {
  /// render.mode "isosurface-mesh": the scene is rendered by the isosurface-mesh oracle
  /// (src/oracle, the CLI routes it), not by a segment integrator; `mode` is then unused.
  bool isosurfaceMesh = false;
  Mode mode = Mode::kPostclass;
  double dt = 1.0;                  ///< world-space step Δt, > 0
  std::optional<double> dtRef;      ///< reference step; default per C9
  double ds = 2.0;                  ///< TF-space step in texels (peak/chord modes), > 0
  std::optional<int> tfRes;         ///< overrides the TF resolution W where the TF has one
  TagRule tagRule = TagRule::kBack;
  OpacityCorrection correction = OpacityCorrection::kExact;
  OpacityLawKind opacityLaw = OpacityLawKind::kNative;
  double vtkUnitDistance = 1.0;    ///< `vtk` law: ScalarOpacityUnitDistance, world units, > 0
  double osprayDensityScale = 1.0; ///< `ospray` law: densityScale, > 0
  /// `render.volume_box` (§1.2): `node` (default, the node hull) or `opengl-half-texel`, the
  /// labelled compatibility box [−½, N − ½] voxels with clamp-to-edge (VolumeBox).
  VolumeBox volumeBox = VolumeBox::kNode;
  ShadingOptions shading;
  PreintOptions preint;             ///< `preint` only (§3)
  PostclassOptions postclass;       ///< `postclass` only: the adaptive truth integrator (§13)
  Peak1dOptions peak1d;             ///< `peak1d` only (§6)
  IsosurfaceOptions isosurface;     ///< `isosurface-mesh` and --compare-oracle only
  /// `render.peak_opacity` of every peak mode (peak1d §6.4, peak-separable §7, peak-chord /
  /// peak-spline / scanline §8, §17 items 5/9): `constant` (default) α = a at the peak,
  /// step-independent; `corrected` α = corr(a, ℓ) (→ postclass as Δt → 0, I21).
  PeakOpacity peakOpacity = PeakOpacity::kConstant;
  ChordStepping chordStepping = ChordStepping::kCorrected; ///< peak-chord / peak-spline (§8)
  SplineTangents splineTangents = SplineTangents::kCatmullRom;  ///< peak-spline (§9)
  SplineLength splineLength = SplineLength::kChord;             ///< peak-spline (§9)
  /// `peak-separable` bisection (§7, `render.bisection_solver`): `gpu` (default) K_bis =
  /// `render.bisection_steps` halvings (default 8, [1, 60]); `reference` until hi − lo ≤ 10⁻⁹ℓ,
  /// at most 60.
  PeakSolver bisectionSolver = PeakSolver::kGpu;
  int bisectionSteps = 8;
  double ert = 0.0;                 ///< early-termination threshold on T, in [0, 1); 0 = off
  Precision precision = Precision::kDouble;
  /// `render.packet_width` (packet lane only): breakpoints per SIMD call, 1–8 (default 8).
  /// Work only, never a pixel; lets tests run every active-lane count.
  int packetWidth = 8;
  PacketMath packetMath = PacketMath::kSimd;  ///< `render.packet_math` (packet lane only)
  glm::dvec3 background{0.0};       ///< composited behind the volume, each in [0, 1]
  /// n_max of §14.2: the most TF-space samples one segment may take (chord and quadrature
  /// modes). Hits are counted in the stats and warned about.
  std::int64_t maxTfSamples = std::int64_t(1) << 16;
  int threads = 0;                  ///< 0: all hardware threads
  int tileSize = 16;                ///< tile edge in pixels, ≥ 1
  SkipOptions skipping;             ///< work only: never changes a pixel (I7)
  /// `render.channel_layout` (work only, never a pixel; read when given): the storage order
  /// the scene's volume is given when it loads (peakcast/volume.h ChannelLayout); empty =
  /// `auto` (autoChannelLayout). The render's stats record the layout used.
  std::optional<ChannelLayout> channelLayout;
};

/// Checks every numeric option (dt > 0 finite, ds > 0 finite, tf_res ≥ 1, ert ∈ [0,1),
/// background ∈ [0,1]^3, threads ≥ 0, tile ≥ 1); `where` prefixes the message.
Status validateOptions(const RenderOptions& options, const std::string& where);

/// What render.mode names: the mode, or the isosurface-mesh oracle.
inline std::string_view renderModeName(const RenderOptions& o) {
  return o.isosurfaceMesh ? kIsosurfaceMeshName : modeName(o.mode);
}

/// A distributed rank's share of every ray (#22, src/dist/distributed.h): the segments whose
/// front point R(t0) has zLo ≤ z < zHi (world z, computed in double from the ray's origin and
/// direction; ±∞ at the outermost slabs). Each segment has exactly one owner; R(t0)'s z is
/// monotone along a ray, so a rank's segments of a ray are one contiguous run, never split.
struct SegmentOwner {
  double zLo = -std::numeric_limits<double>::infinity();
  double zHi = std::numeric_limits<double>::infinity();
};

}  // namespace peakcast
