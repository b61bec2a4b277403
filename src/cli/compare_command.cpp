#include "cli/compare_command.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "cli/report.h"
#include "core/paths.h"
#include "eval/sweep/flip.h"
#include "oracle/feature_oracle.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/image_metrics.h"
#include "core/json_reader.h"
#include "peakcast/metrics.h"

namespace peakcast::cli {

namespace fs = std::filesystem;
using io::Json;

namespace {

constexpr const char* kChannelNames[4] = {"R", "G", "B", "A"};

using io::finiteOrNull;

std::string pixelText(std::size_t index, int width) {
  if (width <= 0) return "-";
  return std::to_string(index % std::size_t(width)) + "," + std::to_string(index / std::size_t(width));
}

std::string sizeText(const Film& f) { return std::to_string(f.width) + "x" + std::to_string(f.height); }

bool samePath(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::absolute(a) == fs::absolute(b) || fs::equivalent(a, b, ec);
}

/// Checks an output path before anything is read: directory exists, not one of the inputs.
Status checkOutput(const std::string& flag, const std::string& path, const CompareArgs& args) {
  const fs::path dir = fs::path(path).parent_path();
  if (!dir.empty() && !isDirectory(dir))
    return Status::badInput(flag + " " + path + ": directory " + dir.string() + " does not exist");
  for (const std::string* input : {&args.test, &args.reference})
    if (samePath(path, *input)) return Status::badInput(flag + " " + path + ": would overwrite the input " + *input);
  return Status::ok();
}

Status checkArgs(const CompareArgs& a) {
  if (!std::isfinite(a.threshold) || a.threshold < 0.0)
    return Status::badInput("--threshold: must be finite and >= 0");
  if (a.allowFraction && !(*a.allowFraction >= 0.0 && *a.allowFraction <= 1.0))
    return Status::badInput("--allow-fraction: must lie in [0, 1]");
  if (a.ssimMin && !(*a.ssimMin >= -1.0 && *a.ssimMin <= 1.0))
    return Status::badInput("--ssim-min: must lie in [-1, 1]");
  if (a.heatScale && !(std::isfinite(*a.heatScale) && *a.heatScale > 0.0))
    return Status::badInput("--heat-scale: must be finite and > 0");
  if (!a.output.empty()) {
    const std::string ext = fs::path(a.output).extension().string();
    if (ext != ".exr" && ext != ".png") return Status::badInput("-o " + a.output + ": the heat map must be an .exr or .png path");
    if (Status s = checkOutput("-o", a.output, a); !s) return s;
  }
  if (!a.json.empty()) {
    if (Status s = checkOutput("--json", a.json, a); !s) return s;
    if (!a.output.empty() && samePath(a.json, a.output))
      return Status::badInput("--json " + a.json + ": is also the -o path");
  }
  return Status::ok();
}

std::string channelList(const io::ExrChannels& c) {
  std::string s = "R G B";
  if (c.alpha) s += " A";
  if (c.depth) s += " Z";
  return s;
}

Json statsJson(const std::array<io::ChannelStats, 4>& st) {
  Json j = Json::object();
  for (int c = 0; c < 4; ++c)
    j[kChannelNames[c]] = {{"min", st[c].min},       {"max", st[c].max},       {"mean", st[c].mean},
                           {"stddev", st[c].stddev}, {"finite", st[c].finite}, {"nan", st[c].nan},
                           {"inf", st[c].inf}};
  return j;
}

std::string rangeText(const std::array<io::ChannelStats, 4>& st) {
  std::ostringstream os;
  os << std::setprecision(4);
  std::size_t nonFinite = 0;
  for (int c = 0; c < 4; ++c) {
    os << (c ? "  " : "") << kChannelNames[c] << " [" << st[c].min << ", " << st[c].max << "]";
    nonFinite += st[c].nan + st[c].inf;
  }
  if (nonFinite) os << "  (" << nonFinite << " NaN/Inf values)";
  return os.str();
}

}  // namespace

CLI::App* addCompareCommand(CLI::App& app, CompareArgs& args) {
  CLI::App* c = app.add_subcommand("compare", "Compare a test EXR with a reference EXR: max-abs, RMSE, PSNR, SSIM, "
                                              "fraction above a threshold, feature recall; optional heat map");
  c->footer(
      "Errors are |TEST - REFERENCE| over all pixels and RGBA values (A = 1 where an EXR has no alpha); PSNR has "
      "peak 1; SSIM is the mean Gaussian-window (11x11, sigma 1.5, K1 0.01, K2 0.03) SSIM of the luminance of the "
      "RGB clamped to [0, 1]; feature recall = fraction of pixels with reference alpha > 0.1 where the test has "
      "alpha > 0.05. Depth statistics when both EXRs have Z. Pass: no pixel has a value differing by more than "
      "--threshold (or at most --allow-fraction of the pixels do), and SSIM >= --ssim-min when given. "
      "Exit 0 pass, 1 fail (or an output could not be written), 2 bad input (nothing is written).");
  c->add_option("test", args.test, "The EXR judged (any EXR with R, G, B channels)")->required();
  c->add_option("reference", args.reference, "The reference EXR it is judged against (feature recall uses its alpha)")
      ->required();
  c->add_option("--threshold", args.threshold, "A pixel is above when any RGBA value differs by more than this (default: 0.01)");
  c->add_option("--allow-fraction", args.allowFraction,
                "Pass while at most this fraction of the pixels is above the threshold (default: 0, none)");
  c->add_option("--ssim-min", args.ssimMin, "Also require SSIM >= this (default: no SSIM criterion)");
  c->add_option("-o,--output", args.output,
                "Write an error heat map: .exr (viridis RGB, A = 1, channel 'error' = per-pixel max-abs RGBA error) "
                "or .png (8-bit sRGB)");
  c->add_option("--heat-scale", args.heatScale,
                "Error mapped to the top (yellow) of the heat map; larger errors saturate (default: --threshold, "
                "else the max error if the threshold is 0)");
  c->add_option("--json", args.json, "Write every metric, the criteria and the verdict as JSON here");
  c->add_option("--feature-truth", args.featureTruth,
                "Score TEST's Z_hit channel against this feature truth (a sweep's gt_cache/ft_<key>.features; "
                "docs/algorithms.md §13.1): feature recall, precision, F1, hole/false/late rates, depth error");
  c->add_option("--tau-z", args.tauZ, "Feature matching tolerance, world units (with --feature-truth; default: --voxel)");
  c->add_option("--voxel", args.voxel, "World units per voxel, for depth errors in voxels (default: 1)");
  c->add_flag("--no-flip", args.noFlip, "Do not compute FLIP (LDR-FLIP of the sRGB previews via flip-evaluator)");
  c->add_flag("-q,--quiet", args.quiet, "Print only errors (the exit code gives the verdict)");
  return c;
}

int runCompare(const CompareArgs& args) {
  if (Status s = checkArgs(args); !s) return fail(s);
  io::ExrChannels testChannels, refChannels;
  Expected<Film> test = io::readExr(args.test, nullptr, &testChannels);
  if (!test) return fail(test.status());
  Expected<Film> ref = io::readExr(args.reference, nullptr, &refChannels);
  if (!ref) return fail(ref.status());
  if (test->width != ref->width || test->height != ref->height)
    return badInput("image sizes differ: " + args.test + " is " + sizeText(*test) + ", " + args.reference + " is " +
                    sizeText(*ref));

  MetricOptions options;
  options.threshold = args.threshold;
  Expected<ImageMetrics> metrics = computeMetrics(*test, *ref, options);
  if (!metrics) return fail(metrics.status());
  const ImageMetrics& m = *metrics;
  Expected<std::array<io::ChannelStats, 4>> testStats = io::rgbaStats(*test), refStats = io::rgbaStats(*ref);
  if (!testStats) return fail(testStats.status());
  if (!refStats) return fail(refStats.status());
  const bool depth = testChannels.depth && refChannels.depth;
  const DepthDiff dd = depth ? compareDepth(*test, *ref) : DepthDiff{};
  // §13.1 feature metrics, against a feature truth file.
  std::optional<oracle::FeatureScore> featureScore;
  if (!args.featureTruth.empty()) {
    if (!(args.voxel > 0.0 && std::isfinite(args.voxel))) return fail(Status::badInput("--voxel: must be finite and > 0"));
    const double tau = args.tauZ.value_or(args.voxel);
    if (!(tau > 0.0 && std::isfinite(tau))) return fail(Status::badInput("--tau-z: must be finite and > 0"));
    int w = 0, h = 0;
    Expected<std::vector<std::vector<oracle::Feature>>> truth = oracle::readFeatureFile(args.featureTruth, w, h);
    if (!truth) return fail(truth.status());
    Expected<oracle::FeatureScore> sc = oracle::scoreFeatures(*test, *truth, w, h, tau, args.voxel);
    if (!sc) return fail(Status::badInput(args.test + ": " + sc.status().message()));
    featureScore = *sc;
  }
  // §13.1 perceptual: LDR-FLIP of the two images' 8-bit sRGB previews (the reference first).
  std::optional<double> flip;
  std::string flipNote;
  if (!args.noFlip) {
    if (Status avail = eval::flipAvailable(); !avail) {
      flipNote = avail.message();
    } else {
      std::error_code ec;
      const fs::path dir = fs::temp_directory_path() / ("peakcast-compare-" + std::to_string(::getpid()));
      fs::create_directories(dir, ec);
      const std::string a = (dir / "reference.png").string(), b = (dir / "test.png").string();
      Status written = io::writePng(*ref, a);
      if (written) written = io::writePng(*test, b);
      Expected<std::vector<double>> f = written ? eval::meanFlip({{a, b}}) : Expected<std::vector<double>>(written);
      fs::remove_all(dir, ec);
      if (!f) return fail(f.status());
      flip = f->front();
    }
  }

  const bool fractionOk = args.allowFraction ? m.fracAbove <= *args.allowFraction : m.pixelsAbove == 0;
  const bool ssimOk = !args.ssimMin || m.ssim >= *args.ssimMin;
  const bool pass = fractionOk && ssimOk;
  // Default heat scale: the threshold (so "yellow" reads "above"), else the max error, else 1.
  double scale = args.heatScale ? *args.heatScale : args.threshold;
  if (!(scale > 0.0)) scale = std::isfinite(m.maxAbs) && m.maxAbs > 0.0 ? m.maxAbs : 1.0;

  Json j;
  j["test"] = args.test;
  j["reference"] = args.reference;
  j["size"] = {m.width, m.height};
  j["metrics"] = {{"max_abs", finiteOrNull(m.maxAbs)},
                  {"max_abs_pixel", {m.width ? m.worstPixel % std::size_t(m.width) : 0,
                                     m.width ? m.worstPixel / std::size_t(m.width) : 0}},
                  {"max_abs_channel", kChannelNames[m.worstChannel]},
                  {"mean_abs", finiteOrNull(m.meanAbs)},
                  {"rmse", finiteOrNull(m.rmse)},
                  {"psnr", finiteOrNull(m.psnr)},
                  {"ssim", finiteOrNull(m.ssim)},
                  {"pixels", std::size_t(m.width) * std::size_t(m.height)},
                  {"pixels_above", m.pixelsAbove},
                  {"frac_above", m.fracAbove},
                  {"feature_recall", m.featureRecall},
                  {"recall_pixels", m.recallPixels},
                  {"recalled_pixels", m.recalledPixels},
                  {"non_finite_pairs", m.nonFinite},
                  {"flip", flip ? Json(*flip) : Json()}};
  if (!flipNote.empty()) j["metrics"]["flip_unavailable"] = flipNote;
  if (featureScore) {
    const oracle::FeatureScore& f = *featureScore;
    j["features"] = {{"truth", args.featureTruth},     {"tau_z", f.tauZ},
                     {"voxel", args.voxel},            {"feature_rays", f.featureRays},
                     {"render_hits", f.renderHits},    {"hits", f.hits},
                     {"holes", f.holes},               {"late", f.late},
                     {"false", f.falseHits},           {"recall", f.recall},
                     {"precision", f.precision},       {"f1", f.f1},
                     {"hole_rate", f.holeRate},        {"false_rate", f.falseRate},
                     {"late_rate", f.lateRate},        {"depth_err_mean_vox", f.depthErrorMean},
                     {"depth_err_max_vox", f.depthErrorMax}};
  }
  j["definitions"] = {
      {"errors", "|test - reference| over all pixels and R, G, B, A values (A = 1 where an EXR has none)"},
      {"psnr", "-20 log10(rmse), peak 1; null when rmse = 0 (identical) or rmse = inf"},
      {"ssim", "mean SSIM (Wang et al. 2004) of Y = 0.2126 R + 0.7152 G + 0.0722 B, RGB clamped to [0, 1]; Gaussian "
               "window 11x11, sigma 1.5, clipped at the border and renormalised; K1 0.01, K2 0.03, L 1"},
      {"above", "a pixel is above when some RGBA value differs by more than the threshold"},
      {"feature_recall", "recalled_pixels / recall_pixels: pixels with reference A > 0.1 where test A > 0.05; 1 when "
                         "there are none"},
      {"non_finite", "a differing pair with a NaN or Inf member differs by +inf; JSON null = not finite"},
      {"flip", "mean LDR-FLIP (flip-evaluator) of the 8-bit sRGB previews, the reference first; null when not "
               "computed (flip_unavailable says why)"},
      {"features", "docs/algorithms.md §13.1: hit = test Z_hit within tau_z of the ray's first feature; hole = a feature "
                   "and no Z_hit; late = Z_hit near a later feature; false = no feature within tau_z; recall = "
                   "hits / feature_rays, precision = hits / (hits + false)"}};
  j["criteria"] = {{"threshold", args.threshold},
                   {"allow_fraction", args.allowFraction ? Json(*args.allowFraction) : Json()},
                   {"ssim_min", args.ssimMin ? Json(*args.ssimMin) : Json()},
                   {"fraction_ok", fractionOk},
                   {"ssim_ok", ssimOk}};
  j["pass"] = pass;
  j["stats"] = {{"test", statsJson(*testStats)}, {"reference", statsJson(*refStats)}};
  if (depth)
    j["depth"] = {{"pixels", dd.pixels},
                  {"hit_both", dd.hitBoth},
                  {"test_only", dd.testOnly},
                  {"reference_only", dd.referenceOnly},
                  {"neither", dd.neither},
                  {"mean_signed", dd.meanSigned},
                  {"mean_abs", dd.meanAbs},
                  {"rms", dd.rms},
                  {"max_abs", dd.maxAbs},
                  {"max_abs_pixel", {m.width ? dd.worstPixel % std::size_t(m.width) : 0,
                                     m.width ? dd.worstPixel / std::size_t(m.width) : 0}},
                  {"note", "Z of test - reference over pixels with finite Z in both, world units"}};
  else
    j["depth"] = Json();
  if (!args.output.empty()) j["heat_map"] = {{"path", args.output}, {"scale", scale}, {"colormap", "viridis"}};

  io::AtomicOutputs outputs;
  if (!args.output.empty()) {
    std::vector<double> error;
    Expected<Film> heat = errorHeatMap(*test, *ref, scale, &error);
    if (!heat) return fail(heat.status());
    const std::string temp = outputs.add(args.output);
    if (fs::path(args.output).extension() == ".png") {
      if (Status s = io::writePng(*heat, temp); !s) return fail(s);
    } else {
      std::vector<float> px(heat->pixelCount() * 5);
      for (std::size_t p = 0; p < heat->pixelCount(); ++p) {
        for (int c = 0; c < 4; ++c) px[5 * p + c] = float(heat->rgba[4 * p + c]);
        px[5 * p + 4] = float(error[p]);
      }
      const std::map<std::string, std::string> meta{
          {"heat_scale", Json(scale).dump()},
          {"heat_map", "RGB = viridis(min(error / heat_scale, 1)), linear; error = max over RGBA of |test - reference|"},
          {"compare", j.dump()},
          {"version", PEAKCAST_VERSION}};
      if (Status s = io::writeExrChannels(temp, heat->width, heat->height, {"R", "G", "B", "A", "error"}, px, meta); !s)
        return fail(s);
    }
  }
  if (!args.json.empty()) {
    const std::string temp = outputs.add(args.json);
    std::ofstream f(temp, std::ios::binary);
    f << j.dump(2) << "\n";
    f.close();
    if (!f) return fail(Status::failure(args.json + ": cannot write"));
  }
  if (Status s = outputs.commit(); !s) return fail(s);
  if (args.quiet) return pass ? 0 : 1;

  std::ostream& os = std::cout;
  os << "test:      " << args.test << " (" << sizeText(*test) << ", " << channelList(testChannels) << ")\n"
     << "reference: " << args.reference << " (" << sizeText(*ref) << ", " << channelList(refChannels) << ")\n"
     << std::setprecision(6) << "max abs:   " << m.maxAbs << " at pixel " << pixelText(m.worstPixel, m.width)
     << " channel " << kChannelNames[m.worstChannel] << "\n"
     << "mean abs:  " << m.meanAbs << "\n"
     << "rmse:      " << m.rmse << "\n"
     << "psnr:      " << m.psnr << " dB (peak 1)\n"
     << "ssim:      " << m.ssim << " (luminance, Gaussian 11x11, sigma 1.5)\n"
     << "above " << args.threshold << ": " << m.pixelsAbove << " of " << test->pixelCount() << " pixels ("
     << 100.0 * m.fracAbove << "%)\n"
     << "feature recall: " << m.featureRecall << " (" << m.recalledPixels << " of " << m.recallPixels
     << " pixels with reference alpha > 0.1 have alpha > 0.05)\n";
  if (m.nonFinite) os << "non-finite: " << m.nonFinite << " differing values with a NaN or Inf\n";
  if (flip) os << "flip:      " << *flip << " (mean LDR-FLIP of the sRGB previews)\n";
  if (!flipNote.empty()) os << "flip:      not computed: " << flipNote << "\n";
  if (featureScore)
    os << "features:  F1 " << featureScore->f1 << ", recall " << featureScore->recall << ", precision "
       << featureScore->precision << " (" << featureScore->hits << " hits, " << featureScore->holes << " holes, "
       << featureScore->late << " late, " << featureScore->falseHits << " false; tau_z " << featureScore->tauZ
       << "), depth error mean " << featureScore->depthErrorMean << " max " << featureScore->depthErrorMax << " voxels\n";
  os << "test range:      " << rangeText(*testStats) << "\n"
     << "reference range: " << rangeText(*refStats) << "\n";
  if (depth)
    os << "depth: " << dd.hitBoth << " pixels hit in both, " << dd.testOnly << " test only, " << dd.referenceOnly
       << " reference only; test - reference: mean " << dd.meanSigned << ", mean abs " << dd.meanAbs << ", rms "
       << dd.rms << ", max abs " << dd.maxAbs << " at pixel " << pixelText(dd.worstPixel, m.width) << "\n";
  if (!args.output.empty()) os << "heat map: " << args.output << " (viridis, top = error >= " << scale << ")\n";
  if (!args.json.empty()) os << "json: " << args.json << "\n";
  os << "result: " << (pass ? "PASS" : "FAIL");
  if (!fractionOk)
    os << " (" << m.pixelsAbove << " pixels above " << args.threshold << ", allowed fraction "
       << (args.allowFraction ? *args.allowFraction : 0.0) << ")";
  if (!ssimOk) os << " (ssim " << m.ssim << " < " << *args.ssimMin << ")";
  os << "\n";
  return pass ? 0 : 1;
}

}  // namespace peakcast::cli
