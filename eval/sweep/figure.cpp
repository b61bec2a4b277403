#include "eval/sweep/figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "core/interrupt.h"
#include "core/paths.h"
#include "eval/sweep/mosaic.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/scene_io.h"
#include "peakcast/metrics.h"
#include "peakcast/modes.h"
#include "peakcast/renderer.h"
#include "peakcast/transfer_function.h"

namespace peakcast::eval {

namespace fs = std::filesystem;
using io::Json;

namespace {

constexpr int kFontSize = 13;  // mosaic.cpp's label size
constexpr const char* kFont = "DejaVuSans";
constexpr int kPad = 4;
constexpr int kBarWidth = 10;  // the heat maps' colour bar, pixels
constexpr int kMaxColumns = 4;  // figure.png and diffs.png: at most this many tiles per row
/// TF tile: the TF is sampled kTfSub × kTfSub times per pixel and the most opaque sample
/// kept, so S13's lobes (σ ≈ 0.0055, a fifth of a pixel of a 128-px tile) stay visible.
constexpr int kTfSub = 4;
/// The colour bar's top when every frame equals the reference: ε_gt of §13 (2^−12).
constexpr double kMinHeatScale = 1.0 / 4096.0;

/// x in the fewest digits that read back as x.
std::string shortest(double x) {
  if (!std::isfinite(x)) return std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
  char b[40];
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(b, sizeof b, "%.*g", p, x);
    if (std::strtod(b, nullptr) == x) break;
  }
  if (std::strchr(b, 'e') && x == std::floor(x) && std::fabs(x) < 1e15) std::snprintf(b, sizeof b, "%.0f", x);
  return b;
}
std::string fixed1(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.1f", x);
  return b;
}
std::string sig3(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// `s` with `prefix` in front of its message, code kept.
Status withContext(const Status& s, const std::string& prefix) {
  switch (s.code()) {
    case ErrorCode::kBadInput: return Status::badInput(prefix + s.message());
    case ErrorCode::kInterrupted: return s;
    default: return Status::failure(prefix + s.message());
  }
}

float srgbEncode(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return float(v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055);
}

bool isPeakMode(const std::string& mode) { return mode.rfind("peak", 0) == 0; }

bool fileNameSafe(const std::string& s) {
  if (s.empty() || s[0] == '.') return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
  });
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

/// "(a) postclass dt 4 ds 2 W 1024" (ASCII: OIIO 2.4's render_text draws Δ and − as boxes).
std::string frameTitle(const FigureFrame& f) {
  std::string s = "(" + f.label + ") " + f.mode + " dt " + shortest(f.dt);
  if (f.ds) s += " ds " + shortest(*f.ds);
  if (f.tfRes) s += " W " + std::to_string(*f.tfRes);
  return s;
}

/// The frames' RGBA spread: per pixel, the largest max − min over frames of one channel.
std::vector<double> frameSpread(const std::vector<const Film*>& films) {
  const std::size_t n = films[0]->pixelCount();
  std::vector<double> d(n, 0.0);
  for (std::size_t p = 0; p < n; ++p)
    for (int c = 0; c < 4; ++c) {
      double lo = films[0]->rgba[4 * p + c], hi = lo;
      for (const Film* f : films) {
        lo = std::min(lo, f->rgba[4 * p + c]);
        hi = std::max(hi, f->rgba[4 * p + c]);
      }
      const double s = hi - lo;
      if (s > d[p] || std::isnan(s)) d[p] = std::isnan(s) ? 1.0 : s;
    }
  return d;
}

/// The cw×ch window with the largest sum of `d` (summed-area table); ties go to the first
/// in row-major order of its top-left corner, so the choice is deterministic.
std::array<int, 4> bestWindow(const std::vector<double>& d, int w, int h, int cw, int ch) {
  std::vector<double> sat(std::size_t(w + 1) * std::size_t(h + 1), 0.0);
  const auto at = [&](int x, int y) -> double& { return sat[std::size_t(y) * std::size_t(w + 1) + std::size_t(x)]; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) at(x + 1, y + 1) = d[std::size_t(y) * w + x] + at(x, y + 1) + at(x + 1, y) - at(x, y);
  std::array<int, 4> best{(w - cw) / 2, (h - ch) / 2, cw, ch};
  double bestSum = 0.0;
  for (int y = 0; y + ch <= h; ++y)
    for (int x = 0; x + cw <= w; ++x) {
      const double s = at(x + cw, y + ch) - at(x, y + ch) - at(x + cw, y) + at(x, y);
      if (s > bestSum) {
        bestSum = s;
        best = {x, y, cw, ch};
      }
    }
  return best;
}

/// The rectangle `r` of `film`, enlarged k× by nearest texel.
Film cropFilm(const Film& film, const std::array<int, 4>& r, int k) {
  Film c;
  c.resize(r[2] * k, r[3] * k);
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const std::size_t src = std::size_t(r[1] + y / k) * std::size_t(film.width) + std::size_t(r[0] + x / k);
      for (int ch = 0; ch < 4; ++ch) c.rgba[4 * (std::size_t(y) * c.width + x) + ch] = film.rgba[4 * src + ch];
    }
  return c;
}

