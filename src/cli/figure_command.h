// peakcast figure: render the frames of a scene's "figure" block as the paper's figure —
// labelled panels, zoomed crops, heat maps, frames.csv and figure.json (eval/sweep/figure.h).
#pragma once

#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace peakcast::cli {

struct FigureArgs {
  std::string scene;
  std::string output;
  std::optional<std::string> size;  ///< WxH: camera.size of every frame (default: the scene's)
  int repeats = 5;
  int warmup = 1;
  int threads = 0;
  double zoom = 4.0;
  bool noCrops = false;
  bool quiet = false;
};

CLI::App* addFigureCommand(CLI::App& app, FigureArgs& args);
int runFigure(const FigureArgs& args);

}  // namespace peakcast::cli
