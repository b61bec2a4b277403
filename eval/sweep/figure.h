// peakcast — a scene's paper figure: every frame of its "figure" block rendered and timed, as
// labelled panels with a TF tile, zoomed crops where the frames differ most, error heat maps
// against the finest postclass frame, frames.csv and figure.json.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "peakcast/status.h"

namespace peakcast::eval {

struct FigureFrame {
  std::string label, mode, note;
  double dt = 0.0;                 ///< the Δt rendered (the frame's, else the scene's)
  std::optional<double> ds;        ///< as the frame gives it
  std::optional<int> tfRes;        ///< as the frame gives it
  std::optional<double> paperFps;  ///< the frame rate the paper reports
  std::vector<double> times;       ///< seconds per timed render (RenderStats::wallSeconds: rays only)
  double timeMedian = 0.0, timeMin = 0.0;
  double fps = 0.0;                ///< 1 / timeMedian
  double tableSeconds = 0.0;       ///< building the mode's tables (once per render, not timed)
  int threads = 0;                 ///< threads the renderer used
  int width = 0, height = 0;
  std::string sceneHash;           ///< the frame's resolved scene (patch applied)
  std::string image, exr;          ///< DIR/<label>.png, DIR/<label>.exr
  std::string diff;                ///< DIR/<label>_diff.png (empty without a reference)
  std::string crop;                ///< DIR/<label>_crop.png (empty with crops off)
  double rmseVsReference = 0.0;    ///< RMSE over RGBA against the reference frame
  double maxAbsVsReference = 0.0;
  io::Json patch;                  ///< the merge patch the frame was loaded with
};

struct FigureOptions {
  std::optional<std::array<int, 2>> size;  ///< camera.size of every frame (default: the scene's)
  int repeats = 5;     ///< timed renders per frame, ≥ 1
  int warmup = 1;      ///< untimed renders before them, ≥ 0
  int threads = 0;     ///< worker threads; 0: the scene's render.threads (default: every core)
  bool crops = true;   ///< write <label>_crop.png and crops.png
  double zoom = 4.0;   ///< crops cover 1/zoom of the width and height, enlarged round(zoom)×; ≥ 1
  /// Called after each frame is rendered and timed (before any file is written).
  std::function<void(const FigureFrame&)> onFrame;
};

struct FigureResult {
  std::string scene, paper, notes, sceneHash;
  std::vector<std::string> hypotheses;
  std::vector<FigureFrame> frames;
  /// The frame every heat map and RMSE is against: mode postclass with the smallest Δt (the
  /// first such in frame order); without a postclass frame, the frame with the smallest Δt.
  int reference = 0;
  double heatScale = 0.0;           ///< top of every heat map's colour bar (the largest error)
  std::array<int, 4> cropRect{0, 0, 0, 0};  ///< x, y, width, height in frame pixels (row 0 at the top)
  std::vector<int> cropOrder;       ///< frame indices, left to right, in crops.png
  std::vector<std::string> panelLabels;  ///< figure.png's tile labels, frames first, then "TF"
  int panelColumns = 0;
  std::string panel, tfImage, crops, diffs, csv, json;  ///< output paths (crops empty when off)
};

/// Renders the frames of `scenePath`'s "figure" block into `outDir` (created if missing): per
/// frame <label>.exr (as `peakcast render` writes it, metadata included), <label>.png,
/// <label>_diff.png (viridis |frame − reference| with a colour bar) and <label>_crop.png;
/// figure.png (the frames and a TF tile, at most 4 per row), tf.png, crops.png, diffs.png,
/// frames.csv and figure.json. Every frame is loaded as the scene with the merge patch
/// frame.patch + {"render": {mode, dt, ds, tf_res}} (+ {"camera": {"size"}} with
/// options.size), through one volume cache, and rendered options.warmup + options.repeats
/// times; the image is the first timed render's. Nothing is written until every frame has
/// rendered, and then all files are committed together (io::AtomicOutputs): a failure leaves
/// no output file. A scene without a "figure" block, a frame that does not load or render
/// (the message names its label), frames of different sizes, labels whose files collide and
/// bad options are Status::badInput; I/O failures Status::failure; an interrupt
/// Status::interrupted.
Expected<FigureResult> renderFigure(const std::string& scenePath, const std::string& outDir,
                                    const FigureOptions& options = {});

}  // namespace peakcast::eval