/// The TF as a w×h picture (linear RGB in a Film). 1-D: the opacity a = 1 − e^{−κ} as a curve
/// over u (left to right), filled with the colour, above a strip of the colour. 2-D and
/// higher: rgb·a over the unit square of axes 0 (right) and 1 (up) in the largest centred
/// square, further axes at 0.5, over black.
Film tfTile(const TransferFunction& tf, int w, int h) {
  Film f;
  f.resize(w, h);
  const int dims = tfDims(tf);
  const auto set = [&](int x, int y, double r, double g, double b) {
    double* p = &f.rgba[4 * (std::size_t(y) * w + x)];
    p[0] = r, p[1] = g, p[2] = b, p[3] = 1.0;
  };
  /// The most opaque of kTfSub (1-D) or kTfSub² sub-samples of a pixel: opacity, colour.
  const auto sample = [&](double u0a, double u0b, double u1a, double u1b, double& alpha, glm::dvec3& color) {
    alpha = -1.0;
    color = glm::dvec3(0.0);
    double u[kMaxTfDims] = {0.5, 0.5, 0.5, 0.5};
    for (int j = 0; j < (dims == 1 ? 1 : kTfSub); ++j)
      for (int i = 0; i < kTfSub; ++i) {
        u[0] = u0a + (u0b - u0a) * (i + 0.5) / kTfSub;
        if (dims > 1) u[1] = u1a + (u1b - u1a) * (j + 0.5) / kTfSub;
        const TfValue v = evalTf(tf, u);
        const double a = std::isfinite(v.kappa) ? -std::expm1(-v.kappa) : 1.0;
        if (a > alpha) {
          alpha = a;
          color = v.color;
        }
      }
    alpha = std::max(alpha, 0.0);  // NaN opacities everywhere: transparent
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) set(x, y, 1.0, 1.0, 1.0);
  if (dims == 1) {
    const int strip = std::max(1, h / 6), plot = std::max(1, h - strip - 1);
    int prev = -1;
    for (int x = 0; x < w; ++x) {
      double a = 0.0;
      glm::dvec3 c(0.0);
      sample(double(x) / w, double(x + 1) / w, 0.0, 0.0, a, c);
      for (int y = h - strip; y < h; ++y) set(x, y, c.r, c.g, c.b);
      const int top = int(std::lround(std::clamp(a, 0.0, 1.0) * (plot - 1)));  // rows above the plot's bottom
      for (int k = 0; k < top; ++k) set(x, plot - 1 - k, 0.5 + 0.5 * c.r, 0.5 + 0.5 * c.g, 0.5 + 0.5 * c.b);
      const int lo = prev < 0 ? top : std::min(prev, top), hi = prev < 0 ? top : std::max(prev, top);
      for (int k = lo; k <= hi; ++k) set(x, plot - 1 - k, 0.0, 0.0, 0.0);
      prev = top;
    }
    return f;
  }
  const int s = std::min(w, h), x0 = (w - s) / 2, y0 = (h - s) / 2;
  for (int j = 0; j < s; ++j)
    for (int i = 0; i < s; ++i) {
      double a = 0.0;
      glm::dvec3 c(0.0);
      sample(double(i) / s, double(i + 1) / s, 1.0 - double(j + 1) / s, 1.0 - double(j) / s, a, c);
      set(x0 + i, y0 + j, a * c.r, a * c.g, a * c.b);
    }
  return f;
}

