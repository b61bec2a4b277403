// peakcast — sweeps: scenes × modes × Δt × Δs × W (× precision × peak opacity rule), each
// timed and scored against a converged ground truth (docs/algorithms.md §13), one row per
// configuration in a resumable results.csv.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "io/scene_io.h"
#include "peakcast/enum_names.h"
#include "oracle/feature_oracle.h"
#include "peakcast/renderer.h"
#include "peakcast/status.h"

namespace peakcast::eval {

/// How the ground truth converges (§13 `gt`, [S]; spec key ground_truth.method).
enum class GtMethod {
  kAdaptive,  ///< one render of adaptive postclass (render.postclass) to a per-pixel bound
  kHalving,   ///< Δt halved until consecutive images agree (the earlier rule, no plane splits)
};
inline constexpr EnumName<GtMethod> kGtMethodNames[] = {{GtMethod::kAdaptive, "adaptive"}, {GtMethod::kHalving, "halving"}};
constexpr std::span<const EnumName<GtMethod>> enumNames(GtMethod) { return kGtMethodNames; }

/// Ground-truth options (§13 `gt`): postclass, rule `mid`, double, ε_ert = 0. `adaptive`
/// (default): the lattice at δ0, every segment split at the grid planes and refined per ray
/// until the per-pixel error estimate is ≤ `bound`; pieces stop at `minDt`. `halving`: Δt
/// halved from δ0 until two consecutive images differ by ≤ `tolerance` (max-abs over RGBA)
/// twice in a row, or δ < `minDt`.
struct GroundTruthOptions {
  GtMethod method = GtMethod::kAdaptive;
  double bound = 1e-6;                ///< adaptive: the per-pixel bound (max over RGBA)
  std::optional<double> dt0;          ///< δ0; default min(dt_ref/2, smallest swept Δt / 2)
  double tolerance = 1.0 / 4096.0;    ///< halving: ε_gt = 2^−12 (§13)
  std::optional<double> minDt;        ///< δ_min (halving, default dt_ref·2^−12) / min_piece (adaptive, dt_ref·2^−30)
  int maxLevels = 16;                 ///< halving: at most this many halvings (a bound on time)
  std::string cacheDir;               ///< where converged images are kept by key (default DIR/gt_cache)
};

/// An extra product beside the spec's main one (spec key "grids"): its own scenes (a subset of
/// the spec's, by name), modes and lists; precision and backend are the spec's. Every row of
/// a grid is judged against the scene's own truths (its TF at the scene's W, not at the row's
/// tf_res), so rows of different W are scored against one reference (§16 H4: the quality a
/// smaller TF costs).
struct SweepGrid {
  std::string name;                          ///< recorded in the report
  std::vector<std::size_t> scenes;           ///< indices into SweepSpec::scenes (grid-only scenes included)
  std::vector<std::string> modes;
  std::vector<double> dt;
  std::vector<std::optional<double>> ds;     ///< nullopt: the scene's
  std::vector<std::optional<int>> tfRes;     ///< nullopt: the scene's
  std::vector<std::string> peakOpacity;
};

struct SweepSpec {
  std::string path;                   ///< the spec file (messages, relative scene paths)
  std::string name;
  std::vector<std::string> scenes;    ///< scene files, resolved against the spec's directory
  std::vector<std::string> sceneNames;  ///< as written in the spec (row keys do not depend on the cwd)
  /// scenes[0, mainScenes) are the spec's "scenes" (the main product, the segment statistics and
  /// H9's ambiguity); the rest are files only a grid names (their figures are rendered too).
  std::size_t mainScenes = 0;
  std::optional<std::array<int, 2>> size;  ///< camera.size override for every scene
  std::vector<std::string> modes;
  std::vector<double> dt;
  /// Δt lists that replace `dt` for the modes named ("dt_by_mode": {"postclass": [...]}): a
  /// dense baseline beside sparse peak modes without rendering the whole product.
  std::map<std::string, std::vector<double>> dtByMode;
  std::vector<std::optional<double>> ds;        ///< nullopt: the scene's
  std::vector<std::optional<int>> tfRes;        ///< nullopt: the scene's
  std::vector<std::string> precision;           ///< "double" | "float"
  std::vector<std::string> peakOpacity;         ///< "constant" | "corrected" (peak modes)
  std::vector<std::string> backend;             ///< "cpu" | "gpu" (the GLSL path renders in float)
  int repeats = 3;                    ///< timed renders per configuration
  int warmup = 1;                     ///< untimed renders before them
  int threads = 0;                    ///< 0: every core
  double threshold = 1e-2;            ///< a pixel is "above" when some RGBA value errs by more
  GroundTruthOptions groundTruth;
  /// The feature truth's options (spec key "feature_truth": floor, prominence, step,
  /// self_check_rays; docs/algorithms.md §13.1); cached beside the ground truth.
  oracle::FeatureOracleOptions featureTruth;
  /// The depth tolerance τ_z a row's Z_hit is matched with (spec key feature_truth.tau_z, §13.1
  /// [S]): "max-dt-voxel" (default, max(Δt, 1 voxel): each row at its own step) or "voxel" (1 voxel
  /// for every row, so rows of different Δt, and k_eq under F1, are matched alike). The value
  /// used is each row's tau_z column; rows keep the rule they were scored with when a sweep
  /// resumes, so another rule needs another output directory.
  std::string tauZRule = "max-dt-voxel";
  /// Spec key "figures" ({"repeats": N, "warmup": N} or true): render every scene's
  /// figure.frames (eval/sweep/figure.h) into DIR/figures/<scene stem>/ at the spec's size,
  /// after the rows. Absent: no figures.
  bool figures = false;
  int figureRepeats = 5, figureWarmup = 1;
  std::vector<SweepGrid> grids;       ///< spec key "grids": extra products (SweepGrid)
  io::Json document;                  ///< the spec as read (copied into the output folder)
};

/// Parses a sweep spec (strict: unknown keys, empty lists and impossible values are bad input
/// naming the file and field).
Expected<SweepSpec> loadSweepSpec(const std::string& path);

/// One configuration: a point of the product, with the parameters that do not apply to its
/// mode left out (Δs only for modes that step in TF space, the peak opacity rule only for
/// peak modes), so no configuration is rendered twice.
struct SweepConfig {
  std::string scene;      ///< the file
  std::string sceneName;  ///< as the spec names it (in the key)
  std::string mode;
  std::string precision;
  double dt = 1.0;
  std::optional<double> ds;
  std::optional<int> tfRes;
  std::optional<std::string> peakOpacity;
  std::string backend = "cpu";
  /// Judged against the truths at the row's tf_res (the main product) or at the scene's own
  /// W (a grid's rows: SweepGrid). Not part of the key.
  bool truthAtRowTfRes = true;
  /// The row key: every field above, canonical (a resumed sweep skips rows with this key);
  /// "|backend=gpu" is appended for GPU rows only, so CPU keys are those of earlier versions.
  std::string key() const;
};

std::vector<SweepConfig> expandSweep(const SweepSpec& spec);

/// Whether Δs / the peak opacity rule changes a mode's image (used by expandSweep).
bool modeUsesDs(const std::string& mode);
bool modeUsesPeakOpacity(const std::string& mode);

/// The parameter patches a configuration is loaded with (io::loadScene overrides): the row's
/// render options, and its truths' (only what changes the reference image: size and W).
io::Json sweepRenderPatch(const SweepSpec& spec, const SweepConfig& c);
io::Json sweepTruthPatch(const SweepSpec& spec, const SweepConfig& c);
/// Which truth a configuration is judged against: its scene file and truth patch. Rows with one
/// id share one ground truth and one feature truth (and so one gt_key and ft_key).
std::string sweepTruthId(const SweepSpec& spec, const SweepConfig& c);

/// One shard of a sweep (`--shard I/N`, docs/sweeps.md "Sharded sweeps"): index in [1, count].
struct SweepShard {
  int index = 1, count = 1;
};

struct SweepProgress {
  std::size_t done = 0, total = 0, skipped = 0;
  double elapsedSeconds = 0.0, etaSeconds = 0.0;
  std::string what;
};

struct SweepRunOptions {
  std::function<void(const SweepProgress&)> progress;  ///< called before and after each row
  /// Non-fatal notes (a torn last row of results.csv dropped on resume); default: none shown.
  std::function<void(const std::string&)> warning;
  /// Stop cleanly after this many new rows (tests of resumption); < 0: no limit.
  long long stopAfterRows = -1;
  /// Renders a scene on the GLSL path (the CLI sets it when peakcast has one); a spec with
  /// backend "gpu" and no renderer here is bad input.
  std::function<Expected<Film>(const Scene&, RenderStats*)> gpuRender;
  /// Run only this shard's configurations (eval/sweep/shard.h assignShards) into `outDir`, with
  /// DIR/shard.json, and skip the post-row phase (finishSweep), which the merge runs.
  std::optional<SweepShard> shard;
  /// The truth cache folder, replacing ground_truth.cache and the default DIR/gt_cache
  /// (`--gt-cache`; shards share one).
  std::string gtCache;
  /// The command that resumes this shard, recorded in shard.json (the merge names it when the
  /// shard is unfinished); default: `peakcast sweep SPEC -o DIR --shard I/N [--gt-cache C]`.
  std::string resumeCommand;
};

struct SweepSummary {
  std::size_t rowsWritten = 0, rowsSkipped = 0, rowsTotal = 0, groundTruths = 0, groundTruthsCached = 0;
  std::size_t rowsNotApplicable = 0;  ///< configurations the mode cannot render (bad input: listed, not fatal)
};

/// Runs (or resumes) a sweep into `outDir`: results.csv (one row per configuration, appended
/// atomically as each finishes), ground_truth/<key>.json convergence records, report.md, and
/// spec.json (the spec as run). A killed sweep resumes where it stopped; finished rows are
/// never lost or duplicated. With options.shard, only the shard's rows (and shard.json,
/// not_applicable.json); the rest is the merge's (shard.h mergeShards).
Expected<SweepSummary> runSweep(const SweepSpec& spec, const std::string& outDir, const SweepRunOptions& options);

/// The post-row phase of a sweep, from the rows of DIR/results.csv and the records of
/// DIR/ground_truth: the mosaics, segment_stats.json, ambiguity.json, one_segment.json, the
/// figures (spec key "figures"), claims.md, not_applicable.json (`notApplicable`: a JSON list of
/// {"key", "reason"}) and report.md. runSweep calls it after the rows; a merge of shards once.
/// `progress` is the state the progress callback continues from; `volumes` may be null.
Status finishSweep(const SweepSpec& spec, const std::string& outDir, const io::Json& notApplicable,
                   const SweepRunOptions& options, SweepProgress progress = {}, io::VolumeCache* volumes = nullptr);

}  // namespace peakcast::eval
