// peakcast — the conformance suite (eval/conformance/README.md): small scenes across every DVR
// mode and TF dimension, reference EXRs rendered by peakcast in `double`, and the check that
// judges another implementation's images against them scene by scene, with the reference's
// probe trace (include/peakcast/probe.h) of the first failing pixel.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "peakcast/metrics.h"
#include "peakcast/renderer.h"
#include "peakcast/scene.h"
#include "peakcast/status.h"

namespace peakcast::eval {

/// When a test image conforms: no value pair is non-finite, RMSE ≤ maxRmse, and at most a
/// fraction maxFractionAbove of the pixels has some RGBA |test − reference| > threshold.
/// Errors are over linear RGBA (RGB composited over the background), as `peakcast compare`.
struct ConformanceTolerance {
  double threshold = 4e-3;
  double maxFractionAbove = 0.0;
  double maxRmse = 1e-3;
};

struct ConformanceScene {
  std::string name;       ///< also the image file name: NAME.exr
  std::string sceneFile;  ///< path of the scene JSON (as resolved from the suite directory)
  std::string covers;     ///< what the scene exercises, for the report
  ConformanceTolerance tolerance;
};

/// `suite.json` of a suite directory ("peakcast_conformance": 1).
struct ConformanceSuite {
  std::string dir;           ///< the suite directory
  std::string file;          ///< its suite.json
  std::string referenceDir;  ///< reference EXRs, NAME.exr (default DIR/reference)
  std::string description;
  ConformanceTolerance defaults;
  std::vector<ConformanceScene> scenes;  ///< in file order; names unique
};

/// Reads DIR/suite.json. Unknown keys, duplicate or unsafe names (anything but letters, digits,
/// '_', '-' and '.'), missing scene files and impossible tolerances are Status::badInput
/// naming the file and the field.
Expected<ConformanceSuite> loadConformanceSuite(const std::string& dir);

/// The scenes named in `only` (all when empty), in suite order; an unknown name is bad input.
Expected<std::vector<const ConformanceScene*>> selectScenes(const ConformanceSuite& suite,
                                                            const std::vector<std::string>& only);

enum class ConformanceVerdict { kPass, kFail, kMissing, kUnreadable };
std::string_view verdictName(ConformanceVerdict v);  ///< "pass", "fail", "missing", "unreadable"

struct ConformanceOutcome {
  std::string name;
  ConformanceVerdict verdict = ConformanceVerdict::kPass;
  std::string reason;  ///< why it failed (empty on pass)
  ConformanceTolerance tolerance;
  std::optional<ImageMetrics> metrics;  ///< when both images were read and their sizes agree
  /// The first failing pixel in row-major order (row 0 at the top): the first pixel above the
  /// threshold, or, when the scene fails on RMSE or non-finite values alone, the worst pixel.
  std::optional<std::array<int, 2>> pixel;
  std::array<double, 4> testRgba{}, referenceRgba{};  ///< at `pixel`
  /// The reference's trace of `pixel` (io::probeJson: the scene in double, every segment);
  /// null when there is no pixel or probing was off.
  io::Json probe;
};

struct ConformanceCheckOptions {
  std::vector<std::string> only;  ///< scene names; empty: all
  bool probe = true;              ///< trace the first failing pixel
};

/// Judges TEST_DIR/NAME.exr against the suite's reference for every selected scene. Missing
/// or unreadable test images are outcomes (kMissing / kUnreadable), not errors; a bad suite, a
/// missing test directory or a missing reference image is Status::badInput.
Expected<std::vector<ConformanceOutcome>> checkConformance(const ConformanceSuite& suite, const std::string& testDir,
                                                           const ConformanceCheckOptions& options = {});

/// Report documents of a check: JSON (every metric, tolerance, pixel and trace) and Markdown
/// (one row per scene, then each failure with its pixel and a summary of its trace).
io::Json conformanceReportJson(const ConformanceSuite& suite, const std::string& testDir,
                               const std::vector<ConformanceOutcome>& outcomes);
std::string conformanceReportMarkdown(const ConformanceSuite& suite, const std::string& testDir,
                                      const std::vector<ConformanceOutcome>& outcomes);

/// Renders the selected scenes into OUT_DIR/NAME.exr (created if missing) at `precision`,
/// each written atomically with the resolved scene as metadata (as `peakcast render`), then
/// OUT_DIR/MANIFEST.json: `command`, the peakcast version, the precision and, per scene, its
/// scene file, mode, scene hash and rgbaSha256 of its image. This is how the references are
/// made (precision double; eval/conformance/regenerate.sh) and how peakcast's own float path
/// is checked. `progress`, when set, is called with each scene's name before it renders.
struct ConformanceRenderOptions {
  std::vector<std::string> only;
  Precision precision = Precision::kDouble;
  int threads = 0;  ///< 0: all cores (the images do not depend on it, I8)
  std::string command;  ///< the command line recorded in MANIFEST.json
  std::function<void(const std::string&)> progress;
  /// Renders one scene; empty: peakcast::render (the CPU path). The CLI's `--backend gpu`
  /// passes the GLSL path here; `backend` names it in MANIFEST.json.
  std::function<Expected<Film>(const Scene&, RenderStats*)> render;
  std::string backend = "cpu";
};
/// SHA-256 of a film's RGBA as the EXR stores it: 32-bit floats, row-major, R G B A per pixel,
/// in the machine's (little-endian) byte order. It identifies the pixels whatever the EXR's
/// header holds (OpenImageIO stamps a DateTime).
std::string rgbaSha256(const Film& film);

Status renderConformance(const ConformanceSuite& suite, const std::string& outDir,
                         const ConformanceRenderOptions& options = {});

/// Writes every selected scene with its volume as files, for renderers that do not generate
/// peakcast's synthetic data: OUT_DIR/NAME.json (the scene, "volume" replaced by
/// {"file": "NAME.volume.json"}) and OUT_DIR/NAME.volume.json + NAME.volume.raw (the grid
/// channels the scene uses, float32, raw+JSON as io::writeRawVolume writes them). The exported
/// scene renders exactly the reference. A scene with an analytic (not sampled) channel is bad
/// input: the suite's volumes are grids, so that every implementation sees the same data.
Status exportConformance(const ConformanceSuite& suite, const std::string& outDir, const std::vector<std::string>& only = {});

}  // namespace peakcast::eval