std::string axisName(const TfAxis& a) {
  switch (a.kind) {
    case TfAxisKind::kChannel: return a.channel;
    case TfAxisKind::kGradientMagnitude: return "|grad " + a.channel + "|";
    case TfAxisKind::kInverseGradientMagnitude: return "1 - |grad " + a.channel + "|";
  }
  return a.channel;
}

/// The heat map with a colour bar (0 at the bottom, `scale` at the top) to its right and a
/// one-line caption under it, `canvasW` wide, written as an 8-bit sRGB PNG to `path`.
Status writeHeatPng(const Film& heat, double scale, const std::string& caption, int canvasW, const std::string& path) {
  namespace IBA = OIIO::ImageBufAlgo;
  const int w = heat.width, h = heat.height;
  const int canvasH = kPad + h + kPad + kFontSize + 6;
  std::vector<float> px(std::size_t(canvasW) * std::size_t(canvasH) * 3, 1.0f);
  const auto put = [&](int x, int y, double r, double g, double b) {
    float* p = &px[3 * (std::size_t(y) * std::size_t(canvasW) + std::size_t(x))];
    p[0] = srgbEncode(r), p[1] = srgbEncode(g), p[2] = srgbEncode(b);
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double* c = &heat.rgba[4 * (std::size_t(y) * w + x)];
      put(kPad + x, kPad + y, c[0], c[1], c[2]);
    }
  const int barX = kPad + w + kPad;
  for (int y = 0; y < h; ++y) {
    const std::array<double, 3> c = viridisLinear(h > 1 ? 1.0 - double(y) / (h - 1) : 1.0);
    for (int x = 0; x < kBarWidth; ++x) put(barX + x, kPad + y, c[0], c[1], c[2]);
  }
  OIIO::ImageBuf canvas(OIIO::ImageSpec(canvasW, canvasH, 3, OIIO::TypeDesc::FLOAT));
  if (!canvas.set_pixels(canvas.roi(), OIIO::TypeDesc::FLOAT, px.data()))
    return Status::failure(path + ": " + canvas.geterror());
  const float ink[3] = {0.05f, 0.05f, 0.05f};
  const int textX = barX + kBarWidth + kPad;
  if (!IBA::render_text(canvas, textX, kPad + kFontSize, sig3(scale), kFontSize, kFont, ink) ||
      !IBA::render_text(canvas, textX, kPad + h, "0", kFontSize, kFont, ink) ||
      !IBA::render_text(canvas, kPad, kPad + h + kPad + kFontSize, caption, kFontSize, kFont, ink))
    return Status::failure(path + ": cannot draw a label: " + canvas.geterror());
  if (!canvas.write(path, OIIO::TypeDesc::UINT8)) return Status::failure(path + ": cannot write: " + canvas.geterror());
  return Status::ok();
}

/// `text` into `temp`, the temporary of `target` (named in the message).
Status writeText(const std::string& temp, const std::string& target, const std::string& text) {
  std::ofstream f(temp, std::ios::binary);
  f << text;
  f.close();
  return f ? Status::ok() : Status::failure(target + ": cannot write");
}

struct FrameRun {
  FigureFrame frame;
  io::LoadedScene loaded;
  Film film;
  RenderStats stats;
};

}  // namespace

