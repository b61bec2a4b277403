#include "eval/peers/peer_cases.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

namespace peakcast::peers {

namespace {

/// The two TFs of the issue's performance comparison, as 1024-texel piecewise-linear textures
/// over the Marschner–Lobb range [0, 1]:
///  * `transparent`: a ≈ 0.002…0.006 per voxel everywhere, so no sample is skipped, no ray
///    terminates early and every sample is composited (T stays ≥ 0.996^443 ≈ 0.17 along the
///    256³ diagonal);
///  * `band`: the opaque band of docs/algorithms.md's ML scenes (a peak 0.7 at ρ = 0.5, zero outside
///    [0.45, 0.55]), where VTK's min-max space leaping and early termination act.
const char* tfJson(const std::string& tf) {
  if (tf == "transparent")
    return R"({"type": "piecewise-linear", "alpha": "opacity", "resolution": 1024, "filter": "linear",
               "points": [[0.0, 0.002, [0.2, 0.4, 1.0]], [1.0, 0.006, [1.0, 0.6, 0.2]]]})";
  return R"({"type": "piecewise-linear", "alpha": "opacity", "resolution": 1024, "filter": "linear",
             "points": [[0.0, 0.0, [0.2, 0.3, 0.9]], [0.45, 0.0, [0.2, 0.3, 0.9]], [0.5, 0.7, [1.0, 0.8, 0.3]],
                        [0.55, 0.0, [0.9, 0.2, 0.1]], [1.0, 0.0, [0.9, 0.2, 0.1]]]})";
}

/// A sampled N³ Marschner–Lobb volume (node values, trilinear: what VTK is given) seen from
/// the direction of eval/scenes/ml_sampled_grid.json, the box filling ~70% of a 30° view.
std::string mlScene(int n, int size, const std::string& tf) {
  const double c = 0.5 * (n - 1);
  std::ostringstream s;
  s << R"({"peakcast": 1, "volume": {"generator": "marschner-lobb", "dims": [)" << n << ", " << n << ", " << n
    << R"(], "sampled": true}, "tf_space": [{"channel": "value", "range": [0, 1]}], "transfer_function": )"
    << tfJson(tf) << R"(, "camera": {"projection": "perspective", "eye": [)" << c + 1.90 * n << ", "
    << c + 1.40 * n << ", " << c + 1.65 * n << "], \"target\": [" << c << ", " << c << ", " << c
    << R"(], "up": [0, 0, 1], "fov_deg": 30, "size": [)" << size << ", " << size
    << R"(]}, "render": {"mode": "postclass", "background": [0, 0, 0]}})";
  return s.str();
}

std::vector<PeerCase> mlGrid(const std::string& preset, int n, int size, const std::vector<int>& threads, bool gpu) {
  std::vector<PeerCase> out;
  for (const char* tf : {"transparent", "band"})
    for (double dt : {1.0, 0.25})
      for (int t : threads) {
        PeerCase c;
        c.label = "ml" + std::to_string(n) + " " + tf;
        c.sceneText = mlScene(n, size, tf);
        c.dt = dt;
        c.threads = t;
        c.gpu = gpu;
        c.overrides = matchedOverrides(dt, t);
        (void)preset;
        out.push_back(std::move(c));
      }
  return out;
}

}  // namespace

io::Json matchedOverrides(double dt, int threads) {
  io::Json r = {{"opacity_law", "vtk"}, {"vtk_unit_distance", 1.0}, {"ert", kVtkFixedPointErt}, {"threads", threads}};
  if (dt > 0.0) r["dt"] = dt;
  return io::Json{{"render", r}};
}

std::vector<PeerCase> casesFromFiles(const std::vector<std::string>& files, int threads, int gpu) {
  std::vector<PeerCase> out;
  for (const std::string& f : files) {
    PeerCase c;
    c.label = std::filesystem::path(f).stem().string();
    c.scenePath = f;
    c.threads = threads > 0 ? threads : 2;
    c.gpu = gpu != 0;
    c.dt = 0.0;  // the scene's
    c.overrides = matchedOverrides(0.0, c.threads);
    out.push_back(std::move(c));
  }
  return out;
}

Expected<std::vector<PeerCase>> makePreset(const std::string& name, const std::string& scenesDir, int threads, int gpu) {
  if (name == "quick") return mlGrid(name, 64, 128, {threads > 0 ? threads : 1}, gpu != 0);
  if (name == "perf") {
    std::vector<int> t = threads > 0 ? std::vector<int>{threads} : std::vector<int>{1, 2};
    return mlGrid(name, 256, 512, t, gpu == 1);
  }
  if (name == "scenes") {
    std::vector<std::string> files;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(scenesDir, ec))
      if (e.path().extension() == ".json") files.push_back(e.path().string());
    if (ec || files.empty()) return Status::badInput(scenesDir + ": no peer scenes (*.json) found");
    std::sort(files.begin(), files.end());
    return casesFromFiles(files, threads, gpu);
  }
  return Status::badInput("--preset: '" + name + "' is not a preset (scenes, quick, perf)");
}

}  // namespace peakcast::peers