Expected<FigureResult> renderFigure(const std::string& scenePath, const std::string& outDir, const FigureOptions& options) {
  namespace IBA = OIIO::ImageBufAlgo;
  if (options.repeats < 1) return Status::badInput("figure: repeats must be ≥ 1, got " + std::to_string(options.repeats));
  if (options.warmup < 0) return Status::badInput("figure: warmup must be ≥ 0, got " + std::to_string(options.warmup));
  if (options.threads < 0) return Status::badInput("figure: threads must be ≥ 0, got " + std::to_string(options.threads));
  if (!(options.zoom >= 1.0 && options.zoom <= 1024.0))
    return Status::badInput("figure: zoom must lie in [1, 1024], got " + shortest(options.zoom));
  if (options.size && ((*options.size)[0] < 1 || (*options.size)[1] < 1 || (*options.size)[0] > 16384 ||
                       (*options.size)[1] > 16384))
    return Status::badInput("figure: size must be W, H in [1, 16384]");

  // The scene as written: its validated "figure" block, and the volume into the cache.
  io::VolumeCache cache;
  Expected<io::LoadedScene> base = io::loadScene(scenePath, Json(), &cache);
  if (!base) return base.status();
  if (!base->resolved.contains("figure"))
    return Status::badInput(scenePath + ": figure: the scene has no \"figure\" block (peakcast figure renders "
                            "the frames it lists: {\"paper\", \"frames\": [{\"label\", \"mode\", \"dt\", ...}]})");
  const Json& fig = base->resolved["figure"];
  FigureResult result;
  result.scene = scenePath;
  result.paper = fig.value("paper", std::string());
  result.notes = fig.value("notes", std::string());
  result.sceneHash = base->hash;
  if (fig.contains("hypotheses")) result.hypotheses = fig["hypotheses"].get<std::vector<std::string>>();

  // Frames: labels must make distinct, plain file names.
  const Json& framesJson = fig["frames"];
  std::set<std::string> names{"figure.png", "tf.png", "crops.png", "diffs.png", "frames.csv", "figure.json"};
  std::vector<FrameRun> runs(framesJson.size());
  for (std::size_t i = 0; i < framesJson.size(); ++i) {
    const Json& j = framesJson[i];
    FigureFrame& f = runs[i].frame;
    f.label = j.at("label").get<std::string>();
    f.mode = j.at("mode").get<std::string>();
    f.note = j.value("note", std::string());
    if (j.contains("ds")) f.ds = j["ds"].get<double>();
    if (j.contains("tf_res")) f.tfRes = j["tf_res"].get<int>();
    if (j.contains("paper_fps")) f.paperFps = j["paper_fps"].get<double>();
    const std::string where = scenePath + ": figure.frames[" + std::to_string(i) + "] (label '" + f.label + "')";
    if (!fileNameSafe(f.label))
      return Status::badInput(where + ": label: peakcast figure names files after it; use letters, digits, '_', "
                                      "'-' and '.' (not first)");
    for (const char* suffix : {".png", ".exr", "_diff.png", "_crop.png"})
      if (!names.insert(f.label + suffix).second)
        return Status::badInput(where + ": label: its output " + f.label + suffix + " is another output's name");

    f.patch = j.contains("patch") ? j["patch"] : Json::object();
    Json ours = Json::object();
    ours["render"]["mode"] = f.mode;
    if (j.contains("dt")) ours["render"]["dt"] = j["dt"];
    if (f.ds) ours["render"]["ds"] = *f.ds;
    if (f.tfRes) ours["render"]["tf_res"] = *f.tfRes;
    if (options.size) ours["camera"]["size"] = {(*options.size)[0], (*options.size)[1]};
    f.patch.merge_patch(ours);

    Expected<io::LoadedScene> l = io::loadScene(scenePath, f.patch, &cache);
    if (!l) return withContext(l.status(), "frame '" + f.label + "' (figure.frames[" + std::to_string(i) + "]): ");
    runs[i].loaded = std::move(*l);
    Scene& scene = runs[i].loaded.scene;
    if (options.threads > 0) scene.render.threads = options.threads;
    f.dt = scene.render.dt;
    f.width = scene.camera.width;
    f.height = scene.camera.height;
    f.sceneHash = runs[i].loaded.hash;
    if (f.width != runs[0].frame.width || f.height != runs[0].frame.height)
      return Status::badInput(where + ": renders " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                              ", frame '" + runs[0].frame.label + "' " + std::to_string(runs[0].frame.width) + "x" +
                              std::to_string(runs[0].frame.height) + " (a figure's frames share one size)");
  }

  // Render and time every frame before anything is written.
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (interruptRequested()) return interruptedStatus();
    FrameRun& run = runs[i];
    FigureFrame& f = run.frame;
    const std::string where = "frame '" + f.label + "' (figure.frames[" + std::to_string(i) + "], " + f.mode + "): ";
    for (int w = 0; w < options.warmup; ++w)
      if (Expected<Film> x = render(run.loaded.scene); !x) return withContext(x.status(), where);
    for (int r = 0; r < options.repeats; ++r) {
      RenderStats st;
      Expected<Film> x = render(run.loaded.scene, &st);
      if (!x) return withContext(x.status(), where);
      if (r == 0) {
        run.film = std::move(*x);
        run.stats = st;
      }
      f.times.push_back(st.wallSeconds);
    }
    f.timeMedian = median(f.times);
    f.timeMin = *std::min_element(f.times.begin(), f.times.end());
    f.fps = f.timeMedian > 0.0 ? 1.0 / f.timeMedian : 0.0;
    f.tableSeconds = run.stats.tableSeconds;
    f.threads = run.stats.threads;
    if (options.onFrame) options.onFrame(f);
  }

  // The reference: postclass at the smallest Δt, else the smallest Δt.
  int ref = -1;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (runs[i].frame.mode == "postclass" && (ref < 0 || runs[i].frame.dt < runs[std::size_t(ref)].frame.dt)) ref = int(i);
  const bool postclassRef = ref >= 0;
  if (ref < 0) {
    ref = 0;
    for (std::size_t i = 1; i < runs.size(); ++i)
      if (runs[i].frame.dt < runs[std::size_t(ref)].frame.dt) ref = int(i);
  }
  result.reference = ref;
  const Film& refFilm = runs[std::size_t(ref)].film;
  std::vector<Film> heats(runs.size());
  double heatMax = 0.0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    Expected<ImageMetrics> m = computeMetrics(runs[i].film, refFilm);
    if (!m) return m.status();
    runs[i].frame.rmseVsReference = m->rmse;
    runs[i].frame.maxAbsVsReference = m->maxAbs;
    if (std::isfinite(m->maxAbs)) heatMax = std::max(heatMax, m->maxAbs);
  }
  result.heatScale = std::max(heatMax, kMinHeatScale);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    Expected<Film> hm = errorHeatMap(runs[i].film, refFilm, result.heatScale);
    if (!hm) return hm.status();
    heats[i] = std::move(*hm);
  }

  // The crop: 1/zoom of each side where the frames differ most; reference, then the first
  // peak-mode frame, then the others in frame order.
  const int W = runs[0].frame.width, H = runs[0].frame.height;
  const int cw = std::clamp(int(std::lround(W / options.zoom)), 1, W), ch = std::clamp(int(std::lround(H / options.zoom)), 1, H);
  const int cropScale = std::max(1, int(std::lround(options.zoom)));
  {
    std::vector<const Film*> films;
    for (const FrameRun& r : runs) films.push_back(&r.film);
    result.cropRect = bestWindow(frameSpread(films), W, H, cw, ch);
  }
  result.cropOrder.push_back(ref);
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (int(i) != ref && isPeakMode(runs[i].frame.mode)) {
      result.cropOrder.push_back(int(i));
      break;
    }
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (std::find(result.cropOrder.begin(), result.cropOrder.end(), int(i)) == result.cropOrder.end())
      result.cropOrder.push_back(int(i));

  if (!IBA::text_size("Ag", kFontSize, kFont).defined())
    return Status::failure(std::string("figure labels: font ") + kFont +
                           " not found (Debian: fonts-dejavu-core; OIIO searches /usr/share/fonts)");
  if (interruptRequested()) return interruptedStatus();
  std::error_code ec;
  // Bad input, not a failure (#24): an existing file, or a file in the way of the path.
  for (fs::path q = fs::path(outDir); !q.empty(); q = q.parent_path()) {
    if (fs::exists(q, ec) && !fs::is_directory(q, ec))
      return Status::badInput("-o " + outDir + ": " + q.string() + " is a file, not a directory");
    if (q == q.parent_path()) break;
  }
  fs::create_directories(outDir, ec);
  if (!isDirectory(outDir)) return Status::failure(outDir + ": cannot create the output directory");
  const fs::path dir(outDir);
  const auto out = [&](const std::string& name) { return (dir / name).string(); };
  result.panel = out("figure.png");
  result.tfImage = out("tf.png");
  result.diffs = out("diffs.png");
  result.csv = out("frames.csv");
  result.json = out("figure.json");
  if (options.crops) result.crops = out("crops.png");

  io::AtomicOutputs outputs;
  std::vector<std::string> pngTemp(runs.size()), diffTemp(runs.size()), cropTemp(runs.size());
  const FigureFrame& refFrame = runs[std::size_t(ref)].frame;
  const std::string refName = refFrame.label + ": " + refFrame.mode + " dt " + shortest(refFrame.dt) +
                              (postclassRef ? "" : " (no postclass frame: the smallest dt)");
  std::vector<std::string> captions(runs.size());
  int heatW = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    captions[i] = "|" + runs[i].frame.label + " - " + refFrame.label + "|, reference " + refName;
    heatW = std::max(heatW, IBA::text_size(captions[i], kFontSize, kFont).width() + 2 * kPad);
  }
  heatW = std::max(heatW, kPad + W + kPad + kBarWidth + kPad + IBA::text_size(sig3(result.heatScale), kFontSize, kFont).width() + kPad);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    FrameRun& run = runs[i];
    FigureFrame& f = run.frame;
    f.exr = out(f.label + ".exr");
    f.image = out(f.label + ".png");
    f.diff = out(f.label + "_diff.png");
    const Json stats{{"rays", run.stats.rays}, {"rays_hit", run.stats.raysHit}, {"segments", run.stats.segments},
                     {"samples", run.stats.samples}, {"wall_seconds", run.stats.wallSeconds},
                     {"table_seconds", run.stats.tableSeconds}, {"threads", run.stats.threads}};
    const std::map<std::string, std::string> meta{{"scene", run.loaded.resolved.dump()},
                                                  {"scene_hash", run.loaded.hash},
                                                  {"version", PEAKCAST_VERSION},
                                                  {"mode", f.mode},
                                                  {"stats", stats.dump()},
                                                  {"figure_frame", f.label},
                                                  {"figure_times", Json(f.times).dump()}};
    if (Status s = io::writeExr(run.film, outputs.add(f.exr), meta); !s) return s;
    pngTemp[i] = outputs.add(f.image);
    if (Status s = io::writePng(run.film, pngTemp[i]); !s) return s;
    diffTemp[i] = outputs.add(f.diff);
    if (Status s = writeHeatPng(heats[i], result.heatScale, captions[i], heatW, diffTemp[i]); !s) return s;
    if (options.crops) {
      f.crop = out(f.label + "_crop.png");
      cropTemp[i] = outputs.add(f.crop);
      if (Status s = io::writePng(cropFilm(run.film, result.cropRect, cropScale), cropTemp[i]); !s) return s;
    }
  }

  // figure.png: the frames, then the TF.
  std::vector<MosaicTile> tiles;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const FigureFrame& f = runs[i].frame;
    std::string second = fixed1(f.timeMedian * 1e3) + " ms, " + fixed1(f.fps) + " fps";
    if (f.paperFps) second += " (paper: " + shortest(*f.paperFps) + " fps)";
    tiles.push_back({pngTemp[i], frameTitle(f) + "\n" + second});
  }
  {
    const Scene& scene = base->scene;
    const int dims = tfDims(scene.tf);
    std::string axes = "u: " + axisName(scene.tfSpace.axes[0]);
    if (dims > 1) axes = "x: " + axisName(scene.tfSpace.axes[0]) + ", y: " + axisName(scene.tfSpace.axes[1]);
    if (dims > 2) axes += ", others 0.5";
    const std::string type = base->resolved.contains("transfer_function")
                                 ? base->resolved["transfer_function"].value("type", std::string("tf"))
                                 : std::string("tf");
    const std::string tfTemp = outputs.add(result.tfImage);
    if (Status s = io::writePng(tfTile(scene.tf, W, H), tfTemp); !s) return s;
    tiles.push_back({tfTemp, "TF (" + type + ", the scene's)\n" + axes});
  }
  for (const MosaicTile& t : tiles) result.panelLabels.push_back(t.label);
  result.panelColumns = std::min<int>(kMaxColumns, int(tiles.size()));
  if (Status s = writeMosaic(tiles, result.panelColumns, outputs.add(result.panel)); !s) return s;

  std::vector<MosaicTile> diffTiles;
  for (std::size_t i = 0; i < runs.size(); ++i)
    diffTiles.push_back({diffTemp[i], "(" + runs[i].frame.label + ") " + runs[i].frame.mode + " dt " +
                                          shortest(runs[i].frame.dt) + "\nRMSE " + sig3(runs[i].frame.rmseVsReference) +
                                          ", max " + sig3(runs[i].frame.maxAbsVsReference)});
  if (Status s = writeMosaic(diffTiles, std::min<int>(kMaxColumns, int(diffTiles.size())), outputs.add(result.diffs)); !s)
    return s;

  if (options.crops) {
    std::vector<MosaicTile> cropTiles;
    for (int i : result.cropOrder) {
      const FigureFrame& f = runs[std::size_t(i)].frame;
      cropTiles.push_back({cropTemp[std::size_t(i)],
                           frameTitle(f) + "\n" + (i == ref ? std::string("reference") : "RMSE " + sig3(f.rmseVsReference))});
    }
    if (Status s = writeMosaic(cropTiles, int(cropTiles.size()), outputs.add(result.crops)); !s) return s;
  }

  // frames.csv and figure.json.
  std::ostringstream csv;
  csv << "label,mode,dt,ds,tf_res,width,height,time_median_s,time_min_s,repeats,fps,paper_fps,rmse_vs_reference,image\n";
  Json frames = Json::array();
  for (const FrameRun& run : runs) {
    const FigureFrame& f = run.frame;
    csv << csvField(f.label) << "," << f.mode << "," << shortest(f.dt) << "," << (f.ds ? shortest(*f.ds) : "") << ","
        << (f.tfRes ? std::to_string(*f.tfRes) : "") << "," << f.width << "," << f.height << "," << shortest(f.timeMedian)
        << "," << shortest(f.timeMin) << "," << f.times.size() << "," << shortest(f.fps) << ","
        << (f.paperFps ? shortest(*f.paperFps) : "") << "," << shortest(f.rmseVsReference) << ","
        << csvField(fs::path(f.image).filename().string()) << "\n";
    Json j{{"label", f.label},
           {"mode", f.mode},
           {"dt", f.dt},
           {"ds", f.ds ? Json(*f.ds) : Json()},
           {"tf_res", f.tfRes ? Json(*f.tfRes) : Json()},
           {"paper_fps", f.paperFps ? Json(*f.paperFps) : Json()},
           {"note", f.note},
           {"patch", f.patch},
           {"scene_hash", f.sceneHash},
           {"width", f.width},
           {"height", f.height},
           {"times_s", f.times},
           {"time_median_s", f.timeMedian},
           {"time_min_s", f.timeMin},
           {"fps", f.fps},
           {"table_seconds", f.tableSeconds},
           {"threads", f.threads},
           {"samples", run.stats.samples},
           {"segments", run.stats.segments},
           {"rmse_vs_reference", io::finiteOrNull(f.rmseVsReference)},
           {"max_abs_vs_reference", io::finiteOrNull(f.maxAbsVsReference)},
           {"image", fs::path(f.image).filename().string()},
           {"exr", fs::path(f.exr).filename().string()},
           {"diff", fs::path(f.diff).filename().string()},
           {"crop", f.crop.empty() ? Json() : Json(fs::path(f.crop).filename().string())}};
    frames.push_back(j);
  }
  Json optionsJson{{"size", options.size ? Json{(*options.size)[0], (*options.size)[1]} : Json()},
                   {"repeats", options.repeats},
                   {"warmup", options.warmup},
                   {"threads", options.threads},
                   {"crops", options.crops},
                   {"zoom", options.zoom}};
  Json record{{"peakcast_version", PEAKCAST_VERSION},
              {"scene", scenePath},
              {"scene_hash", result.sceneHash},
              {"paper", result.paper},
              {"hypotheses", result.hypotheses},
              {"notes", result.notes},
              {"options", optionsJson},
              {"timing", "seconds per render of the rays only (RenderStats.wall_seconds: no loading, tables or "
                         "writing); median and min over the timed repeats after the warm-up renders"},
              {"reference", {{"label", refFrame.label}, {"mode", refFrame.mode}, {"dt", refFrame.dt},
                             {"rule", postclassRef ? "postclass at the smallest dt among the frames"
                                                   : "no postclass frame: the frame with the smallest dt"}}},
              {"heat_scale", result.heatScale},
              {"crop", {{"x", result.cropRect[0]}, {"y", result.cropRect[1]}, {"width", result.cropRect[2]},
                        {"height", result.cropRect[3]}, {"scale", cropScale}, {"enabled", options.crops}}},
              {"panel_columns", result.panelColumns},
              {"frames", frames}};
  Json order = Json::array();
  for (int i : result.cropOrder) order.push_back(runs[std::size_t(i)].frame.label);
  record["crop"]["order"] = order;
  if (Status s = writeText(outputs.add(result.csv), result.csv, csv.str()); !s) return s;
  if (Status s = writeText(outputs.add(result.json), result.json, record.dump(2) + "\n"); !s) return s;
  if (interruptRequested()) return interruptedStatus();
  if (Status s = outputs.commit(); !s) return s;
  for (const FrameRun& run : runs) result.frames.push_back(run.frame);
  return result;
}

}  // namespace peakcast::eval
